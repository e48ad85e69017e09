#include "sensors/simulated_camera.h"

#include "sensors/rgbd_renderer.h"

namespace ipsim::sensors {

struct SimulatedCamera::Impl {
  common::CameraCalibration calibration;
  RgbdRenderer renderer;
  StructuredLightDepthNoise depth_noise;
  RoomScene room;  // Static: drawn last, at fixed poses.
  std::uint64_t frames_rendered = 0;

  Impl(const common::CameraCalibration& camera, const DepthNoiseOptions& noise,
       const RenderOptions& options)
      : calibration(camera), renderer(camera.intrinsics, options), depth_noise(noise) {}
};

namespace {

RenderOptions OptionsOf(const std::optional<RoomDescription>& room) {
  RenderOptions options;
  if (room) options.lighting = room->lighting;
  return options;
}

}  // namespace

SimulatedCamera::SimulatedCamera(const common::CameraCalibration& calibration,
                                 std::vector<RenderMesh> meshes, const DepthNoiseOptions& noise,
                                 const std::optional<RoomDescription>& room)
    : impl_(std::make_unique<Impl>(calibration, noise, OptionsOf(room))) {
  if (room) {
    impl_->room = MakeRoomScene(*room);
    meshes.insert(meshes.end(), impl_->room.meshes.begin(), impl_->room.meshes.end());
  }
  impl_->renderer.SetScene(meshes);
}

SimulatedCamera::~SimulatedCamera() = default;

common::RgbdFrame SimulatedCamera::Render(double time, const std::vector<common::Pose>& X_WM) {
  Impl& s = *impl_;
  std::vector<common::Pose> poses = X_WM;
  poses.insert(poses.end(), s.room.X_WM.begin(), s.room.X_WM.end());
  common::RgbdFrame frame = s.renderer.Render(s.calibration.X_WC, poses);
  frame.time = time;
  frame.depth_m =
      s.depth_noise.Apply(std::move(frame.depth_m), s.calibration.intrinsics, s.frames_rendered++);
  return frame;
}

const common::CameraCalibration& SimulatedCamera::calibration() const { return impl_->calibration; }

}  // namespace ipsim::sensors
