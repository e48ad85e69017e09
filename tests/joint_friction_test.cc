// Stick-slip joint friction against the analytic answers, for prismatic and revolute joints.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "world/simulation.h"

namespace ipsim::world {
namespace {

using common::JointLimits;
using common::Pose;

constexpr double kStiction = 3.0;
constexpr double kKinetic = 1.0;

/// A 2 kg box sliding along world x on a fixed base, gravity along z (no load on the joint).
ArticulatedObject Slider(double stiction = kStiction, double kinetic = kKinetic) {
  ArticulatedObject object;
  object.name = "slider";
  Link base;
  base.name = "base";
  Link slide;
  slide.name = "slide";
  slide.inertial.mass = 2.0;
  slide.inertial.I_Lcm_L = Eigen::Vector3d(0.01, 0.02, 0.02).asDiagonal();
  object.links = {base, slide};
  Joint joint;
  joint.name = "x";
  joint.type = common::JointType::kPrismatic;
  joint.parent = "base";
  joint.child = "slide";
  joint.axis_J = Eigen::Vector3d::UnitX();
  joint.friction = {stiction, kinetic, 0.0};
  object.joints = {joint};
  return object;
}

/// A door leaf 0.4 m wide hinged about world z at its edge; inertia about the hinge 0.05 kg m^2.
ArticulatedObject Door(double stiction, double kinetic) {
  ArticulatedObject object;
  object.name = "door";
  Link frame;
  frame.name = "frame";
  Link leaf;
  leaf.name = "leaf";
  leaf.inertial.mass = 1.0;
  leaf.inertial.p_LoLcm_L = Eigen::Vector3d(0.2, 0.0, 0.0);
  // I_zz about the centre 0.01, plus m d^2 = 0.04 about the hinge.
  leaf.inertial.I_Lcm_L = Eigen::Vector3d(0.03, 0.03, 0.01).asDiagonal();
  object.links = {frame, leaf};
  Joint hinge;
  hinge.name = "hinge";
  hinge.type = common::JointType::kRevolute;
  hinge.parent = "frame";
  hinge.child = "leaf";
  hinge.axis_J = Eigen::Vector3d::UnitZ();
  hinge.friction = {stiction, kinetic, 0.0};
  object.joints = {hinge};
  return object;
}
constexpr double kDoorInertia = 0.05;
constexpr double kLever = 0.4;

PointForce Push(const std::string& link, const Eigen::Vector3d& p_LoP_L,
                const Eigen::Vector3d& direction_W, std::vector<double> times,
                std::vector<double> values) {
  PointForce force;
  force.link = link;
  force.p_LoP_L = p_LoP_L;
  force.direction_W = direction_W;
  force.magnitude = {std::move(times), std::move(values)};
  return force;
}

SimulationSettings Settings(double duration, double report_interval = 0.01) {
  SimulationSettings settings;
  settings.duration = duration;
  settings.report_interval = report_interval;
  return settings;
}

double Column(const SimulationResult& result, size_t row, const std::string& name) {
  const int column = result.series.FindColumn(name);
  EXPECT_GE(column, 0) << name;
  return result.series.rows.at(row).at(column);
}

/// The largest |q - q(0)| over the run.
double MaxDrift(const SimulationResult& result, const std::string& q_name) {
  double drift = 0.0;
  const double q0 = Column(result, 0, q_name);
  for (size_t r = 0; r < result.series.rows.size(); ++r)
    drift = std::max(drift, std::abs(Column(result, r, q_name) - q0));
  return drift;
}

TEST(StickSlipPrismatic, HoldsBelowStiction) {
  const auto result = Simulate(
      Slider(),
      {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {0.0}, {0.98 * kStiction})},
      Settings(5.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  EXPECT_LT(MaxDrift(result, "q_x"), 1e-4);
  EXPECT_FALSE(result.joints[0].breakaway_time.has_value());
  // The friction holding the joint balances the load exactly.
  EXPECT_NEAR(Column(result, result.series.rows.size() - 1, "friction_x"), -0.98 * kStiction, 1e-9);
}

TEST(StickSlipPrismatic, ComesToRestAndSticksAgain) {
  // 5 N for 0.5 s, then nothing: v(0.5) = 1 m/s, then it decelerates at 0.5 m/s^2 and stops at
  // t = 2.5 s, where it must stay.
  const auto result = Simulate(Slider(),
                               {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                     {0.0, 0.5, 0.5000001}, {5.0, 5.0, 0.0})},
                               Settings(4.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  const double travel = 0.5 * 2.0 * 0.5 * 0.5 + 0.5 * 1.0 * 2.0;  // accelerate + coast
  EXPECT_NEAR(result.joints[0].final_q, travel, 0.01 * travel);
  EXPECT_EQ(result.joints[0].final_qdot, 0.0);
  EXPECT_EQ(result.joints[0].breakaways, 1);
  EXPECT_EQ(result.joints[0].rests, 1);
  EXPECT_NEAR(Column(result, 300, "q_x"), Column(result, 400, "q_x"), 1e-12);
}

TEST(StickSlipPrismatic, AJointCreepingToAStopUnderALoadItsStictionHoldsSticks) {
  // 5 N for 0.1 s, then exactly the kinetic force: the load and the kinetic friction cancel and
  // the damping (20 N s/m on 2 kg) alone brakes, v(t) = v(0.1) exp(-10 (t - 0.1)). That reaches
  // zero only in the limit; the joint must stick once it creeps, where the stiction holds the
  // remaining 1 N.
  ArticulatedObject slider = Slider();
  slider.joints[0].friction.damping = 20.0;
  const auto result = Simulate(slider,
                               {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                     {0.0, 0.1, 0.1000001}, {5.0, 5.0, kKinetic})},
                               Settings(3.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  EXPECT_EQ(result.joints[0].breakaways, 1);
  EXPECT_EQ(result.joints[0].rests, 1);
  EXPECT_EQ(result.joints[0].final_qdot, 0.0);
  const size_t last = result.series.rows.size() - 1;
  EXPECT_NEAR(Column(result, last, "friction_x"), -kKinetic, 1e-9);
  EXPECT_NEAR(Column(result, 200, "q_x"), Column(result, last, "q_x"), 1e-12);
}

TEST(StickSlipPrismatic, ReversedLoadAboveStictionSlidesBack) {
  const auto result = Simulate(Slider(),
                               {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                     {0.0, 1.0, 1.0000001}, {5.0, 5.0, -5.0})},
                               Settings(3.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  EXPECT_EQ(result.joints[0].breakaways, 2);
  EXPECT_LT(result.joints[0].final_qdot, -0.1);
}

TEST(StickSlipRevolute, HoldsBelowStiction) {
  constexpr double kStictionTorque = 0.5;
  const auto result =
      Simulate(Door(kStictionTorque, 0.2),
               {Push("leaf", Eigen::Vector3d(kLever, 0, 0), Eigen::Vector3d::UnitY(), {0.0},
                     {0.98 * kStictionTorque / kLever})},
               Settings(5.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  EXPECT_LT(MaxDrift(result, "q_hinge"), 1e-4);
}

TEST(StickSlip, FrictionlessJointMovesUnderAnyLoad) {
  const auto result =
      Simulate(Slider(0.0, 0.0),
               {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {0.0}, {0.1})},
               Settings(1.0, 0.5));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  EXPECT_NEAR(result.joints[0].final_q, 0.5 * 0.05 * 1.0, 1e-6);
}

TEST(JointLimits, StopHoldsTheJointNearItsLimit) {
  ArticulatedObject object = Slider();
  object.joints[0].limits = JointLimits{0.0, 0.1, 1e4, 10.0};
  const auto result = Simulate(
      object, {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {0.0}, {5.0})},
      Settings(2.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  // Penetration of the compliant stop under 5 N (minus friction) stays below a millimetre.
  EXPECT_NEAR(result.joints[0].final_q, 0.1, 1e-3);
  EXPECT_LT(result.joints[0].max_q, 0.1 + 5e-3);
}

}  // namespace
}  // namespace ipsim::world

namespace ipsim::world {
namespace {

// The stick-slip events must work with every integrator a scenario may choose.
class StickSlipIntegrators : public ::testing::TestWithParam<IntegratorType> {};

TEST_P(StickSlipIntegrators, BreakawayAndKineticAccelerationAreExact) {
  SimulationSettings settings = Settings(5.0);
  settings.integrator.type = GetParam();
  const bool bdf =
      GetParam() == IntegratorType::kCpodes || GetParam() == IntegratorType::kSundialsCvode;
  settings.integrator.accuracy = bdf ? 1e-5 : 1e-6;
  // Ramp at 1 N/s: breaks away at 3 s, then slides with (F(t) - 1 N) / 2 kg.
  const auto result = Simulate(
      Slider(),
      {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {0.0, 6.0}, {0.0, 6.0})},
      settings);
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  ASSERT_TRUE(result.joints[0].breakaway_time.has_value());
  EXPECT_NEAR(*result.joints[0].breakaway_time, kStiction, 0.02 * kStiction);
  // v(5) = integral from 3 to 5 of (t - 1) / 2 dt = (t^2/2 - t)/2 |_3^5 = 3.
  EXPECT_NEAR(result.joints[0].final_qdot, 3.0, 0.01 * 3.0);
}

INSTANTIATE_TEST_SUITE_P(All, StickSlipIntegrators,
                         ::testing::Values(IntegratorType::kCpodes,
                                           IntegratorType::kRungeKuttaMerson,
                                           IntegratorType::kRungeKutta3,
                                           IntegratorType::kRungeKuttaFeldberg,
                                           IntegratorType::kSemiExplicitEuler2,
                                           IntegratorType::kVerlet, IntegratorType::kSundialsCvode),
                         [](const auto& info) {
                           std::string name = ToString(info.param);
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace ipsim::world

namespace ipsim::world {
namespace {

// ---- Cases the tests above leave out: load reversals below the stiction, a revolute joint that
// sticks again, a joint on its stop, and the selector's integrator settings.

/// The first row whose time is at least `t` (samples are every report interval from 0).
size_t RowAt(const SimulationResult& result, double t) {
  for (size_t r = 0; r < result.series.rows.size(); ++r) {
    if (Column(result, r, "t") >= t - 1e-12) return r;
  }
  ADD_FAILURE() << "no sample at or after t = " << t;
  return result.series.rows.size() - 1;
}

TEST(StickSlipPrismatic, LoadReversedBelowStictionAtRestNeverMovesIt) {
  // +2 N for 1 s, then -2 N: both between the kinetic (1 N) and the stiction (3 N) force, so the
  // joint never breaks away and the holding friction follows the load's sign.
  const auto result = Simulate(Slider(),
                               {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                     {0.0, 1.0, 1.0000001}, {2.0, 2.0, -2.0})},
                               Settings(2.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  EXPECT_EQ(MaxDrift(result, "q_x"), 0.0);
  EXPECT_EQ(result.joints[0].breakaways, 0);
  EXPECT_EQ(result.joints[0].max_abs_qdot, 0.0);
  EXPECT_NEAR(Column(result, RowAt(result, 0.5), "friction_x"), -2.0, 1e-9);
  EXPECT_NEAR(Column(result, RowAt(result, 1.5), "friction_x"), 2.0, 1e-9);
}

TEST(StickSlipPrismatic, ReverseLoadBelowStictionHoldsAfterComingToRest) {
  // 5 N for 0.5 s: a = (5 - 1) / 2 = 2 m/s^2, v(0.5) = 1 m/s, q(0.5) = 0.25 m. Then -2 N: the
  // load and the kinetic friction both brake, a = -(2 + 1) / 2 = -1.5 m/s^2, so the drawer stops
  // at t = 0.5 + 1 / 1.5 s after another 1 / (2 * 1.5) m. At rest the reverse load (2 N) is above
  // the kinetic force but below the stiction (3 N): it must stay stuck, not slide back.
  const auto result = Simulate(Slider(),
                               {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                     {0.0, 0.5, 0.5000001}, {5.0, 5.0, -2.0})},
                               Settings(3.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  const double stop_time = 0.5 + 1.0 / 1.5;
  const double travel = 0.25 + 1.0 / 3.0;
  EXPECT_NEAR(result.joints[0].max_q, travel, 0.005 * travel);
  EXPECT_EQ(result.joints[0].breakaways, 1);
  EXPECT_EQ(result.joints[0].rests, 1);
  EXPECT_EQ(result.joints[0].final_qdot, 0.0);
  const size_t settled = RowAt(result, stop_time + 0.05);
  const size_t last = result.series.rows.size() - 1;
  EXPECT_EQ(Column(result, settled, "q_x"), Column(result, last, "q_x"));
  EXPECT_EQ(Column(result, last, "mode_x"), 0.0);
  // The friction holds the reverse load exactly.
  EXPECT_NEAR(Column(result, last, "friction_x"), 2.0, 1e-9);
  // Just before the stop it still slid forwards against the kinetic friction.
  EXPECT_EQ(Column(result, RowAt(result, stop_time - 0.05), "friction_x"), -kKinetic);
}

TEST(StickSlipRevolute, SticksAgainWhenTheLoadDropsBelowStiction) {
  constexpr double kStictionTorque = 0.5;
  constexpr double kKineticTorque = 0.2;
  // 2 N at the 0.4 m lever (0.8 N m) breaks the hinge away at once and accelerates it at
  // (0.8 - 0.2) / 0.05 = 12 rad/s^2 for 0.05 s: w = 0.6 rad/s, q = 0.015 rad. Then 0.25 N
  // (0.1 N m, below the stiction): it decelerates at (0.2 - 0.1) / 0.05 = 2 rad/s^2 and stops
  // 0.3 s later, 0.09 rad further, where 0.1 N m cannot break it away again. The force keeps its
  // world direction, so the lever shrinks by cos q (under 0.6 % here).
  const auto result =
      Simulate(Door(kStictionTorque, kKineticTorque),
               {Push("leaf", Eigen::Vector3d(kLever, 0, 0), Eigen::Vector3d::UnitY(),
                     {0.0, 0.05, 0.0500001}, {2.0, 2.0, 0.25})},
               Settings(1.5));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  EXPECT_EQ(result.joints[0].breakaways, 1);
  EXPECT_EQ(result.joints[0].rests, 1);
  EXPECT_EQ(result.joints[0].final_qdot, 0.0);
  EXPECT_NEAR(result.joints[0].final_q, 0.105, 0.01 * 0.105);
  EXPECT_NEAR(result.joints[0].max_abs_qdot, 0.6, 0.01 * 0.6);
  const size_t settled = RowAt(result, 0.45);
  const size_t last = result.series.rows.size() - 1;
  EXPECT_EQ(Column(result, settled, "q_hinge"), Column(result, last, "q_hinge"));
  EXPECT_EQ(Column(result, last, "mode_hinge"), 0.0);
  EXPECT_EQ(Column(result, last, "qdot_hinge"), 0.0);
  // Held: the friction balances the load's torque about the hinge at the final angle.
  const double load_torque = 0.25 * kLever * std::cos(result.joints[0].final_q);
  EXPECT_NEAR(Column(result, last, "friction_hinge"), -load_torque, 1e-9);
  // While sliding, before the stop, the friction was the kinetic torque.
  EXPECT_EQ(Column(result, RowAt(result, 0.2), "friction_hinge"), -kKineticTorque);
}

TEST(JointLimits, APrismaticJointDrivenIntoItsStopSettlesWithinTheStopsComplianceAndSticks) {
  // 5 N pushes the 2 kg slider against its upper stop at 0.1 m (1e4 N/m, Hunt-Crossley 10 s/m).
  // It hits the stop at v = sqrt(2 * 2 m/s^2 * 0.1 m), bounces, and comes to rest stuck where the
  // stiction (3 N) holds the difference between the load and the stop's force k d: with
  // 2 N <= k d <= 8 N, the penetration d lies in [0.2, 0.8] mm.
  ArticulatedObject object = Slider();
  constexpr double kStopStiffness = 1e4;
  object.joints[0].limits = JointLimits{0.0, 0.1, kStopStiffness, 10.0};
  const auto result = Simulate(
      object, {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {0.0}, {5.0})},
      Settings(3.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  const JointOutcome& joint = result.joints[0];
  EXPECT_GE(joint.final_q, 0.1 + (5.0 - kStiction) / kStopStiffness - 1e-9);
  EXPECT_LE(joint.final_q, 0.1 + (5.0 + kStiction) / kStopStiffness + 1e-9);
  EXPECT_EQ(joint.final_qdot, 0.0);
  EXPECT_GE(joint.rests, 1);
  EXPECT_EQ(joint.breakaways, joint.rests);  // Starts stuck, breaks away, ends stuck.
  // No blow-up: the stop only takes energy out. The impact speed bounds every later speed, and
  // the elastic penetration of that impact, 0.5 k d^2 = (5 - 1) N (0.1 m + d), bounds the
  // deepest one (d = 9.35 mm).
  const double impact_speed = std::sqrt(2.0 * 2.0 * 0.1);
  EXPECT_LE(joint.max_abs_qdot, impact_speed * 1.001);
  const double elastic_depth = (4.0 + std::sqrt(16.0 + 4.0 * 5000.0 * 0.4)) / (2.0 * 5000.0);
  EXPECT_LE(joint.max_q, 0.1 + elastic_depth);
  EXPECT_GE(joint.min_q, 0.0);
  // Stuck at the end: the friction holds the load minus the stop's force.
  const size_t last = result.series.rows.size() - 1;
  EXPECT_EQ(Column(result, last, "mode_x"), 0.0);
  const double stop_force = kStopStiffness * (joint.final_q - 0.1);
  EXPECT_NEAR(Column(result, last, "friction_x"), -(5.0 - stop_force), 1e-6);
  EXPECT_LE(std::abs(Column(result, last, "friction_x")), kStiction);
}

TEST(JointLimits, ARevoluteJointDrivenIntoItsStopSettlesWithinTheStopsComplianceAndSticks) {
  // 2 N at the door's 0.4 m lever (0.8 cos q N m, the force keeps its world direction) against
  // the hinge's stiction of 0.5 N m turns the leaf into its stop at 0.3 rad (100 N m/rad). It must
  // come to rest there, stuck where the stiction holds the load minus the stop's torque.
  constexpr double kStictionTorque = 0.5;
  constexpr double kKineticTorque = 0.2;
  constexpr double kStopStiffness = 100.0;
  constexpr double kUpper = 0.3;
  ArticulatedObject object = Door(kStictionTorque, kKineticTorque);
  object.joints[0].limits = JointLimits{0.0, kUpper, kStopStiffness, 1.0};
  const auto result = Simulate(
      object, {Push("leaf", Eigen::Vector3d(kLever, 0, 0), Eigen::Vector3d::UnitY(), {0.0}, {2.0})},
      Settings(3.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  const JointOutcome& joint = result.joints[0];
  const auto load_torque = [](double q) { return 2.0 * kLever * std::cos(q); };
  const double stop_torque = kStopStiffness * (joint.final_q - kUpper);
  EXPECT_GT(joint.final_q, kUpper);
  EXPECT_LE(std::abs(load_torque(joint.final_q) - stop_torque), kStictionTorque + 1e-9);
  EXPECT_EQ(joint.final_qdot, 0.0);
  EXPECT_GE(joint.rests, 1);
  EXPECT_EQ(joint.breakaways, joint.rests);
  // No blow-up. The work done up to the stop, 0.8 sin(0.3) - 0.2 * 0.3 = 0.176 J, bounds the
  // kinetic energy (speed <= 2.66 rad/s) and, with the load's work inside the stop, the elastic
  // penetration: 50 d^2 = 0.176 + 0.6 d gives d = 0.066 rad.
  const double work = 2.0 * kLever * std::sin(kUpper) - kKineticTorque * kUpper;
  EXPECT_LE(joint.max_abs_qdot, std::sqrt(2.0 * work / kDoorInertia) * 1.001);
  const double elastic_depth = (0.6 + std::sqrt(0.36 + 4.0 * 50.0 * work)) / (2.0 * 50.0);
  EXPECT_LE(joint.max_q, kUpper + elastic_depth);
  EXPECT_GE(joint.min_q, 0.0);
  const size_t last = result.series.rows.size() - 1;
  EXPECT_EQ(Column(result, last, "mode_hinge"), 0.0);
  EXPECT_NEAR(Column(result, last, "friction_hinge"), -(load_torque(joint.final_q) - stop_torque),
              1e-6);
}

// The selector simulates sampled models with a BDF integrator at accuracy 1e-2 (world/
// hand_object_simulation.h, `ipsim bench simulate`): CPodes, or the project's CVODE driver. The
// stick-slip physics must hold there too.
SimulationSettings SelectorSettings(double duration, double report_interval = 0.01,
                                    IntegratorType type = IntegratorType::kCpodes) {
  SimulationSettings settings = Settings(duration, report_interval);
  settings.integrator.type = type;
  settings.integrator.accuracy = 1e-2;
  return settings;
}

class StickSlipAtSelectorSettings : public ::testing::TestWithParam<IntegratorType> {};

TEST_P(StickSlipAtSelectorSettings, PrismaticComesToRestAndSticksAgain) {
  // As ComesToRestAndSticksAgain: 5 N for 0.5 s, then nothing. A BDF integrator at 1e-2 does not
  // know of the load's step at 0.5 s and steps across it, losing about 1 % of the push's impulse
  // (measured with CPodes: 0.9426 m/s at t = 0.6 s where the exact answer is 0.95 m/s). The
  // friction's own physics is checked from the state after the step: a kinetic deceleration of
  // 1 N / 2 kg, a stop where that deceleration predicts, and sticking there.
  const auto result = Simulate(Slider(),
                               {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                     {0.0, 0.5, 0.5000001}, {5.0, 5.0, 0.0})},
                               SelectorSettings(4.0, 0.01, GetParam()));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  const size_t after_step = RowAt(result, 0.6);
  const double v = Column(result, after_step, "qdot_x");
  EXPECT_NEAR(v, 0.95, 0.02 * 0.95);
  const double deceleration = (v - Column(result, RowAt(result, 1.4), "qdot_x")) / 0.8;
  EXPECT_NEAR(deceleration, kKinetic / 2.0, 0.001 * kKinetic / 2.0);
  const double predicted_stop = Column(result, after_step, "q_x") + v * v / (2.0 * kKinetic / 2.0);
  EXPECT_NEAR(result.joints[0].final_q, predicted_stop, 0.001 * predicted_stop);
  EXPECT_EQ(result.joints[0].final_qdot, 0.0);
  EXPECT_EQ(result.joints[0].breakaways, 1);
  EXPECT_EQ(result.joints[0].rests, 1);
  EXPECT_EQ(Column(result, 300, "q_x"), Column(result, 400, "q_x"));
  EXPECT_EQ(Column(result, 400, "mode_x"), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Selector, StickSlipAtSelectorSettings,
                         ::testing::Values(IntegratorType::kCpodes, IntegratorType::kSundialsCvode),
                         [](const auto& info) { return std::string(ToString(info.param)); });

/// The integrator settings the stick-slip cases below run at.
enum class FrictionSettings {
  kScenarioDefault,  ///< Runge-Kutta-Merson, 1e-6.
  kSelectorCpodes,   ///< CPodes, 1e-2.
  kSelectorCvode,    ///< The project's CVODE driver, 1e-2.
};

// Breakaway and kinetic friction, prismatic and revolute, at the scenarios' default integrator
// settings and at the selector's (CPodes or the CVODE driver, 1e-2).
class StickSlipAtSettings : public ::testing::TestWithParam<FrictionSettings> {
 protected:
  SimulationSettings At(double duration, double report_interval = 0.01) const {
    switch (GetParam()) {
      case FrictionSettings::kScenarioDefault:
        break;
      case FrictionSettings::kSelectorCpodes:
        return SelectorSettings(duration, report_interval, IntegratorType::kCpodes);
      case FrictionSettings::kSelectorCvode:
        return SelectorSettings(duration, report_interval, IntegratorType::kSundialsCvode);
    }
    return Settings(duration, report_interval);
  }
};

TEST_P(StickSlipAtSettings, PrismaticBreaksAwayAtStiction) {
  // The load ramps at 1 N/s, so the breakaway time is the breakaway force.
  for (double sign : {1.0, -1.0}) {
    SCOPED_TRACE(sign);
    const auto result = Simulate(Slider(),
                                 {Push("slide", Eigen::Vector3d::Zero(),
                                       sign * Eigen::Vector3d::UnitX(), {0.0, 6.0}, {0.0, 6.0})},
                                 At(4.0));
    ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
    ASSERT_TRUE(result.joints[0].breakaway_time.has_value());
    EXPECT_NEAR(*result.joints[0].breakaway_time, kStiction, 0.02 * kStiction);
    EXPECT_GT(sign * result.joints[0].final_q, 0.01) << "slides the way it is pushed";
    // Held exactly before the breakaway.
    EXPECT_EQ(Column(result, RowAt(result, 2.9), "q_x"), 0.0);
  }
}

TEST_P(StickSlipAtSettings, PrismaticSlidesWithKineticFriction) {
  constexpr double kForce = 5.0;
  const auto result = Simulate(
      Slider(), {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {0.0}, {kForce})},
      At(1.0, 0.1));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  const double expected = (kForce - kKinetic) / 2.0;
  // From the velocity gained between two samples and from the distance travelled.
  const double from_velocity = (Column(result, 10, "qdot_x") - Column(result, 5, "qdot_x")) / 0.5;
  EXPECT_NEAR(from_velocity, expected, 0.01 * expected);
  const double from_distance = 2.0 * Column(result, 10, "q_x") / (1.0 * 1.0);
  EXPECT_NEAR(from_distance, expected, 0.01 * expected);
  EXPECT_EQ(Column(result, 10, "friction_x"), -kKinetic);
}

TEST_P(StickSlipAtSettings, RevoluteBreaksAwayAtStiction) {
  constexpr double kStictionTorque = 0.5;
  // Torque ramps at 0.4 N m/s: breakaway at 1.25 s.
  const auto result = Simulate(Door(kStictionTorque, 0.2),
                               {Push("leaf", Eigen::Vector3d(kLever, 0, 0),
                                     Eigen::Vector3d::UnitY(), {0.0, 10.0}, {0.0, 10.0})},
                               At(2.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  ASSERT_TRUE(result.joints[0].breakaway_time.has_value());
  EXPECT_NEAR(*result.joints[0].breakaway_time * kLever, kStictionTorque, 0.02 * kStictionTorque);
  EXPECT_GT(result.joints[0].final_q, 0.0);
  // Held before the breakaway (to round-off: the hinge angle is read back from a rotation).
  EXPECT_NEAR(Column(result, RowAt(result, 1.2), "q_hinge"), 0.0, 1e-12);
}

TEST_P(StickSlipAtSettings, RevoluteSlidesWithKineticFriction) {
  constexpr double kKineticTorque = 0.2;
  constexpr double kForce = 3.0;
  // Early on the door has turned by under 0.1 mrad, so the fixed-direction force's lever is 0.4 m.
  const auto result = Simulate(
      Door(0.5, kKineticTorque),
      {Push("leaf", Eigen::Vector3d(kLever, 0, 0), Eigen::Vector3d::UnitY(), {0.0}, {kForce})},
      At(0.02, 0.01));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  const double expected = (kForce * kLever - kKineticTorque) / kDoorInertia;
  const double measured =
      (Column(result, 2, "qdot_hinge") - Column(result, 1, "qdot_hinge")) / 0.01;
  EXPECT_NEAR(measured, expected, 0.01 * expected);
  EXPECT_EQ(Column(result, 2, "friction_hinge"), -kKineticTorque);
}

INSTANTIATE_TEST_SUITE_P(DefaultAndSelector, StickSlipAtSettings,
                         ::testing::Values(FrictionSettings::kScenarioDefault,
                                           FrictionSettings::kSelectorCpodes,
                                           FrictionSettings::kSelectorCvode),
                         [](const auto& info) {
                           switch (info.param) {
                             case FrictionSettings::kScenarioDefault:
                               return std::string("ScenarioDefault");
                             case FrictionSettings::kSelectorCpodes:
                               return std::string("SelectorCpodes1em2");
                             case FrictionSettings::kSelectorCvode:
                               return std::string("SelectorCvode1em2");
                           }
                           return std::string("Unknown");
                         });

}  // namespace
}  // namespace ipsim::world
