#pragma once

/// @file
/// A static simulated RGB-D camera: the renderer over a scene's meshes, the room around them and
/// the depth-noise model, frame after frame. The simulated backends place the meshes; this
/// class makes the frames.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "common/camera.h"
#include "common/pose.h"
#include "common/rgbd_frame.h"
#include "sensors/depth_noise.h"
#include "sensors/render_mesh.h"
#include "sensors/room.h"

namespace ipsim::sensors {

/// A camera at a fixed pose X_WC watching a fixed set of meshes (and a static room).
class SimulatedCamera {
 public:
  /// A camera of `calibration` over `meshes` (whose poses each frame gives), with the room
  /// `room` drawn around them and lit by its lighting if given (the default lighting if not), and
  /// depth noise `noise` (enabled = false for none).
  SimulatedCamera(const common::CameraCalibration& calibration, std::vector<RenderMesh> meshes,
                  const DepthNoiseOptions& noise, const std::optional<RoomDescription>& room);
  ~SimulatedCamera();
  SimulatedCamera(const SimulatedCamera&) = delete;
  SimulatedCamera& operator=(const SimulatedCamera&) = delete;

  /// Frame k (k counts the calls): the meshes at X_WM (one pose per mesh given to the
  /// constructor) seen at `time`; frame k's depth noise draws from its own stream, so frames are
  /// reproducible whatever else is rendered.
  common::RgbdFrame Render(double time, const std::vector<common::Pose>& X_WM);

  /// The camera's intrinsics and pose.
  const common::CameraCalibration& calibration() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::sensors
