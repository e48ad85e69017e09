#pragma once

/// @file
/// A static pinhole camera as every layer sees it: its intrinsics and its calibration (intrinsics
/// and pose in the world).

#include <Eigen/Core>

#include "common/name_value.h"
#include "common/pose.h"

namespace ipsim::common {

/// Pinhole intrinsics of a camera in the computer-vision camera frame C (x right, y down, z
/// forward, origin at the optical centre). Pixel (u, v) is column u, row v counted from the top
/// left; pixel centres sit at integer coordinates, so pixel (u, v) covers [u-0.5, u+0.5] x
/// [v-0.5, v+0.5]. The defaults are the usual Kinect-like VGA camera.
struct CameraIntrinsics {
  int width = 640;    ///< Pixels.
  int height = 480;   ///< Pixels.
  double fx = 525.0;  ///< Focal length along x, pixels.
  double fy = 525.0;  ///< Focal length along y, pixels.
  double cx = 319.5;  ///< Principal point column, pixels.
  double cy = 239.5;  ///< Principal point row, pixels.
  double near = 0.1;  ///< Closest depth that returns, metres.
  double far = 10.0;  ///< Farthest depth that returns, metres.

  /// The pixel coordinates (u, v) of the point p_C (in C, metres) = (fx x/z + cx, fy y/z + cy).
  /// Requires p_C.z() > 0.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const {
    return {fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy};
  }

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("width", &width).Unit("px").InRange(1, 8192).Doc("Image columns."));
    a->Visit(Field("height", &height).Unit("px").InRange(1, 8192).Doc("Image rows."));
    a->Visit(Field("fx", &fx).Unit("px").Positive().Doc("Focal length along x."));
    a->Visit(Field("fy", &fy).Unit("px").Positive().Doc("Focal length along y."));
    a->Visit(Field("cx", &cx).Unit("px").Doc("Principal point column."));
    a->Visit(Field("cy", &cy).Unit("px").Doc("Principal point row."));
    a->Visit(Field("near", &near).Unit("m").Positive().Doc("Closest depth that returns."));
    a->Visit(Field("far", &far).Unit("m").Positive().Doc("Farthest depth that returns."));
    a->Check(
        "near", [this] { return near < far; }, "must lie below far");
  }
};

/// What a consumer of RGB-D frames needs to know about the (static) camera that took them.
struct CameraCalibration {
  CameraIntrinsics intrinsics;
  /// The camera frame C in the world W: X_WC * p_C is the world position of a point p_C given
  /// in C (x right, y down, z forward).
  Pose X_WC;
};

/// The pose X_WC of a camera at p_WC looking at p_WT with the world's z up in the image: the
/// computer-vision frame C (x right, y down, z forward). p_WT must not lie straight above or
/// below p_WC.
inline Pose LookAt(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_WT) {
  const Eigen::Vector3d z = (p_WT - p_WC).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Pose X_WC;
  X_WC.R.col(0) = x;
  X_WC.R.col(1) = z.cross(x);
  X_WC.R.col(2) = z;
  X_WC.p = p_WC;
  return X_WC;
}

}  // namespace ipsim::common
