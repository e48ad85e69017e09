#include "world/hand_object_simulation.h"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <tuple>

#include <Simbody.h>

#include "world/simbody_conversions.h"
#include "world/simbody_hand.h"
#include "world/simbody_object.h"
#include "world/stepping.h"

namespace ipsim::world {
namespace {

/// The wrist: a spatial spring-damper pulling the palm's frame towards the commanded hand pose.
class WristDrive : public SimTK::Force::Custom::Implementation {
 public:
  WristDrive(SimTK::MobilizedBody palm, HandCommand command, const SoftHandDescription& hand)
      : palm_(std::move(palm)), command_(std::move(command)), hand_(hand) {}

  /// The wrench on the palm about its origin, world frame: torque, force.
  void Wrench(const SimTK::State& state, Eigen::Vector3d* torque_W,
              Eigen::Vector3d* force_W) const {
    common::Pose X_WT;
    Eigen::Vector3d w_WT, v_WT;
    command_.At(state.getTime(), &X_WT, &w_WT, &v_WT);
    const common::Pose X_WP = ToPose(palm_.getBodyTransform(state));
    const SimTK::SpatialVec& V_WP = palm_.getBodyVelocity(state);
    const Eigen::AngleAxisd error(X_WT.R * X_WP.R.transpose());
    *force_W =
        hand_.drive_stiffness * (X_WT.p - X_WP.p) + hand_.drive_damping * (v_WT - ToEigen(V_WP[1]));
    *torque_W = hand_.drive_rotational_stiffness * error.angle() * error.axis() +
                hand_.drive_rotational_damping * (w_WT - ToEigen(V_WP[0]));
  }

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
    Eigen::Vector3d torque_W, force_W;
    Wrench(state, &torque_W, &force_W);
    palm_.applyBodyForce(state, SimTK::SpatialVec(ToVec3(torque_W), ToVec3(force_W)), body_forces);
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  SimTK::MobilizedBody palm_;
  HandCommand command_;
  SoftHandDescription hand_;
};

}  // namespace

HandSimulationResult SimulateHandOnObject(const ArticulatedObject& object,
                                          const SoftHandDescription& hand,
                                          const HandCommand& command,
                                          const SimulationSettings& settings) {
  if (std::string error = ValidateSettings(settings); !error.empty())
    throw std::invalid_argument("simulation." + error);
  if (std::string error = Validate(hand); !error.empty())
    throw std::invalid_argument("hand." + error);
  if (command.times.empty() || command.times.size() != command.X_WH.size())
    throw std::invalid_argument("hand command: needs one pose per time, at least one");
  for (size_t i = 1; i < command.times.size(); ++i)
    if (!(command.times[i] > command.times[i - 1]))
      throw std::invalid_argument("hand command: times must strictly increase");

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  std::vector<FrictionTransition> transitions;
  const SimbodyObject simbody_object(system, matter, forces, object, &transitions);
  const Profile& pressure = command.pressure;
  SimbodyHand simbody_hand(forces, hand, matter.updGround(), common::Pose{}, /*free_palm=*/true,
                           [&pressure](const SimTK::State& s) { return pressure(s.getTime()); });
  simbody_hand.AddContactWith(forces, simbody_object);
  SimTK::Force::Gravity(forces, matter, ToVec3(settings.gravity_W));
  auto* wrist = new WristDrive(simbody_hand.palm(), command, hand);
  SimTK::Force::Custom(forces, wrist);
  system.setUseUniformBackground(true);

  SimTK::State state = system.realizeTopology();
  simbody_hand.palm().setQToFitTransform(state, ToTransform(command.X_WH.front()));
  simbody_object.SetInitialState(state);

  HandSimulationResult result;
  JointRecorder joints(simbody_object);
  result.series.columns.push_back("t");
  joints.AppendColumns(&result.series.columns);
  for (const char* column : {"palm_x", "palm_y", "palm_z", "wrench_fx", "wrench_fy", "wrench_fz",
                             "wrench_tx", "wrench_ty", "wrench_tz", "pressure", "contacts"})
    result.series.columns.push_back(column);
  for (size_t i = 0; i < simbody_hand.segments().size(); ++i)
    result.series.columns.push_back("finger_q_" + std::to_string(i));
  const auto record = [&](const SimTK::State& s) {
    system.realize(s, SimTK::Stage::Acceleration);
    std::vector<double> row{s.getTime()};
    joints.Sample(s, &row);
    const SimTK::Vec3& p_WH = simbody_hand.palm().getBodyOriginLocation(s);
    Eigen::Vector3d torque_W, force_W;
    wrist->Wrench(s, &torque_W, &force_W);
    row.insert(row.end(),
               {p_WH[0], p_WH[1], p_WH[2], force_W.x(), force_W.y(), force_W.z(), torque_W.x(),
                torque_W.y(), torque_W.z(), std::clamp(command.pressure(s.getTime()), 0.0, 1.0),
                static_cast<double>(simbody_hand.CountContacts(s))});
    for (double angle : simbody_hand.FingerAngles(s)) row.push_back(angle);
    result.series.rows.push_back(std::move(row));
  };
  CopyOutcome(StepAndRecord(system, state, settings, record, nullptr), &result);
  result.events = static_cast<long>(transitions.size());
  result.joints = joints.Finish(transitions);
  return result;
}

}  // namespace ipsim::world
