// The shape part of the estimator: surface reconstruction from points, the per-body gathering of
// depth points, and the mesh files a run directory holds.

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "common/camera.h"
#include "common/random.h"
#include "estimator/rigid_body_tracker.h"
#include "estimator/shape_reconstructor.h"
#include "world/mesh_io.h"

namespace ipsim {
namespace {

/// Points on the square [0, 0.2]² of the plane z = 1 m, 4 mm apart, with noise of `sigma`.
std::vector<Eigen::Vector3d> NoisyPlane(double sigma, std::uint64_t seed) {
  common::SplitMix64 rng(seed);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j)
      points.emplace_back(0.004 * i, 0.004 * j, 1.0 + sigma * common::StandardNormal(rng));
  return points;
}

TEST(ShapeReconstruction, MeshesANoisyPlaneFacingItsViewer) {
  const std::vector<Eigen::Vector3d> points = NoisyPlane(0.001, 3);
  const std::vector<Eigen::Vector3d> views(points.size(), Eigen::Vector3d(0.1, 0.1, 0.0));
  const world::TriangleMesh mesh = estimator::ReconstructSurface(points, views, 12, 0.014);
  ASSERT_GT(mesh.triangles.size(), 4000u);  // A full grid has 2 * 49 * 49 = 4802.
  double area = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d n = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
    area += 0.5 * n.norm();
    // Every triangle faces the viewer (at z = 0), and no edge bridges beyond the limit.
    EXPECT_LT(n.z(), 0.0);
    for (int k = 0; k < 3; ++k)
      EXPECT_LE((mesh.vertices[t[k]] - mesh.vertices[t[(k + 1) % 3]]).norm(), 0.014);
  }
  EXPECT_NEAR(area, 0.196 * 0.196, 0.1 * 0.196 * 0.196);
  // Smoothing pulls the vertices towards the plane: their spread is below the noise's.
  double squares = 0.0;
  for (const Eigen::Vector3d& v : mesh.vertices) squares += (v.z() - 1.0) * (v.z() - 1.0);
  EXPECT_LT(std::sqrt(squares / mesh.vertices.size()), 0.001);
}

TEST(ShapeReconstruction, LeavesAGapWiderThanTheEdgeLimitOpen) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& p : NoisyPlane(0.0005, 1))
    if (p.x() < 0.08 || p.x() > 0.12) points.push_back(p);
  const std::vector<Eigen::Vector3d> views(points.size(), Eigen::Vector3d::Zero());
  const world::TriangleMesh mesh = estimator::ReconstructSurface(points, views, 0, 0.014);
  ASSERT_FALSE(mesh.triangles.empty());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const double x =
        (mesh.vertices[t[0]].x() + mesh.vertices[t[1]].x() + mesh.vertices[t[2]].x()) / 3;
    EXPECT_TRUE(x < 0.08 || x > 0.12) << x;
  }
}

TEST(ShapeReconstruction, IsTheSameWhateverTheOrderOfThePoints) {
  // The surface depends on the geometry alone: reversed input gives the same triangles (as
  // vertex positions), which a greedy or address-ordered mesher does not guarantee.
  std::vector<Eigen::Vector3d> points = NoisyPlane(0.001, 5);
  const std::vector<Eigen::Vector3d> views(points.size(), Eigen::Vector3d(0.1, 0.1, 0.0));
  auto triangles = [&](const std::vector<Eigen::Vector3d>& input) {
    const world::TriangleMesh mesh = estimator::ReconstructSurface(input, views, 0, 0.014);
    std::vector<std::array<double, 9>> out;
    for (const Eigen::Vector3i& t : mesh.triangles) {
      std::array<Eigen::Vector3d, 3> c{mesh.vertices[t[0]], mesh.vertices[t[1]],
                                       mesh.vertices[t[2]]};
      std::sort(c.begin(), c.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
      });
      out.push_back({c[0].x(), c[0].y(), c[0].z(), c[1].x(), c[1].y(), c[1].z(), c[2].x(), c[2].y(),
                     c[2].z()});
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  const auto forward = triangles(points);
  std::reverse(points.begin(), points.end());
  EXPECT_FALSE(forward.empty());
  EXPECT_EQ(triangles(points), forward);
}

TEST(ShapeReconstruction, FewOrMismatchedPointsGiveNoMeshOrAnError) {
  EXPECT_TRUE(estimator::ReconstructSurface({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()},
                                            {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()}, 0,
                                            0.01)
                  .triangles.empty());
  EXPECT_THROW(estimator::ReconstructSurface({Eigen::Vector3d::Zero()}, {}, 0, 0.01),
               std::invalid_argument);
}

/// A 64 x 48 frame of a wall at `depth` everywhere.
common::RgbdFrame Wall(double time, float depth) {
  common::RgbdFrame frame;
  frame.time = time;
  frame.width = 64;
  frame.height = 48;
  frame.rgb.assign(64 * 48 * 3, 128);
  frame.depth_m.assign(64 * 48, depth);
  return frame;
}

TEST(ShapeReconstruction, ABodyWithoutPointsHasNoMeshAndSaysWhy) {
  common::CameraCalibration camera;
  camera.intrinsics = {64, 48, 50.0, 50.0, 31.5, 23.5};
  estimator::ShapeReconstructor shapes(camera, {});
  estimator::RigidBodyTracker tracker;
  tracker.Update(0.0, {});
  shapes.AddFrame(Wall(0.0, 1.0f), nullptr, tracker, {});
  // A frame without any depth, then one of a body the tracker never saw points of.
  common::RgbdFrame empty = Wall(0.1, std::nanf(""));
  tracker.Update(0.1, {});
  shapes.AddFrame(empty, nullptr, tracker, {});
  estimator::RigidBodyEstimate ghost;
  ghost.id = 1;
  const std::vector<estimator::BodyShape> result =
      shapes.Reconstruct({tracker.bodies().front(), ghost});
  ASSERT_EQ(result.size(), 2u);
  EXPECT_EQ(result[0].body, 0);
  EXPECT_TRUE(result[0].mesh_W.triangles.empty());
  EXPECT_FALSE(result[0].note.empty());
  EXPECT_EQ(result[1].body, 1);
  EXPECT_TRUE(result[1].mesh_W.triangles.empty());
  EXPECT_NE(result[1].note.find("too few points"), std::string::npos) << result[1].note;
}

TEST(ShapeReconstruction, RejectsAFrameOrMaskOfTheWrongSize) {
  common::CameraCalibration camera;
  camera.intrinsics = {64, 48, 50.0, 50.0, 31.5, 23.5};
  estimator::ShapeReconstructor shapes(camera, {});
  estimator::RigidBodyTracker tracker;
  tracker.Update(0.0, {});
  common::RgbdFrame small = Wall(0.0, 1.0f);
  small.width = 32;
  EXPECT_THROW(shapes.AddFrame(small, nullptr, tracker, {}), std::invalid_argument);
  const std::vector<std::uint8_t> mask(10, 0);
  EXPECT_THROW(shapes.AddFrame(Wall(0.0, 1.0f), &mask, tracker, {}), std::invalid_argument);
}

TEST(ShapeReconstruction, DisabledGathersNothingAndSaysSo) {
  common::CameraCalibration camera;
  camera.intrinsics = {64, 48, 50.0, 50.0, 31.5, 23.5};
  estimator::ShapeOptions options;
  options.enabled = false;
  estimator::ShapeReconstructor shapes(camera, options);
  estimator::RigidBodyTracker tracker;
  tracker.Update(0.0, {});
  shapes.AddFrame(Wall(0.0, 1.0f), nullptr, tracker, {});
  const std::vector<estimator::BodyShape> result = shapes.Reconstruct(tracker.bodies());
  ASSERT_EQ(result.size(), 1u);
  EXPECT_NE(result[0].note.find("not gathered"), std::string::npos) << result[0].note;
}

TEST(FarthestSeenDepth, CountsADepthOnlyWhenSuccessiveFramesConfirmIt) {
  estimator::FarthestSeenDepth farthest(3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Pixel 0: a wall at 2 m, one noisy far reading; pixel 1: a part at 1 m moves away to uncover
  // a wall at 3 m; pixel 2: never a return.
  const std::vector<std::vector<float>> frames = {{2.0f, 1.0f, 0.0f}, {2.0f, 1.0f, nan},
                                                  {2.6f, 1.0f, 0.0f}, {2.0f, 3.0f, 0.0f},
                                                  {2.0f, 3.0f, 0.0f}, {2.0f, 3.0f, 0.0f}};
  for (const std::vector<float>& frame : frames) farthest.Add(frame);
  ASSERT_EQ(farthest.farthest().size(), 3u);
  EXPECT_FLOAT_EQ(farthest.farthest()[0], 2.0f);
  EXPECT_FLOAT_EQ(farthest.farthest()[1], 3.0f);
  EXPECT_TRUE(std::isnan(farthest.farthest()[2]));
  EXPECT_THROW(farthest.Add({1.0f}), std::invalid_argument);
}

/// Whether p_W lies behind `mesh` (farther than its nearest triangle, by that triangle's normal).
bool BehindNearestTriangle(const world::TriangleMesh& mesh, const Eigen::Vector3d& p_W) {
  double nearest = std::numeric_limits<double>::infinity();
  bool behind = false;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d centroid = (a + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
    const double d = (centroid - p_W).norm();
    if (d < nearest) {
      nearest = d;
      const Eigen::Vector3d n = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
      behind = (p_W - a).dot(n) < 0.0;
    }
  }
  return behind;
}

TEST(UnseenSpaceBoundary, LiesOnTheFarthestSeenDepthFacingTheCameraWithAWallAtADepthStep) {
  // A camera at the world origin looking along +z at a wall 2 m away whose right half (u >= 32)
  // the camera only ever saw at 1.5 m (something stood there throughout).
  const common::CameraIntrinsics intrinsics{64, 48, 50.0, 50.0, 31.5, 23.5};
  estimator::ShapeOptions options;
  options.pixel_stride = 1;
  options.unseen_grid_step = 1;
  options.unseen_margin_m = 0.01;
  options.unseen_margin_per_m2 = 0.0;
  std::vector<float> farthest(64 * 48);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) farthest[v * 64 + u] = u < 32 ? 2.0f : 1.5f;
  const Eigen::AlignedBox3d near_C(Eigen::Vector3d(-2, -2, 0.5), Eigen::Vector3d(2, 2, 3));
  const world::TriangleMesh boundary = estimator::UnseenSpaceBoundary(
      intrinsics, Eigen::Isometry3d::Identity(), 64, 48, farthest, near_C, options);
  ASSERT_FALSE(boundary.triangles.empty());
  for (const Eigen::Vector3d& v : boundary.vertices)
    EXPECT_TRUE(std::abs(v.z() - 2.01) < 1e-9 || std::abs(v.z() - 1.51) < 1e-9) << v.transpose();
  // Every triangle faces the camera.
  for (const Eigen::Vector3i& t : boundary.triangles) {
    const Eigen::Vector3d& a = boundary.vertices[t[0]];
    const Eigen::Vector3d n = (boundary.vertices[t[1]] - a).cross(boundary.vertices[t[2]] - a);
    EXPECT_LT(n.dot(a), 0.0);
  }
  // In front of the near surface is seen; behind the wall that stood at 1.5 m is not.
  EXPECT_FALSE(BehindNearestTriangle(boundary, Eigen::Vector3d(0.3, 0.0, 1.3)));
  EXPECT_TRUE(BehindNearestTriangle(boundary, Eigen::Vector3d(0.3, 0.0, 1.7)));
  EXPECT_FALSE(BehindNearestTriangle(boundary, Eigen::Vector3d(-0.3, 0.0, 1.9)));
  // A box that ends at 1.8 m holds the far vertices there.
  const Eigen::AlignedBox3d shallow(Eigen::Vector3d(-2, -2, 0.5), Eigen::Vector3d(2, 2, 1.8));
  const world::TriangleMesh held = estimator::UnseenSpaceBoundary(
      intrinsics, Eigen::Isometry3d::Identity(), 64, 48, farthest, shallow, options);
  for (const Eigen::Vector3d& v : held.vertices) EXPECT_LE(v.z(), 1.8 + 1e-9);
  // Nothing seen, or a grid of the wrong size: no boundary.
  EXPECT_TRUE(estimator::UnseenSpaceBoundary(
                  intrinsics, Eigen::Isometry3d::Identity(), 64, 48,
                  std::vector<float>(64 * 48, std::numeric_limits<float>::quiet_NaN()), near_C,
                  options)
                  .triangles.empty());
  EXPECT_TRUE(estimator::UnseenSpaceBoundary(intrinsics, Eigen::Isometry3d::Identity(), 64, 48,
                                             std::vector<float>(10, 2.0f), near_C, options)
                  .triangles.empty());
}

TEST(UnseenSpaceSolid, IsSolidAlongEachRayFromTheFarthestSeenDepthAsDeepAsAsked) {
  // As in the boundary's test: a wall at 2 m, its right half only ever seen at 1.5 m; margin
  // 1 cm, solid 6 cm deep.
  const common::CameraIntrinsics intrinsics{64, 48, 50.0, 50.0, 31.5, 23.5};
  estimator::ShapeOptions options;
  options.pixel_stride = 1;
  options.voxel_m = 0.005;
  options.unseen_margin_m = 0.01;
  options.unseen_margin_per_m2 = 0.0;
  options.unseen_depth_m = 0.06;
  std::vector<float> farthest(64 * 48);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u)
      farthest[v * 64 + u] = u < 32 ? 2.0f : (u == 50 ? std::nanf("") : 1.5f);
  const Eigen::AlignedBox3d near_C(Eigen::Vector3d(-1.0, -0.6, 1.2),
                                   Eigen::Vector3d(1.0, 0.6, 2.2));
  const world::SignedDistanceGrid solid =
      estimator::UnseenSpaceSolid(intrinsics, 64, 48, farthest, near_C, options);
  // On the ray of pixel (48, 24): x = 0.33 z.
  const auto on_right = [](double z) { return Eigen::Vector3d(0.33 * z, 0.0, z); };
  EXPECT_FALSE(solid.IsSolid(on_right(1.45)));
  EXPECT_TRUE(solid.IsSolid(on_right(1.53)));
  EXPECT_FALSE(solid.IsSolid(on_right(1.60)));  // Deeper than asked.
  const auto on_left = [](double z) { return Eigen::Vector3d(-0.3 * z, 0.0, z); };
  EXPECT_FALSE(solid.IsSolid(on_left(1.9)));
  EXPECT_TRUE(solid.IsSolid(on_left(2.04)));
  // A pixel never seen leaves its ray free.
  const auto never_seen = [](double z) { return Eigen::Vector3d((50 - 31.5) / 50.0 * z, 0.0, z); };
  EXPECT_FALSE(solid.IsSolid(never_seen(1.54)));
  // Nothing to go by: an empty grid.
  EXPECT_EQ(estimator::UnseenSpaceSolid(intrinsics, 64, 48, {}, near_C, options).solid_cells(), 0);
}

TEST(ViewsSeeingThrough, CountsTheViewsThatShowASurfaceBeyondThePointByMoreThanTheMargin) {
  // A camera looking along +z at a wall 1 m away; the body's frame is the camera's in two views
  // and 1.5 m to the side in the third, where its points fall outside the image.
  const common::CameraIntrinsics intrinsics{64, 48, 50.0, 50.0, 31.5, 23.5};
  estimator::ShapeOptions options;
  options.pixel_stride = 2;
  options.carve_margin_m = 0.01;
  options.carve_margin_per_m2 = 0.0;
  estimator::BodyView wall;
  wall.depth_m.assign(32 * 24, 1.0f);
  estimator::BodyView aside = wall;
  aside.X_CB.translation() = Eigen::Vector3d(1.5, 0.0, 0.0);
  const std::vector<estimator::BodyView> views{wall, wall, aside};
  // 2 cm before the wall: both views that see it see through; within the margin: none.
  EXPECT_EQ(estimator::ViewsSeeingThrough(intrinsics, options, views, {0.0, 0.0, 0.98}), 2);
  EXPECT_EQ(estimator::ViewsSeeingThrough(intrinsics, options, views, {0.0, 0.0, 0.995}), 0);
  EXPECT_EQ(estimator::ViewsSeeingThrough(intrinsics, options, views, {0.0, 0.0, 1.05}), 0);
  // No reading (the robot, no return) tells nothing.
  estimator::BodyView blind = wall;
  blind.depth_m.assign(32 * 24, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(estimator::ViewsSeeingThrough(intrinsics, options, {blind}, {0.0, 0.0, 0.5}), 0);
}

/// A 20 cm square plate 1 m in front of a camera at the body's origin, facing it, and a view
/// that shows a surface at the plate's depth everywhere; 2-mm cells, no extension.
struct PlateScene {
  common::CameraIntrinsics intrinsics{64, 48, 50.0, 50.0, 31.5, 23.5};
  estimator::ShapeOptions options;
  world::TriangleMesh plate{
      {{-0.1, -0.1, 1.0}, {0.1, -0.1, 1.0}, {0.1, 0.1, 1.0}, {-0.1, 0.1, 1.0}},
      {{0, 2, 1}, {0, 3, 2}}};  // Normals towards the camera (-z).
  estimator::BodyView front;
  PlateScene() {
    options.pixel_stride = 1;
    options.voxel_m = 0.002;
    options.carve_margin_m = 0.005;
    options.carve_margin_per_m2 = 0.0;
    options.solid_extension_m = 0.0;
    front.depth_m.assign(64 * 48, 1.0f);
  }
};

TEST(SeenSolid, IsSolidBehindTheSeenSurfaceAsDeepAsABoardButNotWhereViewsSawThrough) {
  // The plate seen at 1 m by two views.
  const PlateScene scene;
  const auto& [intrinsics, options, plate, front] = scene;
  const world::SignedDistanceGrid solid =
      estimator::SeenSolid(intrinsics, options, {front, front}, plate);
  EXPECT_TRUE(solid.IsSolid({0.0, 0.0, 1.01}));
  EXPECT_TRUE(solid.IsSolid({0.05, -0.05, 1.018}));
  EXPECT_FALSE(solid.IsSolid({0.0, 0.0, 1.025}));  // Deeper than a board.
  EXPECT_FALSE(solid.IsSolid({0.0, 0.0, 0.99}));   // In front of it.
  // Its signed distance puts the surface on the plate.
  Eigen::Vector3d n;
  EXPECT_NEAR(solid.Evaluate({0.0, 0.0, 0.995}, &n), 0.005, 0.002);
  EXPECT_LT(n.z(), -0.9);
  // Two views that saw 0.5 m beyond where the plate's back would be: nothing is solid there.
  estimator::BodyView through = front;
  through.depth_m.assign(64 * 48, 1.5f);
  EXPECT_FALSE(estimator::SeenSolid(intrinsics, options, {front, through, through}, plate)
                   .IsSolid({0.0, 0.0, 1.01}));
  // One is not enough (carve_views is 2): a single reading may be noise.
  EXPECT_TRUE(
      estimator::SeenSolid(intrinsics, options, {front, through}, plate).IsSolid({0.0, 0.0, 1.01}));
  EXPECT_EQ(estimator::SeenSolid(intrinsics, options, {front}, {}).solid_cells(), 0);
}

TEST(SeenSolid, GoesOnBeyondABorderThatNoViewSawPastAndEndsWhereOneDid) {
  // The plate, with views that show a surface at its depth all around it (a wall its border hides
  // against), and a 4-cm extension.
  PlateScene scene;
  scene.options.solid_extension_m = 0.04;
  auto& [intrinsics, options, plate, front] = scene;
  const world::SignedDistanceGrid solid =
      estimator::SeenSolid(intrinsics, options, {front, front}, plate);
  EXPECT_TRUE(solid.IsSolid({0.13, 0.0, 1.01}));  // 3 cm beyond the border, as deep as the plate.
  EXPECT_TRUE(solid.IsSolid({0.0, -0.135, 1.01}));
  EXPECT_FALSE(solid.IsSolid({0.16, 0.0, 1.01}));  // Beyond the extension.
  EXPECT_FALSE(solid.IsSolid({0.13, 0.0, 0.99}));  // In front of the plate's plane.
  EXPECT_FALSE(solid.IsSolid({0.13, 0.0, 1.03}));  // Deeper than the board.
  // One view (here the reference frame's) that saw 0.5 m beyond the plate right of x = 0.11 m
  // (pixel columns from 37) ends the extension there, and only there.
  estimator::BodyView past_the_right_border = front;
  for (int v = 0; v < 48; ++v)
    for (int u = 37; u < 64; ++u) past_the_right_border.depth_m[v * 64 + u] = 1.5f;
  const world::SignedDistanceGrid cut =
      estimator::SeenSolid(intrinsics, options, {front, front}, plate, {past_the_right_border});
  EXPECT_FALSE(cut.IsSolid({0.13, 0.0, 1.01}));
  EXPECT_TRUE(cut.IsSolid({-0.13, 0.0, 1.01}));
  EXPECT_TRUE(cut.IsSolid({0.0, 0.0, 1.01}));
  // No extension: the solid ends within a board's depth of the border.
  options.solid_extension_m = 0.0;
  EXPECT_FALSE(
      estimator::SeenSolid(intrinsics, options, {front, front}, plate).IsSolid({0.13, 0.0, 1.01}));
}

TEST(DominantFaceAxes, FindsABoardsAxesWithItsBroadFaceFirst) {
  // A board 40 x 2 x 20 cm (its broad faces square to y), turned about an oblique axis.
  const Eigen::Matrix3d R_WB =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const Eigen::Vector3d half(0.2, 0.01, 0.1);
  world::TriangleMesh board;
  for (int i = 0; i < 8; ++i)
    board.vertices.push_back(R_WB * Eigen::Vector3d((i & 1) ? half.x() : -half.x(),
                                                    (i & 2) ? half.y() : -half.y(),
                                                    (i & 4) ? half.z() : -half.z()));
  board.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                     {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  const Eigen::Matrix3d R = estimator::DominantFaceAxes(board);
  EXPECT_NEAR(std::abs(R.col(0).dot(R_WB.col(1))), 1.0, 1e-9);  // The broad face's normal.
  EXPECT_NEAR(std::abs(R.col(1).dot(R_WB.col(2))), 1.0, 1e-9);  // Then the 40 x 2 cm edges.
  EXPECT_NEAR(std::abs(R.col(2).dot(R_WB.col(0))), 1.0, 1e-9);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(estimator::DominantFaceAxes({}).isIdentity());
}

TEST(FillNeverSeen, GivesAHoleTheNearestOfItsSeenNeighboursDepthsRingByRing) {
  // A 7 x 5 grid, 1.0 m on the left half and 2.0 m on the right, with a 3 x 3 hole in the middle
  // that never showed a depth; a pixel far from anything seen stays unseen.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> farthest(7 * 5);
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 7; ++u) farthest[v * 7 + u] = u < 3 ? 1.0f : 2.0f;
  for (int v = 1; v <= 3; ++v)
    for (int u = 2; u <= 4; ++u) farthest[v * 7 + u] = nan;
  const std::vector<float> filled = estimator::FillNeverSeen(farthest, 7, 5, 2);
  EXPECT_EQ(filled[1 * 7 + 4], 2.0f);  // Only the far side beside it.
  EXPECT_EQ(filled[1 * 7 + 3], 1.0f);  // The least of its seen neighbours.
  EXPECT_EQ(filled[2 * 7 + 3], 1.0f);  // The centre, from the first ring, in the second.
  EXPECT_EQ(filled[0], 1.0f);          // Seen pixels keep their depth.
  // One ring only: the centre has no seen neighbour and stays unseen.
  EXPECT_TRUE(std::isnan(estimator::FillNeverSeen(farthest, 7, 5, 1)[2 * 7 + 3]));
  // The same in any orientation: the grid mirrored gives the mirrored fill.
  std::vector<float> mirrored(farthest.size());
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 7; ++u) mirrored[v * 7 + (6 - u)] = farthest[v * 7 + u];
  const std::vector<float> filled_mirrored = estimator::FillNeverSeen(mirrored, 7, 5, 2);
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 7; ++u) EXPECT_EQ(filled_mirrored[v * 7 + (6 - u)], filled[v * 7 + u]);
  // Nothing seen: nothing to fill from.
  EXPECT_TRUE(std::isnan(estimator::FillNeverSeen(std::vector<float>(4, nan), 2, 2, 5)[0]));
}

TEST(FarthestSeenDepth, ExtendsToSpaceKnownFreeWithoutConfirmation) {
  estimator::FarthestSeenDepth farthest(3);
  farthest.ExtendTo(0, 2.0f);  // Before the first frame: nothing to extend.
  EXPECT_TRUE(farthest.farthest().empty());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  farthest.Add({1.0f, nan});
  farthest.ExtendTo(0, 1.5f);
  farthest.ExtendTo(1, 0.8f);
  farthest.ExtendTo(7, 3.0f);  // Out of range: ignored.
  EXPECT_FLOAT_EQ(farthest.farthest()[0], 1.5f);
  EXPECT_FLOAT_EQ(farthest.farthest()[1], 0.8f);
  farthest.ExtendTo(0, 1.2f);  // Never nearer.
  EXPECT_FLOAT_EQ(farthest.farthest()[0], 1.5f);
}

TEST(MeshFiles, APlyWrittenReadsBackTheSame) {
  world::TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.123456789, 0.2, -0.3}};
  mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  const std::string file =
      (std::filesystem::temp_directory_path() / "ipsim_mesh_test.ply").string();
  world::WriteMesh(file, mesh);
  const world::TriangleMesh back = world::ReadMesh(file, Eigen::Vector3d::Ones());
  std::filesystem::remove(file);
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  ASSERT_EQ(back.triangles.size(), mesh.triangles.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    EXPECT_LT((back.vertices[i] - mesh.vertices[i]).norm(), 1e-8);
  for (size_t i = 0; i < mesh.triangles.size(); ++i)
    EXPECT_EQ(back.triangles[i], mesh.triangles[i]);
  mesh.triangles.push_back({0, 1, 7});
  EXPECT_THROW(world::WriteMesh(file, mesh), std::invalid_argument);
  EXPECT_THROW(world::WriteMesh("/nonexistent-folder/x.ply", world::TriangleMesh{{{0, 0, 0}}, {}}),
               std::runtime_error);
}

}  // namespace
}  // namespace ipsim
