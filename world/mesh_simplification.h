#pragma once

/// @file
/// Coarsening a triangle mesh for contact and for the selector's surface queries: a
/// reconstructed link carries tens of thousands of small triangles where a few thousand describe
/// what a hand can touch.

#include "world/mesh_io.h"

namespace ipsim::world {

/// Vertex clustering on a grid of `cell` metres: the vertices in one cell merge into their mean,
/// triangles that lose a corner by it disappear, and a triangle that repeats another (the same
/// three vertices, either orientation) is kept once, in its first orientation. Vertices keep the
/// order of their first use, so the result depends only on the input, not on memory. Throws
/// std::invalid_argument for a cell that is not positive and finite.
TriangleMesh ClusterVertices(const TriangleMesh& mesh, double cell);

}  // namespace ipsim::world
