// Kinematics of the 7-DoF WAM: the URDF against the DH table, the Jacobian against finite
// differences, and inverse kinematics on reachable, unreachable and invalid targets.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "common/random.h"
#include "robot/arm_impedance.h"
#include "robot/wam_kinematics.h"
#include "robot/wrist_reach.h"
#include "world/urdf_import.h"

namespace ipsim::robot {
namespace {

const std::string kWamUrdf = std::string(IPSIM_SOURCE_ROOT) + "/scenarios/robots/wam7.urdf";

/// The WAM arm from its URDF, base to flange.
ArmKinematics LoadWam() {
  return ArmKinematics(world::ReadUrdf(kWamUrdf), "wam_base", "wam_link7");
}

/// A configuration drawn uniformly within the WAM's joint limits.
Eigen::VectorXd RandomConfiguration(common::SplitMix64& random) {
  const JointRanges limits = WamJointRanges();
  Eigen::VectorXd q(7);
  for (int i = 0; i < 7; ++i) q[i] = random.Uniform(limits.lower[i], limits.upper[i]);
  return q;
}

/// The angle of the rotation between two rotation matrices.
double AngleBetween(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  return Eigen::AngleAxisd(Eigen::Matrix3d(R_a.transpose() * R_b)).angle();
}

/// Expects two poses equal within `tolerance` in metres, in radians and per matrix entry.
void ExpectPosesNear(const common::Pose& X_a, const common::Pose& X_b, double tolerance,
                     const std::string& what) {
  EXPECT_LT((X_a.p - X_b.p).norm(), tolerance) << what;
  EXPECT_LT((X_a.R - X_b.R).cwiseAbs().maxCoeff(), tolerance) << what;
}

/// Configurations that exercise the URDF: zero, every joint at its lower or upper bound, the
/// bounds alternating, and random ones within the limits.
std::vector<Eigen::VectorXd> TestConfigurations() {
  const JointRanges limits = WamJointRanges();
  std::vector<Eigen::VectorXd> configurations = {Eigen::VectorXd::Zero(7), limits.lower,
                                                 limits.upper};
  Eigen::VectorXd alternating(7);
  for (int i = 0; i < 7; ++i) alternating[i] = i % 2 == 0 ? limits.lower[i] : limits.upper[i];
  configurations.push_back(alternating);
  common::SplitMix64 random(20240611);
  for (int k = 0; k < 50; ++k) configurations.push_back(RandomConfiguration(random));
  return configurations;
}

TEST(SplitMix64Test, MatchesTheReferenceSequence) {
  // First outputs of the reference implementation (Vigna's splitmix64.c) for seed 0.
  common::SplitMix64 random(0);
  EXPECT_EQ(random.Next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(random.Next(), 0x6e789e6aa1b965f4ULL);
  for (int k = 0; k < 1000; ++k) {
    const double u = random.Uniform(-2.0, 3.0);
    ASSERT_GE(u, -2.0);
    ASSERT_LT(u, 3.0);
  }
}

TEST(WamKinematicsTest, UrdfChainHasTheWamJointsAndLimits) {
  const ArmKinematics arm = LoadWam();
  ASSERT_EQ(arm.num_joints(), 7);
  const std::vector<std::string> names = {"j1", "j2", "j3", "j4", "j5", "j6", "j7"};
  EXPECT_EQ(arm.joint_names(), names);
  EXPECT_EQ(arm.link_names().back(), "wam_link7");
  EXPECT_EQ(arm.joint_limits().lower, WamJointRanges().lower);
  EXPECT_EQ(arm.joint_limits().upper, WamJointRanges().upper);
}

TEST(WamKinematicsTest, UrdfForwardKinematicsEqualsDhTable) {
  const ArmKinematics arm = LoadWam();
  for (const Eigen::VectorXd& q : TestConfigurations()) {
    const common::Pose X_BT = arm.ForwardKinematics(q);
    const common::Pose X_0F7 = DhForwardKinematics(WamDhTable(), q);
    ExpectPosesNear(X_BT, X_0F7, 1e-9, "q = " + ::testing::PrintToString(q.transpose().eval()));
    EXPECT_LT(AngleBetween(X_BT.R, X_0F7.R), 1e-9);
  }
}

TEST(WamKinematicsTest, LinkFramesAreDhFramesOnTheJointAxes) {
  // wam_link<i> is DH frame i moved by -a_i along x_i (exactly DH frame i where a_i = 0).
  const ArmKinematics arm = LoadWam();
  const auto table = WamDhTable();
  for (const Eigen::VectorXd& q : TestConfigurations()) {
    const std::vector<common::Pose> links = arm.LinkPoses(q);
    const auto frames = DhFramePoses(table, q);
    ASSERT_EQ(links.size(), 7u);
    for (int i = 0; i < 7; ++i) {
      const common::Pose X_LF{Eigen::Matrix3d::Identity(), Eigen::Vector3d(table[i].a, 0, 0)};
      ExpectPosesNear(links[i] * X_LF, frames[i], 1e-9, "link " + std::to_string(i + 1));
    }
  }
}

TEST(WamKinematicsTest, UrdfKeepsThePublishedMassProperties) {
  // libbarrett wam7w.conf gives centres of mass in the DH frames; the URDF's link frames of
  // links 3 and 4 are shifted by -a_i along x, so their com must read +a_i along x.
  const world::ArticulatedObject wam = world::ReadUrdf(kWamUrdf);
  struct Published {
    const char* link;
    double mass;
    Eigen::Vector3d com_in_dh_frame;
    double a;
  };
  const std::vector<Published> published = {
      {"wam_link1", 10.7677, {-4.43e-3, 121.89e-3, -0.66e-3}, 0.0},
      {"wam_link3", 1.8023, {-38.26e-3, 207.51e-3, 0.03e-3}, 0.045},
      {"wam_link4", 2.17266212, {0.00553408, 0.00006822, 0.11927695}, -0.045},
      {"wam_link7", 0.07548270, {0.00014836, 0.00007252, -0.00335185}, 0.0}};
  for (const Published& link : published) {
    const int index = wam.FindLink(link.link);
    ASSERT_GE(index, 0) << link.link;
    const world::Inertial& inertial = wam.links[index].inertial;
    EXPECT_DOUBLE_EQ(inertial.mass, link.mass) << link.link;
    EXPECT_LT((inertial.p_LoLcm_L - Eigen::Vector3d(link.a, 0, 0) - link.com_in_dh_frame).norm(),
              1e-12)
        << link.link;
  }
}

TEST(WamKinematicsTest, JacobianMatchesFiniteDifferences) {
  const ArmKinematics arm = LoadWam();
  const double h = 1e-6;
  for (const Eigen::VectorXd& q : TestConfigurations()) {
    const Eigen::MatrixXd J = arm.GeometricJacobian(q);
    ASSERT_EQ(J.rows(), 6);
    ASSERT_EQ(J.cols(), 7);
    for (int i = 0; i < 7; ++i) {
      Eigen::VectorXd q_plus = q, q_minus = q;
      q_plus[i] += h;
      q_minus[i] -= h;
      const common::Pose X_plus = arm.ForwardKinematics(q_plus);
      const common::Pose X_minus = arm.ForwardKinematics(q_minus);
      const Eigen::AngleAxisd turn(Eigen::Matrix3d(X_plus.R * X_minus.R.transpose()));
      const Eigen::Vector3d w = turn.angle() * turn.axis() / (2 * h);
      const Eigen::Vector3d v = (X_plus.p - X_minus.p) / (2 * h);
      EXPECT_LT((J.col(i).head<3>() - w).norm(), 1e-7) << "joint " << i + 1;
      EXPECT_LT((J.col(i).tail<3>() - v).norm(), 1e-7) << "joint " << i + 1;
    }
  }
}

TEST(WamInverseKinematicsTest, ReachesTargetsOfRandomConfigurations) {
  const ArmKinematics arm = LoadWam();
  const InverseKinematicsOptions options;
  common::SplitMix64 random(77);
  const int kTargets = 200;
  int successes = 0;
  std::vector<int> iterations;
  std::vector<double> microseconds;
  for (int k = 0; k < kTargets; ++k) {
    const Eigen::VectorXd q_true = RandomConfiguration(random);
    const Eigen::VectorXd q_seed = RandomConfiguration(random);
    const common::Pose X_BT_target = arm.ForwardKinematics(q_true);
    const auto start = std::chrono::steady_clock::now();
    const InverseKinematicsResult result =
        SolveInverseKinematics(arm, X_BT_target, q_seed, options);
    microseconds.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
            .count());
    iterations.push_back(result.iterations);
    ASSERT_TRUE(result.q.allFinite());
    EXPECT_TRUE(arm.IsWithinLimits(result.q));
    if (!result.success) {
      ADD_FAILURE() << "target " << k << ": " << result.failure_reason;
      continue;
    }
    ++successes;
    EXPECT_TRUE(result.failure_reason.empty());
    // The reported errors are the real ones.
    const common::Pose X_BT = arm.ForwardKinematics(result.q);
    EXPECT_NEAR((X_BT.p - X_BT_target.p).norm(), result.position_error, 1e-12);
    EXPECT_LE(result.position_error, options.position_tolerance);
    EXPECT_LE(AngleBetween(X_BT.R, X_BT_target.R), options.orientation_tolerance);
  }
  std::sort(iterations.begin(), iterations.end());
  std::sort(microseconds.begin(), microseconds.end());
  std::cout << "IK: " << successes << "/" << kTargets << " random reachable targets solved; "
            << "median " << iterations[kTargets / 2] << " iterations (max " << iterations.back()
            << "), median " << microseconds[kTargets / 2] << " us per solve (max "
            << microseconds.back() << " us)\n";
  EXPECT_EQ(successes, kTargets);
}

TEST(WamInverseKinematicsTest, PrefersTheSolutionNearestTheSeed) {
  // From a seed near a configuration, the returned solution is that configuration (the 7-DoF
  // arm has a continuum of others farther away).
  const ArmKinematics arm = LoadWam();
  common::SplitMix64 random(5);
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd q_true = RandomConfiguration(random);
    q_true = arm.ClampToLimits(q_true * 0.8);  // Off the bounds, so the nudge stays inside.
    Eigen::VectorXd nudge(7);
    for (int i = 0; i < 7; ++i) nudge[i] = random.Uniform(-0.02, 0.02);
    const InverseKinematicsResult result =
        SolveInverseKinematics(arm, arm.ForwardKinematics(q_true), q_true + nudge);
    ASSERT_TRUE(result.success) << result.failure_reason;
    EXPECT_LT((result.q - q_true).norm(), 0.1) << "target " << k;
  }
}

TEST(WamInverseKinematicsTest, FailsHonestlyBeyondReach) {
  const ArmKinematics arm = LoadWam();
  const common::Pose X_BT_target{Eigen::Matrix3d::Identity(), Eigen::Vector3d(2.0, 0.0, 0.3)};
  const InverseKinematicsResult result =
      SolveInverseKinematics(arm, X_BT_target, Eigen::VectorXd::Zero(7));
  EXPECT_FALSE(result.success);
  EXPECT_NE(result.failure_reason.find("reach"), std::string::npos) << result.failure_reason;
  EXPECT_TRUE(result.q.allFinite());
  EXPECT_TRUE(arm.IsWithinLimits(result.q));
  EXPECT_TRUE(std::isfinite(result.position_error));
  EXPECT_GT(result.position_error, 1.0);
}

TEST(WamInverseKinematicsTest, FailsHonestlyInsideTheReachSphere) {
  // The flange cannot come within about 0.2 m of the shoulder (the upper arm is longer than the
  // forearm), although the point lies well inside the reach bound: the search must say so.
  const ArmKinematics arm = LoadWam();
  const common::Pose X_BT_target{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, 0.05)};
  const InverseKinematicsResult result =
      SolveInverseKinematics(arm, X_BT_target, Eigen::VectorXd::Zero(7));
  EXPECT_FALSE(result.success);
  EXPECT_FALSE(result.failure_reason.empty());
  EXPECT_EQ(result.restarts, InverseKinematicsOptions().max_restarts);
  EXPECT_TRUE(result.q.allFinite());
  EXPECT_TRUE(arm.IsWithinLimits(result.q));
  EXPECT_GT(result.position_error, InverseKinematicsOptions().position_tolerance);
  // The reported error is the one at the returned q.
  EXPECT_NEAR((arm.ForwardKinematics(result.q).p - X_BT_target.p).norm(), result.position_error,
              1e-12);
}

TEST(WamInverseKinematicsTest, RejectsInvalidInputs) {
  const ArmKinematics arm = LoadWam();
  common::Pose X_BT_target = arm.ForwardKinematics(Eigen::VectorXd::Constant(7, 0.3));
  EXPECT_THROW(SolveInverseKinematics(arm, X_BT_target, Eigen::VectorXd::Zero(6)),
               std::invalid_argument);
  EXPECT_THROW(SolveInverseKinematics(arm, X_BT_target, Eigen::VectorXd::Constant(7, std::nan(""))),
               std::invalid_argument);
  X_BT_target.p.x() = std::nan("");
  const InverseKinematicsResult result =
      SolveInverseKinematics(arm, X_BT_target, Eigen::VectorXd::Zero(7));
  EXPECT_FALSE(result.success);
  EXPECT_FALSE(result.failure_reason.empty());
  EXPECT_TRUE(result.q.allFinite());
  EXPECT_FALSE(std::isnan(result.position_error));
  EXPECT_FALSE(std::isnan(result.orientation_error));
}

TEST(WamInverseKinematicsTest, SeedOutsideTheLimitsGivesASolutionInside) {
  const ArmKinematics arm = LoadWam();
  common::SplitMix64 random(9);
  const common::Pose X_BT_target = arm.ForwardKinematics(RandomConfiguration(random));
  const Eigen::VectorXd q_seed = Eigen::VectorXd::Constant(7, 5.0);
  const InverseKinematicsResult result = SolveInverseKinematics(arm, X_BT_target, q_seed);
  ASSERT_TRUE(result.success) << result.failure_reason;
  EXPECT_TRUE(arm.IsWithinLimits(result.q));
}

TEST(WamInverseKinematicsTest, IsDeterministic) {
  const ArmKinematics arm = LoadWam();
  common::SplitMix64 random(31);
  for (int k = 0; k < 10; ++k) {
    const common::Pose X_BT_target = arm.ForwardKinematics(RandomConfiguration(random));
    const Eigen::VectorXd q_seed = RandomConfiguration(random);
    const InverseKinematicsResult first = SolveInverseKinematics(arm, X_BT_target, q_seed);
    const InverseKinematicsResult second = SolveInverseKinematics(LoadWam(), X_BT_target, q_seed);
    ASSERT_EQ(first.q.size(), second.q.size());
    EXPECT_EQ(std::memcmp(first.q.data(), second.q.data(), sizeof(double) * first.q.size()), 0);
    EXPECT_EQ(first.iterations, second.iterations);
    EXPECT_EQ(first.restarts, second.restarts);
    EXPECT_EQ(first.success, second.success);
  }
}

TEST(WristReachTest, TheWamsWristCentreRangeIsSetByItsElbow) {
  const ArmKinematics arm = LoadWam();
  const std::optional<WristReach> wrist = FindWristReach(arm);
  ASSERT_TRUE(wrist.has_value());
  // DH: the wrist centre lies 0.06 m behind the flange; the shoulder on the base's z axis; the
  // upper arm (0.55 m, elbow offset 0.045 m) and forearm (0.3 m, 0.045 m) stretched in line.
  EXPECT_NEAR(wrist->p_TWc_T.x(), 0.0, 1e-9);
  EXPECT_NEAR(wrist->p_TWc_T.y(), 0.0, 1e-9);
  EXPECT_NEAR(wrist->p_TWc_T.z(), -0.06, 1e-9);
  EXPECT_NEAR(wrist->p_BSo_B.head<2>().norm(), 0.0, 1e-9);
  EXPECT_NEAR(wrist->max_distance, std::hypot(0.55, 0.045) + std::hypot(0.3, 0.045), 1e-4);
  EXPECT_GT(wrist->min_distance, 0.1);
  // Every configuration's tip pose is admitted; a pose whose wrist centre lies beyond the range
  // is not, and the inverse kinematics agrees that it is out of reach.
  common::SplitMix64 rng(5);
  for (int k = 0; k < 100; ++k) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i)
      q[i] = rng.Uniform(arm.joint_limits().lower[i], arm.joint_limits().upper[i]);
    EXPECT_TRUE(wrist->Admits(arm.ForwardKinematics(q), 1e-6));
  }
  common::Pose far_tip;
  far_tip.p = wrist->p_BSo_B + Eigen::Vector3d(wrist->max_distance + 0.01 + 0.06, 0.0, 0.0);
  far_tip.R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(wrist->WristDistance(far_tip), wrist->max_distance + 0.01, 1e-9);
  EXPECT_FALSE(wrist->Admits(far_tip, 0.005));
  EXPECT_FALSE(SolveInverseKinematics(arm, far_tip, Eigen::VectorXd::Zero(7)).success);
}

TEST(WristReachTest, IsUnsetForAnArmWithoutASphericalWrist) {
  // Four revolute joints in a plane: fewer than six joints.
  world::ArticulatedObject planar;
  planar.name = "planar";
  for (int i = 0; i <= 4; ++i) {
    world::Link link;
    link.name = "l" + std::to_string(i);
    link.inertial.mass = 1.0;
    planar.links.push_back(link);
  }
  for (int i = 0; i < 4; ++i) {
    world::Joint joint;
    joint.name = "j" + std::to_string(i);
    joint.type = common::JointType::kRevolute;
    joint.parent = "l" + std::to_string(i);
    joint.child = "l" + std::to_string(i + 1);
    joint.X_PJ.p = Eigen::Vector3d(i == 0 ? 0.0 : 0.3, 0.0, 0.0);
    joint.axis_J = Eigen::Vector3d::UnitZ();
    planar.joints.push_back(joint);
  }
  EXPECT_FALSE(FindWristReach(ArmKinematics(planar, "l0", "l4")).has_value());
}

TEST(ArmKinematicsTest, RejectsChainsThatDoNotExist) {
  const world::ArticulatedObject wam = world::ReadUrdf(kWamUrdf);
  EXPECT_THROW(ArmKinematics(wam, "wam_base", "no_such_link"), std::invalid_argument);
  EXPECT_THROW(ArmKinematics(wam, "wam_link7", "wam_base"), std::invalid_argument);
  const ArmKinematics forearm(wam, "wam_link3", "wam_link7");
  EXPECT_EQ(forearm.num_joints(), 4);
  EXPECT_THROW(forearm.ForwardKinematics(Eigen::VectorXd::Zero(7)), std::invalid_argument);
}

TEST(HandImpedanceTest, AWrenchOnTheHandDeflectsItAsTheArmsJointsYield) {
  // Statics: the joints yield by K_q^-1 J^T W to a wrench W on the hand; the hand, moved there by
  // forward kinematics, must have moved by the hand stiffness's inverse times W.
  const ArmKinematics arm = LoadWam();
  common::Pose X_WA;
  X_WA.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.3, 1.0).normalized()).toRotationMatrix();
  X_WA.p = Eigen::Vector3d(0.1, -0.4, 0.3);
  common::Pose X_TH;
  X_TH.R = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X_TH.p = Eigen::Vector3d(0.02, -0.01, 0.09);
  world::JointImpedanceGains gains;
  gains.stiffness.resize(7);
  gains.stiffness << 260, 1080, 45, 80, 1.6, 2.1, 0.76;
  gains.damping = 0.1 * gains.stiffness;
  common::SplitMix64 random(77);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = RandomConfiguration(random);
    const world::WristImpedance impedance = HandImpedance(arm, X_WA, X_TH, q, gains);
    EXPECT_LT((impedance.stiffness - impedance.stiffness.transpose()).norm(),
              1e-9 * impedance.stiffness.norm());
    const auto hand_in_world = [&](const Eigen::VectorXd& q_at) {
      return X_WA * arm.ForwardKinematics(q_at) * X_TH;
    };
    Eigen::Matrix<double, 6, 1> W;
    W << 0.05, -0.02, 0.03, 1.0, -2.0, 0.5;  // N m about the hand origin, N; world frame.
    // tau = J^T W through virtual work: the hand's twist per joint rate, by finite differences.
    Eigen::MatrixXd J(6, 7);
    const double h = 1e-6;
    const common::Pose X_WH = hand_in_world(q);
    for (int i = 0; i < 7; ++i) {
      Eigen::VectorXd q_plus = q;
      q_plus[i] += h;
      const common::Pose X_plus = hand_in_world(q_plus);
      const Eigen::AngleAxisd turn(Eigen::Matrix3d(X_plus.R * X_WH.R.transpose()));
      J.col(i) << turn.angle() * turn.axis() / h, (X_plus.p - X_WH.p) / h;
    }
    const Eigen::VectorXd dq = gains.stiffness.cwiseInverse().cwiseProduct(J.transpose() * W);
    const double scale = 1e-4;
    const common::Pose X_moved = hand_in_world(q + scale * dq);
    const Eigen::AngleAxisd turn(Eigen::Matrix3d(X_moved.R * X_WH.R.transpose()));
    Eigen::Matrix<double, 6, 1> deflection;
    deflection << turn.angle() * turn.axis() / scale, (X_moved.p - X_WH.p) / scale;
    // Compared as compliances: near a singularity the stiffness is large along the direction the
    // arm cannot move, where a deflection's second-order error would weigh too much.
    const Eigen::Matrix<double, 6, 1> predicted = impedance.stiffness.ldlt().solve(W);
    EXPECT_LT((predicted - deflection).norm(), 1e-3 * deflection.norm()) << "trial " << trial;
  }
}

TEST(HandImpedanceTest, RefusesGainsThatDoNotFitTheArm) {
  const ArmKinematics arm = LoadWam();
  world::JointImpedanceGains gains;
  gains.stiffness = Eigen::VectorXd::Constant(6, 100.0);
  gains.damping = Eigen::VectorXd::Constant(6, 1.0);
  EXPECT_THROW(HandImpedance(arm, {}, {}, Eigen::VectorXd::Zero(7), gains), std::invalid_argument);
  gains.stiffness = Eigen::VectorXd::Constant(7, 100.0);
  gains.damping = Eigen::VectorXd::Constant(7, 1.0);
  gains.damping[3] = 0.0;
  EXPECT_THROW(HandImpedance(arm, {}, {}, Eigen::VectorXd::Zero(7), gains), std::invalid_argument);
}

}  // namespace
}  // namespace ipsim::robot
