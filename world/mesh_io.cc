#include "world/mesh_io.h"

#include <filesystem>
#include <stdexcept>

#include <Simbody.h>

namespace ipsim::world {

TriangleMesh ReadMesh(const std::string& file, const Eigen::Vector3d& scale) {
  if (!std::filesystem::is_regular_file(file))
    throw std::runtime_error("mesh file '" + file + "' does not exist");
  SimTK::PolygonalMesh polygons;
  try {
    polygons.loadFile(file);
  } catch (const std::exception& e) {
    throw std::runtime_error("mesh file '" + file + "' cannot be read: " + e.what());
  }
  if (polygons.getNumFaces() == 0)
    throw std::runtime_error("mesh file '" + file + "' has no faces");
  TriangleMesh mesh;
  mesh.vertices.reserve(polygons.getNumVertices());
  for (int v = 0; v < polygons.getNumVertices(); ++v) {
    const SimTK::Vec3& p = polygons.getVertexPosition(v);
    mesh.vertices.emplace_back(p[0] * scale.x(), p[1] * scale.y(), p[2] * scale.z());
  }
  for (int f = 0; f < polygons.getNumFaces(); ++f) {
    const int n = polygons.getNumVerticesForFace(f);
    for (int k = 1; k + 1 < n; ++k)
      mesh.triangles.emplace_back(polygons.getFaceVertex(f, 0), polygons.getFaceVertex(f, k),
                                  polygons.getFaceVertex(f, k + 1));
  }
  return mesh;
}

MeshBounds ReadMeshBounds(const std::string& file, const Eigen::Vector3d& scale) {
  const TriangleMesh mesh = ReadMesh(file, scale);
  MeshBounds bounds{mesh.vertices.front(), mesh.vertices.front()};
  for (const Eigen::Vector3d& v : mesh.vertices) {
    bounds.min = bounds.min.cwiseMin(v);
    bounds.max = bounds.max.cwiseMax(v);
  }
  return bounds;
}

}  // namespace ipsim::world
