// Which part the hand holds (HandHold), on exact synthetic features through the rigid-body level.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "common/random.h"
#include "estimator/hand_hold.h"
#include "estimator/lie.h"
#include "estimator/rigid_body_tracker.h"
#include "tests/synthetic_points.h"

namespace ipsim::estimator {
namespace {

constexpr double kFrameRate = 25.0;
constexpr int kRestFrames = 8;  // The door starts to turn after these frames.

using ipsim::testing::Cloud;

/// A door leaf turning about a vertical hinge (C's y axis) at 0.8 rad/s after kRestFrames, a
/// static background behind it, and a hand whose pose in C is given per frame.
class DoorAndHand {
 public:
  DoorAndHand() {
    common::SplitMix64 rng(21);
    background_ = Cloud(rng, 120, {0.0, 0.0, 1.8}, {1.6, 1.0, 0.05});
    leaf_ = Cloud(rng, 40, {0.0, 0.0, 1.2}, {0.45, 0.6, 0.02});
  }

  /// The leaf's motion at frame k (applied to its points as at frame 0).
  Eigen::Isometry3d Motion(int k) const {
    Eigen::Isometry3d X_CH = Eigen::Isometry3d::Identity();  // The hinge.
    X_CH.translation() = Eigen::Vector3d(-0.25, 0.0, 1.2);
    const double angle = 0.8 * std::max(0, k - kRestFrames) / kFrameRate;
    return X_CH * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()) * X_CH.inverse();
  }

  /// The hand on the leaf's handle, with its own orientation, carried by the leaf.
  Eigen::Isometry3d HandOnHandle(int k) const {
    Eigen::Isometry3d X_CS0 = Eigen::Isometry3d::Identity();
    X_CS0.linear() = ExpSO3(Eigen::Vector3d(0.3, -1.2, 0.4));
    X_CS0.translation() = Eigen::Vector3d(0.15, 0.05, 1.12);
    return Motion(k) * X_CS0;
  }

  std::vector<TrackedFeature> Features(int k) const {
    std::vector<TrackedFeature> features;
    int id = 0;
    for (const Eigen::Vector3d& p : background_) features.push_back({id++, {0, 0}, p, true, k});
    for (const Eigen::Vector3d& p : leaf_)
      features.push_back({id++, {0, 0}, Motion(k) * p, true, k});
    return features;
  }

 private:
  std::vector<Eigen::Vector3d> background_, leaf_;
};

double Angle(const Eigen::Matrix3d& R) { return LogSO3(R).norm(); }

/// The rigid-body level and the hold, frame by frame.
struct Pipeline {
  RigidBodyTracker tracker;
  HandHold hold;

  /// Frame k of `scene` with the hand at X_CS.
  void Step(const DoorAndHand& scene, int k, const Eigen::Isometry3d& X_CS) {
    const double t = k / kFrameRate;
    tracker.Update(t, scene.Features(k));
    hold.AddHandPose(t, X_CS);
    hold.Update(t, tracker);
  }
  /// Frames 0 to frames - 1 with the hand on the handle.
  void Carry(const DoorAndHand& scene, int frames) {
    for (int k = 0; k < frames; ++k) Step(scene, k, scene.HandOnHandle(k));
  }
};

TEST(HandHoldTest, APartThatKeepsItsPoseInTheMovingHandIsHeldAndCarriedByIt) {
  const DoorAndHand scene;
  Pipeline run;
  run.Carry(scene, 40);
  const RigidBodyTracker& tracker = run.tracker;
  const HandHold& hold = run.hold;
  ASSERT_EQ(tracker.bodies().size(), 2u);
  ASSERT_EQ(hold.held_body(), 1);
  // Exact features: the hand puts the leaf where the camera sees it.
  const std::optional<Eigen::Isometry3d> X_CB = hold.HeldPose(39 / kFrameRate);
  ASSERT_TRUE(X_CB.has_value());
  const Eigen::Isometry3d& seen = tracker.bodies()[1].X_CB;
  EXPECT_LT((X_CB->translation() - seen.translation()).norm(), 1e-3);
  EXPECT_LT(Angle(X_CB->linear().transpose() * seen.linear()), 1e-3);
  EXPECT_LT(hold.position_scatter(), 1e-3);
  // No hand pose at a time without a frame.
  EXPECT_FALSE(hold.HeldPose(39.5 / kFrameRate).has_value());
}

TEST(HandHoldTest, ThePosesFromTheHandReachBackToWhereTheHandStoodStill) {
  const DoorAndHand scene;
  Pipeline run;
  run.Carry(scene, 40);
  const RigidBodyTracker& tracker = run.tracker;
  const HandHold& hold = run.hold;
  ASSERT_EQ(hold.held_body(), 1);
  const RigidBodyEstimate& body = tracker.bodies()[1];
  const int created = static_cast<int>(std::lround(body.created_time * kFrameRate));
  ASSERT_GT(created, kRestFrames);
  const std::vector<std::pair<double, Eigen::Isometry3d>> poses =
      hold.PosesSinceHandRest(body.created_time);
  // From the last frame of the hand at rest (the door's too) up to the one before creation.
  ASSERT_EQ(poses.size(), static_cast<size_t>(created - kRestFrames));
  EXPECT_NEAR(poses.front().first, kRestFrames / kFrameRate, 1e-12);
  EXPECT_NEAR(poses.back().first, (created - 1) / kFrameRate, 1e-12);
  // Each is the leaf's true pose then, in the body's frame convention (its pose at creation).
  const Eigen::Isometry3d X_CB_created =
      scene.Motion(created) * scene.Motion(39).inverse() * body.X_CB;
  for (const auto& [time, X_CB] : poses) {
    const int k = static_cast<int>(std::lround(time * kFrameRate));
    const Eigen::Isometry3d truth =
        scene.Motion(k) * scene.Motion(created).inverse() * X_CB_created;
    EXPECT_LT((X_CB.translation() - truth.translation()).norm(), 1e-3) << "frame " << k;
    EXPECT_LT(Angle(X_CB.linear().transpose() * truth.linear()), 1e-3) << "frame " << k;
  }
}

TEST(HandHoldTest, AHandThatMovesOnItsOwnBesideAMovingPartHoldsNothing) {
  const DoorAndHand scene;
  Pipeline run;
  for (int k = 0; k < 40; ++k) {
    Eigen::Isometry3d X_CS = scene.HandOnHandle(0);
    X_CS.translation() += Eigen::Vector3d(0.0, -0.006 * k, 0.0);  // Up, at 15 cm/s.
    run.Step(scene, k, X_CS);
  }
  const RigidBodyTracker& tracker = run.tracker;
  const HandHold& hold = run.hold;
  ASSERT_EQ(tracker.bodies().size(), 2u);
  EXPECT_EQ(hold.held_body(), -1);
  EXPECT_FALSE(hold.HeldPose(39 / kFrameRate).has_value());
  EXPECT_TRUE(hold.PosesSinceHandRest(39 / kFrameRate).empty());
}

TEST(HandHoldTest, AHoldEndsWhenThePartStaysBehindTheHandOrTheHandLetsGo) {
  const DoorAndHand scene;
  Pipeline run;
  int last_held = -1;
  for (int k = 0; k < 60; ++k) {
    // From frame 40 on the hand slides along the leaf, away from the hinge, at 10 cm/s.
    Eigen::Isometry3d X_CS = scene.HandOnHandle(k);
    if (k > 40)
      X_CS.translation() += scene.Motion(k).linear() * Eigen::Vector3d(0.004 * (k - 40), 0, 0);
    run.Step(scene, k, X_CS);
    if (run.hold.held_body() == 1) last_held = k;
  }
  // Held until twice the scatter bound (2 cm) is exceeded for slip_frames frames in a row.
  EXPECT_GE(last_held, 40);
  EXPECT_LE(last_held, 50);
  EXPECT_EQ(run.hold.held_body(), -1);

  // Held again, then let go.
  Pipeline again;
  again.Carry(scene, 40);
  ASSERT_EQ(again.hold.held_body(), 1);
  again.hold.Release();
  EXPECT_EQ(again.hold.held_body(), -1);
  EXPECT_FALSE(again.hold.HeldPose(39 / kFrameRate).has_value());
}

TEST(HandHoldTest, RejectsOptionsOutsideTheirDomain) {
  HandHoldOptions options;
  options.frames = 1;
  EXPECT_THROW(HandHold{options}, std::invalid_argument);
  options = {};
  options.max_position_scatter = 0.0;
  EXPECT_THROW(HandHold{options}, std::invalid_argument);
  options = {};
  options.rest_frames = 1;
  EXPECT_THROW(HandHold{options}, std::invalid_argument);
}

}  // namespace
}  // namespace ipsim::estimator
