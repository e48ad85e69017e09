#include "world/hand_object_simulation.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <tuple>

#include <Simbody.h>

#include "common/parallel_for.h"
#include "world/contact_geometry.h"
#include "world/hand_object_stepper.h"
#include "world/joint_friction.h"
#include "world/simbody_conversions.h"
#include "world/simbody_hand.h"
#include "world/simbody_object.h"
#include "world/soft_hand_physics.h"
#include "world/stepping.h"

namespace ipsim::world {
namespace {

/// The wrist: an impedance pulling the palm's frame towards the commanded hand pose; when an
/// arm holds the hand (HandCommand::ArmHeld), it also carries the whole hand's weight.
class WristDrive : public SimTK::Force::Custom::Implementation {
 public:
  WristDrive(const SimbodyHand& hand, HandCommand command, const SoftHandDescription& description,
             const Eigen::Vector3d& gravity_W)
      : palm_(hand.palm()),
        segments_(hand.segments()),
        command_(std::move(command)),
        hand_(description),
        gravity_W_(gravity_W) {}

  /// The wrench on the palm about its origin, world frame: torque, force.
  void Wrench(const SimTK::State& state, Eigen::Vector3d* torque_W,
              Eigen::Vector3d* force_W) const {
    common::Pose X_WT;
    Eigen::Vector3d w_WT, v_WT;
    command_.At(state.getTime(), &X_WT, &w_WT, &v_WT);
    const common::Pose X_WP = ToPose(palm_.getBodyTransform(state));
    const SimTK::SpatialVec& V_WP = palm_.getBodyVelocity(state);
    WristWrench(command_.WristAt(state.getTime(), hand_), X_WT, w_WT, v_WT, X_WP, ToEigen(V_WP[0]),
                ToEigen(V_WP[1]), torque_W, force_W);
    if (!command_.ArmHeld()) return;
    auto support = [&](const SimTK::MobilizedBody& body) {
      const Eigen::Vector3d weight = body.getBodyMass(state) * gravity_W_;
      const Eigen::Vector3d p_PoBcm_W =
          ToEigen(body.findStationLocationInGround(state, body.getBodyMassCenterStation(state))) -
          X_WP.p;
      *force_W -= weight;
      *torque_W -= p_PoBcm_W.cross(weight);
    };
    support(palm_);
    for (const SimTK::MobilizedBody& segment : segments_) support(segment);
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
  std::vector<SimTK::MobilizedBody> segments_;
  HandCommand command_;
  SoftHandDescription hand_;
  Eigen::Vector3d gravity_W_;
};

void CheckInputs(const SoftHandDescription& hand, const HandCommand& command,
                 const SimulationSettings& settings, bool allow_stepper = false) {
  if (std::string error = ValidateSettings(settings, allow_stepper); !error.empty())
    throw std::invalid_argument("simulation." + error);
  if (std::string error = Validate(hand); !error.empty())
    throw std::invalid_argument("hand." + error);
  if (std::string error = ValidateCommand(command); !error.empty())
    throw std::invalid_argument("hand command: " + error);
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
    auto* drive = new WristDrive(*hand, command, hand_description, settings.gravity_W);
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

namespace {

/// What SimulateAction() asks of a hand-object world, whichever integrator advances it.
class ActionWorld {
 public:
  virtual ~ActionWorld() = default;
  /// Requires the initial state.
  virtual double DeepestPenetration() = 0;
  /// Starts integrating; returns why it cannot, or "".
  virtual std::string Start() = 0;
  /// Integrates to `time`; returns the divergence met on the way, or "".
  virtual std::string StepTo(double time) = 0;
  virtual int CountContacts() = 0;
  virtual bool ObjectAtRest(double rest_speed) = 0;
  virtual double JointQ(int joint) = 0;
  /// The palm's pose, then every finger segment's (HandContactShape::body order).
  virtual std::vector<common::Pose> HandBodyPoses() = 0;
  virtual double Time() = 0;
  virtual long Steps() = 0;
  virtual long Realizations() = 0;
  virtual long Events() = 0;
};

/// The Simbody hand-object world under one of Simbody's integrators or the CVODE driver.
class SimbodyActionWorld : public ActionWorld {
 public:
  SimbodyActionWorld(const ArticulatedObject& object, const SoftHandDescription& hand,
                     const HandCommand& command, const SimulationSettings& settings)
      : world_(object, hand, command, settings), settings_(settings) {}
  double DeepestPenetration() override {
    world_.system.realize(world_.initial, SimTK::Stage::Position);
    return world_.hand->DeepestPenetration(world_.initial);
  }
  std::string Start() override {
    try {
      stepper_.emplace(world_.system, world_.initial, settings_.integrator);
    } catch (const std::exception& e) {
      return std::string("integrator failure: ") + e.what();
    }
    return "";
  }
  std::string StepTo(double time) override {
    if (const std::optional<CheckedStepper::Divergence> divergence = stepper_->StepTo(time))
      return divergence->message;
    world_.system.realize(stepper_->state(), SimTK::Stage::Velocity);
    return "";
  }
  int CountContacts() override { return world_.hand->CountContacts(stepper_->state()); }
  bool ObjectAtRest(double rest_speed) override {
    return world_.ObjectAtRest(stepper_->state(), rest_speed);
  }
  double JointQ(int joint) override { return world_.object->JointQ(stepper_->state(), joint); }
  std::vector<common::Pose> HandBodyPoses() override {
    std::vector<common::Pose> poses{
        ToPose(world_.hand->palm().getBodyTransform(stepper_->state()))};
    for (const SimTK::MobilizedBody& segment : world_.hand->segments())
      poses.push_back(ToPose(segment.getBodyTransform(stepper_->state())));
    return poses;
  }
  double Time() override { return stepper_->state().getTime(); }
  long Steps() override { return stepper_->steps(); }
  long Realizations() override { return stepper_->realizations(); }
  long Events() override { return static_cast<long>(world_.transitions.size()); }

 private:
  HandObjectWorld world_;
  SimulationSettings settings_;
  std::optional<CheckedStepper> stepper_;
};

/// The same world on the selector's fixed implicit-Euler steps.
class StepperActionWorld : public ActionWorld {
 public:
  StepperActionWorld(const ArticulatedObject& object, const SoftHandDescription& hand,
                     const HandCommand& command, const SimulationSettings& settings)
      : object_(object),
        stepper_((CheckInputs(hand, command, settings, /*allow_stepper=*/true), object), hand,
                 command, settings.gravity_W, settings.integrator.max_step),
        max_steps_(settings.integrator.max_steps) {}
  double DeepestPenetration() override { return stepper_.DeepestPenetration(); }
  std::string Start() override { return ""; }
  std::string StepTo(double time) override {
    if (std::string failure = stepper_.AdvanceTo(time); !failure.empty()) return failure;
    if (stepper_.statistics().steps > max_steps_)
      return "step budget of " + std::to_string(max_steps_) +
             " steps spent at t = " + std::to_string(stepper_.time()) + " s";
    return "";
  }
  int CountContacts() override { return stepper_.CountContacts(); }
  bool ObjectAtRest(double rest_speed) override {
    for (int j : object_.MovableJoints())
      if (!stepper_.IsSticking(j) && std::abs(stepper_.JointU(j)) >= rest_speed) return false;
    return true;
  }
  double JointQ(int joint) override { return stepper_.JointQ(joint); }
  std::vector<common::Pose> HandBodyPoses() override { return stepper_.HandBodyPoses(); }
  double Time() override { return stepper_.time(); }
  long Steps() override { return stepper_.statistics().steps; }
  long Realizations() override { return stepper_.statistics().force_evaluations; }
  long Events() override { return stepper_.statistics().friction_transitions; }

 private:
  const ArticulatedObject& object_;
  HandObjectStepper stepper_;
  long max_steps_;
};

/// A contact primitive grown by `margin` on every side.
ContactShape Grown(ContactShape shape, double margin) {
  shape.radius += margin;
  shape.half_extents.array() += margin;
  return shape;
}

/// Whether the hand, carried along the rest of its command from `time` on with its fingers as
/// they are now, could touch the object, at rest as it is now, again: every hand primitive grown
/// by `margin` is tested against every object primitive at the command's poses, 10 ms apart.
bool CommandMayTouchAgain(const SoftHandDescription& hand, const std::vector<common::Pose>& X_WB,
                          const std::vector<std::pair<ContactShape, common::Pose>>& object_W,
                          const HandCommand& command, double time, double margin) {
  const common::Pose X_PW = X_WB.front().inverse();
  struct GrownShape {
    HandContactShape hand;  // Grown.
    common::Pose X_PS;      // In the palm frame.
  };
  std::vector<GrownShape> hand_P;
  for (HandContactShape shape : HandContactShapes(hand)) {
    const common::Pose X_PS = X_PW * X_WB[shape.body] * shape.shape.X_BS;
    shape.shape = Grown(shape.shape, margin);
    hand_P.push_back({shape, X_PS});
  }
  for (const common::Pose& X_WT : command.PosesFrom(time, 0.01)) {
    for (const auto& [grown, X_PS] : hand_P) {
      const common::Pose X_WS = X_WT * X_PS;
      for (const auto& [object_shape, X_WO] : object_W)
        if (FindHandContact(grown, X_WS, object_shape, X_WO)) return true;
    }
  }
  return false;
}

}  // namespace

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
  std::unique_ptr<ActionWorld> world;
  if (settings.integrator.type == IntegratorType::kImplicitEuler)
    world = std::make_unique<StepperActionWorld>(object, hand, rollout.command, settings);
  else
    world = std::make_unique<SimbodyActionWorld>(object, hand, rollout.command, settings);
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
  if (const double depth = world->DeepestPenetration(); depth > options.max_initial_penetration) {
    outcome.status = ActionStatus::kInfeasible;
    outcome.message = "the hand starts " + std::to_string(depth * 1000.0) +
                      " mm inside the object at its grasp pose";
    return outcome;
  }
  outcome.delta_q.clear();
  if (std::string failure = world->Start(); !failure.empty()) {
    outcome.status = ActionStatus::kDiverged;
    outcome.message = failure;
    outcome.delta_q.assign(movable.size(), 0.0);
    return outcome;
  }
  // The object's primitives, read once and only if an early decision needs them.
  std::vector<std::vector<ContactShape>> link_shapes;
  const auto HandMayReturn = [&](double t) {
    if (link_shapes.empty())
      for (const Link& link : object.links) link_shapes.push_back(ContactShapesOf(link));
    std::vector<double> q;
    for (size_t j = 0; j < object.joints.size(); ++j)
      q.push_back(object.joints[j].type == common::JointType::kRigid
                      ? 0.0
                      : world->JointQ(static_cast<int>(j)));
    const std::vector<common::Pose> X_WL = LinkPoses(object, q);
    std::vector<std::pair<ContactShape, common::Pose>> object_W;
    for (size_t l = 0; l < object.links.size(); ++l)
      for (const ContactShape& shape : link_shapes[l])
        object_W.emplace_back(shape, X_WL[l] * shape.X_BS);
    const std::vector<common::Pose> X_WB = world->HandBodyPoses();
    common::Pose X_WT;
    Eigen::Vector3d w_WT, v_WT;
    rollout.command.At(t, &X_WT, &w_WT, &v_WT);
    // The palm lags its command by the wrist spring's stretch; a centimetre more covers how the
    // fingers may still settle.
    const double margin = options.return_margin + (X_WB.front().p - X_WT.p).norm();
    return CommandMayTouchAgain(hand, X_WB, object_W, rollout.command, t, margin);
  };
  bool missed = false;
  bool contact_decided = false;
  int contacts = 0;
  const long reports = ReportCount(settings);
  for (long r = 1; r <= reports; ++r) {
    const double t = ReportTime(settings, r);
    if (std::string divergence = world->StepTo(t); !divergence.empty()) {
      outcome.status = ActionStatus::kDiverged;
      outcome.message = divergence;
      break;
    }
    contacts = world->CountContacts();
    if (!contact_decided && t >= rollout.closed_time - 1e-9) {
      contact_decided = true;
      missed = contacts == 0;
    }
    if (!options.decide_early || r == reports || !contact_decided) continue;
    const bool at_rest = world->ObjectAtRest(options.rest_speed);
    // Missed or slipped off, with the object at rest: decided once the rest of the command
    // cannot bring the hand back to the object.
    if (contacts == 0 && at_rest && !HandMayReturn(t)) {
      outcome.decided_early = true;
      break;
    }
    if (contacts > 0 && at_rest && goal_limit &&
        sign * (world->JointQ(rollout.goal_joint) - *goal_limit) >= -limit_tolerance) {
      outcome.decided_early = true;  // Held at the limit the move drives it to.
      break;
    }
  }

  outcome.end_time = world->Time();
  outcome.steps = world->Steps();
  outcome.realizations = world->Realizations();
  outcome.events = world->Events();
  for (int j : movable) {
    const double dq = world->JointQ(j) - object.joints[j].q0;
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

std::vector<std::vector<HandObjectContact>> ContactsAlong(const ArticulatedObject& object,
                                                          const SoftHandDescription& hand,
                                                          const ActionRollout& rollout,
                                                          const SimulationSettings& settings,
                                                          const std::vector<double>& times) {
  CheckInputs(hand, rollout.command, settings, /*allow_stepper=*/true);
  HandObjectStepper stepper(object, hand, rollout.command, settings.gravity_W,
                            settings.integrator.max_step);
  std::vector<std::vector<HandObjectContact>> contacts;
  for (double time : times) {
    if (!stepper.AdvanceTo(std::max(stepper.time(), time)).empty()) break;
    contacts.push_back(stepper.Contacts());
  }
  return contacts;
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
