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

TEST(StickSlipPrismatic, BreaksAwayAtStiction) {
  // The load ramps at 1 N/s, so the breakaway time is the breakaway force.
  for (double sign : {1.0, -1.0}) {
    const auto result = Simulate(Slider(),
                                 {Push("slide", Eigen::Vector3d::Zero(),
                                       sign * Eigen::Vector3d::UnitX(), {0.0, 6.0}, {0.0, 6.0})},
                                 Settings(4.0));
    ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
    ASSERT_TRUE(result.joints[0].breakaway_time.has_value());
    EXPECT_NEAR(*result.joints[0].breakaway_time, kStiction, 0.02 * kStiction);
    EXPECT_GT(sign * result.joints[0].final_q, 0.01) << "slides the way it is pushed";
  }
}

TEST(StickSlipPrismatic, SlidesWithKineticFriction) {
  constexpr double kForce = 5.0;
  const auto result = Simulate(
      Slider(), {Push("slide", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), {0.0}, {kForce})},
      Settings(1.0, 0.1));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  const double expected = (kForce - kKinetic) / 2.0;
  // From the velocity gained between two samples and from the distance travelled.
  const double from_velocity = (Column(result, 10, "qdot_x") - Column(result, 5, "qdot_x")) / 0.5;
  EXPECT_NEAR(from_velocity, expected, 0.01 * expected);
  const double from_distance = 2.0 * Column(result, 10, "q_x") / (1.0 * 1.0);
  EXPECT_NEAR(from_distance, expected, 0.01 * expected);
  EXPECT_NEAR(Column(result, 10, "friction_x"), -kKinetic, 1e-12);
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

TEST(StickSlipRevolute, BreaksAwayAtStiction) {
  constexpr double kStictionTorque = 0.5;
  // Torque ramps at 0.4 N m/s: breakaway at 1.25 s.
  const auto result = Simulate(Door(kStictionTorque, 0.2),
                               {Push("leaf", Eigen::Vector3d(kLever, 0, 0),
                                     Eigen::Vector3d::UnitY(), {0.0, 10.0}, {0.0, 10.0})},
                               Settings(2.0));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  ASSERT_TRUE(result.joints[0].breakaway_time.has_value());
  const double torque_at_breakaway = *result.joints[0].breakaway_time * kLever;
  EXPECT_NEAR(torque_at_breakaway, kStictionTorque, 0.02 * kStictionTorque);
  EXPECT_GT(result.joints[0].final_q, 0.0);
}

TEST(StickSlipRevolute, SlidesWithKineticFriction) {
  constexpr double kKineticTorque = 0.2;
  constexpr double kForce = 3.0;
  // Early on the door has turned by under 0.1 mrad, so the fixed-direction force's lever is 0.4 m.
  const auto result = Simulate(
      Door(0.5, kKineticTorque),
      {Push("leaf", Eigen::Vector3d(kLever, 0, 0), Eigen::Vector3d::UnitY(), {0.0}, {kForce})},
      Settings(0.02, 0.01));
  ASSERT_EQ(result.status, SimulationStatus::kOk) << result.message;
  const double expected = (kForce * kLever - kKineticTorque) / kDoorInertia;
  const double measured =
      (Column(result, 2, "qdot_hinge") - Column(result, 1, "qdot_hinge")) / 0.01;
  EXPECT_NEAR(measured, expected, 0.01 * expected);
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
  settings.integrator.accuracy = GetParam() == IntegratorType::kCpodes ? 1e-5 : 1e-6;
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

INSTANTIATE_TEST_SUITE_P(
    All, StickSlipIntegrators,
    ::testing::Values(IntegratorType::kCpodes, IntegratorType::kRungeKuttaMerson,
                      IntegratorType::kRungeKutta3, IntegratorType::kRungeKuttaFeldberg,
                      IntegratorType::kSemiExplicitEuler2, IntegratorType::kVerlet),
    [](const auto& info) {
      std::string name = ToString(info.param);
      std::replace(name.begin(), name.end(), '-', '_');
      return name;
    });

}  // namespace
}  // namespace ipsim::world
