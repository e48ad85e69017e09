#include "robot/self_filter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sensors/rgbd_renderer.h"
#include "sensors/scene_meshes.h"

namespace ipsim::robot {

struct RobotSelfFilter::Impl {
  world::ArticulatedObject arm;
  int flange = -1;
  common::Pose X_FH;
  common::Pose X_HBox;
  common::Pose X_WC;
  SelfFilterOptions options;
  sensors::ObjectRenderScene arm_scene;
  std::unique_ptr<sensors::RgbdRenderer> renderer;
  std::vector<int> movable;
};

RobotSelfFilter::RobotSelfFilter(const world::ArticulatedObject& arm,
                                 const std::string& flange_link, const common::Pose& X_FH,
                                 const common::CameraCalibration& camera, SelfFilterOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.arm = arm;
  s.flange = arm.FindLink(flange_link);
  if (s.flange < 0) throw std::invalid_argument("self filter: no arm link '" + flange_link + "'");
  s.X_FH = X_FH;
  s.X_HBox.p = options.hand_box_center_H;
  s.X_WC = camera.X_WC;
  s.options = options;
  s.movable = arm.MovableJoints();
  s.arm_scene = sensors::MakeObjectRenderScene(arm);
  std::vector<sensors::RenderMesh> meshes = s.arm_scene.meshes;
  meshes.push_back(sensors::BoxMesh(options.hand_box_size));
  s.renderer = std::make_unique<sensors::RgbdRenderer>(camera.intrinsics);
  s.renderer->SetScene(meshes);
}

RobotSelfFilter::~RobotSelfFilter() = default;

std::vector<std::uint8_t> RobotSelfFilter::Mask(const Eigen::VectorXd& q,
                                                const common::RgbdFrame& frame) {
  Impl& s = *impl_;
  if (q.size() != static_cast<Eigen::Index>(s.movable.size()))
    throw std::invalid_argument("self filter: " + std::to_string(s.movable.size()) +
                                " joint angles needed, got " + std::to_string(q.size()));
  const common::CameraIntrinsics& intrinsics = s.renderer->intrinsics();
  if (frame.width != intrinsics.width || frame.height != intrinsics.height ||
      frame.depth_m.size() != static_cast<size_t>(frame.width) * frame.height)
    throw std::invalid_argument("self filter: the frame does not fit the camera");
  std::vector<double> q_joints(s.arm.joints.size(), 0.0);
  for (size_t k = 0; k < s.movable.size(); ++k)
    q_joints[s.movable[k]] = q[static_cast<Eigen::Index>(k)];
  const std::vector<common::Pose> X_WL = world::LinkPoses(s.arm, q_joints);
  std::vector<common::Pose> X_WM = s.arm_scene.MeshPoses(X_WL);
  X_WM.push_back(X_WL[s.flange] * s.X_FH * s.X_HBox);
  const common::RgbdFrame robot = s.renderer->Render(s.X_WC, X_WM);

  const int w = frame.width, h = frame.height;
  std::vector<std::uint8_t> seed(static_cast<size_t>(w) * h, 0);
  for (size_t i = 0; i < seed.size(); ++i) {
    const float z_robot = robot.depth_m[i];
    if (!std::isfinite(z_robot)) continue;
    const float z = frame.depth_m[i];
    // Something measured well in front of the robot's surface is not the robot (the object
    // occludes the arm there); anything else where the robot is drawn is taken as the robot.
    seed[i] = !(std::isfinite(z) && z < z_robot - s.options.depth_margin_m);
  }
  // Dilation by a square of radius r: a row pass, then a column pass (separable max filter).
  const int r = std::max(0, s.options.dilate_px);
  std::vector<std::uint8_t> rows(seed.size(), 0), mask(seed.size(), 0);
  for (int v = 0; v < h; ++v) {
    int last = -1000000;  // The latest robot column at or left of u + r.
    for (int u = 0; u < w + r; ++u) {
      if (u < w && seed[static_cast<size_t>(v) * w + u]) last = u;
      const int target = u - r;
      if (target >= 0 && target < w) rows[static_cast<size_t>(v) * w + target] = last >= target - r;
    }
  }
  for (int u = 0; u < w; ++u) {
    int last = -1000000;
    for (int v = 0; v < h + r; ++v) {
      if (v < h && rows[static_cast<size_t>(v) * w + u]) last = v;
      const int target = v - r;
      if (target >= 0 && target < h) mask[static_cast<size_t>(target) * w + u] = last >= target - r;
    }
  }
  return mask;
}

}  // namespace ipsim::robot
