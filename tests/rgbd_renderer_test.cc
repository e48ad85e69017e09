// Offscreen RGB-D rendering (OSMesa): projection, depth, registration, determinism, scene meshes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>

#include "common/camera.h"
#include "common/rgbd_frame.h"
#include "sensors/procedural_texture.h"
#include "sensors/render_benchmark.h"
#include "sensors/rgbd_renderer.h"
#include "sensors/scene_meshes.h"
#include "sensors/simulated_camera.h"

namespace ipsim::sensors {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A quad (two triangles) through the four corners, in order around it.
RenderMesh Quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                const Eigen::Vector3f& d) {
  RenderMesh mesh;
  mesh.vertices = {a, b, c, d};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

/// A UV sphere of `stacks` x `slices` quads (2 stacks x slices triangles).
RenderMesh Sphere(float radius, int stacks, int slices) {
  RenderMesh mesh;
  for (int i = 0; i <= stacks; ++i) {
    const double polar = kPi * i / stacks;
    for (int j = 0; j <= slices; ++j) {
      const double azimuth = 2.0 * kPi * j / slices;
      mesh.vertices.emplace_back(radius * std::sin(polar) * std::cos(azimuth),
                                 radius * std::cos(polar),
                                 radius * std::sin(polar) * std::sin(azimuth));
    }
  }
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const int a = i * (slices + 1) + j, b = a + slices + 1;
      mesh.triangles.emplace_back(a, b, a + 1);
      mesh.triangles.emplace_back(a + 1, b, b + 1);
    }
  return mesh;
}

common::Pose Translation(double x, double y, double z) {
  common::Pose X;
  X.p = {x, y, z};
  return X;
}

int CountFinite(const common::RgbdFrame& image) {
  int n = 0;
  for (float d : image.depth_m) n += std::isfinite(d) ? 1 : 0;
  return n;
}

TEST(CameraIntrinsicsTest, ProjectIsThePinholeModel) {
  const common::CameraIntrinsics k;
  const Eigen::Vector2d uv = k.Project({0.3, -0.15, 1.5});
  EXPECT_DOUBLE_EQ(uv.x(), 525.0 * 0.2 + 319.5);
  EXPECT_DOUBLE_EQ(uv.y(), -525.0 * 0.1 + 239.5);
}

TEST(RgbdRendererTest, PlaneFacingTheCameraHasItsDepthEverywhere) {
  RgbdRenderer renderer{common::CameraIntrinsics{}};
  renderer.SetScene({Quad({-3, -3, 1.5f}, {3, -3, 1.5f}, {3, 3, 1.5f}, {-3, 3, 1.5f})});
  const common::RgbdFrame image = renderer.Render(common::Pose{}, {common::Pose{}});
  ASSERT_EQ(image.width, 640);
  ASSERT_EQ(image.height, 480);
  ASSERT_EQ(image.depth_m.size(), 640u * 480u);
  ASSERT_EQ(image.rgb.size(), 3u * 640u * 480u);
  double worst = 0.0;
  for (float d : image.depth_m) {
    ASSERT_TRUE(std::isfinite(d));
    worst = std::max(worst, std::abs(d - 1.5));
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(RgbdRendererTest, TiltedPlaneDepthMatchesTheRayIntersection) {
  // The plane n . p_C = d, seen by a camera with off-centre intrinsics; the depth of pixel (u, v)
  // is z = d / (n . ((u - cx) / fx, (v - cy) / fy, 1)).
  common::CameraIntrinsics k;
  k.fx = 600.0;
  k.fy = 570.0;
  k.cx = 301.25;
  k.cy = 250.75;
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const double d = 2.0;
  // Four points of the plane far outside the view.
  const Eigen::Vector3d a = Eigen::Vector3d(1, 0, 0).cross(n).normalized();
  const Eigen::Vector3d b = n.cross(a);
  const Eigen::Vector3d o = d * n;
  auto corner = [&](double s, double t) { return (o + 8.0 * (s * a + t * b)).cast<float>(); };
  RgbdRenderer renderer{k};
  renderer.SetScene({Quad(corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1))});
  const common::RgbdFrame image = renderer.Render(common::Pose{}, {common::Pose{}});
  double worst = 0.0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      ASSERT_TRUE(std::isfinite(image.depth(u, v))) << u << ", " << v;
      worst = std::max(worst, std::abs(image.depth(u, v) - d / n.dot(ray)));
    }
  EXPECT_LT(worst, 1e-3);
}

TEST(RgbdRendererTest, BoxEdgesProjectToThePixelsTheIntrinsicsPredict) {
  common::CameraIntrinsics k;
  k.fx = 610.0;
  k.fy = 590.0;
  k.cx = 310.3;
  k.cy = 250.7;
  RgbdRenderer renderer{k};
  Appearance look;
  look.texture = RenderMesh::kNone;
  renderer.SetScene({BoxMesh({0.4, 0.3, 0.4}, look)});
  // Box centre 1.5 m ahead, offset so that only its front face (z = 1.3) bounds the silhouette.
  const common::Pose X_WB = Translation(0.05, 0.03, 1.5);
  const common::RgbdFrame image = renderer.Render(common::Pose{}, {X_WB});
  const double right_edge = k.Project({0.25, 0.0, 1.3}).x();   // x = 0.05 + 0.2.
  const double bottom_edge = k.Project({0.0, 0.18, 1.3}).y();  // y = 0.03 + 0.15.
  const int v_mid = static_cast<int>(k.Project({0.05, 0.03, 1.3}).y());
  const int u_mid = static_cast<int>(k.Project({0.05, 0.03, 1.3}).x());
  // The last covered column / row: the discontinuity lies half a pixel beyond its centre.
  int last_u = -1, last_v = -1;
  for (int u = u_mid; u < k.width && std::isfinite(image.depth(u, v_mid)); ++u) last_u = u;
  for (int v = v_mid; v < k.height && std::isfinite(image.depth(u_mid, v)); ++v) last_v = v;
  EXPECT_NEAR(last_u + 0.5, right_edge, 1.0);
  EXPECT_NEAR(last_v + 0.5, bottom_edge, 1.0);
  // The colour image has the same discontinuity (background black, box lit grey).
  EXPECT_GT(image.color(last_u, v_mid, 0), 0);
  EXPECT_EQ(image.color(last_u + 1, v_mid, 0), 0);
  EXPECT_NEAR(image.depth(u_mid, v_mid), 1.3, 1e-3);
}

TEST(RgbdRendererTest, EdgesFollowThePixelCentreRuleAtSubpixelOffsets) {
  // A pixel is covered when its centre is: the last covered column is floor(u_edge) exactly.
  // Moving the box by a third of a pixel per render sweeps the edge's fractional part, so a
  // projection that is off by half a pixel fails for about half of the offsets.
  common::CameraIntrinsics k;
  k.fx = 610.0;
  k.fy = 590.0;
  k.cx = 310.3;
  k.cy = 250.7;
  RgbdRenderer renderer{k};
  renderer.SetScene({BoxMesh({0.4, 0.3, 0.4})});
  int checked = 0;
  for (int step = 0; step < 12; ++step) {
    const double dx = 0.05 + 7e-4 * step, dy = 0.03 + 7e-4 * step;
    const common::RgbdFrame image = renderer.Render(common::Pose{}, {Translation(dx, dy, 1.5)});
    const double right_edge = k.Project({dx + 0.2, 0.0, 1.3}).x();
    const double bottom_edge = k.Project({0.0, dy + 0.15, 1.3}).y();
    const Eigen::Vector2d mid = k.Project({dx, dy, 1.3});
    const int u_mid = static_cast<int>(mid.x()), v_mid = static_cast<int>(mid.y());
    int last_u = u_mid, last_v = v_mid;
    while (std::isfinite(image.depth(last_u + 1, v_mid))) ++last_u;
    while (std::isfinite(image.depth(u_mid, last_v + 1))) ++last_v;
    // Edges within 1/100 pixel of a pixel centre are left out: there the rasterizer's fixed-point
    // subpixel grid decides.
    if (std::abs(right_edge - std::round(right_edge)) > 0.01) {
      EXPECT_EQ(last_u, static_cast<int>(std::floor(right_edge))) << "step " << step;
      ++checked;
    }
    if (std::abs(bottom_edge - std::round(bottom_edge)) > 0.01) {
      EXPECT_EQ(last_v, static_cast<int>(std::floor(bottom_edge))) << "step " << step;
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(RgbdRendererTest, ColourAndDepthCoverTheSamePixelsAndBackgroundIsNan) {
  RenderOptions options;
  options.background_rgb = {10, 200, 30};
  RgbdRenderer renderer{common::CameraIntrinsics{}, options};
  Appearance wood;
  Appearance plain;
  plain.texture = RenderMesh::kNone;
  plain.color = {0.9f, 0.1f, 0.6f};
  renderer.SetScene(
      {BoxMesh({0.3, 0.2, 0.25}, wood), CylinderMesh(0.08, 0.3, 24, plain), Sphere(0.1f, 20, 20)});
  common::Pose X_WC;
  X_WC.R = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  common::Pose X_WCyl = Translation(0.25, 0.1, 1.2);
  X_WCyl.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const common::RgbdFrame image =
      renderer.Render(X_WC, {Translation(0.0, 0.0, 1.4), X_WCyl, Translation(-0.1, -0.2, 1.0)});
  int covered = 0;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const bool background =
          image.color(u, v, 0) == 10 && image.color(u, v, 1) == 200 && image.color(u, v, 2) == 30;
      ASSERT_EQ(std::isnan(image.depth(u, v)), background) << u << ", " << v;
      covered += background ? 0 : 1;
    }
  EXPECT_GT(covered, 10000);
  EXPECT_LT(covered, image.width * image.height / 2);
  EXPECT_TRUE(std::isnan(image.depth(0, 0)));
}

TEST(RgbdRendererTest, TwoRendersAreByteIdentical) {
  const CabinetScene scene = LoadCabinetScene();
  RgbdRenderer first{common::CameraIntrinsics{}};
  first.SetScene(scene.meshes);
  const common::Pose X_WC = CabinetBenchmarkCameraPose();
  const common::RgbdFrame a = first.Render(X_WC, scene.X_WM);
  const common::RgbdFrame b = first.Render(X_WC, scene.X_WM);
  RgbdRenderer second{common::CameraIntrinsics{}};  // A second context, alive beside the first.
  second.SetScene(scene.meshes);
  const common::RgbdFrame c = second.Render(X_WC, scene.X_WM);
  const common::RgbdFrame d =
      first.Render(X_WC, scene.X_WM);  // After the other context was current.
  for (const common::RgbdFrame* other : {&b, &c, &d}) {
    ASSERT_EQ(a.rgb, other->rgb);
    ASSERT_EQ(a.depth_m.size(), other->depth_m.size());
    EXPECT_EQ(std::memcmp(a.depth_m.data(), other->depth_m.data(), a.depth_m.size() * 4), 0);
  }
  EXPECT_GT(CountFinite(a), 40000);  // The 0.5 m x 0.8 m front is about 175 x 280 pixels.
}

TEST(RgbdRendererTest, CameraSeeingNothingGivesAllNanDepth) {
  RgbdRenderer renderer{common::CameraIntrinsics{}};
  renderer.SetScene({Sphere(0.2f, 10, 10)});
  // The sphere is behind the camera, and another beyond the far plane.
  const common::RgbdFrame behind = renderer.Render(common::Pose{}, {Translation(0, 0, -1.0)});
  const common::RgbdFrame beyond = renderer.Render(common::Pose{}, {Translation(0, 0, 12.0)});
  for (const common::RgbdFrame* image : {&behind, &beyond}) {
    EXPECT_EQ(CountFinite(*image), 0);
    for (uint8_t c : image->rgb) ASSERT_EQ(c, 0);
  }
  // An empty scene, too.
  renderer.SetScene({});
  EXPECT_EQ(CountFinite(renderer.Render(common::Pose{}, {})), 0);
}

TEST(RgbdRendererTest, RendersFiveThousandTrianglesAtVga) {
  RenderMesh sphere = Sphere(0.3f, 50, 50);
  ASSERT_EQ(sphere.triangles.size(), 5000u);
  sphere.texture = RenderMesh::kChecker;
  RgbdRenderer renderer{common::CameraIntrinsics{}};
  renderer.SetScene({sphere});
  const common::RgbdFrame image = renderer.Render(common::Pose{}, {Translation(0, 0, 2.0)});
  EXPECT_NEAR(image.depth(320, 240), 1.7, 2e-3);  // Faceting moves the surface < 1 mm.
  // The silhouette is a disc of radius f r / sqrt(z^2 - r^2) pixels.
  const double radius_px = 525.0 * 0.3 / std::sqrt(2.0 * 2.0 - 0.3 * 0.3);
  EXPECT_NEAR(CountFinite(image), kPi * radius_px * radius_px, 0.02 * kPi * radius_px * radius_px);
  // The checker texture shows: both dark and bright pixels on the sphere.
  int dark = 0, bright = 0;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u)
      if (std::isfinite(image.depth(u, v))) {
        dark += image.color(u, v, 0) < 60 ? 1 : 0;
        bright += image.color(u, v, 0) > 150 ? 1 : 0;
      }
  EXPECT_GT(dark, 2000);
  EXPECT_GT(bright, 2000);
}

TEST(RgbdRendererTest, LightingShadesFacesByTheirAngleToTheLight) {
  RenderOptions options;
  options.lighting.direction_C = {0.0, 0.0, 1.0};  // Along the view direction.
  RgbdRenderer renderer{common::CameraIntrinsics{}, options};
  Appearance white;
  white.texture = RenderMesh::kNone;
  renderer.SetScene({BoxMesh({0.3, 0.3, 0.3}, white)});
  common::Pose X_WB = Translation(0, 0, 1.5);
  X_WB.R = Eigen::AngleAxisd(kPi / 3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const common::RgbdFrame image = renderer.Render(common::Pose{}, {X_WB});
  // Two faces are visible, at 60 and 30 degrees to the view direction: ambient + diffuse cos.
  std::vector<int> levels;
  for (int u = 0; u < image.width; ++u)
    if (std::isfinite(image.depth(u, 240))) levels.push_back(image.color(u, 240, 0));
  ASSERT_FALSE(levels.empty());
  const double shallow = 255.0 * (0.35 + 0.65 * std::cos(kPi / 3));
  const double steep = 255.0 * (0.35 + 0.65 * std::cos(kPi / 6));
  // The box's -z face (normal turned to (-sin 60, 0, -cos 60)) is on the left, its +x face
  // (normal (cos 60, 0, -sin 60)) on the right.
  EXPECT_NEAR(levels.front(), shallow, 2.0);
  EXPECT_NEAR(levels.back(), steep, 2.0);
}

// Mean of the red channel over the image.
double MeanRed(const common::RgbdFrame& frame) {
  double sum = 0.0;
  for (int v = 0; v < frame.height; ++v)
    for (int u = 0; u < frame.width; ++u) sum += frame.color(u, v, 0);
  return sum / (frame.width * frame.height);
}

TEST(SimulatedCameraTest, TheRoomsLightingLightsTheFrames) {
  common::CameraCalibration calibration;
  calibration.X_WC = common::LookAt({0.0, 0.0, 1.2}, {3.0, 0.0, 1.0});  // At the far wall.
  DepthNoiseOptions no_noise;
  no_noise.enabled = false;
  RoomDescription room;
  SimulatedCamera lit(calibration, {}, no_noise, room);
  room.lighting.ambient = 0.1;
  room.lighting.diffuse = 0.3;
  SimulatedCamera dim(calibration, {}, no_noise, room);
  const double bright = MeanRed(lit.Render(0.0, {}));
  const double dark = MeanRed(dim.Render(0.0, {}));
  EXPECT_GT(bright, 50.0);
  // Ambient and diffuse both scaled by less than half: the wall, lit nearly head-on, is less than
  // half as bright.
  EXPECT_LT(dark, 0.5 * bright);
  EXPECT_GT(dark, 0.0);
}

TEST(RgbdRendererTest, TexturedCabinetFrontIsAtItsDepthAndHasContrast) {
  const CabinetScene scene = LoadCabinetScene();
  RgbdRenderer renderer{common::CameraIntrinsics{}};
  renderer.SetScene(scene.meshes);
  const common::RgbdFrame image = renderer.Render(CabinetBenchmarkCameraPose(), scene.X_WM);
  // The door's front face is 2 cm proud of the cabinet front, 1.48 m from the camera.
  EXPECT_NEAR(image.depth(320, 240), 1.48, 1e-3);
  int lo = 255, hi = 0;
  for (int v = 200; v < 280; ++v)
    for (int u = 280; u < 360; ++u) {
      lo = std::min<int>(lo, image.color(u, v, 1));
      hi = std::max<int>(hi, image.color(u, v, 1));
    }
  EXPECT_GT(hi - lo, 40) << "wood grain shows as intensity variation";
}

TEST(RgbdRendererTest, RejectsImpossibleInputs) {
  common::CameraIntrinsics bad;
  bad.near = 0.0;
  EXPECT_THROW(RgbdRenderer{bad}, std::invalid_argument);
  bad = common::CameraIntrinsics{};
  bad.width = 0;
  EXPECT_THROW(RgbdRenderer{bad}, std::invalid_argument);
  RgbdRenderer renderer{common::CameraIntrinsics{}};
  renderer.SetScene({Sphere(0.1f, 4, 4)});
  EXPECT_THROW(renderer.Render(common::Pose{}, {}), std::invalid_argument);
  RenderMesh broken = Quad({0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1});
  broken.triangles.emplace_back(0, 1, 4);
  EXPECT_THROW(renderer.SetScene({broken}), std::invalid_argument);
}

TEST(ProceduralTextureTest, TexturesAreDeterministicAndDetailed) {
  for (const auto texture : {RenderMesh::kWoodGrain, RenderMesh::kLabel, RenderMesh::kChecker}) {
    const TextureImage a = MakeTexture(texture, 128), b = MakeTexture(texture, 128);
    EXPECT_EQ(a.rgb, b.rgb);
    // Strong horizontal and vertical gradients both occur (corners need both).
    int horizontal = 0, vertical = 0;
    for (int y = 0; y + 1 < a.size; ++y)
      for (int x = 0; x + 1 < a.size; ++x) {
        const int c = a.rgb[3 * (y * a.size + x) + 1];
        horizontal += std::abs(a.rgb[3 * (y * a.size + x + 1) + 1] - c) > 20 ? 1 : 0;
        vertical += std::abs(a.rgb[3 * ((y + 1) * a.size + x) + 1] - c) > 20 ? 1 : 0;
      }
    EXPECT_GT(horizontal, 100) << texture;
    EXPECT_GT(vertical, 100) << texture;
  }
  EXPECT_EQ(Downsample(MakeTexture(RenderMesh::kChecker, 16)).size, 8);
  EXPECT_THROW(MakeTexture(RenderMesh::kChecker, 100), std::invalid_argument);
}

TEST(SceneMeshesTest, BoxesAndCylindersBecomeClosedMeshes) {
  const RenderMesh box = BoxMesh({0.2, 0.4, 0.6});
  EXPECT_EQ(box.triangles.size(), 12u);
  EXPECT_EQ(box.vertices.size(), 24u);
  EXPECT_EQ(box.uv.size(), 24u);
  Eigen::Vector3f lo = box.vertices[0], hi = box.vertices[0];
  for (const Eigen::Vector3f& v : box.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_TRUE(hi.isApprox(Eigen::Vector3f(0.1f, 0.2f, 0.3f)));
  EXPECT_TRUE(lo.isApprox(Eigen::Vector3f(-0.1f, -0.2f, -0.3f)));
  const RenderMesh cylinder = CylinderMesh(0.05, 0.2, 16);
  EXPECT_EQ(cylinder.triangles.size(), 4u * 16u);
  for (const Eigen::Vector3f& v : cylinder.vertices) {
    EXPECT_LE(std::hypot(v.x(), v.y()), 0.05f + 1e-6f);
    EXPECT_NEAR(std::abs(v.z()), 0.1f, 1e-6f);
  }
}

TEST(SceneMeshesTest, CabinetLinksAtZeroSitAtTheirJointOrigins) {
  const CabinetScene scene = LoadCabinetScene();
  // Links in the importer's order (cabinet, door, drawer): cabinet 6 boxes, door a box and a
  // mesh file, drawer 5 boxes and a cylinder.
  ASSERT_EQ(scene.meshes.size(), 14u);
  ASSERT_EQ(scene.X_WM.size(), 14u);
  // The door's panel and handle mesh: joint origin (0, 0.25, 0.28) then X_LG.
  EXPECT_TRUE(scene.X_WM[6].p.isApprox(Eigen::Vector3d(-0.01, 0.01, 0.28)));
  EXPECT_TRUE(scene.X_WM[7].p.isApprox(Eigen::Vector3d(-0.05, -0.17, 0.38)));
  EXPECT_GT(scene.meshes[7].triangles.size(), 0u);
  EXPECT_TRUE(scene.meshes[7].uv.empty());  // Box-projected by the renderer.
  // The drawer's front panel: joint origin (0, 0, 0.675) then X_LG (-0.01, 0, 0).
  EXPECT_TRUE(scene.X_WM[8].p.isApprox(Eigen::Vector3d(-0.01, 0.0, 0.675)));
  // The handle cylinder, rotated a quarter turn about x: its axis along the drawer's y.
  EXPECT_TRUE(scene.X_WM[13].R.col(2).isApprox(Eigen::Vector3d(0, -1, 0), 1e-9));
}

}  // namespace
}  // namespace ipsim::sensors
