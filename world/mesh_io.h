#pragma once

/// @file
/// Reading triangle-mesh files of link shapes.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "world/articulated_object.h"

namespace ipsim::world {

/// The axis-aligned bounds of a mesh's vertices, in the mesh's own frame.
struct MeshBounds {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

/// A triangle mesh in memory: vertices (metres, scale applied) and triangles as vertex indices.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< Polygons with more sides are fanned.
};

/// Reads a Wavefront OBJ, OFF, PLY or STL file (by its extension) and scales its vertices. Throws
/// std::runtime_error naming the file if it is missing, unreadable or has no faces.
TriangleMesh ReadMesh(const std::string& file, const Eigen::Vector3d& scale);

/// Writes `mesh` to `file` as ASCII (PLY, OBJ, OFF or STL by the extension; 9 significant
/// digits). Throws std::runtime_error naming the file if it cannot be written, and
/// std::invalid_argument for a triangle with a vertex index out of range.
void WriteMesh(const std::string& file, const TriangleMesh& mesh);

/// A link shape's mesh: its in-memory data if it has any, else ReadMesh(file, scale); scaled
/// either way. Throws what ReadMesh throws.
TriangleMesh LoadMesh(const Mesh& mesh);

/// The axis-aligned bounds of `mesh`'s vertices; zeros for a mesh without vertices.
MeshBounds BoundsOf(const TriangleMesh& mesh);

/// The bounds of ReadMesh(file, scale).
MeshBounds ReadMeshBounds(const std::string& file, const Eigen::Vector3d& scale);

}  // namespace ipsim::world
