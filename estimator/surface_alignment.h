#pragma once

/// @file
/// Dense depth evidence for the rigid-body level: each moving body's surface, taken from the
/// depth image around its features when the body is found, is aligned point-to-plane with every
/// later depth image. A far part carries few features whose depths come in disparity steps; the
/// hundreds of depth pixels of its surface pin its pose where those few cannot.

#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/camera.h"
#include "common/name_value.h"
#include "common/rgbd_frame.h"
#include "estimator/feature_tracker.h"
#include "estimator/rigid_body_tracker.h"

namespace ipsim::estimator {

/// Parameters of SurfaceAlignment. Distances in metres.
struct SurfaceAlignmentOptions {
  /// Whether moving bodies are aligned with the depth images at all.
  bool enabled = true;
  /// A body's surface is the depth pixels within this many pixels (at a 640-pixel-wide image;
  /// scaled with the width) of its supporting features, every pixel_stride-th along a row and a
  /// column, ...
  int window_radius_px = 10;
  int pixel_stride = 2;
  /// ... whose depth lies within this of the feature's: the patch around a feature on the part's
  /// front, not the cabinet behind its edge.
  double depth_tolerance_m = 0.02;
  /// At most this many surface points per body, spread evenly over those found.
  int max_points = 600;
  /// Fewest surface points for a body to be aligned at all.
  int min_points = 40;
  /// A point's residual along its normal has the depth noise's axial standard deviation at its
  /// depth (RigidBodyTrackerOptions' measurement noise), times this: neighbouring pixels of a
  /// structured-light camera share their disparity errors, so the points are not independent.
  double sigma_scale = 1.4;
  /// The surface is taken once the body has this many supporting features.
  int min_features = 6;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("enabled", &enabled).Doc("Align moving bodies' surfaces with the depth."));
    a->Visit(Field("window_radius_px", &window_radius_px)
                 .AtLeast(1)
                 .Doc("Surface pixels lie this near a feature (at 640 pixels wide)."));
    a->Visit(Field("pixel_stride", &pixel_stride)
                 .AtLeast(1)
                 .Doc("Every this-many pixel of a window is a surface point."));
    a->Visit(Field("depth_tolerance_m", &depth_tolerance_m)
                 .Unit("m")
                 .Positive()
                 .Doc("A surface pixel's depth lies this near its feature's."));
    a->Visit(Field("max_points", &max_points).AtLeast(1).Doc("Most surface points per body."));
    a->Visit(
        Field("min_points", &min_points).AtLeast(6).Doc("Fewest surface points for alignment."));
    a->Visit(Field("sigma_scale", &sigma_scale)
                 .Positive()
                 .Doc("A point's noise is the axial depth noise times this."));
    a->Visit(Field("min_features", &min_features)
                 .AtLeast(3)
                 .Doc("Supporting features a body needs before its surface is taken."));
    a->Check(
        "min_points", [this] { return min_points <= max_points; }, "must not exceed max_points");
  }
};

/// The surfaces of the moving bodies and the depth image they are aligned with
/// (a PoseEvidence for RigidBodyTracker::Update).
///
/// Each frame: SetFrame with the new depth image before the tracker's update (which then adds
/// the point-to-plane residuals of each body's surface to its features' in the same
/// Gauss–Newton steps), and TakeSurfaces after it, which takes the surface of every body that
/// has none yet. A surface point p_B with normal n_B in its body B measures the pose X_CB through
/// the residual n·(q - X_CB p_B), q the depth point of the pixel that X_CB p_B falls on, n =
/// R_CB n_B. Points that fall outside the image, on a pixel without depth or of the robot, or
/// whose normal turned away from the camera, say nothing.
class SurfaceAlignment : public PoseEvidence {
 public:
  /// `noise` gives the axial depth noise (its measurement_sigma_* fields). Throws
  /// std::invalid_argument for options outside their domain.
  SurfaceAlignment(const common::CameraIntrinsics& camera, SurfaceAlignmentOptions options,
                   const RigidBodyTrackerOptions& noise);

  /// The depth image the next tracker update aligns with; `ignore` (optional, width * height)
  /// is nonzero on the robot's pixels. Both are copied.
  void SetFrame(const common::RgbdFrame& frame, const std::vector<std::uint8_t>* ignore);

  /// Takes, from the frame of SetFrame, the surface of each moving body that has none yet, has
  /// min_features supporting features and was not merged into another.
  void TakeSurfaces(const RigidBodyTracker& bodies, const std::vector<TrackedFeature>& features);

  /// The number of surface points of body `body_id` (0: none taken).
  int SurfacePoints(int body_id) const;

  void Accumulate(int body_id, const Eigen::Isometry3d& X_CB, const Stage& stage, Matrix6d* A,
                  Vector6d* g) const override;

 private:
  struct SurfacePoint {
    Eigen::Vector3d p_B, n_B;
  };
  /// The depth point at pixel (u, v) in C, if the pixel has a usable depth.
  bool DepthPoint(int u, int v, Eigen::Vector3d* q_C) const;
  /// The standard deviation of a residual at depth z.
  double Sigma(double z) const;

  common::CameraIntrinsics camera_;
  SurfaceAlignmentOptions options_;
  RigidBodyTrackerOptions noise_;
  std::vector<float> depth_m_;
  std::vector<std::uint8_t> ignore_;
  std::map<int, std::vector<SurfacePoint>> surfaces_;
};

}  // namespace ipsim::estimator
