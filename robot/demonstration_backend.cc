#include "robot/demonstration_backend.h"

#include <stdexcept>

#include "sensors/scene_meshes.h"
#include "sensors/simulated_camera.h"

namespace ipsim::robot {

struct DemonstrationBackend::Impl {
  world::ArticulatedObject object;
  world::ScriptedSimulation simulation;
  sensors::ObjectRenderScene scene;
  mutable std::unique_ptr<sensors::SimulatedCamera> camera;  // Rendering changes no state.

  Impl(const world::ArticulatedObject& description,
       const std::vector<world::Interaction>& interactions,
       const world::SimulationSettings& settings)
      : object(description), simulation(description, interactions, settings) {}
};

DemonstrationBackend::DemonstrationBackend(const world::ArticulatedObject& object,
                                           const std::vector<world::Interaction>& interactions,
                                           const world::SimulationSettings& settings,
                                           const std::optional<SimCamera>& camera)
    : impl_(std::make_unique<Impl>(object, interactions, settings)) {
  if (camera) {
    impl_->scene = sensors::MakeObjectRenderScene(object);
    impl_->camera = std::make_unique<sensors::SimulatedCamera>(
        common::CameraCalibration{camera->intrinsics, camera->X_WC}, impl_->scene.meshes,
        camera->noise, camera->room);
  }
}

DemonstrationBackend::~DemonstrationBackend() = default;

double DemonstrationBackend::Now() const { return impl_->simulation.Now(); }

void DemonstrationBackend::AdvanceTo(double time) {
  // ScriptedSimulation::AdvanceTo rejects a time in the past.
  if (const std::string divergence = impl_->simulation.AdvanceTo(time); !divergence.empty())
    throw BackendError("simulation diverged: " + divergence);
}

common::ArmState DemonstrationBackend::GetArmState() const {
  common::ArmState state;
  state.time = Now();
  state.q = state.qdot = state.torque = Eigen::VectorXd(0);
  return state;
}

void DemonstrationBackend::CommandArm(const common::ArmCommand& command) {
  if (command.q_desired.size() != 0 || command.qdot_desired.size() != 0)
    throw std::invalid_argument("CommandArm: a demonstration has no arm");
}

void DemonstrationBackend::CommandHand(double) {
  throw BackendError("CommandHand: a demonstration has no hand");
}

common::Wrench DemonstrationBackend::GetWristWrench() const {
  common::Wrench wrench;
  wrench.time = Now();
  return wrench;
}

std::optional<common::RgbdFrame> DemonstrationBackend::GetRgbdFrame() const {
  if (!impl_->camera) return std::nullopt;
  return impl_->camera->Render(Now(), impl_->scene.MeshPoses(impl_->simulation.LinkPosesNow()));
}

std::optional<common::CameraCalibration> DemonstrationBackend::GetCameraCalibration() const {
  if (!impl_->camera) return std::nullopt;
  return impl_->camera->calibration();
}

std::vector<std::string> DemonstrationBackend::ObjectColumns() const {
  return impl_->simulation.Columns();
}

std::vector<double> DemonstrationBackend::SampleObject() { return impl_->simulation.SampleRow(); }

world::SimulationResult DemonstrationBackend::Outcome() const {
  return impl_->simulation.Outcome();
}

}  // namespace ipsim::robot
