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

// ---------------------------------------------------------------------------------------------
// Prismatic against revolute by the evidence, where the track alone leaves it close.

// The noise floors the image pipeline hands the joint level (ArticulationEstimatorOptions).
constexpr double kPipelinePositionSigma = 0.003, kPipelineRotationSigma = 0.03;

// A drawer's track as a tracked body gives it: a lateral bow of `bow` metres at mid-travel (a
// slide with play, a grasp that gives) and an orientation that drifts by `drift` radians over
// the pull about an axis across it (a small patch of features), with the pipeline's noise.
std::vector<JointMeasurement> WobblyDrawer(std::uint64_t seed, double bow, double drift) {
  SyntheticJoint drawer = testing::Drawer(true, seed);
  drawer.travel = 0.35;
  drawer.position_sigma = kPipelinePositionSigma;
  drawer.rotation_sigma = kPipelineRotationSigma;
  const Eigen::Vector3d across = drawer.axis.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d tilt = drawer.axis.cross(across).normalized();
  std::vector<JointMeasurement> track = drawer.Track();
  for (JointMeasurement& m : track) {
    const double s = drawer.Q(m.time) / drawer.travel;
    m.p_AB += across * bow * std::sin(M_PI * s);
    *m.R_AB = Eigen::Quaterniond(ExpSO3(tilt * drift * s) * m.R_AB->toRotationMatrix());
  }
  return track;
}

TEST(JointModelEstimatorTest, StraightTrackWithWobbleAndDriftIsPrismatic) {
  // A 3 mm bow over 35 cm is a circle of 5 m radius, and 1.5 degrees of drift over the pull
  // makes its rotation agree: only the prior over the centre's offset (a hinge within about a
  // metre of the part) tells that from a slide.
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    for (double bow : {0.0, 0.003}) {
      const JointEstimate e = RunTrack(WobblyDrawer(seed, bow, 1.5 * kDeg));
      std::printf("bow %.0f mm, seed %d: p = [%.3f %.3f %.3f %.3f], revolute radius %.2f m\n",
                  1000 * bow, static_cast<int>(seed), e.probabilities[0], e.probabilities[1],
                  e.probabilities[2], e.probabilities[3], e.revolute.radius);
      EXPECT_EQ(e.type, common::JointType::kPrismatic) << "bow " << bow << ", seed " << seed;
    }
  }
}

TEST(JointModelEstimatorTest, StraightTrackWithWobbleWithoutOrientationsIsPrismatic) {
  // As the TUM tracks are: positions only, the noise estimated from the track itself.
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    std::vector<JointMeasurement> track = WobblyDrawer(seed, 0.003, 0.0);
    for (JointMeasurement& m : track) m.R_AB.reset();
    const double sigma = EstimateJointNoise(track);
    for (JointMeasurement& m : track) m.position_sigma = sigma;
    const JointEstimate e = RunTrack(track);
    EXPECT_EQ(e.type, common::JointType::kPrismatic)
        << "seed " << seed << ", radius " << e.revolute.radius;
  }
}

// A door whose tracked point is `radius` from the hinge, opened by `angle`.
SyntheticJoint WideDoor(double radius, double angle, bool with_rotation, std::uint64_t seed) {
  SyntheticJoint door = testing::Door(with_rotation, seed);
  door.p0 = door.point + radius * Eigen::Vector3d(-0.2, -1.0, 0.0).normalized() +
            Eigen::Vector3d(0, 0, 0.4);
  door.travel = angle;
  door.position_sigma = kPipelinePositionSigma;
  door.rotation_sigma = kPipelineRotationSigma;
  return door;
}

TEST(JointModelEstimatorTest, SlightlyCurvedTrackOfALargeDoorIsRevolute) {
  // 20 degrees at 1.2 m: a 0.42 m arc that bends by 1.8 cm from its chord.
  for (bool with_rotation : {true, false}) {
    for (std::uint64_t seed : {2, 3, 4}) {
      const SyntheticJoint door = WideDoor(1.2, 20 * kDeg, with_rotation, seed);
      const JointEstimate e = RunTrack(door.Track());
      const double true_radius = DistanceToLine(door.p0, door.point, door.axis);
      EXPECT_EQ(e.type, common::JointType::kRevolute)
          << "rotation " << with_rotation << ", seed " << seed;
      EXPECT_NEAR(e.revolute.radius, true_radius, 0.1 * true_radius)
          << "rotation " << with_rotation << ", seed " << seed;
    }
  }
}

TEST(JointModelEstimatorTest, LargeRadiusDoorIsRevoluteWithItsHinge) {
  // A 1.5 m radius pays 1.1 nats of prior against the evidence of a 60-degree opening.
  for (bool with_rotation : {true, false}) {
    for (std::uint64_t seed : {2, 3}) {
      const SyntheticJoint door = WideDoor(1.5, M_PI / 3.0, with_rotation, seed);
      const JointEstimate e = RunTrack(door.Track());
      const Accuracy a = Evaluate(door, e);
      EXPECT_EQ(e.type, common::JointType::kRevolute);
      EXPECT_GE(a.p_correct, 0.95);
      EXPECT_LE(a.axis_error_deg, 2.0);
      EXPECT_LE(a.point_error, 0.01);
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

// The entropy at zero motion (the prior's) and at every tenth of the travel.
std::vector<double> EntropyOverTheTravel(const SyntheticJoint& truth) {
  JointModelEstimator estimator;
  std::vector<double> entropy = {estimator.Estimate().entropy};
  int next = 1;
  for (const JointMeasurement& m : truth.Track()) {
    estimator.Update(m);
    if (truth.Q(m.time) >= next * truth.travel / 10) {
      entropy.push_back(estimator.Estimate().entropy);
      ++next;
    }
  }
  std::printf("%s (rotation %d) entropy from the prior on:", truth.revolute ? "door" : "drawer",
              truth.with_rotation);
  for (double h : entropy) std::printf(" %.2f", h);
  std::printf("\n");
  return entropy;
}

TEST(JointModelEstimatorTest, EntropyFallsFromZeroMotionOnWithPoses) {
  // Fig. 3 (a tracked part gives poses): from the prior, before anything is seen, the entropy
  // at every tenth of the travel is at most the one before, and the fall is large by the end.
  for (bool revolute : {false, true}) {
    SyntheticJoint truth = revolute ? testing::Door(true, 8) : testing::Drawer(true, 8);
    truth.rest = 0.0;  // the scripted interaction starts at once, as in Fig. 3
    const std::vector<double> entropy = EntropyOverTheTravel(truth);
    ASSERT_GE(entropy.size(), 10u);
    for (size_t i = 1; i < entropy.size(); ++i)
      EXPECT_LE(entropy[i], entropy[i - 1]) << "at " << i << " tenths of the travel";
    EXPECT_LT(entropy.back(), entropy.front() - 10.0);
  }
}

TEST(JointModelEstimatorTest, EntropyOfAPositionOnlyTrackFallsOverTheMotion) {
  // Without orientations a short straight track fits a circle about as well as a line, and
  // weight moving to a revolute fit whose axis is still unknown raises the entropy on the way
  // (by up to 5 nats at 2 tenths of the drawer's travel); over the whole motion it falls.
  for (bool revolute : {false, true}) {
    SyntheticJoint truth = revolute ? testing::Door(false, 8) : testing::Drawer(false, 8);
    truth.rest = 0.0;
    const std::vector<double> entropy = EntropyOverTheTravel(truth);
    ASSERT_GE(entropy.size(), 10u);
    for (size_t i = 1; i < entropy.size(); ++i) EXPECT_LT(entropy[i], entropy.front());
    EXPECT_LT(entropy.back(), entropy.front() - 10.0);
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
