// The joint-model level of the estimator: type selection, parameter accuracy and entropy on
// synthetic drawers and doors, free motion and a part at rest; the Lie-group helpers it uses.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/random.h"
#include "estimator/joint_model_estimator.h"
#include "estimator/lie.h"
#include "tests/estimator_joint_tracks.h"

namespace ipsim::estimator {
namespace {

using testing::SyntheticJoint;

constexpr double kDeg = M_PI / 180.0;

double Probability(const JointEstimate& e, common::JointType type) {
  return e.probabilities[static_cast<int>(type)];
}

void ExpectFinite(const JointEstimate& e) {
  EXPECT_TRUE(std::isfinite(e.entropy));
  for (double p : e.probabilities) EXPECT_TRUE(std::isfinite(p));
  EXPECT_TRUE(e.prismatic.axis.allFinite());
  EXPECT_TRUE(e.prismatic.covariance.allFinite());
  EXPECT_TRUE(e.revolute.axis.allFinite());
  EXPECT_TRUE(e.revolute.point.allFinite());
  EXPECT_TRUE(e.revolute.covariance.allFinite());
  EXPECT_TRUE(std::isfinite(e.revolute.radius));
  EXPECT_TRUE(std::isfinite(e.prismatic.q_std));
  EXPECT_TRUE(std::isfinite(e.revolute.q_std));
}

JointEstimate RunTrack(const std::vector<JointMeasurement>& track, JointModelOptions options = {}) {
  JointModelEstimator estimator(options);
  for (const JointMeasurement& m : track) estimator.Update(m);
  return estimator.Estimate();
}

// Distance of `p` from the line through `point` along `axis`.
double DistanceToLine(const Eigen::Vector3d& p, const Eigen::Vector3d& point,
                      const Eigen::Vector3d& axis) {
  const Eigen::Vector3d d = p - point;
  return (d - axis * axis.dot(d)).norm();
}

// ---------------------------------------------------------------------------------------------
// The Lie-group helpers.

TEST(LieTest, ExpLogSO3RoundTripIncludingNearZeroAndNearPi) {
  common::SplitMix64 rng(7);
  for (double angle : {0.0, 1e-9, 1e-5, 0.3, 2.0, M_PI - 1e-7, M_PI}) {
    for (int i = 0; i < 5; ++i) {
      Eigen::Vector3d axis(common::StandardNormal(rng), common::StandardNormal(rng),
                           common::StandardNormal(rng));
      axis.normalize();
      const Eigen::Vector3d w = angle * axis;
      const Eigen::Matrix3d R = ExpSO3(w);
      EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
      const Eigen::Matrix3d expected = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      EXPECT_NEAR((R - expected).norm(), 0.0, 1e-12);
      // Near π the logarithm may return -w; both are the same rotation.
      EXPECT_NEAR((ExpSO3(LogSO3(R)) - R).norm(), 0.0, 1e-9);
      if (angle < 3.0) {
        EXPECT_NEAR((LogSO3(R) - w).norm(), 0.0, 1e-9);
      }
    }
  }
}

TEST(LieTest, ExpLogSE3RoundTrip) {
  Vector6d xi;
  xi << 0.3, -0.2, 0.5, 1.0, -2.0, 0.25;
  const Eigen::Isometry3d X = ExpSE3(xi);
  EXPECT_NEAR((LogSE3(X) - xi).norm(), 0.0, 1e-12);
  Vector6d tiny = 1e-9 * xi;
  EXPECT_NEAR((LogSE3(ExpSE3(tiny)) - tiny).norm(), 0.0, 1e-18);
  // A pure translation.
  Vector6d t = Vector6d::Zero();
  t.tail<3>() << 1, 2, 3;
  EXPECT_NEAR((ExpSE3(t).translation() - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-15);
}

TEST(LieTest, TangentBasisIsOrthonormalAndContinuousEverywhere) {
  for (const Eigen::Vector3d& n :
       {Eigen::Vector3d::UnitZ().eval(), (-Eigen::Vector3d::UnitZ()).eval(),
        Eigen::Vector3d(0, 1e-6, -1).normalized(), Eigen::Vector3d(1, 2, 3).normalized(),
        Eigen::Vector3d::UnitX().eval()}) {
    const Eigen::Matrix<double, 3, 2> B = TangentBasisS2(n);
    EXPECT_NEAR((B.transpose() * B - Eigen::Matrix2d::Identity()).norm(), 0.0, 1e-9);
    EXPECT_NEAR((B.transpose() * n).norm(), 0.0, 1e-9);
    // Right-handed: b1 × b2 = n, so the tangent coordinates have a fixed orientation.
    EXPECT_NEAR((B.col(0).cross(B.col(1)) - n).norm(), 0.0, 1e-6);
  }
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
  const Eigen::Vector3d moved = RetractS2(n, Eigen::Vector2d(0.1, -0.05));
  EXPECT_NEAR(moved.norm(), 1.0, 1e-15);
  EXPECT_NEAR(AngleBetween(n, moved, false), std::hypot(0.1, 0.05), 1e-12);
  EXPECT_EQ(RetractS2(n, Eigen::Vector2d::Zero()), n);
  EXPECT_NEAR(AngleBetween(n, -n, true), 0.0, 1e-12);
  EXPECT_NEAR(AngleBetween(n, -n, false), M_PI, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Type selection and accuracy.

TEST(JointModelEstimatorTest, NoMeasurementAndOneMeasurementAreDefined) {
  JointModelEstimator estimator;
  EXPECT_FALSE(estimator.PredictPose(0.0).has_value());
  JointEstimate e = estimator.Estimate();
  ExpectFinite(e);
  EXPECT_EQ(e.num_measurements, 0);
  EXPECT_NEAR(e.probabilities[0] + e.probabilities[1] + e.probabilities[2] + e.probabilities[3],
              1.0, 1e-12);
  JointMeasurement m;
  m.p_AB = Eigen::Vector3d(0.1, 0.2, 0.3);
  estimator.Update(m);
  e = estimator.Estimate();
  ExpectFinite(e);
  EXPECT_EQ(e.num_measurements, 1);
  EXPECT_EQ(e.type, common::JointType::kRigid);  // ties go to the simplest hypothesis
  ASSERT_TRUE(estimator.PredictPose(1.0).has_value());
  EXPECT_NEAR((estimator.PredictPose(1.0)->translation() - m.p_AB).norm(), 0.0, 1e-12);
}

TEST(JointModelEstimatorTest, NoMotionStaysRigidWithoutNaN) {
  for (bool with_rotation : {true, false}) {
    SyntheticJoint still = testing::Drawer(with_rotation, 11);
    still.travel = 0.0;
    JointModelEstimator estimator;
    for (const JointMeasurement& m : still.Track()) {
      estimator.Update(m);
      const JointEstimate e = estimator.Estimate();
      ExpectFinite(e);
      if (e.num_measurements > 10) {
        EXPECT_EQ(e.type, common::JointType::kRigid);
      }
    }
    const JointEstimate e = estimator.Estimate();
    EXPECT_GT(Probability(e, common::JointType::kRigid), 0.99) << "with rotation " << with_rotation;
    EXPECT_FALSE(e.prismatic_valid);
    EXPECT_FALSE(e.revolute_valid);
    // A part at rest with exactly repeated measurements (zero innovation throughout).
    JointModelEstimator exact;
    JointMeasurement m;
    m.p_AB = Eigen::Vector3d(0.5, 0.0, 0.2);
    if (with_rotation) m.R_AB = Eigen::Quaterniond::Identity();
    for (int i = 0; i < 100; ++i, m.time += 1.0 / 30) exact.Update(m);
    ExpectFinite(exact.Estimate());
    EXPECT_EQ(exact.Estimate().type, common::JointType::kRigid);
  }
}

struct Accuracy {
  double axis_error_deg;
  double point_error;
  double q_error_fraction;
  double p_correct;
};

Accuracy Evaluate(const SyntheticJoint& truth, const JointEstimate& e) {
  Accuracy a{};
  const double q_true = truth.Q(1e9);
  if (truth.revolute) {
    a.axis_error_deg = AngleBetween(e.revolute.axis, truth.axis, true) / kDeg;
    a.point_error = DistanceToLine(e.revolute.point, truth.point, truth.axis);
    // The sign of q follows the estimated axis.
    const double q = e.revolute.axis.dot(truth.axis) > 0 ? e.revolute.q : -e.revolute.q;
    a.q_error_fraction = std::abs(q - q_true) / truth.travel;
    a.p_correct = Probability(e, common::JointType::kRevolute);
  } else {
    a.axis_error_deg = AngleBetween(e.prismatic.axis, truth.axis, true) / kDeg;
    const double q = e.prismatic.axis.dot(truth.axis) > 0 ? e.prismatic.q : -e.prismatic.q;
    a.q_error_fraction = std::abs(q - q_true) / truth.travel;
    a.p_correct = Probability(e, common::JointType::kPrismatic);
  }
  return a;
}

TEST(JointModelEstimatorTest, DrawerIsPrismaticWithAccurateAxisAndConfiguration) {
  for (bool with_rotation : {true, false}) {
    for (std::uint64_t seed : {1, 2, 3}) {
      const SyntheticJoint drawer = testing::Drawer(with_rotation, seed);
      const JointEstimate e = RunTrack(drawer.Track());
      ExpectFinite(e);
      const Accuracy a = Evaluate(drawer, e);
      std::printf("drawer (rotation %d, seed %d): p = %.4f, axis error %.3f deg, q error %.2f%%\n",
                  with_rotation, static_cast<int>(seed), a.p_correct, a.axis_error_deg,
                  100 * a.q_error_fraction);
      EXPECT_EQ(e.type, common::JointType::kPrismatic);
      EXPECT_GE(a.p_correct, 0.95);
      EXPECT_LE(a.axis_error_deg, 2.0);
      EXPECT_LE(a.q_error_fraction, 0.05);
      EXPECT_TRUE(e.prismatic_valid);
      EXPECT_NEAR(e.prismatic.q_max - e.prismatic.q_min, drawer.travel, 0.05 * drawer.travel);
      EXPECT_GT(e.prismatic.q_std, 0.0);
      EXPECT_LT(e.prismatic.q_std, 0.01);
    }
  }
}

TEST(JointModelEstimatorTest, DoorIsRevoluteWithAccurateAxisPointAndConfiguration) {
  for (bool with_rotation : {true, false}) {
    for (std::uint64_t seed : {2, 3, 4}) {
      const SyntheticJoint door = testing::Door(with_rotation, seed);
      const JointEstimate e = RunTrack(door.Track());
      ExpectFinite(e);
      const Accuracy a = Evaluate(door, e);
      const double true_radius = DistanceToLine(door.p0, door.point, door.axis);
      std::printf(
          "door (rotation %d, seed %d): p = %.4f, axis error %.3f deg, axis position error "
          "%.2f mm, q error %.2f%%, radius %.4f (true %.4f) +- %.4f\n",
          with_rotation, static_cast<int>(seed), a.p_correct, a.axis_error_deg,
          1000 * a.point_error, 100 * a.q_error_fraction, e.revolute.radius, true_radius,
          e.revolute.radius_std);
      EXPECT_EQ(e.type, common::JointType::kRevolute);
      EXPECT_GE(a.p_correct, 0.95);
      EXPECT_LE(a.axis_error_deg, 2.0);
      EXPECT_LE(a.point_error, 0.01);
      EXPECT_LE(a.q_error_fraction, 0.05);
      EXPECT_NEAR(e.revolute.radius, true_radius, 0.01);
      EXPECT_TRUE(e.revolute_valid);
      // The point is the one of the axis closest to the first position.
      EXPECT_NEAR(e.revolute.axis.dot(e.revolute.point - door.Track().front().p_AB), 0.0, 0.01);
    }
  }
}

// The angle (or distance) moved when a hypothesis first becomes, and stays, the most probable.
double MotionWhenRecognised(const SyntheticJoint& truth, common::JointType type, bool* recognised) {
  JointModelEstimator estimator;
  const std::vector<JointMeasurement> track = truth.Track();
  double when = -1.0;
  for (const JointMeasurement& m : track) {
    estimator.Update(m);
    const bool top = estimator.Estimate().type == type;
    if (top && when < 0) when = truth.Q(m.time);
    if (!top) when = -1.0;
  }
  *recognised = when >= 0;
  return when;
}

TEST(JointModelEstimatorTest, RevoluteIsRecognisedSoonAfterThreeDegreesWithPoses) {
  // How soon depends on the noise: at the default 0.02 rad (1.15 degrees) per axis, 3 degrees
  // is 2.6 standard deviations, and the half second at rest before the pull gives rigid an
  // Occam lead that the first degrees must overturn.
  for (double rotation_sigma : {0.02, 0.01}) {
    for (std::uint64_t seed : {2, 3, 4, 5}) {
      testing::SyntheticJoint door = testing::Door(true, seed);
      door.rotation_sigma = rotation_sigma;
      door.position_sigma = rotation_sigma == 0.02 ? 0.005 : 0.003;
      bool recognised = false;
      const double angle = MotionWhenRecognised(door, common::JointType::kRevolute, &recognised);
      std::printf("rotation noise %.3f rad, seed %d: revolute recognised after %.2f deg\n",
                  rotation_sigma, static_cast<int>(seed), angle / kDeg);
      ASSERT_TRUE(recognised);
      EXPECT_LE(angle, (rotation_sigma == 0.02 ? 5.5 : 4.0) * kDeg);
    }
  }
}

TEST(JointModelEstimatorTest, RigidIsRejectedOnceMotionExceedsFiveCentimetresOrATenthRadian) {
  for (bool with_rotation : {true, false}) {
    for (const SyntheticJoint& truth :
         {testing::Drawer(with_rotation, 5), testing::Door(with_rotation, 6)}) {
      JointModelEstimator estimator;
      bool checked = false;
      for (const JointMeasurement& m : truth.Track()) {
        estimator.Update(m);
        const Eigen::Vector3d moved = truth.Pose(truth.Q(m.time)).translation() - truth.p0;
        const bool beyond = moved.norm() > 0.05 || (truth.revolute && truth.Q(m.time) > 0.1);
        if (!beyond) continue;
        checked = true;
        EXPECT_LT(Probability(estimator.Estimate(), common::JointType::kRigid), 0.05)
            << (truth.revolute ? "door" : "drawer") << " at t = " << m.time;
      }
      EXPECT_TRUE(checked);
    }
  }
}

TEST(JointModelEstimatorTest, FreeMotionIsDisconnected) {
  for (bool with_rotation : {true, false}) {
    common::SplitMix64 rng(99);
    JointModelEstimator estimator;
    Eigen::Vector3d p(0.5, 0.0, 0.3), v = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    const double dt = 1.0 / 30;
    for (int i = 0; i < 150; ++i) {
      // Smooth random motion: velocities that wander.
      for (int k = 0; k < 3; ++k) {
        v(k) = 0.9 * v(k) + 0.05 * common::StandardNormal(rng);
        w(k) = 0.9 * w(k) + 0.2 * common::StandardNormal(rng);
      }
      p += v * dt;
      R = R * ExpSO3(w * dt);
      JointMeasurement m;
      m.time = i * dt;
      for (int k = 0; k < 3; ++k) m.p_AB(k) = p(k) + 0.005 * common::StandardNormal(rng);
      if (with_rotation) m.R_AB = Eigen::Quaterniond(R);
      estimator.Update(m);
    }
    const JointEstimate e = estimator.Estimate();
    ExpectFinite(e);
    EXPECT_EQ(e.type, common::JointType::kDisconnected) << "with rotation " << with_rotation;
    EXPECT_GT(Probability(e, common::JointType::kDisconnected), 0.95);
  }
}

TEST(JointModelEstimatorTest, EntropyDecreasesAsMotionIsObserved) {
  for (bool revolute : {false, true}) {
    SyntheticJoint truth = revolute ? testing::Door(true, 8) : testing::Drawer(true, 8);
    truth.rest = 0.0;  // the scripted interaction starts at once, as in Fig. 3
    JointModelEstimator estimator;
    std::vector<double> entropy;  // at every tenth of the travel
    int next = 1;
    double first_entropy = 0;
    for (const JointMeasurement& m : truth.Track()) {
      estimator.Update(m);
      if (estimator.num_measurements() == 2) first_entropy = estimator.Estimate().entropy;
      if (truth.Q(m.time) >= next * truth.travel / 10) {
        entropy.push_back(estimator.Estimate().entropy);
        ++next;
      }
    }
    ASSERT_GE(entropy.size(), 9u);
    std::printf("%s entropy: start %.2f", revolute ? "door" : "drawer", first_entropy);
    for (double h : entropy) std::printf(" %.2f", h);
    std::printf("\n");
    EXPECT_LT(entropy.front(), first_entropy);
    for (size_t i = 1; i < entropy.size(); ++i) EXPECT_LE(entropy[i], entropy[i - 1] + 0.05);
    EXPECT_LT(entropy.back(), entropy.front() - 1.0);
  }
}

TEST(JointModelEstimatorTest, PredictPoseFollowsTheMostProbableModel) {
  const SyntheticJoint door = testing::Door(true, 4);
  JointModelEstimator estimator;
  const std::vector<JointMeasurement> track = door.Track();
  const int stop = static_cast<int>(track.size()) / 2;
  for (int i = 0; i < stop; ++i) estimator.Update(track[i]);
  ASSERT_EQ(estimator.Estimate().type, common::JointType::kRevolute);
  const double t = track[stop].time;
  const std::optional<Eigen::Isometry3d> X = estimator.PredictPose(t);
  ASSERT_TRUE(X.has_value());
  const Eigen::Isometry3d truth = door.Pose(door.Q(t));
  EXPECT_LT((X->translation() - truth.translation()).norm(), 0.01);
  EXPECT_LT(LogSO3(X->linear().transpose() * truth.linear()).norm(), 0.02);
}

TEST(JointModelEstimatorTest, RejectsNonFiniteMeasurementsAndKeepsItsState) {
  JointModelEstimator estimator;
  JointMeasurement m;
  m.p_AB = Eigen::Vector3d(0.1, 0.2, 0.3);
  estimator.Update(m);
  JointMeasurement bad = m;
  bad.time = 1.0;
  bad.p_AB.y() = std::nan("");
  EXPECT_THROW(estimator.Update(bad), std::invalid_argument);
  bad.p_AB.y() = 0.2;
  bad.position_sigma = -1;
  EXPECT_THROW(estimator.Update(bad), std::invalid_argument);
  bad.position_sigma = 0.005;
  bad.time = -1.0;
  EXPECT_THROW(estimator.Update(bad), std::invalid_argument);
  EXPECT_EQ(estimator.num_measurements(), 1);
  ExpectFinite(estimator.Estimate());
}

TEST(JointModelEstimatorTest, ReportsTheCostPerUpdate) {
  // Not a timed assertion (timings belong to benchmarks): the figure goes into the notes.
  const SyntheticJoint door = testing::Door(true, 9);
  std::vector<JointMeasurement> track = door.Track();
  JointModelEstimator estimator;
  const auto start = std::chrono::steady_clock::now();
  for (const JointMeasurement& m : track) estimator.Update(m);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%zu updates with poses: %.1f us per update\n", track.size(),
              1e6 * seconds / track.size());
  EXPECT_EQ(estimator.num_measurements(), static_cast<int>(track.size()));
  EXPECT_EQ(estimator.Estimate().type, common::JointType::kRevolute);
}

}  // namespace
}  // namespace ipsim::estimator
