#include "world/joint_friction.h"

#include <cmath>

namespace ipsim::world {

struct StickSlipFriction::Shared {
  SimTK::MobilizedBody mobod;
  SimTK::Constraint::ConstantSpeed hold;
  const SimTK::GeneralForceSubsystem* forces = nullptr;
  // Sliding direction, a discrete state variable of the force subsystem: 0 sticking, +1 or -1.
  mutable SimTK::DiscreteVariableIndex direction_index;
  int joint_index = -1;
  double stiction = 0.0;
  double kinetic = 0.0;
  std::vector<FrictionTransition>* log = nullptr;

  int Direction(const SimTK::State& state) const {
    return SimTK::Value<int>::downcast(forces->getDiscreteVariable(state, direction_index)).get();
  }
  void SetDirection(SimTK::State& state, int direction) const {
    SimTK::Value<int>::updDowncast(forces->updDiscreteVariable(state, direction_index)).upd() =
        direction;
  }
  double Speed(const SimTK::State& state) const {
    return mobod.getOneU(state, SimTK::MobilizerUIndex(0));
  }
  /// The generalized force the constraint applies to hold the joint; Stage::Acceleration.
  double HoldingForce(const SimTK::State& state) const {
    // Simbody's multiplier is the force the constraint *removes*; the force it applies to the
    // mobility is its negative.
    return -hold.getMultiplier(state);
  }
  void Record(const SimTK::State& state, bool to_sliding, int direction) const {
    if (log) log->push_back({state.getTime(), joint_index, to_sliding, direction});
  }

  /// Holds the joint at rest: u = 0, the constraint on, no sliding direction.
  void Hold(SimTK::State& state) const {
    mobod.setOneU(state, SimTK::MobilizerUIndex(0), 0.0);
    hold.enable(state);
    SetDirection(state, 0);
  }

  /// Releases a sticking joint whose load exceeds the stiction, sliding the way the load pushes.
  void BreakAwayIfOverloaded(SimTK::State& state) const {
    if (Direction(state) != 0) return;
    hold.getMatterSubsystem().getSystem().realize(state, SimTK::Stage::Acceleration);
    if (std::abs(HoldingForce(state)) > stiction) BreakAway(state);
  }

  /// Releases a sticking joint to slide the way its load pushes.
  void BreakAway(SimTK::State& state) const {
    hold.getMatterSubsystem().getSystem().realize(state, SimTK::Stage::Acceleration);
    // The holding force opposes the load.
    const int direction = HoldingForce(state) > 0.0 ? -1 : 1;
    hold.disable(state);
    SetDirection(state, direction);
    Record(state, true, direction);
  }
};

namespace {

using Shared = StickSlipFriction::Shared;

/// The kinetic friction while sliding; nothing while sticking (the constraint holds the joint).
class KineticFrictionForce : public SimTK::Force::Custom::Implementation {
 public:
  explicit KineticFrictionForce(std::shared_ptr<Shared> shared) : shared_(std::move(shared)) {}

  void realizeTopology(SimTK::State& state) const override {
    shared_->direction_index = shared_->forces->allocateDiscreteVariable(
        state, SimTK::Stage::Dynamics, new SimTK::Value<int>(0));
  }

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>&,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector& mobility_forces) const override {
    const int direction = shared_->Direction(state);
    if (direction == 0) return;
    const SimTK::MobilizedBody& mobod = shared_->mobod;
    mobod.applyOneMobilityForce(state, SimTK::MobilizerUIndex(0), -direction * shared_->kinetic,
                                mobility_forces);
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }

 private:
  std::shared_ptr<Shared> shared_;
};

/// Holds a sliding joint that has slowed below JointFriction::kStickingSpeed, if its stiction
/// can; the zero-speed event of StickSlipEvent then never fires for it.
class SlowSlidingEvent : public SimTK::TriggeredEventHandler {
 public:
  explicit SlowSlidingEvent(std::shared_ptr<Shared> shared)
      : SimTK::TriggeredEventHandler(SimTK::Stage::Velocity), shared_(std::move(shared)) {
    getTriggerInfo().setTriggerOnRisingSignTransition(false);
    getTriggerInfo().setTriggerOnFallingSignTransition(true);
    getTriggerInfo().setRequiredLocalizationTimeWindow(1e-3);
  }

  SimTK::Real getValue(const SimTK::State& state) const override {
    const int direction = shared_->Direction(state);
    if (direction == 0) return 1.0;
    return direction * shared_->Speed(state) - JointFriction::kStickingSpeed;
  }

  void handleEvent(SimTK::State& state, SimTK::Real, bool&) const override {
    if (shared_->Direction(state) == 0) return;
    const int direction = shared_->Direction(state);
    const SimTK::Real speed = shared_->Speed(state);
    shared_->Hold(state);
    shared_->hold.getMatterSubsystem().getSystem().realize(state, SimTK::Stage::Acceleration);
    if (std::abs(shared_->HoldingForce(state)) > shared_->stiction) {
      // The stiction cannot hold it: it slides on as before, and the zero-speed event decides
      // where it stops.
      shared_->hold.disable(state);
      shared_->SetDirection(state, direction);
      shared_->mobod.setOneU(state, SimTK::MobilizerUIndex(0), speed);
      return;
    }
    shared_->Record(state, false, 0);
  }

 private:
  std::shared_ptr<Shared> shared_;
};

/// Watches the current phase's switching condition and performs the switch.
class StickSlipEvent : public SimTK::TriggeredEventHandler {
 public:
  explicit StickSlipEvent(std::shared_ptr<Shared> shared)
      : SimTK::TriggeredEventHandler(SimTK::Stage::Acceleration), shared_(std::move(shared)) {
    getTriggerInfo().setTriggerOnRisingSignTransition(false);
    getTriggerInfo().setTriggerOnFallingSignTransition(true);
    // Simbody's default window (0.1 s) would let the load overshoot the stiction by 0.1 s of
    // loading; a millisecond keeps breakaway well within 1% at the loading rates of a hand.
    getTriggerInfo().setRequiredLocalizationTimeWindow(1e-3);
  }

  SimTK::Real getValue(const SimTK::State& state) const override {
    const int direction = shared_->Direction(state);
    if (direction == 0) return shared_->stiction - std::abs(shared_->HoldingForce(state));
    return direction * shared_->Speed(state);
  }

  void handleEvent(SimTK::State& state, SimTK::Real, bool&) const override {
    if (shared_->Direction(state) == 0) {
      // The load reached the stiction. The event is localized to where the witness has crossed
      // zero or just reached it, so the load may equal the stiction here: release regardless.
      shared_->BreakAway(state);
      return;
    }
    // Came to rest: hold the joint, then check that the stiction can.
    shared_->Hold(state);
    shared_->Record(state, false, 0);
    shared_->BreakAwayIfOverloaded(state);
  }

 private:
  std::shared_ptr<Shared> shared_;
};

}  // namespace

StickSlipFriction::StickSlipFriction(SimTK::MultibodySystem& system,
                                     SimTK::GeneralForceSubsystem& forces,
                                     SimTK::MobilizedBody& mobod, int joint_index,
                                     const JointFriction& friction,
                                     std::vector<FrictionTransition>* log)
    : shared_(std::make_shared<Shared>()) {
  shared_->mobod = mobod;
  shared_->hold = SimTK::Constraint::ConstantSpeed(mobod, SimTK::MobilizerUIndex(0), 0.0);
  shared_->forces = &forces;
  shared_->joint_index = joint_index;
  shared_->stiction = friction.stiction;
  shared_->kinetic = friction.kinetic;
  shared_->log = log;
  SimTK::Force::Custom(forces, new KineticFrictionForce(shared_));
  system.addEventHandler(new StickSlipEvent(shared_));
  if (friction.stiction > 0.0) system.addEventHandler(new SlowSlidingEvent(shared_));
}

bool StickSlipFriction::IsSticking(const SimTK::State& state) const {
  return shared_->Direction(state) == 0;
}

int StickSlipFriction::SlidingDirection(const SimTK::State& state) const {
  return shared_->Direction(state);
}

double StickSlipFriction::FrictionForce(const SimTK::State& state) const {
  const int direction = shared_->Direction(state);
  return direction == 0 ? shared_->HoldingForce(state) : -direction * shared_->kinetic;
}

void StickSlipFriction::BreakAwayIfOverloaded(SimTK::State& state) const {
  shared_->BreakAwayIfOverloaded(state);
}

void StickSlipFriction::Stick(SimTK::State& state) const { shared_->Hold(state); }

}  // namespace ipsim::world
