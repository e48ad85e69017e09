// Analytic contact between the hand's and the object's primitives: every pair the hand relies on
// reports a contact that pushes the shapes apart.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

/// scenarios/meshes/bar_handle.obj: a 0.02 x 0.02 x 0.12 m box as 12 triangles.
ContactShape BarMesh() {
  ContactShape s;
  s.kind = Kind::kMesh;
  s.mesh = std::make_shared<const ContactMesh>(
      ReadMesh(std::string(IPSIM_SOURCE_ROOT) + "/scenarios/meshes/bar_handle.obj",
               Eigen::Vector3d::Ones()));
  return s;
}

TEST(FindContact, RoundShapesOnAMeshMatchTheSameShapesOnTheBoxItMeshes) {
  const ContactShape mesh = BarMesh();
  const ContactShape box = Box({0.01, 0.01, 0.06});
  EXPECT_NEAR(mesh.BoundingRadius(), box.BoundingRadius(), 1e-12);
  const Pose X_WB = At(0.3, -0.2, 0.5, {0.2, -0.4, 0.7});
  // A sphere on a face, one on an edge, one whose centre is inside, a capsule across the bar,
  // and one that misses it.
  const struct {
    ContactShape round;
    Pose X_BA;
  } cases[] = {{Sphere(0.01), At(0.018, 0.0, 0.02)},
               {Sphere(0.01), At(0.016, 0.016, 0.0)},
               {Sphere(0.01), At(0.007, 0.0, -0.03)},
               {Capsule(0.009, 0.03), At(0.0, 0.017, 0.01, {0, M_PI / 2, 0})},
               {Capsule(0.009, 0.03), At(0.0, 0.03, 0.01, {0, M_PI / 2, 0})}};
  for (size_t i = 0; i < std::size(cases); ++i) {
    SCOPED_TRACE(i);
    const Pose X_WA = X_WB * cases[i].X_BA;
    const auto on_mesh = FindContact(cases[i].round, X_WA, mesh, X_WB);
    const auto on_box = FindContact(cases[i].round, X_WA, box, X_WB);
    ASSERT_EQ(on_mesh.has_value(), on_box.has_value());
    if (!on_box) continue;
    EXPECT_NEAR(on_mesh->depth, on_box->depth, 1e-9);
    EXPECT_TRUE(on_mesh->n_W.isApprox(on_box->n_W, 1e-6)) << on_mesh->n_W.transpose();
    // The same depth through the overlap; along a capsule lying flat on a face every point is as
    // deep, so only a sphere's contact point is unique.
    EXPECT_NEAR(on_mesh->n_W.dot(on_mesh->p_W), on_box->n_W.dot(on_box->p_W), 1e-9);
    if (cases[i].round.kind == Kind::kSphere) {
      EXPECT_TRUE(on_mesh->p_W.isApprox(on_box->p_W, 1e-9));
    }
    // Symmetric: the mesh as shape A flips the normal.
    const auto flipped = FindContact(mesh, X_WB, cases[i].round, X_WA);
    ASSERT_TRUE(flipped);
    EXPECT_TRUE(flipped->n_W.isApprox(-on_mesh->n_W, 1e-12));
  }
  EXPECT_FALSE(FindContact(box, X_WB, mesh, X_WB));  // Box-mesh is not supported.
  EXPECT_FALSE(ContactSupported(box, mesh));
}

/// The occupancy of a box of half extents `half` centred at the origin of a grid of 2-mm cells
/// spanning ±0.1 m.
SignedDistanceGrid VoxelBox(const Eigen::Vector3d& half) {
  const double cell = 0.002;
  const Eigen::Vector3i dims(100, 100, 100);
  const Eigen::Vector3d origin(-0.1, -0.1, -0.1);
  std::vector<std::uint8_t> solid(100 * 100 * 100, 0);
  for (int k = 0; k < 100; ++k)
    for (int j = 0; j < 100; ++j)
      for (int i = 0; i < 100; ++i) {
        const Eigen::Vector3d centre =
            origin + (Eigen::Vector3d(i, j, k).array() + 0.5).matrix() * cell;
        solid[i + 100 * (j + 100 * k)] = (centre.cwiseAbs().array() < half.array()).all();
      }
  return SignedDistanceGrid::FromOccupancy(origin, cell, dims, solid);
}

TEST(SignedDistanceGrid, AVoxelBoxGivesTheBoxsDistanceAndNormalToWithinACell) {
  const Eigen::Vector3d half(0.02, 0.03, 0.05);
  const SignedDistanceGrid grid = VoxelBox(half);
  EXPECT_EQ(grid.solid_cells(), 20 * 30 * 50);
  const Eigen::Vector3d points[] = {{0.0, 0.0, 0.0},    {0.025, 0.0, 0.01}, {0.015, 0.01, 0.0},
                                    {0.0, -0.04, 0.02}, {0.03, 0.04, 0.0},  {0.0, 0.0, 0.07}};
  for (const Eigen::Vector3d& p : points) {
    SCOPED_TRACE(p.transpose());
    Eigen::Vector3d n_grid, n_box;
    const double d_grid = grid.Evaluate(p, &n_grid);
    const double d_box = BoxSignedDistance(half, p, &n_box);
    EXPECT_NEAR(d_grid, d_box, 0.002);
    EXPECT_EQ(grid.IsSolid(p), d_box < 0.0);
    // Within a face's reach the normals agree (the centre has none to agree on).
    if (std::abs(d_box) < 0.012 && p.norm() > 0.0) {
      EXPECT_GT(n_grid.dot(n_box), 0.95);
    }
  }
  // Beyond the grid the distance keeps growing away from it.
  Eigen::Vector3d n;
  EXPECT_GT(grid.Evaluate({0.0, 0.0, 0.3}, &n), 0.24);
  EXPECT_GT(n.z(), 0.99);
}

TEST(SignedDistanceGrid, NothingSolidIsOutsideEverywhereAndBadShapesThrow) {
  const SignedDistanceGrid empty = SignedDistanceGrid::FromOccupancy(
      Eigen::Vector3d::Zero(), 0.01, Eigen::Vector3i(4, 4, 4), std::vector<std::uint8_t>(64, 0));
  Eigen::Vector3d n;
  EXPECT_GT(empty.Evaluate({0.02, 0.02, 0.02}, &n), 1.0);
  EXPECT_FALSE(empty.IsSolid({0.02, 0.02, 0.02}));
  EXPECT_THROW(
      SignedDistanceGrid::FromOccupancy(Eigen::Vector3d::Zero(), 0.01, Eigen::Vector3i(4, 4, 4),
                                        std::vector<std::uint8_t>(63, 0)),
      std::invalid_argument);
  EXPECT_THROW(
      SignedDistanceGrid::FromOccupancy(Eigen::Vector3d::Zero(), 0.0, Eigen::Vector3i(4, 4, 4),
                                        std::vector<std::uint8_t>(64, 0)),
      std::invalid_argument);
}

TEST(FindContact, RoundShapesOnADistanceGridMatchTheBoxItSamples) {
  const Eigen::Vector3d half(0.01, 0.01, 0.06);
  ContactShape grid;
  grid.kind = Kind::kDistanceGrid;
  grid.grid = std::make_shared<const SignedDistanceGrid>(VoxelBox(half));
  const ContactShape box = Box(half);
  const Pose X_WB = At(0.3, -0.2, 0.5, {0.2, -0.4, 0.7});
  const struct {
    ContactShape round;
    Pose X_BA;
  } cases[] = {{Sphere(0.01), At(0.018, 0.0, 0.02)},
               {Sphere(0.01), At(0.007, 0.0, -0.03)},
               {Capsule(0.009, 0.03), At(0.0, 0.017, 0.01, {0, M_PI / 2, 0})},
               {Capsule(0.009, 0.03), At(0.0, 0.03, 0.01, {0, M_PI / 2, 0})}};
  for (size_t i = 0; i < std::size(cases); ++i) {
    SCOPED_TRACE(i);
    const Pose X_WA = X_WB * cases[i].X_BA;
    const auto on_grid = FindContact(cases[i].round, X_WA, grid, X_WB);
    const auto on_box = FindContact(cases[i].round, X_WA, box, X_WB);
    ASSERT_EQ(on_grid.has_value(), on_box.has_value());
    if (!on_box) continue;
    EXPECT_NEAR(on_grid->depth, on_box->depth, 0.002);
    EXPECT_GT(on_grid->n_W.dot(on_box->n_W), 0.95) << on_grid->n_W.transpose();
    // The grid as shape A flips the normal.
    const auto flipped = FindContact(grid, X_WB, cases[i].round, X_WA);
    ASSERT_TRUE(flipped);
    EXPECT_TRUE(flipped->n_W.isApprox(-on_grid->n_W, 1e-12));
  }
  EXPECT_FALSE(ContactSupported(box, grid));
}

TEST(FindContact, ACapsuleMeetsAGridExactlyWhereOneOfItsAxisSamplesDipsIn) {
  // Capsules of several lengths all about a voxel box, near it and far from it (beyond the
  // grid too): the contact's depth is the radius less the least distance over 17 points
  // evenly along the axis, however the test rejects capsules that cannot touch.
  const SignedDistanceGrid voxels = VoxelBox({0.02, 0.03, 0.05});
  ContactShape grid;
  grid.kind = Kind::kDistanceGrid;
  grid.grid = std::make_shared<const SignedDistanceGrid>(voxels);
  const Pose X_WB = At(0.1, 0.2, 0.3, {0.3, 0.1, -0.2});
  int touching = 0, apart = 0;
  for (double half_length : {0.005, 0.02, 0.06})
    for (double x = -0.16; x <= 0.16; x += 0.02)
      for (double z = -0.12; z <= 0.12; z += 0.03)
        for (double angle : {0.0, 0.7, 1.6}) {
          const ContactShape capsule = Capsule(0.009, half_length);
          const Pose X_BA = At(x, 0.5 * x - 0.01, z, {angle, 0.5 * angle, 0.0});
          Eigen::Vector3d n;
          double least = std::numeric_limits<double>::max();
          const Eigen::Vector3d axis = X_BA.R.col(2) * half_length;
          for (int i = 0; i < 17; ++i)
            least = std::min(least, voxels.Evaluate(X_BA.p - axis + (i / 16.0) * 2.0 * axis, &n));
          const auto contact = FindContact(capsule, X_WB * X_BA, grid, X_WB);
          ASSERT_EQ(contact.has_value(), 0.009 - least > 0.0) << x << " " << z << " " << angle;
          if (!contact) {
            ++apart;
            continue;
          }
          ++touching;
          EXPECT_NEAR(contact->depth, 0.009 - least, 1e-12);
        }
  EXPECT_GT(touching, 50);
  EXPECT_GT(apart, 200);
}

TEST(ContactShapesOf, AMeshWithASolidGridMeetsTheHandThroughTheGridInItsFrame) {
  Link link;
  Mesh mesh;
  mesh.file = "reconstructed";
  mesh.data = std::make_shared<const TriangleMesh>(
      TriangleMesh{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}});
  mesh.solid = std::make_shared<const SignedDistanceGrid>(VoxelBox({0.01, 0.01, 0.01}));
  mesh.X_MF = At(0.1, 0.0, 0.0);
  link.shapes.push_back(Shape{mesh, At(0.0, 0.2, 0.0)});
  const auto shapes = ContactShapesOf(link);
  ASSERT_EQ(shapes.size(), 1u);
  EXPECT_EQ(shapes[0].kind, Kind::kDistanceGrid);
  EXPECT_TRUE(shapes[0].X_BS.p.isApprox(Eigen::Vector3d(0.1, 0.2, 0.0)));
  // Its contact mesh is not built.
  ArticulatedObject object;
  object.links.push_back(link);
  PrepareContactMeshes(&object);
  EXPECT_FALSE(std::get<Mesh>(object.links[0].shapes[0].geometry).prepared);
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
