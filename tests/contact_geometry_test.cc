// Analytic contact between the hand's and the object's primitives: every pair the hand relies on
// reports a contact that pushes the shapes apart.

#include <gtest/gtest.h>

#include <cmath>

#include "world/contact_geometry.h"

namespace ipsim::world {
namespace {

using common::JointLimits;
using common::Pose;

using Kind = ContactShape::Kind;

ContactShape Sphere(double r) {
  ContactShape s;
  s.kind = Kind::kSphere;
  s.radius = r;
  return s;
}
ContactShape Capsule(double r, double half_length) {
  ContactShape s = Sphere(r);
  s.kind = Kind::kCapsule;
  s.half_length = half_length;
  return s;
}
ContactShape Box(const Eigen::Vector3d& half) {
  ContactShape s;
  s.kind = Kind::kBox;
  s.half_extents = half;
  return s;
}
Pose At(double x, double y, double z, const Eigen::Vector3d& rpy = Eigen::Vector3d::Zero()) {
  return Pose::FromXyzRpy(Eigen::Vector3d(x, y, z), rpy);
}

TEST(BoxSignedDistance, InsideOutsideAndGradient) {
  const Eigen::Vector3d h(0.1, 0.2, 0.3);
  Eigen::Vector3d g;
  EXPECT_NEAR(BoxSignedDistance(h, Eigen::Vector3d(0.15, 0, 0), &g), 0.05, 1e-15);
  EXPECT_TRUE(g.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(BoxSignedDistance(h, Eigen::Vector3d(0.13, 0.24, 0), &g), 0.05, 1e-12);
  EXPECT_TRUE(g.isApprox(Eigen::Vector3d(0.6, 0.8, 0)));
  EXPECT_NEAR(BoxSignedDistance(h, Eigen::Vector3d(0, -0.15, 0), &g), -0.05, 1e-15);
  EXPECT_TRUE(g.isApprox(-Eigen::Vector3d::UnitY()));
}

TEST(ClosestSegments, CrossingAndParallelSegments) {
  double s = 0, t = 0;
  ClosestSegmentParameters({-1, 0, 0}, {1, 0, 0}, {0.5, -1, 1}, {0.5, 1, 1}, &s, &t);
  EXPECT_NEAR(s, 0.75, 1e-12);
  EXPECT_NEAR(t, 0.5, 1e-12);
  ClosestSegmentParameters({0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {3, 1, 0}, &s, &t);
  EXPECT_NEAR(s, 1.0, 1e-12);
  EXPECT_NEAR(t, 0.0, 1e-12);
}

TEST(FindContact, SphereSphere) {
  const auto contact = FindContact(Sphere(0.1), At(0.15, 0, 0), Sphere(0.1), At(0, 0, 0));
  ASSERT_TRUE(contact);
  EXPECT_NEAR(contact->depth, 0.05, 1e-12);
  EXPECT_TRUE(contact->n_W.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(contact->p_W.isApprox(Eigen::Vector3d(0.075, 0, 0)));
  EXPECT_FALSE(FindContact(Sphere(0.1), At(0.25, 0, 0), Sphere(0.1), At(0, 0, 0)));
}

TEST(FindContact, FingerCapsuleOnBarCapsule) {
  // A finger (along y) lying across a bar (along x) from above.
  const auto contact = FindContact(Capsule(0.009, 0.01), At(0, 0, 0.018, {M_PI / 2, 0, 0}),
                                   Capsule(0.01, 0.06), At(0, 0, 0, {0, M_PI / 2, 0}));
  ASSERT_TRUE(contact);
  EXPECT_NEAR(contact->depth, 0.001, 1e-12);
  EXPECT_TRUE(contact->n_W.isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(FindContact, FingerCapsuleOnBoxFaceAndEdge) {
  const ContactShape panel = Box(Eigen::Vector3d(0.01, 0.23, 0.095));
  // Flat on the top face, tilted 0.3 rad: the lower end dips deepest.
  const auto face = FindContact(
      Capsule(0.009, 0.01), At(0, 0, 0.095 + 0.0085, {0, M_PI / 2 + 0.3, 0}), panel, At(0, 0, 0));
  ASSERT_TRUE(face);
  EXPECT_GT(face->depth, 0.0005);
  EXPECT_TRUE(face->n_W.isApprox(Eigen::Vector3d::UnitZ(), 1e-9));
  // Hooked over the edge, diagonally above and behind it.
  const double d = 0.008 / std::sqrt(2.0);
  const auto edge = FindContact(Capsule(0.009, 0.01), At(0.01 + d, 0, 0.095 + d, {M_PI / 2, 0, 0}),
                                panel, At(0, 0, 0));
  ASSERT_TRUE(edge);
  EXPECT_NEAR(edge->depth, 0.001, 1e-6);
  EXPECT_TRUE(edge->n_W.isApprox(Eigen::Vector3d(1, 0, 1).normalized(), 1e-6));
}

TEST(FindContact, PalmCornerSphereOnRotatedBox) {
  const Pose X_WB = At(0, 0, 0, {0, 0, M_PI / 4});
  const auto contact = FindContact(Sphere(0.01), At(0, 0, 0.1 + 0.009), Box({0.2, 0.2, 0.1}), X_WB);
  ASSERT_TRUE(contact);
  EXPECT_NEAR(contact->depth, 0.001, 1e-12);
  EXPECT_TRUE(contact->n_W.isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(FindContact, PalmBoxOnBarCapsuleNormalPointsFromBarToPalm) {
  // The palm box is shape A, the bar capsule shape B: the normal must point from the bar to the
  // palm, so that the force on the palm (along +n) pushes it away from the bar.
  const auto contact = FindContact(Box({0.045, 0.05, 0.015}), At(0, 0, -0.015 + 0.0),
                                   Capsule(0.01, 0.06), At(0, 0, 0.009, {0, M_PI / 2, 0}));
  ASSERT_TRUE(contact);
  EXPECT_NEAR(contact->depth, 0.001, 1e-9);
  EXPECT_TRUE(contact->n_W.isApprox(-Eigen::Vector3d::UnitZ(), 1e-9));
}

TEST(FindContact, BoxBoxIsNotSupported) {
  EXPECT_FALSE(FindContact(Box({0.1, 0.1, 0.1}), At(0, 0, 0), Box({0.1, 0.1, 0.1}), At(0.1, 0, 0)));
}

TEST(ContactShapesOf, CylindersBecomeCapsulesOfTheSameLength) {
  Link link;
  link.shapes.push_back(Shape{Cylinder{0.01, 0.14}, Pose{}});
  link.shapes.push_back(Shape{world::Box{Eigen::Vector3d(0.2, 0.4, 0.6)}, Pose{}});
  const auto shapes = ContactShapesOf(link);
  ASSERT_EQ(shapes.size(), 2u);
  EXPECT_EQ(shapes[0].kind, Kind::kCapsule);
  EXPECT_NEAR(shapes[0].half_length + shapes[0].radius, 0.07, 1e-15);
  EXPECT_TRUE(shapes[1].half_extents.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
}

}  // namespace
}  // namespace ipsim::world
