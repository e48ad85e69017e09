#pragma once

/// @file
/// Level 1 of the estimator: point features tracked over the colour stream and lifted to 3-D
/// with the registered depth.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "common/camera.h"
#include "common/name_value.h"
#include "common/rgbd_frame.h"

namespace ipsim::estimator {

/// One tracked point feature in the current frame.
struct TrackedFeature {
  int id = -1;                    ///< Unique over the tracker's life; never reused.
  Eigen::Vector2f pixel{0, 0};    ///< (u, v), sub-pixel, pixel centres at integers.
  Eigen::Vector3d p_CF{0, 0, 0};  ///< Position in the camera frame C, metres; zeros without depth.
  bool has_depth = false;         ///< Whether p_CF is a measurement (valid, consistent depth).
  int age = 0;                    ///< Frames tracked since detection (0 in the detection frame).
  /// The surface's unit normal at the feature in C, towards the camera, fitted to the depth
  /// around it; zeros without one. It tells how the surface is turned where the points alone do
  /// not (features along one edge of a part say nothing of its turn about that edge).
  Eigen::Vector3d n_CF{0, 0, 0};
  bool has_normal = false;    ///< Whether n_CF is a measurement (has_depth, and a flat patch).
  double normal_sigma = 0.0;  ///< n_CF's standard deviation per axis from its fit, rad.
};

/// Parameters of FeatureTracker. The defaults suit 640x480 frames of a Kinect-like camera.
struct FeatureTrackerOptions {
  /// Most features tracked at once; new ones are detected up to this number.
  int max_features = 300;
  /// Re-detection runs when fewer than this fraction of max_features survive tracking (or when
  /// there are none): detection is the expensive step, so it is not repeated every frame.
  double redetect_fraction = 0.9;
  /// Shi–Tomasi: a corner's smaller structure-tensor eigenvalue must be at least this fraction
  /// of the frame's largest one.
  double quality_level = 0.01;
  /// Shi–Tomasi: smallest absolute eigenvalue (of the mean structure tensor of grey levels in
  /// [0, 1]) a corner needs, so that a frame without texture yields no features at all instead of
  /// the best of its noise.
  double min_corner_eigenvalue = 1e-4;
  /// New corners are detected only where the registered depth gives them a 3-D position (the
  /// criteria of depth_window_radius_px...): a corner without depth cannot serve the rigid-body
  /// level, and far textured walls would otherwise take most of the feature budget.
  bool detect_only_with_depth = true;
  /// Detection buckets: the image is split into bucket_columns x bucket_rows cells, and no cell
  /// holds more than bucket_capacity_factor times its even share of max_features, so that one
  /// strongly textured region cannot take every feature.
  int bucket_columns = 8;
  int bucket_rows = 6;
  double bucket_capacity_factor = 2.0;
  /// The image width that min_distance_px, block_size and lk_window_px are given for, pixels.
  /// Frames of another width scale the block and the window in proportion (to the nearest odd
  /// size), so that a 320x240 camera looks for corners of the same apparent size as a 640x480
  /// one, and the smallest distance by the square root of the ratio, so that a part of a given
  /// apparent size gets half as many features at half the width instead of a quarter. (Scaled in
  /// proportion, the features packed along a moving silhouette at 320x240 are swept onto the part
  /// from the occluded background in numbers that found a duplicate body.) 0 uses them as given.
  int reference_width_px = 640;
  /// Smallest distance between two features, pixels; also how far from existing features new
  /// ones are detected.
  double min_distance_px = 8.0;
  /// Features kept, beyond max_features and outside the buckets' caps, where the depth has
  /// changed lately: a part that moves shows there first, however small it looks, and the static
  /// scene cannot take its share. 0 turns this off.
  int motion_features = 100;
  /// A pixel has changed once its depth differs from the reference's by more than the larger
  /// of motion_depth_change_m and motion_depth_change_per_m2 z², m. The quadratic part keeps a
  /// far surface's depth noise (a structured-light camera's disparity steps, some 1.6 cm at
  /// 2.2 m) from changing a quarter of the image in every frame, where the motion features then
  /// go to noise; 0.005 does. Off (0) by default, as is motion_reference_age_s: together they
  /// found a door at 2.2 m that is otherwise missed, but added a spurious body from silhouette
  /// features on the shipped door and cabinet views (docs/estimator.md).
  double motion_depth_change_m = 0.01;
  double motion_depth_change_per_m2 = 0.0;
  /// The reference depth is that of a frame between this and twice this long ago, seconds, so
  /// that only what moves now counts: a part that moved before and rests (a drawer pulled out
  /// before the door below it swings) would otherwise keep the motion features' share on
  /// itself. 0: the first frame's depth throughout.
  double motion_reference_age_s = 0.0;
  /// Shi–Tomasi averaging block, pixels (odd).
  int block_size = 5;
  /// Lucas–Kanade window edge, pixels (odd).
  int lk_window_px = 21;
  /// Pyramid levels above the full-resolution image (0: none).
  int pyramid_levels = 3;
  /// Lucas–Kanade iterations per level and the step (pixels) below which it stops.
  int lk_max_iterations = 30;
  double lk_epsilon_px = 0.01;
  /// Lucas–Kanade gives up on a point whose window has less texture than this (OpenCV's
  /// minEigThreshold, the smaller eigenvalue of the spatial gradient matrix over window area).
  double lk_min_eigenvalue = 1e-4;
  /// A feature tracked forward and back must land within this distance of where it started,
  /// pixels, or it is dropped (Kalal, Mikolajczyk, Matas, "Forward-backward error", ICPR 2010).
  double forward_backward_threshold_px = 1.0;
  /// Features closer than this to the image border are dropped, pixels.
  double border_px = 3.0;
  /// Depth comes from the valid depths within this radius of the pixel (a square window), at
  /// most 7: their median, or the plane through them (depth_from_plane).
  int depth_window_radius_px = 2;
  /// The depth counts only if at least this fraction of the window is valid...
  double depth_min_valid_fraction = 0.4;
  /// ...and if at least depth_min_consistent_fraction of the valid depths lie within this of the
  /// median, metres: a window straddling a depth discontinuity has no single depth.
  double depth_consistency_m = 0.03;
  double depth_min_consistent_fraction = 0.8;
  /// Whether the depth is that of a plane fitted to the window's consistent depths, at the
  /// feature's sub-pixel place, and consistency is judged against that plane. A median holds a
  /// surface seen square-on, but on one seen at a slant (a door turning away, a front seen from
  /// high above) the window spans more depth than depth_consistency_m and the feature loses its
  /// depth; and a camera whose depth comes in disparity steps moves a median by whole steps where
  /// the plane moves smoothly. Off by default: on the shipped door and drawer views it delayed
  /// the door's segmentation and worsened the drawer's configuration (docs/estimator.md).
  bool depth_from_plane = false;
  /// ...up to this angle between the plane's normal and the line of sight, radians: nearer
  /// grazing, a structured-light camera's depth is too poor to lift a feature.
  double depth_plane_max_slant_rad = 1.31;
  /// The surface normal is fitted to the depth within this radius of the pixel (a square window,
  /// at reference_width_px; 0: no normals), over the pixels within depth_consistency_m of the
  /// feature's depth, which must be at least depth_min_consistent_fraction of the window...
  int normal_window_radius_px = 6;
  /// ...and flat: the patch's thickness along the normal (the smallest principal deviation, the
  /// depth noise mostly) at most this fraction of its extent across (the middle one). The
  /// normal's standard deviation is the thickness over the extent and the square root of the
  /// patch's independent samples (a ninth of its pixels: neighbouring depths share their
  /// errors), at least normal_min_sigma_rad.
  double normal_max_flatness = 0.6;
  double normal_min_sigma_rad = 0.02;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("max_features", &max_features).AtLeast(1).Doc("Most features tracked at once."));
    a->Visit(Field("redetect_fraction", &redetect_fraction)
                 .InRange(0.0, 1.0)
                 .Doc("Re-detection runs when fewer than this fraction of max_features survive."));
    a->Visit(Field("quality_level", &quality_level)
                 .Positive()
                 .Doc("Shi-Tomasi: a corner's eigenvalue relative to the frame's largest."));
    a->Visit(Field("min_corner_eigenvalue", &min_corner_eigenvalue)
                 .NonNegative()
                 .Doc("Shi-Tomasi: smallest absolute eigenvalue (grey levels in [0, 1])."));
    a->Visit(Field("detect_only_with_depth", &detect_only_with_depth)
                 .Doc("Detect new corners only where the depth gives them a 3-D position."));
    a->Visit(Field("bucket_columns", &bucket_columns).AtLeast(1).Doc("Detection buckets across."));
    a->Visit(Field("bucket_rows", &bucket_rows).AtLeast(1).Doc("Detection buckets down."));
    a->Visit(Field("bucket_capacity_factor", &bucket_capacity_factor)
                 .Positive()
                 .Doc("A bucket holds at most this many times its even share of max_features."));
    a->Visit(Field("reference_width_px", &reference_width_px)
                 .NonNegative()
                 .Doc("Image width the pixel sizes below are given for; other widths scale them "
                      "(0: as given)."));
    a->Visit(Field("min_distance_px", &min_distance_px)
                 .Unit("px")
                 .NonNegative()
                 .Doc("Smallest distance between two features."));
    a->Visit(Field("motion_features", &motion_features)
                 .AtLeast(0)
                 .Doc("Extra features kept where the depth has changed lately; 0 turns this "
                      "off."));
    a->Visit(Field("motion_depth_change_m", &motion_depth_change_m)
                 .Unit("m")
                 .Positive()
                 .Doc("Depth change from the first frame that marks a pixel as changed."));
    a->Visit(Field("motion_depth_change_per_m2", &motion_depth_change_per_m2)
                 .Unit("1/m")
                 .NonNegative()
                 .Doc("... or, if larger, this times the depth squared (far surfaces' noise)."));
    a->Visit(Field("motion_reference_age_s", &motion_reference_age_s)
                 .Unit("s")
                 .NonNegative()
                 .Doc("Age (up to twice this) of the depth frame the change is taken against "
                      "(0: the first frame)."));
    a->Visit(Field("block_size", &block_size)
                 .Unit("px")
                 .AtLeast(1)
                 .Doc("Shi-Tomasi averaging block (odd)."));
    a->Visit(Field("lk_window_px", &lk_window_px)
                 .Unit("px")
                 .AtLeast(3)
                 .Doc("Lucas-Kanade window edge (odd)."));
    a->Visit(Field("pyramid_levels", &pyramid_levels)
                 .NonNegative()
                 .Doc("Pyramid levels above the full-resolution image."));
    a->Visit(Field("lk_max_iterations", &lk_max_iterations)
                 .AtLeast(1)
                 .Doc("Lucas-Kanade iterations per level."));
    a->Visit(Field("lk_epsilon_px", &lk_epsilon_px)
                 .Unit("px")
                 .Positive()
                 .Doc("Lucas-Kanade stops below this step."));
    a->Visit(
        Field("lk_min_eigenvalue", &lk_min_eigenvalue)
            .NonNegative()
            .Doc("Lucas-Kanade gives up on windows with less texture (OpenCV's minEigThreshold)."));
    a->Visit(Field("forward_backward_threshold_px", &forward_backward_threshold_px)
                 .Unit("px")
                 .Positive()
                 .Doc("Forward-backward tracking error above which a feature is dropped."));
    a->Visit(Field("border_px", &border_px)
                 .Unit("px")
                 .NonNegative()
                 .Doc("Features closer to the image border are dropped."));
    a->Visit(Field("depth_window_radius_px", &depth_window_radius_px)
                 .Unit("px")
                 .InRange(0, 7)
                 .Doc("A feature's depth comes from the valid depths within this radius."));
    a->Visit(Field("depth_min_valid_fraction", &depth_min_valid_fraction)
                 .InRange(0.0, 1.0)
                 .Doc("Fraction of the window that must hold valid depth."));
    a->Visit(Field("depth_consistency_m", &depth_consistency_m)
                 .Unit("m")
                 .Positive()
                 .Doc("Valid depths within this of the median count as consistent."));
    a->Visit(Field("depth_min_consistent_fraction", &depth_min_consistent_fraction)
                 .InRange(0.0, 1.0)
                 .Doc("Fraction of the valid depths that must be consistent."));
    a->Visit(Field("depth_from_plane", &depth_from_plane)
                 .Doc("Depth and consistency from a plane fitted to the window (slanted "
                      "surfaces, sub-step depth), not from the median alone."));
    a->Visit(Field("depth_plane_max_slant_rad", &depth_plane_max_slant_rad)
                 .Unit("rad")
                 .InRange(0.0, 1.5707963267948966)
                 .Doc("Steepest slant (normal against line of sight) of a plane that lifts a "
                      "feature."));
    a->Visit(Field("normal_window_radius_px", &normal_window_radius_px)
                 .Unit("px")
                 .NonNegative()
                 .Doc("Radius of the depth window a feature's surface normal is fitted to "
                      "(0: no normals)."));
    a->Visit(Field("normal_max_flatness", &normal_max_flatness)
                 .Positive()
                 .Doc("A normal's patch may be at most this thick along it, relative to its "
                      "extent."));
    a->Visit(Field("normal_min_sigma_rad", &normal_min_sigma_rad)
                 .Unit("rad")
                 .Positive()
                 .Doc("Floor of a surface normal's standard deviation."));
  }
};

/// Tracks Shi–Tomasi corners over the colour frames with pyramidal Lucas–Kanade and a
/// forward-backward check, and lifts each to 3-D with the registered depth.
///
/// Deterministic: the same frames give the same features, bit for bit. OpenCV's parallel
/// back-end would split corner detection and optical flow across threads whose reductions (the
/// maximum eigenvalue, the order of found corners) then depend on scheduling, and it would compete
/// with the testbed's own worker threads; the constructor therefore sets OpenCV's thread count to
/// one (process-wide OpenCV state, which is why it is done where the tracker is made).
class FeatureTracker {
 public:
  /// A tracker for frames of `camera`. Throws std::invalid_argument for impossible options
  /// (max_features < 1, even or tiny windows, negative thresholds) or a camera without pixels.
  explicit FeatureTracker(common::CameraIntrinsics camera, FeatureTrackerOptions options = {});
  ~FeatureTracker();
  /// Moves the tracker; a moved-from tracker may only be destroyed or assigned to.
  FeatureTracker(FeatureTracker&&) noexcept;
  /// Moves the tracker; a moved-from tracker may only be destroyed or assigned to.
  FeatureTracker& operator=(FeatureTracker&&) noexcept;
  FeatureTracker(const FeatureTracker&) = delete;
  FeatureTracker& operator=(const FeatureTracker&) = delete;

  /// Tracks into `frame` (converted to grey internally), lifts every feature to 3-D with the
  /// registered depth (median of valid depth in a small window; has_depth = false and p_CF zeros
  /// when there is no valid, consistent depth), drops lost features, and re-detects new ones in
  /// empty regions. Features keep their order of detection (ascending id). Throws
  /// std::invalid_argument if the frame's size differs from the camera's or it lacks pixels.
  /// `ignore` (optional, width * height) is nonzero where the pixel shows the robot itself (its
  /// self-filter): no feature comes from there.
  const std::vector<TrackedFeature>& Track(const common::RgbdFrame& frame,
                                           const std::vector<std::uint8_t>* ignore = nullptr);

  /// The features of the last tracked frame.
  const std::vector<TrackedFeature>& features() const;

  /// The camera the tracker was made for.
  const common::CameraIntrinsics& camera() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::estimator
