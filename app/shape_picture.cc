#include "app/shape_picture.h"

#include <array>

#include "sensors/rgbd_renderer.h"

namespace ipsim::app {

common::RgbdFrame RenderShapes(const common::CameraCalibration& camera,
                               const std::vector<estimator::BodyShape>& shapes) {
  // Colours that stay apart on screen for the first few moving bodies, then repeat.
  const std::array<Eigen::Vector3f, 4> body_colors{
      Eigen::Vector3f(0.90f, 0.45f, 0.10f), Eigen::Vector3f(0.15f, 0.55f, 0.90f),
      Eigen::Vector3f(0.30f, 0.75f, 0.30f), Eigen::Vector3f(0.80f, 0.25f, 0.60f)};
  std::vector<sensors::RenderMesh> meshes;
  for (const estimator::BodyShape& shape : shapes) {
    if (shape.mesh_W.triangles.empty()) continue;
    sensors::RenderMesh mesh;
    mesh.vertices.reserve(shape.mesh_W.vertices.size());
    for (const Eigen::Vector3d& v : shape.mesh_W.vertices) mesh.vertices.push_back(v.cast<float>());
    mesh.triangles = shape.mesh_W.triangles;
    mesh.color = shape.body == 0 ? Eigen::Vector3f::Constant(0.55f)
                                 : body_colors[(shape.body - 1) % body_colors.size()];
    meshes.push_back(std::move(mesh));
  }
  sensors::RenderOptions options;
  options.background_rgb = {30, 30, 36};
  sensors::RgbdRenderer renderer(camera.intrinsics, options);
  renderer.SetScene(meshes);
  return renderer.Render(camera.X_WC, std::vector<common::Pose>(meshes.size()));
}

}  // namespace ipsim::app
