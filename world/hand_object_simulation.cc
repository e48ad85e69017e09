#include "world/hand_object_simulation.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <tuple>

#include <Simbody.h>

#include "common/parallel_for.h"
#include "world/joint_friction.h"
#include "world/simbody_conversions.h"
#include "world/simbody_hand.h"
#include "world/simbody_object.h"
#include "world/soft_hand_physics.h"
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
    WristWrench(hand_, X_WT, w_WT, v_WT, X_WP, ToEigen(V_WP[0]), ToEigen(V_WP[1]), torque_W,
                force_W);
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

void CheckInputs(const SoftHandDescription& hand, const HandCommand& command,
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
}

/// The hand on its wrist spring and the object in one Simbody system, at the start: the object's
/// joints at q0, fingers straight, the palm at the first commanded pose.
struct HandObjectWorld {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::vector<FrictionTransition> transitions;
  std::unique_ptr<SimbodyObject> object;
  std::unique_ptr<SimbodyHand> hand;
  const WristDrive* wrist = nullptr;  // Owned by the force subsystem.
  HandCommand command;
  SimTK::State initial;

  HandObjectWorld(const ArticulatedObject& object_description,
                  const SoftHandDescription& hand_description, const HandCommand& hand_command,
                  const SimulationSettings& settings)
      : command(hand_command) {
    CheckInputs(hand_description, hand_command, settings);
    object =
        std::make_unique<SimbodyObject>(system, matter, forces, object_description, &transitions);
    const Profile* pressure = &command.pressure;
    hand = std::make_unique<SimbodyHand>(
        forces, hand_description, matter.updGround(), common::Pose{}, /*free_palm=*/true,
        [pressure](const SimTK::State& s) { return (*pressure)(s.getTime()); });
    hand->AddContactWith(forces, *object);
    SimTK::Force::Gravity(forces, matter, ToVec3(settings.gravity_W));
    auto* drive = new WristDrive(hand->palm(), command, hand_description);
    SimTK::Force::Custom(forces, drive);  // The force subsystem owns `drive`.
    wrist = drive;
    system.setUseUniformBackground(true);
    initial = system.realizeTopology();
    hand->palm().setQToFitTransform(initial, ToTransform(command.X_WH.front()));
    object->SetInitialState(initial);
  }

  std::vector<std::string> Columns() const {
    std::vector<std::string> columns{"t"};
    JointRecorder(*object).AppendColumns(&columns);
    for (const char* column : {"palm_x", "palm_y", "palm_z", "wrench_fx", "wrench_fy", "wrench_fz",
                               "wrench_tx", "wrench_ty", "wrench_tz", "pressure", "contacts"})
      columns.push_back(column);
    for (size_t i = 0; i < hand->segments().size(); ++i)
      columns.push_back("finger_q_" + std::to_string(i));
    return columns;
  }

  std::vector<double> Row(const SimTK::State& s, JointRecorder* joints) const {
    system.realize(s, SimTK::Stage::Acceleration);
    std::vector<double> row{s.getTime()};
    joints->Sample(s, &row);
    const SimTK::Vec3& p_WH = hand->palm().getBodyOriginLocation(s);
    Eigen::Vector3d torque_W, force_W;
    wrist->Wrench(s, &torque_W, &force_W);
    row.insert(row.end(),
               {p_WH[0], p_WH[1], p_WH[2], force_W.x(), force_W.y(), force_W.z(), torque_W.x(),
                torque_W.y(), torque_W.z(), std::clamp(command.pressure(s.getTime()), 0.0, 1.0),
                static_cast<double>(hand->CountContacts(s))});
    for (double angle : hand->FingerAngles(s)) row.push_back(angle);
    return row;
  }

  /// Whether every movable joint of the object is at rest at `s` (sticking, or slower than
  /// `rest_speed`).
  bool ObjectAtRest(const SimTK::State& s, double rest_speed) const {
    for (int j : object->object().MovableJoints()) {
      const StickSlipFriction* friction = object->Friction(j);
      if (friction && friction->IsSticking(s)) continue;
      if (std::abs(object->JointU(s, j)) >= rest_speed) return false;
    }
    return true;
  }
};

}  // namespace

HandSimulationResult SimulateHandOnObject(const ArticulatedObject& object,
                                          const SoftHandDescription& hand,
                                          const HandCommand& command,
                                          const SimulationSettings& settings) {
  HandObjectWorld world(object, hand, command, settings);
  HandSimulationResult result;
  JointRecorder joints(*world.object);
  result.series.columns = world.Columns();
  const auto record = [&](const SimTK::State& s) {
    result.series.rows.push_back(world.Row(s, &joints));
  };
  CopyOutcome(StepAndRecord(world.system, world.initial, settings, record, nullptr), &result);
  result.events = static_cast<long>(world.transitions.size());
  result.joints = joints.Finish(world.transitions);
  return result;
}

const char* ToString(ActionStatus status) {
  switch (status) {
    case ActionStatus::kMoved:
      return "moved";
    case ActionStatus::kStuck:
      return "stuck";
    case ActionStatus::kSlippedOff:
      return "slipped_off";
    case ActionStatus::kMissed:
      return "missed";
    case ActionStatus::kInfeasible:
      return "infeasible";
    case ActionStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

ActionOutcome SimulateAction(ArticulatedObject object, const SoftHandDescription& hand,
                             const ActionRollout& rollout, const SimulationSettings& settings,
                             const ActionDecisionOptions& options) {
  const std::vector<int> movable = object.MovableJoints();
  const auto goal = std::find(movable.begin(), movable.end(), rollout.goal_joint);
  if (goal == movable.end())
    throw std::invalid_argument("action rollout: goal_joint " + std::to_string(rollout.goal_joint) +
                                " is not a movable joint");
  if (!std::isfinite(rollout.closed_time) || !std::isfinite(rollout.q_goal))
    throw std::invalid_argument("action rollout: closed_time and q_goal must be finite");
  HandObjectWorld world(object, hand, rollout.command, settings);
  const Joint& goal_joint = object.joints[rollout.goal_joint];
  const double q0 = goal_joint.q0;
  const double sign = rollout.q_goal >= q0 ? 1.0 : -1.0;
  // The limit the move drives the goal joint to, if it has one.
  std::optional<double> goal_limit;
  double limit_tolerance = 0.0;
  if (goal_joint.limits) {
    goal_limit = sign > 0.0 ? goal_joint.limits->upper : goal_joint.limits->lower;
    limit_tolerance =
        options.limit_fraction * (goal_joint.limits->upper - goal_joint.limits->lower);
  }

  ActionOutcome outcome;
  outcome.delta_q.assign(movable.size(), 0.0);
  world.system.realize(world.initial, SimTK::Stage::Position);
  if (const double depth = world.hand->DeepestPenetration(world.initial);
      depth > options.max_initial_penetration) {
    outcome.status = ActionStatus::kInfeasible;
    outcome.message = "the hand starts " + std::to_string(depth * 1000.0) +
                      " mm inside the object at its grasp pose";
    return outcome;
  }
  outcome.delta_q.clear();
  std::optional<CheckedStepper> stepper;
  try {
    stepper.emplace(world.system, world.initial, settings.integrator);
  } catch (const std::exception& e) {
    outcome.status = ActionStatus::kDiverged;
    outcome.message = std::string("integrator failure: ") + e.what();
    return outcome;
  }
  bool missed = false;
  bool contact_decided = false;
  int contacts = 0;
  const long reports = ReportCount(settings);
  for (long r = 1; r <= reports; ++r) {
    const double t = ReportTime(settings, r);
    if (const std::optional<CheckedStepper::Divergence> divergence = stepper->StepTo(t)) {
      outcome.status = ActionStatus::kDiverged;
      outcome.message = divergence->message;
      break;
    }
    const SimTK::State& s = stepper->state();
    world.system.realize(s, SimTK::Stage::Velocity);
    contacts = world.hand->CountContacts(s);
    if (!contact_decided && t >= rollout.closed_time - 1e-9) {
      contact_decided = true;
      missed = contacts == 0;
    }
    if (!options.decide_early || r == reports || !contact_decided) continue;
    if (missed) {
      outcome.decided_early = true;
      break;
    }
    const bool at_rest = world.ObjectAtRest(s, options.rest_speed);
    if (contacts == 0 && at_rest) {  // Slipped off: nothing moves the object any more.
      outcome.decided_early = true;
      break;
    }
    if (contacts > 0 && at_rest && goal_limit &&
        sign * (world.object->JointQ(s, rollout.goal_joint) - *goal_limit) >= -limit_tolerance) {
      outcome.decided_early = true;  // Held at the limit the move drives it to.
      break;
    }
  }

  const SimTK::State& end = stepper->state();
  outcome.end_time = end.getTime();
  outcome.steps = stepper->steps();
  outcome.realizations = stepper->realizations();
  outcome.events = static_cast<long>(world.transitions.size());
  for (int j : movable) {
    const double dq = world.object->JointQ(end, j) - object.joints[j].q0;
    outcome.delta_q.push_back(j == rollout.goal_joint ? sign * dq : dq);
    if (j == rollout.goal_joint) outcome.goal_delta_q = sign * dq;
  }
  if (outcome.status == ActionStatus::kDiverged) return outcome;
  if (missed) {
    outcome.status = ActionStatus::kMissed;
  } else if (contacts == 0) {
    outcome.status = ActionStatus::kSlippedOff;
  } else {
    const double travel = std::abs(rollout.q_goal - q0);
    outcome.status =
        outcome.goal_delta_q >= options.moved_fraction * travel && outcome.goal_delta_q > 0.0
            ? ActionStatus::kMoved
            : ActionStatus::kStuck;
  }
  return outcome;
}

std::vector<ActionOutcome> SimulateActions(const ArticulatedObject& object,
                                           const SoftHandDescription& hand,
                                           const std::vector<ActionRollout>& rollouts,
                                           const SimulationSettings& settings,
                                           const ActionDecisionOptions& options, int threads) {
  std::vector<ActionOutcome> outcomes(rollouts.size());
  common::ParallelFor(static_cast<int>(rollouts.size()), threads, [&](int i) {
    outcomes[i] = SimulateAction(object, hand, rollouts[i], settings, options);
  });
  return outcomes;
}

}  // namespace ipsim::world
