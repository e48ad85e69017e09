#include "world/joint_impedance_controller.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include <Simbody.h>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "world/simbody_object.h"
#include "world/simulation.h"
#include "world/stepping.h"

namespace ipsim::world {
namespace {

constexpr double kPeriod = 0.002;  // s, the WAM's control period.
const Eigen::Vector3d kGravity_W(0.0, 0.0, -9.81);

/// A link of a serial arm: a slender rod along `axis_L` from its joint, as a real arm link's mass
/// is spread along its length.
struct RodLink {
  double mass;                 // kg
  double length;               // m
  Eigen::Vector3d joint_axis;  // Rotation axis in the joint frame.
  double q0;                   // rad
};

/// A serial arm of revolute joints whose links are rods along their frame's `extent_L`; each
/// joint sits at the far end of its parent's rod. The base is welded 1 m above the ground.
ArticulatedObject SerialArm(const std::vector<RodLink>& rods, const Eigen::Vector3d& extent_L) {
  ArticulatedObject arm;
  arm.name = "arm";
  arm.X_WR.p = Eigen::Vector3d(0.0, 0.0, 1.0);
  Link base;
  base.name = "base";
  base.inertial.mass = 5.0;
  arm.links.push_back(base);
  double parent_length = 0.0;
  for (size_t i = 0; i < rods.size(); ++i) {
    const RodLink& rod = rods[i];
    Link link;
    link.name = "link" + std::to_string(i + 1);
    link.inertial.mass = rod.mass;
    link.inertial.p_LoLcm_L = 0.5 * rod.length * extent_L;
    // A rod of radius 4 cm: m L^2 / 12 across, m r^2 / 2 along.
    const double across = rod.mass * rod.length * rod.length / 12.0;
    const double along = rod.mass * 0.04 * 0.04 / 2.0;
    link.inertial.I_Lcm_L =
        across * Eigen::Matrix3d::Identity() + (along - across) * extent_L * extent_L.transpose();
    arm.links.push_back(link);
    Joint joint;
    joint.name = "joint" + std::to_string(i + 1);
    joint.type = common::JointType::kRevolute;
    joint.parent = arm.links[i].name;
    joint.child = link.name;
    joint.X_PJ.p = parent_length * extent_L;
    joint.axis_J = rod.joint_axis;
    joint.limits = common::JointLimits{-2.8, 2.8, 1e4, 10.0};
    joint.q0 = rod.q0;
    arm.joints.push_back(joint);
    parent_length = rod.length;
  }
  return arm;
}

/// A planar three-link arm in the x-z plane (pitch joints about y), links horizontal-ish so that
/// gravity loads every joint: the shoulder carries about 25 N m.
ArticulatedObject ThreeLinkArm() {
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  return SerialArm({{2.5, 0.45, y, 0.3}, {2.0, 0.35, y, -0.6}, {1.2, 0.3, y, 0.5}},
                   Eigen::Vector3d::UnitX());
}

/// A WAM-like seven-joint chain (alternating yaw and pitch joints along a vertical chain), WAM-like
/// link masses with a 1.3 kg hand on the last link, bent so that gravity loads the pitch joints.
ArticulatedObject SevenJointArm() {
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  return SerialArm({{10.0, 0.35, z, 0.1},
                    {3.9, 0.3, y, 0.5},
                    {1.8, 0.45, z, -0.2},
                    {2.4, 0.3, y, 1.0},
                    {0.5, 0.2, z, 0.3},
                    {0.5, 0.1, y, 0.4},
                    {1.3, 0.1, z, 0.0}},
                   z);
}

std::unique_ptr<SimTK::Integrator> MakeIntegrator(const SimTK::MultibodySystem& system,
                                                  IntegratorType type, double accuracy) {
  IntegratorSettings settings;
  settings.type = type;
  settings.accuracy = accuracy;
  settings.max_step = 0.01;
  return MakeIntegrator(system, settings);
}

/// A realistic control bandwidth for the WAM's shoulder, rad/s.
constexpr double kBandwidth = 15.0;

/// Gains at `bandwidth` rad/s with damping ratio `zeta` for each joint moving while the others are
/// held: K = M_ii w^2, D = 2 zeta M_ii w.
JointImpedanceGains GainsAtBandwidth(const Eigen::MatrixXd& M, double bandwidth,
                                     bool gravity_compensation, double zeta = 1.0) {
  const Eigen::VectorXd inertia = M.diagonal();
  JointImpedanceGains gains;
  gains.stiffness = inertia * bandwidth * bandwidth;
  gains.damping = 2.0 * zeta * bandwidth * inertia;
  gains.torque_limit = Eigen::VectorXd::Constant(inertia.size(), 1000.0);
  gains.period = kPeriod;
  gains.gravity_compensation = gravity_compensation;
  return gains;
}

/// The largest eigenvalue of M^-1 diag(D) times the period: the damping loop under the hold is
/// stable below 2.
double DampingLoopGain(const Eigen::MatrixXd& M, const Eigen::VectorXd& damping) {
  const Eigen::MatrixXd A = M.inverse() * damping.asDiagonal();
  return A.eigenvalues().real().maxCoeff() * kPeriod;
}

/// The response to a step in the target predicted by the linearized, gravity-compensated arm with
/// mass matrix M under the same zero-order hold: per tick tau = -K e - D v, then exactly
/// e += v T + a T^2 / 2, v += a T with M a = tau. Returns e = q - q_d at every tick 1..ticks.
std::vector<Eigen::VectorXd> PredictedStepResponse(const Eigen::MatrixXd& M,
                                                   const JointImpedanceGains& gains,
                                                   const Eigen::VectorXd& step, int ticks) {
  const Eigen::MatrixXd M_inverse = M.inverse();
  Eigen::VectorXd e = -step;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(step.size());
  std::vector<Eigen::VectorXd> errors;
  for (int k = 0; k < ticks; ++k) {
    const Eigen::VectorXd tau = -gains.stiffness.cwiseProduct(e) - gains.damping.cwiseProduct(v);
    const Eigen::VectorXd a = M_inverse * tau;
    e += v * kPeriod + a * (0.5 * kPeriod * kPeriod);
    v += a * kPeriod;
    errors.push_back(e);
  }
  return errors;
}

/// An arm under gravity with an impedance controller on all its joints, stepped by a TimeStepper.
class ControlledArm {
 public:
  ControlledArm(const ArticulatedObject& object, const JointImpedanceGains& gains,
                IntegratorType integrator_type, double accuracy = 1e-6)
      : matter_(system_), forces_(system_) {
    arm_ = std::make_unique<SimbodyObject>(system_, matter_, forces_, object, nullptr);
    SimTK::Force::Gravity(forces_, matter_,
                          SimTK::Vec3(kGravity_W.x(), kGravity_W.y(), kGravity_W.z()));
    controller_ = std::make_unique<JointImpedanceController>(
        system_, matter_, forces_, *arm_, object.MovableJoints(), gains, kGravity_W);
    state_ = system_.realizeTopology();
    arm_->SetInitialState(state_);
    controller_->InitializeTargetsToCurrent(state_);
    integrator_ = MakeIntegrator(system_, integrator_type, accuracy);
    stepper_ = std::make_unique<SimTK::TimeStepper>(system_, *integrator_);
    stepper_->initialize(state_);
  }

  /// The mass matrix of the arm at `q` (at q0 if empty), for choosing gains.
  static Eigen::MatrixXd MassMatrixAt(const ArticulatedObject& object,
                                      const Eigen::VectorXd& q = Eigen::VectorXd()) {
    const int n = static_cast<int>(object.MovableJoints().size());
    JointImpedanceGains gains;
    gains.stiffness = gains.damping = Eigen::VectorXd::Zero(n);
    gains.torque_limit = Eigen::VectorXd::Ones(n);
    ControlledArm probe(object, gains, IntegratorType::kRungeKuttaMerson);
    SimTK::State state = probe.now();
    for (int i = 0; i < q.size(); ++i)
      probe.arm_->LinkBody(object.FindLink(object.joints[i].child))
          .setOneQ(state, SimTK::MobilizerQIndex(0), q[i]);
    return probe.controller().MassMatrix(state);
  }

  void StepTo(double t) { stepper_->stepTo(t); }
  /// The state reported at the last StepTo() time.
  const SimTK::State& now() const { return stepper_->getState(); }
  /// The state the integrator continues from: the one to change between StepTo() calls.
  SimTK::State& advanced() { return integrator_->updAdvancedState(); }
  const JointImpedanceController& controller() const { return *controller_; }
  const SimTK::Integrator& integrator() const { return *integrator_; }
  Eigen::VectorXd q() const { return controller_->JointPositions(now()); }

 private:
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  std::unique_ptr<SimbodyObject> arm_;
  std::unique_ptr<JointImpedanceController> controller_;
  SimTK::State state_;
  std::unique_ptr<SimTK::Integrator> integrator_;
  std::unique_ptr<SimTK::TimeStepper> stepper_;
};

/// The tick times of the controller, computed as Simbody's PeriodicEventHandler does.
double TickTime(long long k) { return static_cast<double>(k) * kPeriod; }

class IntegratorTest : public ::testing::TestWithParam<IntegratorType> {};

std::string IntegratorName(const ::testing::TestParamInfo<IntegratorType>& info) {
  std::string name = ToString(info.param);
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

// (a) With gravity compensation and the target at the initial pose, the arm stays put.
TEST_P(IntegratorTest, GravityCompensatedArmHoldsItsPose) {
  const ArticulatedObject object = ThreeLinkArm();
  const Eigen::MatrixXd M = ControlledArm::MassMatrixAt(object);
  ControlledArm arm(object, GainsAtBandwidth(M, kBandwidth, true), GetParam());
  const Eigen::VectorXd q0 = arm.q();
  // The load is real: without compensation these joints would carry tens of N m.
  EXPECT_GT(std::abs(arm.controller().GravityTorque(arm.now())[0]), 15.0);
  double drift = 0.0;
  for (int r = 1; r <= 200; ++r) {
    arm.StepTo(0.01 * r);
    drift = std::max(drift, (arm.q() - q0).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(drift, 1e-3);
  std::cout << ToString(GetParam()) << ": hold drift over 2 s " << drift << " rad\n";
}

// (a) Without compensation the arm sags until the spring carries gravity: K (q_d - q) = g(q).
TEST_P(IntegratorTest, UncompensatedArmSagsByTheStaticDeflection) {
  const ArticulatedObject object = ThreeLinkArm();
  const Eigen::MatrixXd M = ControlledArm::MassMatrixAt(object);
  // Stiff, so that the sag stays small and g(q0)/K predicts it well; underdamped, so that the
  // damping loop stays within the sampling limit.
  const JointImpedanceGains gains = GainsAtBandwidth(M, 40.0, false, 0.5);
  ASSERT_LT(DampingLoopGain(M, gains.damping), 1.0);
  ControlledArm arm(object, gains, GetParam());
  const Eigen::VectorXd q0 = arm.q();
  const Eigen::VectorXd predicted_linear =
      arm.controller().GravityTorque(arm.now()).cwiseQuotient(gains.stiffness);
  arm.StepTo(3.0);
  const Eigen::VectorXd sag = q0 - arm.q();
  // At rest the spring balances gravity at the sagged configuration exactly ...
  const Eigen::VectorXd predicted =
      arm.controller().GravityTorque(arm.now()).cwiseQuotient(gains.stiffness);
  EXPECT_LT(arm.controller().JointVelocities(arm.now()).cwiseAbs().maxCoeff(), 1e-6);
  for (int i = 0; i < sag.size(); ++i) {
    SCOPED_TRACE("joint " + std::to_string(i));
    EXPECT_GT(std::abs(sag[i]), 1e-3);  // A visible sag, not a held pose.
    EXPECT_NEAR(sag[i], predicted[i], 1e-3 * std::abs(predicted[i]) + 1e-9);
    // ... and g(q0)/K predicts it to first order (g changes by a few percent over the sag).
    EXPECT_NEAR(sag[i], predicted_linear[i], 0.05 * std::abs(predicted_linear[i]));
  }
  std::cout << ToString(GetParam()) << ": sag " << sag.transpose() << " rad, g(q0)/K "
            << predicted_linear.transpose() << " rad\n";
}

// (b) A step in the target converges, overshooting no more than the gains predict: the
// linearized arm under the same hold. These gains damp each joint critically while the others are
// held; coupled through M, the arm still overshoots a little on some joints.
TEST_P(IntegratorTest, StepInTargetConvergesAsTheGainsPredict) {
  const ArticulatedObject object = ThreeLinkArm();
  const Eigen::MatrixXd M0 = ControlledArm::MassMatrixAt(object);
  const JointImpedanceGains gains = GainsAtBandwidth(M0, kBandwidth, true);
  ControlledArm arm(object, gains, GetParam());
  const Eigen::VectorXd q0 = arm.q();
  const Eigen::VectorXd step = (Eigen::VectorXd(3) << 0.2, -0.15, 0.25).finished();
  const Eigen::VectorXd target = q0 + step;
  const long long start_tick = 50;
  arm.StepTo(TickTime(start_tick));
  arm.controller().SetTarget(arm.advanced(), target, Eigen::VectorXd::Zero(3));
  ASSERT_LT(DampingLoopGain(M0, gains.damping), 1.0);
  const int ticks = 1000;  // 2 s, 30 time constants of the 15 rad/s bandwidth.
  const std::vector<Eigen::VectorXd> predicted = PredictedStepResponse(
      ControlledArm::MassMatrixAt(object, q0 + 0.5 * step), gains, step, ticks);
  Eigen::VectorXd overshoot = Eigen::VectorXd::Zero(3);
  Eigen::VectorXd predicted_overshoot = Eigen::VectorXd::Zero(3);
  double deviation = 0.0;  // From the linear prediction.
  double settled_error = 0.0;
  for (int k = 1; k <= ticks; ++k) {
    arm.StepTo(TickTime(start_tick + k));
    const Eigen::VectorXd error = arm.q() - target;
    for (int i = 0; i < 3; ++i) {
      // Beyond the target is the direction of the step.
      const double sign = step[i] > 0 ? 1.0 : -1.0;
      overshoot[i] = std::max(overshoot[i], sign * error[i]);
      predicted_overshoot[i] = std::max(predicted_overshoot[i], sign * predicted[k - 1][i]);
    }
    deviation = std::max(deviation, (error - predicted[k - 1]).cwiseAbs().maxCoeff());
    if (k >= 500) settled_error = std::max(settled_error, error.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(settled_error, 1e-3);
  EXPECT_LT(arm.controller().JointVelocities(arm.now()).cwiseAbs().maxCoeff(), 1e-3);
  // The nonlinear arm (M varies along the path, Coriolis forces) follows the linear prediction
  // to a few percent of the step, and overshoots no more than it by 1% of the step.
  EXPECT_LT(deviation, 0.05 * step.cwiseAbs().maxCoeff());
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(overshoot[i], predicted_overshoot[i] + 0.01 * std::abs(step[i])) << "joint " << i;
  std::cout << ToString(GetParam()) << ": overshoot " << overshoot.transpose() << " rad (predicted "
            << predicted_overshoot.transpose() << "), deviation " << deviation << " rad, steps "
            << arm.integrator().getNumStepsTaken() << "\n";
}

// The sampling limit of the damping loop: at 40 rad/s, critically damped gains drive the damping
// loop of this coupled arm past the stability limit of the 2 ms hold (the arm ends in a limit
// cycle at the tick rate); at 15 rad/s it settles.
TEST(JointImpedanceControllerTest, DampingBeyondTheSamplingLimitNeverSettles) {
  const ArticulatedObject object = ThreeLinkArm();
  const Eigen::VectorXd target = (Eigen::VectorXd(3) << 0.8, -0.1, 1.0).finished();
  const Eigen::MatrixXd M = ControlledArm::MassMatrixAt(object, target);
  for (double bandwidth : {40.0, kBandwidth}) {
    SCOPED_TRACE("bandwidth " + std::to_string(bandwidth));
    const JointImpedanceGains gains = GainsAtBandwidth(M, bandwidth, true);
    const bool beyond = bandwidth > kBandwidth;
    if (beyond)
      EXPECT_GT(DampingLoopGain(M, gains.damping), 2.0);
    else
      EXPECT_LT(DampingLoopGain(M, gains.damping), 1.0);
    ControlledArm arm(object, gains, IntegratorType::kRungeKuttaMerson);
    arm.controller().SetTarget(arm.advanced(), target, Eigen::VectorXd::Zero(3));
    arm.StepTo(3.0);
    const double speed = arm.controller().JointVelocities(arm.now()).cwiseAbs().maxCoeff();
    if (beyond)
      EXPECT_GT(speed, 1e-2);  // Still oscillating after 3 s.
    else
      EXPECT_LT(speed, 1e-5);
  }
}

// (d) The commanded torque never exceeds its limit, and a saturated arm still gets there.
TEST_P(IntegratorTest, TorqueSaturationIsRespected) {
  const ArticulatedObject object = ThreeLinkArm();
  const Eigen::MatrixXd M = ControlledArm::MassMatrixAt(object);
  JointImpedanceGains gains = GainsAtBandwidth(M, kBandwidth, true);
  // Above the largest gravity load (29, 9.3 and 1.8 N m, arm horizontal) but below what the step
  // asks for at first.
  gains.torque_limit = (Eigen::VectorXd(3) << 35.0, 16.0, 3.0).finished();
  ControlledArm arm(object, gains, GetParam());
  const Eigen::VectorXd target = arm.q() + Eigen::VectorXd::Constant(3, 0.5);
  arm.controller().SetTarget(arm.advanced(), target, Eigen::VectorXd::Zero(3));
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(3);
  for (int r = 1; r <= 3000; ++r) {
    arm.StepTo(0.001 * r);
    peak = peak.cwiseMax(arm.controller().CommandedTorque(arm.now()).cwiseAbs());
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(peak[i], gains.torque_limit[i]) << "joint " << i;
    EXPECT_EQ(peak[i], gains.torque_limit[i]) << "joint " << i << " never saturated";
  }
  EXPECT_LT((arm.q() - target).cwiseAbs().maxCoeff(), 1e-3);
}

// (e) The integrators agree on the controlled motion (each integrates the same piecewise-smooth
// dynamics to its accuracy).
TEST_P(IntegratorTest, AgreesWithRungeKuttaMerson) {
  const ArticulatedObject object = ThreeLinkArm();
  const Eigen::MatrixXd M = ControlledArm::MassMatrixAt(object);
  const JointImpedanceGains gains = GainsAtBandwidth(M, kBandwidth, true);
  ControlledArm arm(object, gains, GetParam(), 1e-8);
  ControlledArm reference(object, gains, IntegratorType::kRungeKuttaMerson, 1e-8);
  const Eigen::VectorXd target = arm.q() + Eigen::VectorXd::Constant(3, 0.3);
  arm.controller().SetTarget(arm.advanced(), target, Eigen::VectorXd::Zero(3));
  reference.controller().SetTarget(reference.advanced(), target, Eigen::VectorXd::Zero(3));
  double difference = 0.0;
  for (int r = 1; r <= 50; ++r) {
    arm.StepTo(0.01 * r);
    reference.StepTo(0.01 * r);
    difference = std::max(difference, (arm.q() - reference.q()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(difference, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(AllIntegrators, IntegratorTest,
                         ::testing::Values(IntegratorType::kRungeKuttaMerson,
                                           IntegratorType::kCpodes, IntegratorType::kRungeKutta3,
                                           IntegratorType::kRungeKuttaFeldberg,
                                           IntegratorType::kSemiExplicitEuler2,
                                           IntegratorType::kVerlet),
                         IntegratorName);

// (c) The torque is held between ticks: it changes only at multiples of the period.
TEST(JointImpedanceControllerTest, TorqueIsPiecewiseConstantOverControlPeriods) {
  const ArticulatedObject object = ThreeLinkArm();
  const Eigen::MatrixXd M = ControlledArm::MassMatrixAt(object);
  ControlledArm arm(object, GainsAtBandwidth(M, kBandwidth, true), IntegratorType::kCpodes);
  arm.controller().SetTarget(arm.advanced(), arm.q() + Eigen::VectorXd::Constant(3, 0.2),
                             Eigen::VectorXd::Zero(3));
  // Report times never on a tick (t = 0.0001 + j T/8), eight per period.
  Eigen::VectorXd previous_torque;
  double previous_sample = -1.0;
  int changes = 0;
  for (int j = 0; j < 800; ++j) {
    const double t = 0.0001 + j * kPeriod / 8.0;
    arm.StepTo(t);
    const double sample = arm.controller().SampleTime(arm.now());
    ASSERT_EQ(sample, TickTime(static_cast<long long>(std::floor(t / kPeriod)))) << "t = " << t;
    const Eigen::VectorXd torque = arm.controller().CommandedTorque(arm.now());
    if (sample == previous_sample) {
      EXPECT_EQ(torque, previous_torque) << "changed between ticks at t = " << t;
    } else if (j > 0) {
      // The arm moves, so every tick commands something new.
      EXPECT_NE(torque, previous_torque) << "t = " << t;
      ++changes;
    }
    previous_torque = torque;
    previous_sample = sample;
  }
  EXPECT_EQ(changes, 99);  // Ticks at 2, 4, ..., 198 ms after the one at 0.
}

// (c) Each tick holds the control law evaluated on the state at the tick.
TEST(JointImpedanceControllerTest, HeldTorqueIsTheLawAtTheTick) {
  const ArticulatedObject object = ThreeLinkArm();
  const Eigen::MatrixXd M = ControlledArm::MassMatrixAt(object);
  const JointImpedanceGains gains = GainsAtBandwidth(M, kBandwidth, true);
  ControlledArm arm(object, gains, IntegratorType::kRungeKuttaMerson);
  const JointImpedanceController& controller = arm.controller();
  const Eigen::VectorXd q_d = arm.q() + Eigen::VectorXd::Constant(3, 0.2);
  const Eigen::VectorXd qdot_d = Eigen::VectorXd::Constant(3, 0.1);
  controller.SetTarget(arm.advanced(), q_d, qdot_d);
  for (long long k = 1; k <= 50; ++k) {
    arm.StepTo(TickTime(k));
    const SimTK::State at_tick = arm.now();
    const Eigen::VectorXd expected =
        gains.stiffness.cwiseProduct(q_d - controller.JointPositions(at_tick)) +
        gains.damping.cwiseProduct(qdot_d - controller.JointVelocities(at_tick)) +
        controller.GravityTorque(at_tick);
    arm.StepTo(TickTime(k) + kPeriod / 2.0);
    EXPECT_EQ(controller.SampleTime(arm.now()), TickTime(k));
    EXPECT_LT((controller.CommandedTorque(arm.now()) - expected).cwiseAbs().maxCoeff(), 1e-9)
        << "k = " << k;
  }
}

// A target set between stepTo() calls, off a tick, takes effect at the next tick and not before.
TEST(JointImpedanceControllerTest, NewTargetTakesEffectAtTheNextTick) {
  const ArticulatedObject object = ThreeLinkArm();
  const Eigen::MatrixXd M = ControlledArm::MassMatrixAt(object);
  ControlledArm arm(object, GainsAtBandwidth(M, kBandwidth, true), IntegratorType::kCpodes);
  const JointImpedanceController& controller = arm.controller();
  arm.StepTo(0.2003);
  const Eigen::VectorXd held = controller.CommandedTorque(arm.now());
  const Eigen::VectorXd q_d = arm.q() + Eigen::VectorXd::Constant(3, 0.1);
  controller.SetTarget(arm.advanced(), q_d, Eigen::VectorXd::Zero(3));
  EXPECT_EQ(controller.TargetPosition(arm.advanced()), q_d);
  arm.StepTo(0.2015);
  EXPECT_EQ(controller.CommandedTorque(arm.now()), held);
  EXPECT_EQ(controller.SampleTime(arm.now()), TickTime(100));
  arm.StepTo(0.2025);
  EXPECT_EQ(controller.SampleTime(arm.now()), TickTime(101));
  // About K * 0.1 rad more on every joint.
  const Eigen::VectorXd change = controller.CommandedTorque(arm.now()) - held;
  const Eigen::VectorXd expected = controller.gains().stiffness * 0.1;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(change[i], expected[i], 0.02 * expected[i]);
  arm.StepTo(1.5);
  EXPECT_LT((arm.q() - q_d).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(JointImpedanceControllerTest, RejectsBadJointsGainsAndTargets) {
  const ArticulatedObject object = ThreeLinkArm();
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  const SimbodyObject arm(system, matter, forces, object, nullptr);
  const JointImpedanceGains good = GainsAtBandwidth(Eigen::MatrixXd::Identity(3, 3), 10.0, true);
  const auto make = [&](std::vector<int> joints, const JointImpedanceGains& gains) {
    JointImpedanceController(system, matter, forces, arm, std::move(joints), gains, kGravity_W);
  };
  EXPECT_THROW(make({0, 1, 7}, good), std::invalid_argument);  // No such joint.
  EXPECT_THROW(make({0, 1, 1}, good), std::invalid_argument);  // Repeated.
  EXPECT_THROW(make({0, 1}, good), std::invalid_argument);     // Gains for three.
  JointImpedanceGains bad = good;
  bad.damping[2] = -1.0;
  EXPECT_EQ(Validate(bad, 3), "damping[2]: negative (-1.000000)");
  bad = good;
  bad.torque_limit[0] = 0.0;
  EXPECT_EQ(Validate(bad, 3), "torque_limit[0]: not positive (0.000000)");
  bad = good;
  bad.stiffness[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Validate(bad, 3), "stiffness[1]: not finite");
  bad = good;
  bad.period = 0.0;
  EXPECT_EQ(Validate(bad, 3), "period: must be positive");
  EXPECT_THROW(make({0, 1, 2}, bad), std::invalid_argument);
  bad = good;
  bad.torque_limit[0] = std::numeric_limits<double>::infinity();  // Unlimited is allowed.
  EXPECT_EQ(Validate(bad, 3), "");

  const JointImpedanceController controller(
      system, matter, forces, arm, {0, 2},
      GainsAtBandwidth(Eigen::MatrixXd::Identity(2, 2), 10.0, true), kGravity_W);
  SimTK::State state = system.realizeTopology();
  EXPECT_EQ(controller.TargetPosition(state), Eigen::Vector2d(0.3, 0.5));  // The joints' q0.
  EXPECT_THROW(controller.SetTarget(state, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2)),
               std::invalid_argument);
  EXPECT_THROW(
      controller.SetTarget(state, Eigen::Vector2d(0.0, std::nan("")), Eigen::VectorXd::Zero(2)),
      std::invalid_argument);
}

// The cost of a WAM-sized arm under control: wall time per simulated second, held and stepping.
TEST(JointImpedanceControllerTest, SevenJointArmHoldsAndTracks) {
  const ArticulatedObject object = SevenJointArm();
  const Eigen::MatrixXd M = ControlledArm::MassMatrixAt(object);
  // The two yaw joints at the shoulder (about the same vertical axis while the pitch between them
  // is small) couple strongly; 10 rad/s keeps the damping loop within the sampling limit.
  const JointImpedanceGains gains = GainsAtBandwidth(M, 10.0, true);
  ASSERT_LT(DampingLoopGain(M, gains.damping), 1.0);
  for (IntegratorType type : {IntegratorType::kRungeKuttaMerson, IntegratorType::kCpodes}) {
    SCOPED_TRACE(ToString(type));
    ControlledArm arm(object, gains, type);
    const Eigen::VectorXd q0 = arm.q();
    const auto start = std::chrono::steady_clock::now();
    double drift = 0.0;
    for (int r = 1; r <= 100; ++r) {
      arm.StepTo(0.01 * r);
      drift = std::max(drift, (arm.q() - q0).cwiseAbs().maxCoeff());
    }
    const Eigen::VectorXd target = q0 + Eigen::VectorXd::Constant(7, 0.2);
    arm.controller().SetTarget(arm.advanced(), target, Eigen::VectorXd::Zero(7));
    arm.StepTo(4.0);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(drift, 1e-3);
    EXPECT_LT((arm.q() - target).cwiseAbs().maxCoeff(), 1e-3);
    std::cout << "7-joint arm, " << ToString(type) << ": " << seconds / 4.0
              << " s wall per simulated s, " << arm.integrator().getNumStepsTaken()
              << " steps, hold drift " << drift << " rad\n";
  }
}

}  // namespace
}  // namespace ipsim::world
