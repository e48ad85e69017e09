#include "world/mesh_io.h"

#include <filesystem>
#include <stdexcept>
#include <vector>

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>

namespace ipsim::world {

TriangleMesh ReadMesh(const std::string& file, const Eigen::Vector3d& scale) {
  if (!std::filesystem::is_regular_file(file))
    throw std::runtime_error("mesh file '" + file + "' does not exist");
  using Point = CGAL::Simple_cartesian<double>::Point_3;
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool read = false;
  try {
    read = CGAL::IO::read_polygon_soup(file, points, polygons, CGAL::parameters::verbose(false));
  } catch (const std::exception& e) {
    throw std::runtime_error("mesh file '" + file + "' cannot be read: " + e.what());
  }
  if (!read)
    throw std::runtime_error("mesh file '" + file +
                             "' cannot be read (OBJ, OFF, PLY or STL, by its extension)");
  TriangleMesh mesh;
  mesh.vertices.reserve(points.size());
  for (const Point& p : points)
    mesh.vertices.emplace_back(p.x() * scale.x(), p.y() * scale.y(), p.z() * scale.z());
  for (const std::vector<std::size_t>& polygon : polygons) {
    for (std::size_t index : polygon)
      if (index >= points.size())
        throw std::runtime_error("mesh file '" + file + "' has a face with vertex " +
                                 std::to_string(index) + " of " + std::to_string(points.size()));
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
      mesh.triangles.emplace_back(static_cast<int>(polygon[0]), static_cast<int>(polygon[k]),
                                  static_cast<int>(polygon[k + 1]));
  }
  if (mesh.triangles.empty()) throw std::runtime_error("mesh file '" + file + "' has no faces");
  return mesh;
}

TriangleMesh LoadMesh(const Mesh& mesh) {
  if (!mesh.data) return ReadMesh(mesh.file, mesh.scale);
  TriangleMesh scaled = *mesh.data;
  for (Eigen::Vector3d& v : scaled.vertices) v = v.cwiseProduct(mesh.scale);
  if (scaled.triangles.empty()) throw std::runtime_error("mesh '" + mesh.file + "' has no faces");
  return scaled;
}

void WriteMesh(const std::string& file, const TriangleMesh& mesh) {
  using Point = CGAL::Simple_cartesian<double>::Point_3;
  std::vector<Point> points;
  points.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= static_cast<int>(points.size()))
        throw std::invalid_argument("mesh for '" + file + "' has a face with vertex " +
                                    std::to_string(t[k]) + " of " + std::to_string(points.size()));
    polygons.push_back({static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                        static_cast<std::size_t>(t[2])});
  }
  bool written = false;
  try {
    written = CGAL::IO::write_polygon_soup(
        file, points, polygons, CGAL::parameters::use_binary_mode(false).stream_precision(9));
  } catch (const std::exception& e) {
    throw std::runtime_error("mesh file '" + file + "' cannot be written: " + e.what());
  }
  if (!written) throw std::runtime_error("mesh file '" + file + "' cannot be written");
}

MeshBounds BoundsOf(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) return {};
  MeshBounds bounds{mesh.vertices.front(), mesh.vertices.front()};
  for (const Eigen::Vector3d& v : mesh.vertices) {
    bounds.min = bounds.min.cwiseMin(v);
    bounds.max = bounds.max.cwiseMax(v);
  }
  return bounds;
}

MeshBounds ReadMeshBounds(const std::string& file, const Eigen::Vector3d& scale) {
  return BoundsOf(ReadMesh(file, scale));
}

}  // namespace ipsim::world
