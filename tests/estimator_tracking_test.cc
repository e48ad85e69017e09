// Levels 1 and 2 of the estimator: features tracked over rendered RGB-D frames and lifted to 3-D,
// rigid bodies segmented and tracked from them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include "common/camera.h"
#include "common/random.h"
#include "common/rgbd_frame.h"
#include "estimator/feature_tracker.h"
#include "estimator/lie.h"
#include "estimator/rigid_alignment.h"
#include "estimator/rigid_body_tracker.h"
#include "estimator/surface_alignment.h"
#include "sensors/depth_noise.h"
#include "sensors/rgbd_renderer.h"
#include "sensors/scene_meshes.h"
#include "tests/synthetic_points.h"

namespace ipsim::estimator {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFrameRate = 30.0;

common::CameraIntrinsics Intrinsics(int width, int height) {
  common::CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 525.0 * width / 640.0;
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  return k;
}

common::Pose ToPose(const Eigen::Isometry3d& X) { return {X.linear(), X.translation()}; }

/// A box in the scene and how it moves: its pose in the camera frame at frame k.
struct SceneBox {
  Eigen::Vector3d size;
  sensors::Appearance appearance;
  // Pose of the box at frame k (the camera frame is the world frame: X_WC = identity).
  std::function<Eigen::Isometry3d(int)> X_CM;
};

/// Renders the boxes with the camera at the world origin (so world = camera frame C), with
/// optional depth noise.
class SyntheticScene {
 public:
  SyntheticScene(const common::CameraIntrinsics& k, std::vector<SceneBox> boxes, bool noise)
      : intrinsics_(k), renderer_(k), boxes_(std::move(boxes)) {
    std::vector<sensors::RenderMesh> meshes;
    for (const SceneBox& b : boxes_) meshes.push_back(sensors::BoxMesh(b.size, b.appearance));
    renderer_.SetScene(meshes);
    if (noise) {
      sensors::DepthNoiseOptions options;
      options.seed = 7;
      noise_.emplace(options);
    }
  }

  const common::RgbdFrame& Render(int k) {
    std::vector<common::Pose> poses;
    for (const SceneBox& b : boxes_) poses.push_back(ToPose(b.X_CM(k)));
    image_ = renderer_.Render(common::Pose{}, poses);
    if (noise_) image_.depth_m = noise_->Apply(image_.depth_m, intrinsics_, k);
    return image_;
  }

  common::RgbdFrame View(int k) {
    common::RgbdFrame view = Render(k);
    view.time = k / kFrameRate;
    return view;
  }

  const SceneBox& box(int i) const { return boxes_[i]; }
  const common::CameraIntrinsics& intrinsics() const { return intrinsics_; }

 private:
  common::CameraIntrinsics intrinsics_;
  sensors::RgbdRenderer renderer_;
  std::vector<SceneBox> boxes_;
  std::optional<sensors::StructuredLightDepthNoise> noise_;
  common::RgbdFrame image_;
};

Eigen::Isometry3d Translated(const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  return X;
}

sensors::Appearance Look(sensors::RenderMesh::Texture texture, float tile_m,
                         Eigen::Vector3f color = Eigen::Vector3f::Ones()) {
  sensors::Appearance a;
  a.texture = texture;
  a.texture_tile_m = tile_m;
  a.color = color;
  return a;
}

SceneBox Background() {
  return {
      {1.8, 1.4, 0.02}, Look(sensors::RenderMesh::kWoodGrain, 0.3f, {0.9f, 0.8f, 0.7f}), [](int) {
        return Translated({0.0, 0.0, 1.5});
      }};
}

/// The drawer front: 20 cm along `direction` (mostly toward the camera) over `frames` frames,
/// starting after `still_frames`.
SceneBox DrawerFront(const Eigen::Vector3d& centre, const Eigen::Vector3d& direction,
                     int still_frames = 3, int frames = 40) {
  const Eigen::Vector3d d = direction.normalized();
  return {{0.34, 0.22, 0.03}, Look(sensors::RenderMesh::kLabel, 0.2f), [=](int k) {
            const double s = std::clamp(k - still_frames, 0, frames) / static_cast<double>(frames);
            return Translated(centre + 0.2 * s * d);
          }};
}

/// A door leaf hinged about a vertical axis (y of C) through its left edge, opening 30 degrees
/// toward the camera over `frames` frames after `still_frames`.
SceneBox Door(int still_frames = 3, int frames = 40) {
  const Eigen::Vector3d size(0.36, 0.4, 0.025);
  return {
      size, Look(sensors::RenderMesh::kWoodGrain, 0.15f, {0.8f, 0.9f, 1.0f}), [=](int k) {
        const double s = std::clamp(k - still_frames, 0, frames) / static_cast<double>(frames);
        const Eigen::Vector3d hinge(-0.25, 0.0, 1.15);
        Eigen::Isometry3d X_CH = Translated(hinge);
        // Rotating about +y by a positive angle moves +x points toward -z (the camera).
        X_CH.linear() =
            Eigen::AngleAxisd(30.0 * kPi / 180.0 * s, Eigen::Vector3d::UnitY()).toRotationMatrix();
        return X_CH * Translated({size.x() / 2, 0.0, 0.0});
      }};
}

struct RunResult {
  std::vector<std::vector<RigidBodyEstimate>> bodies;  // Per frame.
  int min_features = std::numeric_limits<int>::max();
  int min_features_with_depth = std::numeric_limits<int>::max();
};

/// Runs both levels over frames [0, frames) of the scene; `blank_depth(k)` replaces frame k's
/// depth by NaN. With `surfaces`, the moving bodies' surfaces are aligned with the depth too.
RunResult RunBothLevels(
    SyntheticScene& scene, int frames,
    const std::function<bool(int)>& blank_depth = [](int) { return false; },
    bool surfaces = false) {
  FeatureTracker tracker(scene.intrinsics());
  RigidBodyTrackerOptions options;
  options.focal_length_px = scene.intrinsics().fx;
  RigidBodyTracker bodies(options);
  SurfaceAlignment alignment(scene.intrinsics(), {}, options);
  RunResult result;
  std::vector<float> nan_depth;
  for (int k = 0; k < frames; ++k) {
    common::RgbdFrame view = scene.View(k);
    if (blank_depth(k)) {
      nan_depth.assign(static_cast<size_t>(view.width) * view.height,
                       std::numeric_limits<float>::quiet_NaN());
      view.depth_m = nan_depth;
    }
    const std::vector<TrackedFeature>& features = tracker.Track(view);
    if (surfaces) {
      alignment.SetFrame(view, nullptr);
      bodies.Update(view.time, features, &alignment);
      alignment.TakeSurfaces(bodies, features);
    } else {
      bodies.Update(view.time, features);
    }
    result.bodies.push_back(bodies.bodies());
    result.min_features = std::min(result.min_features, static_cast<int>(features.size()));
    if (!blank_depth(k)) {
      const int with_depth = static_cast<int>(
          std::count_if(features.begin(), features.end(), [](auto& f) { return f.has_depth; }));
      result.min_features_with_depth = std::min(result.min_features_with_depth, with_depth);
    }
  }
  return result;
}

/// The worst position error (at `point_C`, where the part is at the body's creation) and
/// rotation error (degrees) of body `id`'s motion since its creation against the true motion of
/// scene box `box`.
struct MotionError {
  double position_m = 0.0;
  double rotation_deg = 0.0;
  int frames_compared = 0;
};

MotionError CompareMotion(const RunResult& run, const SceneBox& box, int id) {
  MotionError error;
  int created = -1;
  for (size_t k = 0; k < run.bodies.size(); ++k) {
    if (static_cast<int>(run.bodies[k].size()) <= id) continue;
    if (created < 0) created = static_cast<int>(k);
    const Eigen::Isometry3d estimated =
        run.bodies[k][id].X_CB * run.bodies[created][id].X_CB.inverse();
    const Eigen::Isometry3d truth = box.X_CM(static_cast<int>(k)) * box.X_CM(created).inverse();
    // Compare where the motions take the part's centre: a translation of the motion alone
    // would weigh a rotation error by the distance from the camera's origin.
    const Eigen::Vector3d centre = box.X_CM(created).translation();
    error.position_m = std::max(error.position_m, (estimated * centre - truth * centre).norm());
    error.rotation_deg =
        std::max(error.rotation_deg,
                 LogSO3(estimated.linear() * truth.linear().transpose()).norm() * 180.0 / kPi);
    ++error.frames_compared;
  }
  return error;
}

bool AllFinite(const std::vector<RigidBodyEstimate>& bodies) {
  for (const RigidBodyEstimate& b : bodies)
    if (!b.X_CB.matrix().allFinite() || !b.covariance.allFinite() || !b.velocity.allFinite())
      return false;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Level 1: features.

TEST(FeatureTrackerTest, TracksATexturedMovingPartWithSubpixelError) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  SyntheticScene scene(k, {Background(), DrawerFront({0.0, 0.0, 1.0}, {0.3, 0.1, -1.0}, 0, 30)},
                       false);
  FeatureTracker tracker(k);
  // Where each feature was first seen with depth, on the drawer front's face (in the box frame),
  // or on the static background; features near a silhouette follow no surface and are skipped.
  struct Origin {
    bool on_drawer;
    Eigen::Vector3d p;  // p_MF on the drawer, p_CF on the background.
  };
  std::map<int, Origin> origins;
  std::vector<double> errors;
  int tracked_over_20 = 0;
  for (int frame = 0; frame < 25; ++frame) {
    const common::RgbdFrame view = scene.View(frame);
    const std::vector<TrackedFeature>& features = tracker.Track(view);
    const Eigen::Isometry3d X_CM = scene.box(1).X_CM(frame);
    const Eigen::Vector3d half = scene.box(1).size / 2;
    for (const TrackedFeature& f : features) {
      if (f.age > 20) ++tracked_over_20;
      auto it = origins.find(f.id);
      if (it == origins.end()) {
        if (!f.has_depth) continue;
        const Eigen::Vector3d p_MF = X_CM.inverse() * f.p_CF;
        const bool on_face = std::abs(p_MF.z() + half.z()) < 0.003 &&
                             std::abs(p_MF.x()) < half.x() - 0.01 &&
                             std::abs(p_MF.y()) < half.y() - 0.01;
        // The background's face, away from where the drawer ever passes.
        const bool on_background =
            std::abs(f.p_CF.z() - 1.49) < 0.003 &&
            (f.pixel.x() < 40 || f.pixel.x() > 280 || f.pixel.y() < 30 || f.pixel.y() > 210);
        if (on_face) origins[f.id] = {true, p_MF};
        if (on_background) origins[f.id] = {false, f.p_CF};
        continue;
      }
      const Eigen::Vector3d p_C = it->second.on_drawer ? X_CM * it->second.p : it->second.p;
      errors.push_back((k.Project(p_C) - f.pixel.cast<double>()).norm());
    }
  }
  ASSERT_GT(errors.size(), 1000u);
  EXPECT_GT(tracked_over_20, 100);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p90 = errors[errors.size() * 9 / 10];
  EXPECT_LT(median, 0.3);
  EXPECT_LT(p90, 1.0);
}

/// How many of `features` (with depth) lie on the face of `box` nearest the camera at frame k,
/// its -z face in the box's frame M, within 5 mm.
int FeaturesOnFrontFace(const std::vector<TrackedFeature>& features, const SceneBox& box, int k) {
  const Eigen::Isometry3d X_MC = box.X_CM(k).inverse();
  int count = 0;
  for (const TrackedFeature& f : features)
    if (f.has_depth && std::abs((X_MC * f.p_CF).z() + box.size.z() / 2) < 0.005) ++count;
  return count;
}

/// Features on the drawer front at the last of `frames` frames of a front that comes 20 cm
/// towards the camera, with a feature budget the textured background fills.
int FeaturesOnAMovingFront(int motion_features) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  SyntheticScene scene(k, {Background(), DrawerFront({0.0, 0.0, 1.2}, {0.0, 0.0, -1.0}, 2, 20)},
                       false);
  FeatureTrackerOptions options;
  options.max_features = 60;
  options.motion_features = motion_features;
  FeatureTracker tracker(k, options);
  for (int frame = 0; frame < 19; ++frame) tracker.Track(scene.View(frame));
  return FeaturesOnFrontFace(tracker.Track(scene.View(19)), scene.box(1), 19);
}

TEST(FeatureTrackerTest, MotionFeaturesGatherWhereTheDepthHasChanged) {
  // The front comes 20 cm closer: its pixels change depth, and the extra budget lands there
  // instead of staying with the static background.
  const int without = FeaturesOnAMovingFront(0);
  const int with = FeaturesOnAMovingFront(60);
  std::cout << "features on the moving front: " << without << " without, " << with
            << " with motion features\n";
  EXPECT_GE(with, without + 20);
}

TEST(FeatureTrackerTest, LiftsFeaturesWithTheRegisteredDepth) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  SyntheticScene scene(k, {Background()}, false);
  FeatureTracker tracker(k);
  const std::vector<TrackedFeature>& features = tracker.Track(scene.View(0));
  ASSERT_GT(features.size(), 150u);
  for (const TrackedFeature& f : features) {
    ASSERT_TRUE(f.has_depth);
    EXPECT_NEAR(f.p_CF.z(), 1.49, 1e-3);
    // The 3-D point projects back onto the pixel it was lifted from.
    EXPECT_LT((k.Project(f.p_CF) - f.pixel.cast<double>()).norm(), 1e-3);
  }
}

TEST(FeatureTrackerTest, FitsTheSurfaceNormalOfTheFeaturesPatch) {
  // The wall turned by 30 degrees about the vertical, and a box in front of part of it: each
  // feature's normal is that of the surface it lies on, towards the camera, also beside the box's
  // edge (the wall behind an edge is not part of the patch).
  const common::CameraIntrinsics k = Intrinsics(640, 480);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitY()).toRotationMatrix();
  SceneBox wall = Background();
  wall.X_CM = [R](int) {
    Eigen::Isometry3d X = Translated({0.0, 0.0, 1.6});
    X.linear() = R;
    return X;
  };
  SceneBox box = {{0.3, 0.3, 0.1}, Look(sensors::RenderMesh::kLabel, 0.1f), [](int) {
                    return Translated({0.15, 0.0, 1.0});
                  }};
  for (const bool noise : {false, true}) {
    SCOPED_TRACE(noise ? "depth noise" : "exact depth");
    SyntheticScene scene(k, {wall, box}, noise);
    FeatureTracker tracker(k);
    const std::vector<TrackedFeature>& features = tracker.Track(scene.View(0));
    const Eigen::Vector3d n_wall = -R.col(2), n_box = -Eigen::Vector3d::UnitZ();
    int on_wall = 0, on_box = 0, outside = 0;
    for (const TrackedFeature& f : features) {
      if (!f.has_normal) continue;
      ASSERT_TRUE(f.has_depth);
      EXPECT_NEAR(f.n_CF.norm(), 1.0, 1e-9);
      EXPECT_LT(f.n_CF.dot(f.p_CF), 0.0);  // Towards the camera.
      const bool box_front = std::abs(f.p_CF.z() - 0.95) < 0.01;
      const Eigen::Vector3d& expected = box_front ? n_box : n_wall;
      const double error = std::acos(std::clamp(f.n_CF.dot(expected), -1.0, 1.0));
      EXPECT_LT(error, 0.2) << f.p_CF.transpose();
      outside += error > 3.0 * f.normal_sigma ? 1 : 0;
      (box_front ? on_box : on_wall) += 1;
    }
    EXPECT_GT(on_wall, 50);
    EXPECT_GT(on_box, 5);
    // Nearly all within three of their own standard deviations.
    EXPECT_LE(outside, (on_wall + on_box) / 50);
  }
}

TEST(FeatureTrackerTest, KeepsFeaturesWithoutDepthForTwoDimensionalTrackingOnly) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  SyntheticScene scene(k, {Background()}, false);
  // Detection where depth is missing too: this test is about features that have none.
  FeatureTrackerOptions options;
  options.detect_only_with_depth = false;
  FeatureTracker tracker(k, options);
  const common::RgbdFrame& image = scene.Render(0);
  // Left half of the depth image missing, the rest a valid return.
  std::vector<float> depth = image.depth_m;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width / 2; ++u)
      depth[static_cast<size_t>(v) * k.width + u] = std::numeric_limits<float>::quiet_NaN();
  common::RgbdFrame view{0.0, k.width, k.height, image.rgb, depth};
  const std::vector<TrackedFeature> first = tracker.Track(view);
  int without = 0, with = 0;
  for (const TrackedFeature& f : first) {
    ASSERT_TRUE(f.p_CF.allFinite());
    if (f.pixel.x() < k.width / 2 - 3) {
      EXPECT_FALSE(f.has_depth);
      EXPECT_EQ(f.p_CF, Eigen::Vector3d::Zero());
      ++without;
    }
    if (f.pixel.x() > k.width / 2 + 3) {
      EXPECT_TRUE(f.has_depth);
      ++with;
    }
  }
  EXPECT_GT(without, 50);
  EXPECT_GT(with, 50);
  // All depth gone: the features are still tracked, none has depth, nothing is NaN.
  std::vector<float> nan_depth(depth.size(), std::numeric_limits<float>::quiet_NaN());
  view.time = 1 / kFrameRate;
  view.depth_m = nan_depth;
  const std::vector<TrackedFeature>& second = tracker.Track(view);
  EXPECT_GE(second.size(), first.size() * 9 / 10);
  for (const TrackedFeature& f : second) {
    EXPECT_FALSE(f.has_depth);
    EXPECT_TRUE(f.p_CF.allFinite());
    EXPECT_EQ(f.age, 1);
  }
}

TEST(FeatureTrackerTest, UniformFramesGiveNoFeatures) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  std::vector<std::uint8_t> rgb(3 * k.width * k.height, 140);
  std::vector<float> depth(k.width * k.height, 1.2f);
  FeatureTracker tracker(k);
  RigidBodyTracker bodies;
  for (int frame = 0; frame < 5; ++frame) {
    const common::RgbdFrame view{frame / kFrameRate, k.width, k.height, rgb, depth};
    EXPECT_TRUE(tracker.Track(view).empty());
    bodies.Update(view.time, tracker.features());
  }
  ASSERT_EQ(bodies.bodies().size(), 1u);
  EXPECT_TRUE(bodies.bodies()[0].X_CB.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(bodies.bodies()[0].feature_ids.empty());
  EXPECT_TRUE(AllFinite(bodies.bodies()));
}

// A print of strong contrast beyond the depth sensor's range (no depth) beside a faint texture
// that has depth: the faint corners are judged against the strongest corner that could be taken,
// so they are found.
TEST(FeatureTrackerTest, FindsFaintCornersBesideAStrongPrintWithoutDepth) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  std::vector<std::uint8_t> rgb(3 * k.width * k.height);
  std::vector<float> depth(k.width * k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const bool dark = ((u / 12) + (v / 12)) % 2 == 0;
      const bool far = u < k.width / 2;
      const std::uint8_t grey =
          far ? (dark ? 10 : 245) : static_cast<std::uint8_t>(dark ? 120 : 132);
      for (int c = 0; c < 3; ++c) rgb[3 * (v * k.width + u) + c] = grey;
      depth[v * k.width + u] = far ? 0.0f : 1.2f;
    }
  FeatureTracker tracker(k);
  const common::RgbdFrame view{0.0, k.width, k.height, rgb, depth};
  int with_depth = 0;
  for (const TrackedFeature& f : tracker.Track(view)) {
    EXPECT_GE(f.pixel.x(), k.width / 2 - 3);
    with_depth += f.has_depth ? 1 : 0;
  }
  // The faint half has some 12 x 20 checker corners.
  EXPECT_GT(with_depth, 100);
}

// A checkered plane seen at a slant of some 70 degrees: a 5 x 5 depth window spans more than
// depth_consistency_m, so no median lifts its features, while a plane through the window does,
// to the true depth.
TEST(FeatureTrackerTest, LiftsFeaturesOnASlantedSurfaceWithAPlaneThroughTheirWindow) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  const double theta = 72.0 * kPi / 180.0, z0 = 2.0;
  const Eigen::Vector3d n(std::sin(theta), 0.0, -std::cos(theta));  // Through (0, 0, z0).
  const auto ray = [&](double u, double v) {
    return Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
  };
  const auto true_depth = [&](double u, double v) { return z0 * n.z() / n.dot(ray(u, v)); };
  std::vector<std::uint8_t> rgb(3 * k.width * k.height);
  std::vector<float> depth(k.width * k.height, 0.0f);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double z = true_depth(u, v);
      if (!(z > 0.5 && z < 3.5)) continue;
      // A checker on the plane itself, so that its squares shrink with the slant.
      const Eigen::Vector3d p = z * ray(u, v);
      const int a = static_cast<int>(std::floor(p.z() / 0.04)),
                b = static_cast<int>(std::floor(p.y() / 0.04));
      const std::uint8_t grey = (a + b) % 2 == 0 ? 40 : 220;
      for (int c = 0; c < 3; ++c) rgb[3 * (v * k.width + u) + c] = grey;
      depth[v * k.width + u] = static_cast<float>(z);
    }
  const common::RgbdFrame view{0.0, k.width, k.height, rgb, depth};
  // Features where the slant is at most 74 degrees (the line of sight turns with the pixel) and
  // the window spans more depth than depth_consistency_m.
  const auto lifted = [&](bool from_plane, int* candidates, double* worst_error_m) {
    FeatureTrackerOptions options;
    options.depth_from_plane = from_plane;
    FeatureTracker tracker(k, options);
    int with_depth = 0;
    *candidates = 0;
    *worst_error_m = 0.0;
    for (const TrackedFeature& f : tracker.Track(view)) {
      const Eigen::Vector3d sight = ray(f.pixel.x(), f.pixel.y()).normalized();
      if (std::acos(std::abs(n.dot(sight))) > 74.0 * kPi / 180.0) continue;
      // Nearer, two pixels change the depth by less than depth_consistency_m.
      if (true_depth(f.pixel.x(), f.pixel.y()) < 1.7) continue;
      ++*candidates;
      if (!f.has_depth) continue;
      ++with_depth;
      *worst_error_m =
          std::max(*worst_error_m, std::abs(f.p_CF.z() - true_depth(f.pixel.x(), f.pixel.y())));
    }
    return with_depth;
  };
  int candidates = 0, candidates_median = 0;
  double worst = 0.0, worst_median = 0.0;
  const int with_plane = lifted(true, &candidates, &worst);
  const int with_median = lifted(false, &candidates_median, &worst_median);
  std::printf("slanted plane: %d of %d lifted by a plane (worst %.2f mm), %d of %d by the median\n",
              with_plane, candidates, worst * 1e3, with_median, candidates_median);
  // Lifted or not, a corner is only kept where it has a depth: the median keeps none there.
  EXPECT_GE(with_plane, 15);
  EXPECT_EQ(with_plane, candidates);
  EXPECT_LT(worst, 0.003);
  EXPECT_LT(3 * with_median, with_plane);
}

/// Features on front B at the end of a scene where front A comes 20 cm toward the camera and
/// rests, and then B does the same, under a budget of motion features that A alone would fill.
int FeaturesOnTheSecondMovingFront(double motion_reference_age_s) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  SyntheticScene scene(k,
                       {Background(), DrawerFront({-0.2, -0.13, 1.2}, {0.0, 0.0, -1.0}, 2, 10),
                        DrawerFront({0.2, 0.13, 1.2}, {0.0, 0.0, -1.0}, 30, 10)},
                       false);
  FeatureTrackerOptions options;
  options.max_features = 60;
  options.motion_features = 30;
  options.motion_reference_age_s = motion_reference_age_s;
  FeatureTracker tracker(k, options);
  for (int frame = 0; frame < 41; ++frame) tracker.Track(scene.View(frame));
  return FeaturesOnFrontFace(tracker.Track(scene.View(41)), scene.box(2), 41);
}

// The motion features go where the depth changes now: against the first frame, the front that
// moved first and rests keeps them, and the one moving now gets none.
TEST(FeatureTrackerTest, MotionFeaturesGoWhereTheDepthChangesNow) {
  const int against_first = FeaturesOnTheSecondMovingFront(0.0);
  const int against_recent = FeaturesOnTheSecondMovingFront(0.2);
  std::printf(
      "features on the second moving front: %d against the first frame, %d against a "
      "recent one\n",
      against_first, against_recent);
  EXPECT_GE(against_recent, against_first + 10);
}

TEST(FeatureTrackerTest, IsDeterministic) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  std::vector<std::vector<TrackedFeature>> runs[2];
  for (auto& run : runs) {
    SyntheticScene scene(k, {Background(), Door(0, 10)}, true);
    FeatureTracker tracker(k);
    for (int frame = 0; frame < 8; ++frame) run.push_back(tracker.Track(scene.View(frame)));
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (size_t i = 0; i < runs[0].size(); ++i) {
    ASSERT_EQ(runs[0][i].size(), runs[1][i].size());
    for (size_t j = 0; j < runs[0][i].size(); ++j) {
      EXPECT_EQ(runs[0][i][j].id, runs[1][i][j].id);
      EXPECT_EQ(runs[0][i][j].pixel, runs[1][i][j].pixel);
      EXPECT_EQ(runs[0][i][j].p_CF, runs[1][i][j].p_CF);
    }
  }
}

TEST(FeatureTrackerTest, RejectsFramesOfAnotherSize) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  std::vector<std::uint8_t> rgb(3 * 64 * 48, 0);
  std::vector<float> depth(64 * 48, 1.0f);
  FeatureTracker tracker(k);
  EXPECT_THROW(tracker.Track(common::RgbdFrame{0.0, 64, 48, rgb, depth}), std::invalid_argument);
  EXPECT_THROW(tracker.Track(common::RgbdFrame{0.0, 320, 240, {}, {}}), std::invalid_argument);
  FeatureTrackerOptions bad;
  bad.lk_window_px = 4;
  EXPECT_THROW(FeatureTracker(k, bad), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Rigid alignment.

TEST(AlignPointsTest, RecoversARigidTransformAndRefusesCollinearPoints) {
  common::SplitMix64 rng(3);
  std::vector<Eigen::Vector3d> p_B, p_A;
  Eigen::Isometry3d X_AB = ExpSE3((Vector6d() << 0.3, -0.2, 0.5, 0.1, 0.4, -0.3).finished());
  for (int i = 0; i < 12; ++i) {
    p_B.emplace_back(rng.Uniform01() - 0.5, rng.Uniform01() - 0.5, rng.Uniform01() - 0.5);
    p_A.push_back(X_AB * p_B.back());
  }
  const std::optional<Eigen::Isometry3d> fit = AlignPoints(p_A, p_B);
  ASSERT_TRUE(fit.has_value());
  EXPECT_TRUE(fit->isApprox(X_AB, 1e-12));
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_FALSE(AlignPoints(line, line).has_value());
  EXPECT_FALSE(AlignPoints(line, {{0, 0, 0}}).has_value());
}

// ---------------------------------------------------------------------------------------------
// Level 2: rigid bodies, first on exact synthetic features (no rendering), then on rendered
// frames through level 1.

/// Feature lists of point clouds: `static_points` fixed in C, and each moving cloud carried by
/// its motion X(k) (applied to its points as given at frame 0).
std::vector<TrackedFeature> Features(const std::vector<Eigen::Vector3d>& static_points,
                                     const std::vector<std::vector<Eigen::Vector3d>>& moving,
                                     const std::vector<Eigen::Isometry3d>& motion) {
  std::vector<TrackedFeature> features;
  int id = 0;
  for (const Eigen::Vector3d& p : static_points) features.push_back({id++, {0, 0}, p, true, 0});
  for (size_t m = 0; m < moving.size(); ++m)
    for (const Eigen::Vector3d& p : moving[m])
      features.push_back({id++, {0, 0}, motion[m] * p, true, 0});
  return features;
}

using ipsim::testing::Cloud;

TEST(RigidBodyTrackerTest, SegmentsAndTracksExactSyntheticMotion) {
  common::SplitMix64 rng(11);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 150, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> part = Cloud(rng, 40, {0.1, 0.0, 1.0}, {0.3, 0.2, 0.05});
  const Vector6d twist = (Vector6d() << 0.0, 0.3, 0.0, 0.02, 0.0, -0.15).finished();  // Per s.
  RigidBodyTracker tracker;
  const Eigen::Isometry3d X_CP0 = Translated({0.1, 0.0, 1.0});  // Where the part's motion acts.
  const auto motion = [&](int k) {
    return X_CP0 * ExpSE3(twist * std::max(0, k - 2) / kFrameRate) * X_CP0.inverse();
  };
  // Features that appear on the part while it moves (ids after the others'): they must join it.
  const std::vector<Eigen::Vector3d> late = Cloud(rng, 8, {0.1, 0.0, 1.0}, {0.3, 0.2, 0.05});
  const int first_late_id = static_cast<int>(background.size() + part.size());
  int created = -1;
  Eigen::Isometry3d X_C1_created;
  for (int k = 0; k < 40; ++k) {
    std::vector<TrackedFeature> features = Features(background, {part}, {motion(k)});
    if (k >= 20)
      for (size_t i = 0; i < late.size(); ++i)
        features.push_back(
            {first_late_id + static_cast<int>(i), {0, 0}, motion(k) * late[i], true, k - 20});
    tracker.Update(k / kFrameRate, features);
    if (created < 0 && tracker.bodies().size() > 1) {
      created = k;
      X_C1_created = tracker.bodies()[1].X_CB;
    }
  }
  ASSERT_EQ(tracker.bodies().size(), 2u);
  ASSERT_GE(created, 0);
  const RigidBodyEstimate& environment = tracker.bodies()[0];
  const RigidBodyEstimate& body = tracker.bodies()[1];
  EXPECT_TRUE(environment.X_CB.isApprox(Eigen::Isometry3d::Identity(), 1e-6));
  EXPECT_EQ(environment.feature_ids.size(), background.size());
  EXPECT_EQ(body.feature_ids.size(), part.size() + late.size());
  for (size_t i = 0; i < late.size(); ++i)
    EXPECT_EQ(tracker.BodyOfFeature(first_late_id + static_cast<int>(i)), 1);
  EXPECT_EQ(body.id, 1);
  EXPECT_NEAR(body.created_time, created / kFrameRate, 1e-12);
  // The motion since creation is the part's true motion since then.
  const Eigen::Isometry3d truth = motion(39) * motion(created).inverse();
  // The body's convention: axes of C at creation.
  EXPECT_TRUE(X_C1_created.linear().isIdentity());
  const Eigen::Isometry3d estimated = body.X_CB * X_C1_created.inverse();
  EXPECT_LT((estimated.translation() - truth.translation()).norm(), 1e-4);
  EXPECT_LT(LogSO3(estimated.linear() * truth.linear().transpose()).norm(), 1e-4);
  // The constant-velocity model has learnt the body twist of the part.
  EXPECT_LT((body.velocity.head<3>() - twist.head<3>()).norm(), 0.02);
  // Covariances are symmetric positive definite.
  for (const RigidBodyEstimate& b : tracker.bodies()) {
    EXPECT_TRUE(b.covariance.isApprox(b.covariance.transpose()));
    EXPECT_EQ(b.covariance.llt().info(), Eigen::Success);
  }
}

TEST(RigidBodyTrackerTest, MotionPredictionIsFusedWhenTheFeaturesAreGone) {
  common::SplitMix64 rng(5);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 80, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> part = Cloud(rng, 30, {0.0, 0.0, 1.0}, {0.3, 0.2, 0.05});
  RigidBodyTracker tracker;
  const auto motion = [](int k) { return Translated({0.0, 0.0, -0.006 * std::max(0, k - 2)}); };
  for (int k = 0; k < 15; ++k)
    tracker.Update(k / kFrameRate, Features(background, {part}, {motion(k)}));
  ASSERT_EQ(tracker.bodies().size(), 2u);
  EXPECT_THROW(tracker.SetMotionPrediction(2, Eigen::Isometry3d::Identity(), Matrix6d::Identity()),
               std::invalid_argument);
  EXPECT_THROW(tracker.SetMotionPrediction(1, Eigen::Isometry3d::Identity(), -Matrix6d::Identity()),
               std::invalid_argument);
  // The part stops; without features the constant-velocity model would carry it on, but the
  // joint level predicts it where it stopped, much more confidently.
  const Eigen::Isometry3d X_stop = tracker.bodies()[1].X_CB;
  tracker.SetMotionPrediction(1, X_stop, Matrix6d::Identity() * 1e-10);
  tracker.Update(15 / kFrameRate, {});
  EXPECT_LT((tracker.bodies()[1].X_CB.translation() - X_stop.translation()).norm(), 1e-4);
  // Without the prediction the body would have kept moving at about 18 cm/s.
  tracker.Update(16 / kFrameRate, {});
  EXPECT_GT((tracker.bodies()[1].X_CB.translation() - X_stop.translation()).norm(), 0.003);
  EXPECT_TRUE(AllFinite(tracker.bodies()));
}

TEST(RigidBodyTrackerTest, IgnoresNonFiniteAndMissingDepthAndNormals) {
  common::SplitMix64 rng(9);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 60, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  RigidBodyTracker tracker;
  for (int k = 0; k < 5; ++k) {
    std::vector<TrackedFeature> features = Features(background, {}, {});
    for (size_t i = 0; i < features.size(); i += 3) features[i].p_CF.z() = std::nan("");
    for (size_t i = 1; i < features.size(); i += 3) features[i].has_depth = false;
    // The rest carry normals, some of them not finite or not of unit length.
    for (size_t i = 2; i < features.size(); i += 3) {
      features[i].has_normal = true;
      features[i].normal_sigma = 0.03;
      features[i].n_CF = i % 2 ? Eigen::Vector3d(0, 0, -1) : Eigen::Vector3d(std::nan(""), 0, 1);
      if (i % 5 == 0) features[i].n_CF *= 3.0;
    }
    tracker.Update(k / kFrameRate, features);
  }
  ASSERT_EQ(tracker.bodies().size(), 1u);
  EXPECT_EQ(tracker.bodies()[0].feature_ids.size(), 20u);
  EXPECT_LT(tracker.bodies()[0].X_CB.translation().norm(), 1e-9);
  EXPECT_TRUE(AllFinite(tracker.bodies()));
  EXPECT_THROW(tracker.Update(0.0, {}), std::invalid_argument);  // Time went back.
  std::vector<TrackedFeature> twins = Features(background, {}, {});
  twins[1].id = twins[0].id;
  EXPECT_THROW(tracker.Update(1.0, twins), std::invalid_argument);
}

TEST(RigidBodyTrackerTest, StaticSceneGivesOnlyTheEnvironment) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  SyntheticScene scene(k, {Background(), DrawerFront({0.0, 0.0, 1.0}, {0, 0, -1}, 1000)}, true);
  const RunResult run = RunBothLevels(scene, 30);
  EXPECT_GT(run.min_features_with_depth, 100);
  ASSERT_EQ(run.bodies.back().size(), 1u);
  const RigidBodyEstimate& environment = run.bodies.back()[0];
  EXPECT_LT(environment.X_CB.translation().norm(), 0.002);
  EXPECT_LT(LogSO3(environment.X_CB.linear()).norm(), 0.002);
  EXPECT_GT(environment.feature_ids.size(), 100u);
}

void ExpectPartFound(const common::CameraIntrinsics& k, bool noise, const SceneBox& part,
                     double position_tolerance_m, double rotation_tolerance_deg) {
  SyntheticScene scene(k, {Background(), part}, noise);
  const RunResult run = RunBothLevels(scene, 46);
  for (const auto& frame : run.bodies) ASSERT_TRUE(AllFinite(frame));
  ASSERT_EQ(run.bodies.back().size(), 2u);
  const MotionError error = CompareMotion(run, scene.box(1), 1);
  EXPECT_GT(error.frames_compared, 30);
  EXPECT_LT(error.position_m, position_tolerance_m);
  EXPECT_LT(error.rotation_deg, rotation_tolerance_deg);
  EXPECT_GE(run.bodies.back()[1].feature_ids.size(), 10u);
  // The environment stays where it was.
  EXPECT_LT(run.bodies.back()[0].X_CB.translation().norm(), 0.003);
  std::printf(
      "noise %d: body 1 from frame %d, worst motion error %.2f mm, %.2f deg, %zu features\n", noise,
      static_cast<int>(run.bodies.size()) - error.frames_compared, error.position_m * 1e3,
      error.rotation_deg, run.bodies.back()[1].feature_ids.size());
}

// A part whose features all appear while it moves (a drawer's side coming out of its cabinet):
// each joins the environment where it first shows and leaves it at once, so since they joined
// they have moved by different amounts. Over a window common to them they agree on one motion.
TEST(RigidBodyTrackerTest, FindsAPartWhoseFeaturesAppearedAtDifferentTimesWhileItMoved) {
  common::SplitMix64 rng(7);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 100, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> side = Cloud(rng, 24, {0.1, 0.0, 1.0}, {0.3, 0.05, 0.2});
  // 3 cm per frame toward the camera, from frame 2 on.
  const auto motion = [](int k) { return Translated({0.0, 0.0, -0.03 * std::max(0, k - 2)}); };
  const auto first_frame = [](size_t i) { return 3 + 2 * static_cast<int>(i % 6); };
  RigidBodyTracker tracker;
  for (int k = 0; k < 20; ++k) {
    std::vector<TrackedFeature> features = Features(background, {}, {});
    for (size_t i = 0; i < side.size(); ++i)
      if (k >= first_frame(i))
        features.push_back({static_cast<int>(background.size() + i),
                            {0, 0},
                            motion(k) * side[i],
                            true,
                            k - first_frame(i)});
    tracker.Update(k / kFrameRate, features);
  }
  ASSERT_EQ(tracker.bodies().size(), 2u);
  EXPECT_EQ(tracker.bodies()[0].feature_ids.size(), background.size());
  EXPECT_EQ(tracker.bodies()[1].feature_ids.size(), side.size());
  // The body follows the part: its motion over the last frame is the part's.
  const std::vector<std::pair<double, Eigen::Isometry3d>> poses = tracker.RecentPoses(1);
  ASSERT_GE(poses.size(), 2u);
  const Eigen::Vector3d step =
      poses.back().second.translation() - poses[poses.size() - 2].second.translation();
  EXPECT_NEAR(step.z(), -0.03, 1e-3);
}

// Far away, a depth camera's depth comes in disparity steps (some 2 cm at 2.5 m): static
// features that jump a step from frame to frame stay with the environment, and no body is made
// of them, while fixed centimetre thresholds let them leave.
int FeaturesLeavingTheEnvironmentUnderDepthSteps(double threshold_axial_sigmas, int* bodies) {
  common::SplitMix64 rng(3);
  const std::vector<Eigen::Vector3d> far = Cloud(rng, 150, {0, 0, 2.5}, {2.0, 1.5, 0.5});
  RigidBodyTrackerOptions options;
  options.threshold_axial_sigmas = threshold_axial_sigmas;
  RigidBodyTracker tracker(options);
  int left = 0;
  for (int k = 0; k < 40; ++k) {
    std::vector<TrackedFeature> features = Features(far, {}, {});
    for (TrackedFeature& f : features) {
      const double z = f.p_CF.z();
      const double step = z * z / (525.0 * 0.075) / 8.0;
      // One feature in three is read a step off in any frame.
      const double jump = (rng.Next() % 3 == 0) ? (rng.Next() % 2 == 0 ? step : -step) : 0.0;
      f.p_CF *= (z + jump) / z;
    }
    tracker.Update(k / kFrameRate, features);
    left = static_cast<int>(far.size() - tracker.bodies()[0].feature_ids.size());
  }
  *bodies = static_cast<int>(tracker.bodies().size());
  return left;
}

TEST(RigidBodyTrackerTest, FarStaticFeaturesThatJumpADisparityStepStayWithTheEnvironment) {
  int bodies = 0;
  const int left = FeaturesLeavingTheEnvironmentUnderDepthSteps(1.5, &bodies);
  EXPECT_EQ(bodies, 1);
  EXPECT_LT(left, 8);  // Of 150, in the last frame.
  int fixed_bodies = 0;
  const int left_fixed = FeaturesLeavingTheEnvironmentUnderDepthSteps(0.0, &fixed_bodies);
  EXPECT_GT(left_fixed, 3 * std::max(left, 1));
}

// A small part that keeps seven features: too few to found a body in one search, enough once the
// same seven agree over several frames.
TEST(RigidBodyTrackerTest, ASmallPartWhoseFeaturesAgreeOverSeveralFramesIsFound) {
  common::SplitMix64 rng(5);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 100, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> handle = Cloud(rng, 7, {0.1, 0.0, 1.0}, {0.25, 0.1, 0.03});
  const auto motion = [](int k) { return Translated({0.0, 0.0, -0.01 * std::max(0, k - 2)}); };
  RigidBodyTrackerOptions options;
  options.min_features_small_body = 6;
  RigidBodyTracker tracker(options);
  int created = -1;
  for (int k = 0; k < 30; ++k) {
    tracker.Update(k / kFrameRate, Features(background, {handle}, {motion(k)}));
    if (created < 0 && tracker.bodies().size() > 1) created = k;
  }
  ASSERT_EQ(tracker.bodies().size(), 2u);
  EXPECT_EQ(tracker.bodies()[1].feature_ids.size(), handle.size());
  // With small bodies off (as many as min_features_new_body), the ten-feature minimum holds.
  RigidBodyTrackerOptions off;
  off.min_features_small_body = off.min_features_new_body;
  RigidBodyTracker without_small_bodies(off);
  for (int k = 0; k < 30; ++k)
    without_small_bodies.Update(k / kFrameRate, Features(background, {handle}, {motion(k)}));
  EXPECT_EQ(without_small_bodies.bodies().size(), 1u);
  // Not at the first search that could find them (the first frame with more than
  // min_motion_to_segment_m of motion), but confirm_frames_small_body searches later.
  int first_search = 0;
  while (0.01 * std::max(0, first_search - 2) <= options.min_motion_to_segment_m) ++first_search;
  EXPECT_GE(created, first_search + options.confirm_frames_small_body - 1);
  // Features that are lost after fewer searches than that found nothing.
  RigidBodyTracker brief(options);
  for (int k = 0; k < 30; ++k)
    brief.Update(k / kFrameRate, k < 7 ? Features(background, {handle}, {motion(k)})
                                       : Features(background, {}, {}));
  EXPECT_EQ(brief.bodies().size(), 1u);
}

// A drawer moves 3 cm and rests; a little later a door beside it moves as far in the same
// direction. Over the history window both moved by as much, but not at the same time: the
// door's features do not join the drawer, they found a body of their own.
TEST(RigidBodyTrackerTest, APartThatStartsMovingJustAfterAnotherCameToRestIsNotTakenForIt) {
  common::SplitMix64 rng(11);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 100, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> drawer = Cloud(rng, 30, {-0.3, 0.2, 1.0}, {0.3, 0.1, 0.05});
  const std::vector<Eigen::Vector3d> door = Cloud(rng, 30, {0.2, -0.2, 1.0}, {0.3, 0.3, 0.05});
  const auto drawer_motion = [](int k) {
    return Translated({0.0, 0.0, -0.01 * std::clamp(k - 2, 0, 3)});
  };
  const auto door_motion = [](int k) {
    return Translated({0.0, 0.0, -0.01 * std::max(0, k - 12)});
  };
  RigidBodyTracker tracker;
  for (int k = 0; k < 22; ++k)
    tracker.Update(k / kFrameRate,
                   Features(background, {drawer, door}, {drawer_motion(k), door_motion(k)}));
  const int first_door_id = static_cast<int>(background.size() + drawer.size());
  ASSERT_EQ(tracker.bodies().size(), 3u);
  int on_drawer = 0, on_door = 0;
  for (size_t i = 0; i < door.size(); ++i) {
    const int body = tracker.BodyOfFeature(first_door_id + static_cast<int>(i));
    on_drawer += body == 1;
    on_door += body == 2;
  }
  EXPECT_EQ(on_drawer, 0);
  EXPECT_GE(on_door, 27);
}

// Of a part's sixteen features, eight joined the drawer resting beside it (they lay among its
// features when they were found) and eight the environment: neither share alone is enough for a
// body, but when the part moves, the features that left both are found as one.
TEST(RigidBodyTrackerTest, APartWhoseFeaturesLeaveTwoBodiesIsFoundAsOne) {
  common::SplitMix64 rng(13);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 100, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> drawer = Cloud(rng, 30, {-0.2, 0.2, 1.0}, {0.3, 0.1, 0.05});
  // The part's features: the first eight a millimetre from drawer features, the others a
  // millimetre from background ones (each joins the body of its nearest neighbour).
  std::vector<Eigen::Vector3d> part;
  for (int i = 0; i < 8; ++i) part.push_back(drawer[3 * i] + Eigen::Vector3d(0.001, 0, 0));
  for (int i = 0; i < 8; ++i) part.push_back(background[7 * i] + Eigen::Vector3d(0.001, 0, 0));
  const auto drawer_motion = [](int k) {
    return Translated({0.0, 0.0, -0.01 * std::clamp(k - 2, 0, 5)});
  };
  // The part shows (gets its features) at frame 12 and moves along x from frame 18 on.
  const auto part_motion = [](int k) { return Translated({0.01 * std::max(0, k - 18), 0.0, 0.0}); };
  const int first_part_id = static_cast<int>(background.size() + drawer.size());
  RigidBodyTracker tracker;
  bool split = false;
  for (int k = 0; k < 30; ++k) {
    std::vector<TrackedFeature> features = Features(background, {drawer}, {drawer_motion(k)});
    if (k >= 12)
      for (size_t i = 0; i < part.size(); ++i)
        features.push_back({first_part_id + static_cast<int>(i),
                            {0, 0},
                            part_motion(k) * (i < 8 ? drawer_motion(k) * part[i] : part[i]),
                            true,
                            k - 12});
    tracker.Update(k / kFrameRate, features);
    if (k == 17) {
      int with_drawer = 0, with_environment = 0;
      for (size_t i = 0; i < part.size(); ++i) {
        const int body = tracker.BodyOfFeature(first_part_id + static_cast<int>(i));
        with_drawer += body == 1;
        with_environment += body == 0;
      }
      split = with_drawer == 8 && with_environment == 8;
    }
  }
  ASSERT_TRUE(split) << "the part's features did not split between the drawer and the environment";
  ASSERT_EQ(tracker.bodies().size(), 3u);
  for (size_t i = 0; i < part.size(); ++i)
    EXPECT_EQ(tracker.BodyOfFeature(first_part_id + static_cast<int>(i)), 2) << "feature " << i;
}

// Two bodies that move by one rigid motion over the window are one part found twice; two that
// move apart are not.
TEST(RigidBodyTrackerTest, TwoBodiesMoveAsOneOnlyWhileTheirFeaturesFollowOneMotion) {
  const auto run = [](double second_speed) {
    common::SplitMix64 rng(17);
    const std::vector<Eigen::Vector3d> background = Cloud(rng, 300, {0, 0, 1.5}, {1.5, 1.0, 0.05});
    const std::vector<Eigen::Vector3d> first = Cloud(rng, 20, {-0.2, 0.0, 1.0}, {0.2, 0.2, 0.05});
    const std::vector<Eigen::Vector3d> second = Cloud(rng, 20, {0.2, 0.0, 1.0}, {0.2, 0.2, 0.05});
    // The first moves from frame 2 at 15 cm/s, the second from frame 12 along the same line
    // as fast (or half as fast).
    const auto first_motion = [](int k) {
      return Translated({0.005 * std::max(0, k - 2), 0.0, 0.0});
    };
    const auto second_motion = [second_speed](int k) {
      return Translated({second_speed * 0.005 * std::max(0, k - 12), 0.0, 0.0});
    };
    RigidBodyTracker tracker;
    for (int k = 0; k < 40; ++k) {
      tracker.Update(k / kFrameRate,
                     Features(background, {first, second}, {first_motion(k), second_motion(k)}));
    }
    EXPECT_EQ(tracker.bodies().size(), 3u);
    return tracker.bodies().size() == 3u && tracker.MoveAsOne(1, 2);
  };
  EXPECT_TRUE(run(1.0));
  EXPECT_FALSE(run(0.5));
}

TEST(RigidBodyTrackerTest, RebuiltPosesLeaveOutWhereItsFeaturesWereNotYetOnThePart) {
  // Some of a part's features were on the wall behind it at first (corners that slid onto the
  // part's edge, depths of the background), while most of its own had no depth yet: the poses
  // rebuilt for the part before it was found must not follow the first back to the wall.
  common::SplitMix64 rng(3);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 100, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> part = Cloud(rng, 30, {0.1, 0.0, 1.0}, {0.3, 0.2, 0.05});
  const std::vector<Eigen::Vector3d> slid = Cloud(rng, 12, {0.1, 0.0, 1.0}, {0.3, 0.2, 0.05});
  // Where each slid feature was before, on the wall: no common motion takes them onto the part.
  const std::vector<Eigen::Vector3d> wall = Cloud(rng, 12, {0.1, 0.0, 1.5}, {0.6, 0.4, 0.05});
  constexpr int kOnThePartFrom = 6, kMovingFrom = 8;
  const auto motion = [](int k) {
    return Translated({0.0, 0.0, -0.01 * std::max(0, k - kMovingFrom)});
  };
  const int first_part_id = static_cast<int>(background.size());
  const int first_slid_id = first_part_id + static_cast<int>(part.size());
  RigidBodyTracker tracker;
  for (int k = 0; k < 14; ++k) {
    std::vector<TrackedFeature> features = Features(background, {part}, {motion(k)});
    // Two thirds of the part's own features get their depth only when the slid ones arrive.
    for (size_t i = 0; i < part.size(); ++i)
      if (k < kOnThePartFrom && i % 3 != 0) features[first_part_id + i].has_depth = false;
    for (size_t i = 0; i < slid.size(); ++i) {
      const Eigen::Vector3d p = k < kOnThePartFrom ? wall[i] : motion(k) * slid[i];
      features.push_back({first_slid_id + static_cast<int>(i), {0, 0}, p, true, k});
    }
    tracker.Update(k / kFrameRate, features);
  }
  ASSERT_EQ(tracker.bodies().size(), 2u);
  const double created = tracker.bodies()[1].created_time;
  const Eigen::Isometry3d X_CB_now = tracker.bodies()[1].X_CB;
  int rebuilt = 0;
  for (const auto& [time, X_CB] : tracker.RecentPoses(1)) {
    const int k = static_cast<int>(std::lround(time * kFrameRate));
    // The body moved as the part did from that frame to now.
    const Eigen::Isometry3d truth = motion(13) * motion(k).inverse();
    const Eigen::Isometry3d estimated = X_CB_now * X_CB.inverse();
    EXPECT_LT((estimated.translation() - truth.translation()).norm(), 0.002) << "frame " << k;
    rebuilt += time < created;
  }
  EXPECT_GT(rebuilt, 0);
}

// A door leaf seen along its free edge: its features lie in a thin vertical strip, so their
// points hardly tell its turn about the (vertical) hinge from a sideways slide. Their surface
// normals turn with the leaf, and with them the body turns as the leaf does.
double TurnErrorOfALeafSeenAlongItsEdge(bool with_normals) {
  common::SplitMix64 rng(11);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 100, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> strip = Cloud(rng, 20, {0.3, 0.0, 1.0}, {0.03, 0.6, 0.002});
  const Eigen::Vector3d hinge(0.0, 0.0, 1.0);  // The strip is 0.3 m from the hinge line.
  constexpr double kTurnPerFrame = 0.02;
  constexpr double kPositionNoise = 0.003, kNormalNoise = 0.03;
  const auto motion = [&](int k) {
    Eigen::Isometry3d X = Translated(hinge);
    X.rotate(Eigen::AngleAxisd(kTurnPerFrame * std::max(0, k - 2), Eigen::Vector3d::UnitY()));
    return X * Translated(-hinge);
  };
  const auto noise = [&rng](double sigma) {
    const double x = common::StandardNormal(rng), y = common::StandardNormal(rng),
                 z = common::StandardNormal(rng);
    return Eigen::Vector3d(sigma * x, sigma * y, sigma * z);
  };
  RigidBodyTracker tracker;
  constexpr int kFrames = 40;
  for (int k = 0; k < kFrames; ++k) {
    std::vector<TrackedFeature> features = Features(background, {strip}, {motion(k)});
    for (TrackedFeature& f : features) {
      const bool on_strip = f.id >= static_cast<int>(background.size());
      if (on_strip) f.p_CF += noise(kPositionNoise);
      f.has_normal = with_normals;
      const Eigen::Matrix3d R = on_strip ? Eigen::Matrix3d(motion(k).linear())
                                         : Eigen::Matrix3d(Eigen::Matrix3d::Identity());
      f.n_CF = (R * Eigen::Vector3d(0, 0, -1) + noise(kNormalNoise)).normalized();
      f.normal_sigma = kNormalNoise;
    }
    tracker.Update(k / kFrameRate, features);
  }
  EXPECT_GE(tracker.bodies().size(), 2u);
  if (tracker.bodies().size() < 2) return M_PI;
  // The turn the body tracked from where it was found to now, against the leaf's.
  const double found = tracker.bodies()[1].created_time;
  std::optional<std::pair<double, Eigen::Isometry3d>> start;
  for (const auto& pose : tracker.RecentPoses(1))
    if (!start && pose.first >= found - 1e-9) start = pose;
  const int first = static_cast<int>(std::lround(start->first * kFrameRate));
  const Eigen::Matrix3d turned =
      tracker.bodies()[1].X_CB.linear() * start->second.linear().transpose();
  const Eigen::Matrix3d truth = motion(kFrames - 1).linear() * motion(first).linear().transpose();
  return Eigen::AngleAxisd(turned * truth.transpose()).angle();
}

TEST(RigidBodyTrackerTest, NormalsGiveTheTurnOfAPartSeenAlongOneEdge) {
  const double with_normals = TurnErrorOfALeafSeenAlongItsEdge(true);
  const double without = TurnErrorOfALeafSeenAlongItsEdge(false);
  std::printf("turn error over 0.68 rad tracked: %.4f rad with normals, %.4f rad without\n",
              with_normals, without);
  EXPECT_LT(with_normals, 0.02);
  EXPECT_GT(without, 2.0 * with_normals);
}

TEST(RigidBodyTrackerTest, RebuiltPosesReachBackBeyondTheJudgingWindow) {
  // The judging window (history_frames) is short, the part found a few frames after it started
  // moving; the rebuild reaches back rebuild_frames, to the part's rest.
  common::SplitMix64 rng(13);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 100, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> part = Cloud(rng, 30, {0.1, 0.0, 1.0}, {0.3, 0.2, 0.05});
  constexpr int kMovingFrom = 12;
  const auto motion = [](int k) {
    return Translated({0.0, 0.0, -0.004 * std::max(0, k - kMovingFrom)});
  };
  RigidBodyTrackerOptions options;
  options.history_frames = 6;
  options.frames_to_assign = 2;
  options.rebuild_frames = 30;
  RigidBodyTracker tracker(options);
  int k = 0;
  for (; tracker.bodies().size() < 2 && k < 40; ++k)
    tracker.Update(k / kFrameRate, Features(background, {part}, {motion(k)}));
  ASSERT_EQ(tracker.bodies().size(), 2u);
  const std::vector<std::pair<double, Eigen::Isometry3d>> poses = tracker.RecentPoses(1);
  EXPECT_GT(poses.size(), static_cast<size_t>(options.history_frames));
  // The oldest rebuilt pose is at rest: the part moved from it as it did from its rest.
  const Eigen::Isometry3d moved = poses.back().second * poses.front().second.inverse();
  EXPECT_NEAR(moved.translation().z(), motion(k - 1).translation().z(), 0.002);
  EXPECT_LT(poses.front().first, kMovingFrom / kFrameRate);
}

TEST(RigidBodyTrackerTest, MergeMovesEveryFeatureToTheKeptBodyWhereItIsNow) {
  common::SplitMix64 rng(5);
  const std::vector<Eigen::Vector3d> background = Cloud(rng, 100, {0, 0, 1.5}, {1.5, 1.0, 0.05});
  const std::vector<Eigen::Vector3d> part = Cloud(rng, 30, {0.1, 0.0, 1.0}, {0.3, 0.2, 0.05});
  const auto motion = [](int k) { return Translated({0.0, 0.0, -0.01 * std::max(0, k - 2)}); };
  RigidBodyTracker tracker;
  for (int k = 0; k < 12; ++k)
    tracker.Update(k / kFrameRate, Features(background, {part}, {motion(k)}));
  ASSERT_EQ(tracker.bodies().size(), 2u);
  const std::vector<int> moved = tracker.bodies()[1].feature_ids;
  ASSERT_FALSE(moved.empty());
  EXPECT_THROW(tracker.Merge(0, 1), std::invalid_argument);
  EXPECT_THROW(tracker.Merge(1, 1), std::invalid_argument);
  EXPECT_THROW(tracker.Merge(2, 0), std::invalid_argument);
  EXPECT_FALSE(tracker.Merged(1));
  tracker.Merge(1, 0);
  EXPECT_TRUE(tracker.Merged(1));
  EXPECT_FALSE(tracker.Merged(0));
  EXPECT_THROW(tracker.Merged(2), std::invalid_argument);
  EXPECT_TRUE(tracker.bodies()[1].feature_ids.empty());
  for (const int id : moved) EXPECT_EQ(tracker.BodyOfFeature(id), 0);
  // Each merged feature sits in the environment where it is now: with the part still (the same
  // frame again), the environment stays put and keeps all of them as inliers.
  tracker.Update(12 / kFrameRate, Features(background, {part}, {motion(11)}));
  EXPECT_TRUE(tracker.bodies()[0].X_CB.isApprox(Eigen::Isometry3d::Identity(), 1e-6));
  EXPECT_EQ(tracker.bodies()[0].feature_ids.size(), background.size() + part.size());
  // The merged body takes nothing again, even where its motion model fits exactly: the part
  // moving on as before leaves the environment for a new body.
  for (int k = 13; k < 30; ++k)
    tracker.Update(k / kFrameRate, Features(background, {part}, {motion(k - 1)}));
  EXPECT_TRUE(tracker.bodies()[1].feature_ids.empty());
  ASSERT_EQ(tracker.bodies().size(), 3u);
  for (const int id : moved) EXPECT_EQ(tracker.BodyOfFeature(id), 2);
}

TEST(RigidBodyTrackerTest, FindsAndTracksAPulledDrawer) {
  ExpectPartFound(Intrinsics(320, 240), false, DrawerFront({0.05, 0.05, 1.0}, {0.2, 0.1, -1.0}),
                  0.005, 1.0);
}

TEST(RigidBodyTrackerTest, FindsAndTracksAPulledDrawerWithDepthNoise) {
  ExpectPartFound(Intrinsics(320, 240), true, DrawerFront({0.05, 0.05, 1.0}, {0.2, 0.1, -1.0}),
                  0.01, 2.0);
}

// The door at full resolution: its leaf turns and foreshortens, and at 320 x 240 the features'
// sub-pixel slide on it alone costs about a degree.
TEST(RigidBodyTrackerTest, FindsAndTracksAnOpeningDoor) {
  ExpectPartFound(Intrinsics(640, 480), false, Door(), 0.005, 1.0);
}

TEST(RigidBodyTrackerTest, FindsAndTracksAnOpeningDoorWithDepthNoise) {
  ExpectPartFound(Intrinsics(640, 480), true, Door(), 0.01, 2.0);
}

// A door 2.3 m away seen at 320 x 240: its features' depths come in disparity steps of some
// 1.3 cm, and the few features on its leaf leave its turn uncertain by degrees (9° here). The
// leaf's depth pixels, hundreds of them, pin it (under 3°).
TEST(SurfaceAlignmentTest, TheSurfaceOfAFarDoorCutsTheErrorOfItsTurn) {
  const Eigen::Vector3d size(0.5, 0.6, 0.025);
  const SceneBox door{
      size, Look(sensors::RenderMesh::kWoodGrain, 0.15f, {0.8f, 0.9f, 1.0f}), [=](int k) {
        const double s = std::clamp(k - 3, 0, 40) / 40.0;
        Eigen::Isometry3d X_CH = Translated({-0.3, 0.0, 2.3});
        X_CH.linear() =
            Eigen::AngleAxisd(40.0 * kPi / 180.0 * s, Eigen::Vector3d::UnitY()).toRotationMatrix();
        return X_CH * Translated({size.x() / 2, 0.0, 0.0});
      }};
  SceneBox wall = Background();
  wall.size = {3.0, 2.0, 0.02};
  wall.X_CM = [](int) { return Translated({0.0, 0.0, 2.6}); };
  MotionError errors[2];
  for (const bool surfaces : {false, true}) {
    SyntheticScene scene(Intrinsics(320, 240), {wall, door}, true);
    const RunResult run = RunBothLevels(
        scene, 46, [](int) { return false; }, surfaces);
    ASSERT_GE(run.bodies.back().size(), 2u);
    errors[surfaces] = CompareMotion(run, scene.box(1), 1);
    EXPECT_GT(errors[surfaces].frames_compared, 25);
    std::printf("surfaces %d: worst motion error %.2f mm, %.2f deg over %d frames\n", surfaces,
                errors[surfaces].position_m * 1e3, errors[surfaces].rotation_deg,
                errors[surfaces].frames_compared);
  }
  EXPECT_LT(errors[1].rotation_deg, 0.5 * errors[0].rotation_deg);
  EXPECT_LT(errors[1].position_m, errors[0].position_m);
}

TEST(SurfaceAlignmentTest, TakesASurfaceOnlyForAMovingBodyWithEnoughFeaturesAndRejectsBadOptions) {
  SurfaceAlignmentOptions bad;
  bad.min_points = bad.max_points + 1;
  EXPECT_THROW(SurfaceAlignment(Intrinsics(320, 240), bad, {}), std::invalid_argument);
  bad = {};
  bad.sigma_scale = 0.0;
  EXPECT_THROW(SurfaceAlignment(Intrinsics(320, 240), bad, {}), std::invalid_argument);

  const common::CameraIntrinsics k = Intrinsics(320, 240);
  SyntheticScene scene(k, {Background(), DrawerFront({0.05, 0.05, 1.0}, {0.2, 0.1, -1.0})}, false);
  FeatureTracker tracker(k);
  RigidBodyTrackerOptions options;
  options.focal_length_px = k.fx;
  RigidBodyTracker bodies(options);
  SurfaceAlignment alignment(k, {}, options);
  int first_surface_frame = -1, first_body_frame = -1;
  for (int f = 0; f < 20; ++f) {
    const common::RgbdFrame view = scene.View(f);
    const std::vector<TrackedFeature>& features = tracker.Track(view);
    alignment.SetFrame(view, nullptr);
    bodies.Update(view.time, features, &alignment);
    alignment.TakeSurfaces(bodies, features);
    // The environment never gets a surface: it is not aligned.
    EXPECT_EQ(alignment.SurfacePoints(0), 0);
    if (first_body_frame < 0 && bodies.bodies().size() > 1) first_body_frame = f;
    if (first_surface_frame < 0 && alignment.SurfacePoints(1) > 0) first_surface_frame = f;
  }
  ASSERT_GE(first_body_frame, 0);
  EXPECT_EQ(first_surface_frame, first_body_frame);
  EXPECT_GE(alignment.SurfacePoints(1), SurfaceAlignmentOptions{}.min_points);
  EXPECT_LE(alignment.SurfacePoints(1), SurfaceAlignmentOptions{}.max_points);
  // Without a depth image nothing is taken or aligned.
  SurfaceAlignment empty(k, {}, options);
  empty.TakeSurfaces(bodies, tracker.features());
  EXPECT_EQ(empty.SurfacePoints(1), 0);
  Matrix6d A = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  empty.Accumulate(1, bodies.bodies()[1].X_CB, {}, &A, &g);
  EXPECT_EQ(A.norm(), 0.0);
}

TEST(RigidBodyTrackerTest, TwoIndependentlyMovingPartsGiveTwoBodies) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  SceneBox left = DrawerFront({-0.3, 0.0, 1.0}, {0.0, 0.0, -1.0}, 3, 40);
  SceneBox right = DrawerFront({0.3, 0.05, 1.1}, {0.0, -0.5, -1.0}, 8, 30);
  SyntheticScene scene(k, {Background(), left, right}, true);
  const RunResult run = RunBothLevels(scene, 45);
  ASSERT_EQ(run.bodies.back().size(), 3u);
  // Each body follows one of the parts: match by where the body is now.
  for (int id = 1; id <= 2; ++id) {
    const Eigen::Vector3d p = run.bodies.back()[id].X_CB.translation();
    const int box = (p - scene.box(1).X_CM(44).translation()).norm() <
                            (p - scene.box(2).X_CM(44).translation()).norm()
                        ? 1
                        : 2;
    const MotionError error = CompareMotion(run, scene.box(box), id);
    EXPECT_LT(error.position_m, 0.01) << "body " << id;
    EXPECT_LT(error.rotation_deg, 2.0) << "body " << id;
  }
}

TEST(RigidBodyTrackerTest, IsDeterministic) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  std::vector<RunResult> runs;
  for (int i = 0; i < 2; ++i) {
    SyntheticScene scene(k, {Background(), DrawerFront({0.05, 0.05, 1.0}, {0.2, 0.1, -1.0}, 2, 12)},
                         true);
    runs.push_back(RunBothLevels(scene, 14));
  }
  ASSERT_GE(runs[0].bodies.back().size(), 2u);
  for (size_t frame = 0; frame < runs[0].bodies.size(); ++frame) {
    ASSERT_EQ(runs[0].bodies[frame].size(), runs[1].bodies[frame].size());
    for (size_t b = 0; b < runs[0].bodies[frame].size(); ++b) {
      const RigidBodyEstimate& x = runs[0].bodies[frame][b];
      const RigidBodyEstimate& y = runs[1].bodies[frame][b];
      EXPECT_TRUE(x.X_CB.matrix() == y.X_CB.matrix());
      EXPECT_TRUE(x.covariance == y.covariance);
      EXPECT_TRUE(x.velocity == y.velocity);
      EXPECT_EQ(x.feature_ids, y.feature_ids);
    }
  }
}

TEST(RigidBodyTrackerTest, AllNanDepthFramesKeepTheBodiesPredicting) {
  const common::CameraIntrinsics k = Intrinsics(320, 240);
  SyntheticScene scene(k, {Background(), DrawerFront({0.05, 0.05, 1.0}, {0.2, 0.1, -1.0})}, false);
  const RunResult run =
      RunBothLevels(scene, 40, [](int frame) { return frame >= 20 && frame < 25; });
  for (const auto& frame : run.bodies) ASSERT_TRUE(AllFinite(frame));
  ASSERT_GE(run.bodies[19].size(), 2u);
  // Without depth no feature supports any body, but the drawer keeps moving at its velocity.
  for (int frame = 20; frame < 25; ++frame) {
    EXPECT_TRUE(run.bodies[frame][1].feature_ids.empty());
    EXPECT_GT(
        (run.bodies[frame][1].X_CB.translation() - run.bodies[frame - 1][1].X_CB.translation())
            .norm(),
        0.002);
  }
  // With depth back, the same two bodies carry on.
  EXPECT_EQ(run.bodies.back().size(), 2u);
  EXPECT_GE(run.bodies.back()[1].feature_ids.size(), 10u);
  const MotionError error = CompareMotion(run, scene.box(1), 1);
  EXPECT_LT(error.position_m, 0.02);
}

}  // namespace
}  // namespace ipsim::estimator
