#include "sensors/render_benchmark.h"

#include <chrono>
#include <stdexcept>
#include <string>

#include "world/urdf_import.h"

namespace ipsim::sensors {

CabinetScene LoadCabinetScene() {
  const world::ArticulatedObject cabinet =
      world::ReadUrdf(std::string(IPSIM_SOURCE_ROOT) + "/scenarios/cabinet.urdf");
  std::vector<Appearance> looks(cabinet.links.size());
  for (size_t i = 0; i < cabinet.links.size(); ++i) {
    const std::string& name = cabinet.links[i].name;
    if (name == "drawer") looks[i].texture = RenderMesh::kLabel;
    if (name == "door") looks[i].color = {1.0f, 0.9f, 0.8f};
  }
  const ObjectRenderScene scene = MakeObjectRenderScene(cabinet, looks);
  return {scene.meshes, scene.MeshPoses(world::LinkPoses(
                            cabinet, std::vector<double>(cabinet.joints.size(), 0.0)))};
}

common::Pose CabinetBenchmarkCameraPose() {
  common::Pose X_WC;
  // Columns: the camera's x (right) is the cabinet's -y, its y (down) is -z, its z (forward) +x.
  X_WC.R << 0, 0, 1,  //
      -1, 0, 0,       //
      0, -1, 0;
  X_WC.p = {-1.5, 0.0, 0.4};
  return X_WC;
}

double BenchmarkRenderFps(int frames) {
  if (frames < 1) throw std::invalid_argument("BenchmarkRenderFps needs at least one frame");
  const CabinetScene scene = LoadCabinetScene();
  RgbdRenderer renderer{common::CameraIntrinsics{}};
  renderer.SetScene(scene.meshes);
  const common::Pose X_WC = CabinetBenchmarkCameraPose();
  renderer.Render(X_WC, scene.X_WM);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) renderer.Render(X_WC, scene.X_WM);
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  return frames / elapsed.count();
}

}  // namespace ipsim::sensors
