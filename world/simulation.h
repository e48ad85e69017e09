#pragma once

/// @file
/// Simulating an articulated object under scripted interactions: the testbed's spine.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/name_value.h"
#include "world/articulated_object.h"
#include "world/scripted_interaction.h"
#include "world/time_series.h"

namespace ipsim::world {

/// The integrators a simulation may use: Simbody's, and a CVODE driver of the project's own.
enum class IntegratorType {
  kCpodes,              ///< SUNDIALS CVODE via Simbody's CPodes: BDF, Newton; for stiff systems.
  kRungeKuttaMerson,    ///< Explicit, 4th order, error-controlled; the default for mechanisms.
  kRungeKutta3,         ///< Explicit, 3rd order, error-controlled.
  kRungeKuttaFeldberg,  ///< Explicit, 4th/5th order, error-controlled.
  kSemiExplicitEuler2,  ///< Semi-explicit Euler with error control.
  kVerlet,              ///< Velocity Verlet with error control.
  /// SUNDIALS CVODE driven by the project (world/cvode_integrator.h): BDF, Newton, for stiff
  /// systems like kCpodes at a fraction of its cost. Only for the scripted and hand simulations
  /// (world::CheckedStepper); the robot simulation rejects it.
  kSundialsCvode,
  /// Fixed implicit-Euler steps of max_step on the project's own small-tree dynamics
  /// (world/hand_object_stepper.h), the same physics as the others: the selector's fast
  /// simulate. Only for world::SimulateAction(); accuracy is not used.
  kImplicitEuler,
};

/// The name used in scenario files: "cpodes", "rk-merson", "rk3", "rk-feldberg",
/// "semi-explicit-euler2", "verlet", "cvode", "implicit-euler".
const char* ToString(IntegratorType type);

/// Parses a name of ToString(IntegratorType); false if unknown.
bool ParseIntegratorType(const std::string& name, IntegratorType* type);

/// Every integrator with its ToString() name, in declaration order.
std::vector<std::pair<std::string, IntegratorType>> IntegratorTypeNames();

/// How to integrate.
struct IntegratorSettings {
  IntegratorType type = IntegratorType::kRungeKuttaMerson;
  double accuracy = 1e-6;       ///< Relative local error target.
  double max_step = 0.01;       ///< Seconds.
  long max_steps = 20'000'000;  ///< A run that needs more is recorded as diverged.

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("type", &type)
                 .Choices(IntegratorTypeNames(), "integrator")
                 .Doc("Integrator: cpodes (stiff), rk-merson, rk3, rk-feldberg, "
                      "semi-explicit-euler2, verlet (Simbody's), cvode (stiff, SUNDIALS CVODE "
                      "driven by ipsim; not for the robot simulation), implicit-euler (fixed steps "
                      "of max_step "
                      "on ipsim's own hand-object dynamics; only for simulated actions)."));
    a->Visit(
        Field("accuracy", &accuracy).Positive().Below(1.0).Doc("Relative local error target."));
    a->Visit(Field("max_step", &max_step).Unit("s").Positive().Doc("Largest step."));
    a->Visit(Field("max_steps", &max_steps)
                 .AtLeast(1)
                 .Doc("A run needing more steps is recorded as diverged."));
  }
};

/// What to simulate for how long and how to record it.
struct SimulationSettings {
  double duration = 1.0;          ///< Seconds of simulated time.
  double report_interval = 0.01;  ///< Seconds between recorded samples.
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< m/s^2.
  IntegratorSettings integrator;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("duration", &duration).Unit("s").Positive().Doc("Simulated time."));
    a->Visit(Field("report_interval", &report_interval)
                 .Unit("s")
                 .Positive()
                 .Doc("One timeseries.csv row per interval (the reporting rate)."));
    a->Visit(Field("gravity", &gravity_W).Unit("m/s^2").Doc("Gravity in the world frame."));
    a->Visit(Field("integrator", &integrator).Doc("How to integrate."));
  }
};

/// Why a simulation ended.
enum class SimulationStatus {
  kOk,        ///< Reached the end time.
  kDiverged,  ///< Non-finite state, energy blow-up, integrator failure or step budget spent.
};

/// What happened to one movable joint.
struct JointOutcome {
  std::string name;
  common::JointType type = common::JointType::kPrismatic;
  double final_q = 0.0;
  double final_qdot = 0.0;
  double min_q = 0.0;
  double max_q = 0.0;
  double max_abs_qdot = 0.0;
  std::optional<double> breakaway_time;  ///< First stick-to-slide switch, seconds.
  int breakaways = 0;                    ///< Number of stick-to-slide switches.
  int rests = 0;                         ///< Number of slide-to-stick switches.
};

/// The outcome of Simulate().
struct SimulationResult {
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;    ///< Why it diverged; empty when ok.
  double end_time = 0.0;  ///< Time reached, seconds.
  /// Columns: t, then per movable joint q_<name>, qdot_<name>, friction_<name> (generalized
  /// friction force acting, N or N m) and mode_<name> (0 sticking, +1/-1 sliding direction), then
  /// f_x, f_y, f_z: the total scripted force in the world frame, N.
  TimeSeries series;
  std::vector<JointOutcome> joints;  ///< Movable joints in declaration order.
  long steps = 0;                    ///< Integrator steps taken.
  long realizations = 0;             ///< Realizations of the system.
  long events = 0;                   ///< Stick/slip events handled.
};

/// Called with the simulated time reached, about once per simulated second and at the end.
using ProgressCallback = std::function<void(double time)>;

/// Simulates `object` under `interactions` from rest at each joint's q0. Never throws for a
/// simulation that fails: divergence is recorded in the result. Throws std::invalid_argument for
/// an invalid object, interaction or settings (see Validate()).
SimulationResult Simulate(const ArticulatedObject& object,
                          const std::vector<Interaction>& interactions,
                          const SimulationSettings& settings,
                          const ProgressCallback& progress = nullptr);

/// An articulated object under scripted interactions, advanced step by step: the world of a
/// demonstration that a camera watches frame by frame. Simulate() runs the same world to its end
/// in one call; a ScriptedSimulation advanced to the same report times gives the same bits.
class ScriptedSimulation {
 public:
  /// Assembles the world at rest (each joint at q0). Throws std::invalid_argument as Simulate()
  /// does.
  ScriptedSimulation(const ArticulatedObject& object, const std::vector<Interaction>& interactions,
                     const SimulationSettings& settings);
  ~ScriptedSimulation();
  ScriptedSimulation(const ScriptedSimulation&) = delete;
  ScriptedSimulation& operator=(const ScriptedSimulation&) = delete;

  /// The simulated time, seconds.
  double Now() const;

  /// Integrates to `time` (>= Now()). Returns "" or, once the simulation has diverged, why (it
  /// then stays where it stopped and every later call returns the same message).
  std::string AdvanceTo(double time);

  /// The columns of SampleRow(), as in SimulationResult::series.
  std::vector<std::string> Columns() const;

  /// The state now as one row of Columns(); also updates the joints' outcomes.
  std::vector<double> SampleRow();

  /// The world pose X_WL of every link of the object now (in link order).
  std::vector<common::Pose> LinkPosesNow() const;

  /// What happened so far: status, message, end time, steps, realizations, events and joint
  /// outcomes from the rows sampled (the series is left empty: the caller samples it).
  SimulationResult Outcome() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::world
