// The friction estimator on synthetic wrist streams: a hand that loads a part at rest until it
// breaks away and then drags it at a steady speed, read by a sensor with an offset and noise; and
// the streams it must survive (NaN, saturation, no contact, no sliding, no samples).

#include "estimator/friction_estimator.h"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/random.h"

namespace ipsim::estimator {
namespace {

constexpr double kRate = 500.0;

/// A synthetic interaction: the hand rests free, touches the part and loads it (the working force
/// ramps from `preload` to `stiction` while the part is held), the part breaks away and the hand
/// accelerates it to `speed`, then drags it with τ = kinetic + damping q̇ + inertia q̈.
struct SyntheticPull {
  double stiction = 2.9;
  double kinetic = 1.0;
  double damping = 0.0;
  double inertia = 2.0;  // kg or kg m^2.
  double preload = 0.6;
  double speed = 0.1;   // m/s or rad/s.
  double radius = 0.0;  // 0: prismatic along x; else revolute about z through the origin.
  Eigen::Vector3d force_offset_S{0.8, -0.5, 1.5};
  Eigen::Vector3d torque_offset_S{0.03, 0.02, -0.04};
  double noise = 0.05;  // Force noise per channel, N (torque: noise / 20).
  /// Before the touch the free hand swings along x and back, starting at this acceleration
  /// (m/s^2), as an arm does on its way to the grasp; 0: it rests.
  double free_acceleration = 0.0;
  /// The grasp's contact rings with a period of three samples while the part slides: the load
  /// is this much (N or N m) above its mean in one sample and half of it below in the two others.
  double ringing = 0.0;

  /// The stream, the joint it moves, and the hand.
  std::vector<WristSample> Samples(const HandInertia& hand, std::uint64_t seed,
                                   double time_offset = 0.0) const {
    common::SplitMix64 rng(seed);
    const Eigen::Matrix3d R_WS =
        Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
    std::vector<WristSample> samples;
    // Phases: free rest 0.2 s, loading 0.4 s, acceleration 0.3 s, steady drag 1.0 s.
    const double t_load = 0.2, t_break = 0.6, t_steady = 0.9, t_end = 1.9;
    for (int k = 0; k / kRate < t_end; ++k) {
      const double t = k / kRate;
      double q = 0.0, qd = 0.0, qdd = 0.0, tau = 0.0;
      if (t >= t_load && t < t_break) {
        tau = preload + (stiction - preload) * (t - t_load) / (t_break - t_load);
      } else if (t >= t_break && t < t_steady) {
        qdd = speed / (t_steady - t_break);
        qd = qdd * (t - t_break);
        q = 0.5 * qdd * (t - t_break) * (t - t_break);
        tau = kinetic + damping * qd + inertia * qdd;
      } else if (t >= t_steady) {
        qd = speed;
        q = 0.5 * speed * (t_steady - t_break) + speed * (t - t_steady);
        tau = kinetic + damping * qd;
      }
      if (t >= t_break) tau += ringing * (k % 3 == 0 ? 1.0 : -0.5);
      // The sensor's position and acceleration, and the force the hand applies to the part.
      Eigen::Vector3d p_WS, a_WS, force_W;
      if (t < t_load && free_acceleration != 0.0) {
        // One swing of 1 - cos over the free phase: at rest at its ends, accelerating at its start.
        const double w = 2.0 * M_PI / t_load;
        const double swing = free_acceleration / (w * w);
        const Eigen::Vector3d p_W0 =
            radius == 0.0 ? Eigen::Vector3d(0.5, 0.1, 0.7) : Eigen::Vector3d(0.0, radius, 0.7);
        p_WS = p_W0 + Eigen::Vector3d(swing * (1.0 - std::cos(w * t)), 0.0, 0.0);
        a_WS = Eigen::Vector3d(free_acceleration * std::cos(w * t), 0.0, 0.0);
        force_W.setZero();
      } else if (radius == 0.0) {
        p_WS = Eigen::Vector3d(0.5 + q, 0.1, 0.7);
        a_WS = Eigen::Vector3d(qdd, 0.0, 0.0);
        force_W = Eigen::Vector3d(tau, 0.0, 0.0);
      } else {
        const Eigen::Vector3d radial(std::cos(q), std::sin(q), 0.0);
        const Eigen::Vector3d tangent(-std::sin(q), std::cos(q), 0.0);
        p_WS = radius * radial + Eigen::Vector3d(0.0, 0.0, 0.7);
        a_WS = radius * (qdd * tangent - qd * qd * radial);
        force_W = tangent * tau / radius;
      }
      // What the hand exerts on the sensor: its weight and inertia less what the part pushes
      // back with (the part's force on the hand is -force_W, at the sensor origin).
      const Eigen::Vector3d inertial = hand.mass_kg * (hand.g_W - a_WS);
      const Eigen::Vector3d reading_force_W = inertial - force_W;
      const Eigen::Vector3d reading_torque_W = (R_WS * hand.p_SC).cross(inertial);
      WristSample s;
      s.time = t + time_offset;
      s.X_WS = {R_WS, p_WS};
      for (int i = 0; i < 3; ++i) {
        s.wrench.force_S(i) = (R_WS.transpose() * reading_force_W)(i) + force_offset_S(i) +
                              noise * common::StandardNormal(rng);
        s.wrench.torque_S(i) = (R_WS.transpose() * reading_torque_W)(i) + torque_offset_S(i) +
                               noise / 20.0 * common::StandardNormal(rng);
      }
      samples.push_back(s);
    }
    return samples;
  }

  common::JointModel Joint() const {
    common::JointModel joint;
    if (radius == 0.0) {
      joint.type = common::JointType::kPrismatic;
      joint.axis_W = Eigen::Vector3d::UnitX();
    } else {
      joint.type = common::JointType::kRevolute;
      joint.axis_W = Eigen::Vector3d::UnitZ();
      joint.point_W = Eigen::Vector3d::Zero();
    }
    return joint;
  }
};

HandInertia Hand() {
  HandInertia hand;
  hand.mass_kg = 0.22;
  hand.p_SC = Eigen::Vector3d(0.0, 0.026, -0.007);
  return hand;
}

FrictionEstimate Feed(const SyntheticPull& pull, std::uint64_t seed, FrictionEstimator* estimator,
                      double time_offset = 0.0) {
  estimator->BeginInteraction();
  for (const WristSample& s : pull.Samples(Hand(), seed, time_offset)) estimator->Add(s);
  return estimator->Estimate(pull.Joint());
}

TEST(FrictionEstimator, RecoversStictionAndKineticFrictionOfADrawerFromANoisyOffsetSensor) {
  SyntheticPull pull;
  FrictionEstimator estimator(Hand());
  const FrictionEstimate e = Feed(pull, 1, &estimator);
  ASSERT_TRUE(e.stiction.measured) << e.note;
  ASSERT_TRUE(e.kinetic.measured) << e.note;
  EXPECT_NEAR(e.stiction.mean, pull.stiction, 0.05 * pull.stiction);
  EXPECT_NEAR(e.kinetic.mean, pull.kinetic, 0.05 * pull.kinetic);
  EXPECT_LT(std::abs(e.stiction.mean - pull.stiction), 3.0 * e.stiction.std);
  EXPECT_LT(std::abs(e.kinetic.mean - pull.kinetic), 3.0 * e.kinetic.std);
  EXPECT_NEAR(e.inertia, pull.inertia, 0.2 * pull.inertia);
  EXPECT_TRUE(e.note.empty()) << e.note;
}

TEST(FrictionEstimator, TheOffsetTakesOutTheInertiaOfAFreeHandOnItsWay) {
  // A hand that accelerates at 1.5 m/s^2 while the offset is read would put 0.33 N (its mass
  // times that) into the offset: a third of the kinetic friction.
  SyntheticPull pull;
  pull.free_acceleration = 1.5;
  FrictionEstimator estimator(Hand());
  const FrictionEstimate e = Feed(pull, 1, &estimator);
  ASSERT_TRUE(e.kinetic.measured) << e.note;
  EXPECT_NEAR(e.kinetic.mean, pull.kinetic, 0.03 * pull.kinetic);
  EXPECT_LT(std::abs(e.kinetic.mean - pull.kinetic), 2.0 * e.kinetic.std);
  ASSERT_TRUE(e.stiction.measured) << e.note;
  EXPECT_NEAR(e.stiction.mean, pull.stiction, 0.05 * pull.stiction);
}

TEST(FrictionEstimator, AGraspThatRingsEveryThirdSampleKeepsItsMeanLoad) {
  // 1.8 N in one sample of three and 0.1 N in the others, as a slow pull's contact does: the
  // kinetic friction is their mean, 1 N.
  SyntheticPull pull;
  pull.ringing = 0.8;
  FrictionEstimator estimator(Hand());
  const FrictionEstimate e = Feed(pull, 1, &estimator);
  ASSERT_TRUE(e.kinetic.measured) << e.note;
  EXPECT_NEAR(e.kinetic.mean, pull.kinetic, 0.03 * pull.kinetic);
  EXPECT_LT(std::abs(e.kinetic.mean - pull.kinetic), 3.0 * e.kinetic.std);
}

TEST(FrictionEstimator, RecoversTheTorquesOfADoorAboutItsHinge) {
  SyntheticPull pull;
  pull.radius = 0.45;
  pull.stiction = 0.4;
  pull.kinetic = 0.15;
  pull.inertia = 0.3;
  pull.preload = 0.3;  // Some 0.7 N at the handle: the hand touches.
  pull.speed = 0.3;
  FrictionEstimator estimator(Hand());
  const FrictionEstimate e = Feed(pull, 2, &estimator);
  ASSERT_TRUE(e.stiction.measured) << e.note;
  ASSERT_TRUE(e.kinetic.measured) << e.note;
  EXPECT_NEAR(e.stiction.mean, pull.stiction, 0.1 * pull.stiction);
  EXPECT_NEAR(e.kinetic.mean, pull.kinetic, 0.1 * pull.kinetic);
}

TEST(FrictionEstimator, AnUncertainAxisWidensTheGaussians) {
  SyntheticPull pull;
  FrictionEstimator estimator(Hand());
  Feed(pull, 3, &estimator);
  const FrictionEstimate sharp = estimator.Estimate(pull.Joint());
  const FrictionEstimate wide = estimator.Estimate(pull.Joint(), 0.1);
  EXPECT_GT(wide.kinetic.std, sharp.kinetic.std);
}

TEST(FrictionEstimator, TwoInteractionsFuseIntoANarrowerGaussian) {
  SyntheticPull pull;
  FrictionEstimator one(Hand()), two(Hand());
  const FrictionEstimate single = Feed(pull, 4, &one);
  Feed(pull, 4, &two);
  // The second interaction starts again with the hand free, from where the first ended.
  const FrictionEstimate fused = Feed(pull, 5, &two, 10.0);
  EXPECT_EQ(fused.interactions, 2);
  EXPECT_LT(fused.kinetic.std, single.kinetic.std);
  EXPECT_NEAR(fused.kinetic.mean, pull.kinetic, 0.05);
}

TEST(FrictionEstimator, DropsNonFiniteAndSaturatedSamplesAndStillEstimates) {
  SyntheticPull pull;
  FrictionEstimator estimator(Hand());
  estimator.BeginInteraction();
  int k = 0;
  for (WristSample s : pull.Samples(Hand(), 6)) {
    if (k % 97 == 5) s.wrench.force_S.x() = NAN;
    if (k % 89 == 7) s.X_WS.p.y() = INFINITY;
    if (k % 83 == 11) s.wrench.force_S.z() = 400.0;  // The Fz channel's range.
    estimator.Add(s);
    ++k;
  }
  EXPECT_GE(estimator.num_dropped(), 25);
  const FrictionEstimate e = estimator.Estimate(pull.Joint());
  EXPECT_TRUE(e.kinetic.measured) << e.note;
  EXPECT_NEAR(e.kinetic.mean, pull.kinetic, 0.1);
  EXPECT_TRUE(std::isfinite(e.stiction.mean) && std::isfinite(e.stiction.std));
}

TEST(FrictionEstimator, WithoutSamplesContactOrSlidingItKeepsTheWidePrior) {
  const FrictionEstimatorOptions options;
  SyntheticPull pull;
  {
    FrictionEstimator estimator(Hand());
    const FrictionEstimate e = estimator.Estimate(pull.Joint());
    EXPECT_FALSE(e.stiction.measured);
    EXPECT_FALSE(e.kinetic.measured);
    EXPECT_EQ(e.kinetic.std, options.prior_std);
    EXPECT_NE(e.note.find("no wrist samples"), std::string::npos) << e.note;
  }
  {
    // The hand never touches: only its own weight on the sensor.
    SyntheticPull free = pull;
    free.stiction = free.kinetic = free.preload = free.inertia = 0.0;
    free.speed = 0.0;
    FrictionEstimator estimator(Hand());
    const FrictionEstimate e = Feed(free, 7, &estimator);
    EXPECT_FALSE(e.kinetic.measured);
    EXPECT_FALSE(e.stiction.measured);
    EXPECT_FALSE(e.note.empty());
  }
  {
    // The part never breaks away: loaded but held, it never slides.
    SyntheticPull held = pull;
    held.speed = 0.0;
    held.inertia = 0.0;
    held.kinetic = held.stiction;
    FrictionEstimator estimator(Hand());
    const FrictionEstimate e = Feed(held, 8, &estimator);
    EXPECT_FALSE(e.kinetic.measured);
    EXPECT_NE(e.note.find("did not slide"), std::string::npos) << e.note;
  }
  {
    // A rigid or undefined joint says so.
    FrictionEstimator estimator(Hand());
    common::JointModel rigid;
    rigid.type = common::JointType::kRigid;
    EXPECT_FALSE(estimator.Estimate(rigid).note.empty());
    common::JointModel undefined = pull.Joint();
    undefined.axis_W = Eigen::Vector3d::Constant(NAN);
    EXPECT_FALSE(estimator.Estimate(undefined).note.empty());
  }
}

TEST(FrictionEstimator, RejectsAnImpossibleHandAndOptions) {
  HandInertia hand = Hand();
  hand.mass_kg = -1.0;
  EXPECT_THROW(FrictionEstimator{hand}, std::invalid_argument);
  FrictionEstimatorOptions options;
  options.force_smoothing_samples = 2;
  EXPECT_THROW(FrictionEstimator(Hand(), options), std::invalid_argument);
}

}  // namespace
}  // namespace ipsim::estimator
