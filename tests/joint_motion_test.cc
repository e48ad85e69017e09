#include <cmath>

#include <gtest/gtest.h>

#include "common/joint.h"

namespace ipsim {
namespace {

common::JointModel Slide() {
  common::JointModel slide;
  slide.type = common::JointType::kPrismatic;
  slide.axis_W = Eigen::Vector3d(-1.0, 0.0, 0.0);
  return slide;
}

common::JointModel Hinge() {
  common::JointModel hinge;
  hinge.type = common::JointType::kRevolute;
  hinge.axis_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  hinge.point_W = Eigen::Vector3d(1.0, -0.3, 0.0);
  return hinge;
}

TEST(JointMotion, MovesTheChildAlongTheSlideAndAboutTheHinge) {
  const Eigen::Vector3d p_W(0.98, 0.1, 0.7);
  const common::Pose slid = common::JointMotion(Slide(), 0.2);
  EXPECT_TRUE((slid.R * p_W + slid.p).isApprox(Eigen::Vector3d(0.78, 0.1, 0.7), 1e-12));
  const common::Pose turned = common::JointMotion(Hinge(), M_PI / 2);
  // A point 0.4 m along +y from the hinge goes to 0.4 m along -x.
  EXPECT_TRUE((turned.R * Eigen::Vector3d(1.0, 0.1, 0.7) + turned.p)
                  .isApprox(Eigen::Vector3d(0.6, -0.3, 0.7), 1e-12));
  common::JointModel rigid;
  rigid.type = common::JointType::kRigid;
  EXPECT_TRUE(common::JointMotion(rigid, 1.0).R.isIdentity());
  EXPECT_TRUE(common::JointMotion(rigid, 1.0).p.isZero());
}

TEST(JointDisplacement, RecoversTheJointsOwnMotionAndIgnoresATrackersSmallRotationOffIt) {
  const Eigen::Vector3d p_W(0.8, 0.05, 0.68);
  EXPECT_NEAR(common::JointDisplacement(Slide(), common::JointMotion(Slide(), 0.35), p_W), 0.35,
              1e-12);
  EXPECT_NEAR(common::JointDisplacement(Hinge(), common::JointMotion(Hinge(), -1.2), p_W), -1.2,
              1e-12);
  // The slide's motion with a 1.5-degree turn about the point: still 0.35 m there.
  common::Pose tilted;
  tilted.R = Eigen::AngleAxisd(0.026, Eigen::Vector3d(0.0, 0.0, 1.0)).toRotationMatrix();
  tilted.p = p_W - tilted.R * p_W + Eigen::Vector3d(-0.35, 0.0, 0.0);
  EXPECT_NEAR(common::JointDisplacement(Slide(), tilted, p_W), 0.35, 1e-12);
  // The hinge's turn with a tilt about a horizontal axis: the turn about the hinge is what counts.
  const common::Pose swung = common::JointMotion(Hinge(), 0.8);
  common::Pose wobbly = swung;
  wobbly.R = swung.R * Eigen::AngleAxisd(0.02, Eigen::Vector3d(1.0, 0.0, 0.0)).toRotationMatrix();
  EXPECT_NEAR(common::JointDisplacement(Hinge(), wobbly, p_W), 0.8, 1e-3);
  // Past half a turn the angle wraps into (-pi, pi].
  EXPECT_NEAR(common::JointDisplacement(Hinge(), common::JointMotion(Hinge(), 3.5), p_W),
              3.5 - 2.0 * M_PI, 1e-12);
}

}  // namespace
}  // namespace ipsim
