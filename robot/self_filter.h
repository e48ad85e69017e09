#pragma once

/// @file
/// The robot's self-filter: which pixels of an RGB-D frame show the robot itself, found by
/// rendering the arm's model at its measured joint angles (and a box around the hand) from the
/// calibrated camera, as a lab robot does with its URDF and encoders. The estimator ignores those
/// pixels, so that the moving arm is not mistaken for a part of the object.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "robot/backend.h"
#include "world/articulated_object.h"

namespace ipsim::robot {

/// How generous the self-filter is.
struct SelfFilterOptions {
  /// A pixel whose measured depth is within this of the rendered robot's, or behind it, shows the
  /// robot (the model is not exact, and the depth is noisy), metres.
  double depth_margin_m = 0.04;
  /// The mask grows by this many pixels: corners on the robot's silhouette are junctions with
  /// the background that slide as the arm moves.
  int dilate_px = 6;
  /// The box standing in for the soft hand, whose finger curl the arm state does not hold: edge
  /// lengths in the hand frame H and its centre in H, metres.
  Eigen::Vector3d hand_box_size = Eigen::Vector3d(0.12, 0.22, 0.08);
  Eigen::Vector3d hand_box_center_H = Eigen::Vector3d(0.0, 0.0, 0.0);
};

/// Renders the arm `arm` (its root link at arm.X_WR, the arm's base in W) and the hand box on
/// its link `flange_link` at X_FH, from `camera`.
class RobotSelfFilter {
 public:
  /// Throws std::invalid_argument if `flange_link` is not a link of `arm`, and what the renderer
  /// throws for impossible intrinsics.
  RobotSelfFilter(const world::ArticulatedObject& arm, const std::string& flange_link,
                  const common::Pose& X_FH, const common::CameraCalibration& camera,
                  SelfFilterOptions options = {});
  ~RobotSelfFilter();
  RobotSelfFilter(const RobotSelfFilter&) = delete;
  RobotSelfFilter& operator=(const RobotSelfFilter&) = delete;

  /// The mask of `frame` (1: the robot, 0: the rest), width * height, row-major, top row first,
  /// with the arm's movable joints at `q` (declaration order). Throws std::invalid_argument if q
  /// or the frame does not fit the arm or the camera.
  std::vector<std::uint8_t> Mask(const Eigen::VectorXd& q, const common::RgbdFrame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::robot
