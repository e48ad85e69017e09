#pragma once

/// @file
/// A triangle mesh with an appearance, as the RGB-D renderer draws it.

#include <vector>

#include <Eigen/Core>

namespace ipsim::sensors {

/// A rigid triangle mesh in its own frame M, with a base colour and an optional procedural
/// texture. Surfaces are shaded flat (one normal per triangle) and lit from both sides, so the
/// winding of the triangles does not matter.
struct RenderMesh {
  /// The procedural textures (generated in code, see procedural_texture.h).
  enum Texture {
    kNone,       ///< Plain base colour.
    kWoodGrain,  ///< Growth rings with knots: edges and blob-like corners.
    kLabel,      ///< A printed label: header band, text-like blocks, a barcode.
    kChecker,    ///< An 8 x 8 black-and-white checkerboard.
  };

  std::vector<Eigen::Vector3f> vertices;   ///< p_MV, metres.
  std::vector<Eigen::Vector3i> triangles;  ///< Indices into `vertices`.
  /// Texture coordinates of each vertex, in texture repeats (1 = one tile of the texture, which
  /// repeats). Empty: box projection, each triangle takes the two coordinates of M orthogonal to
  /// the axis its normal is closest to, divided by `texture_tile_m`.
  std::vector<Eigen::Vector2f> uv;
  Texture texture = kNone;
  /// The base colour, linear RGB in [0, 1]; a texture's texels multiply it.
  Eigen::Vector3f color = Eigen::Vector3f::Constant(0.8f);
  /// Metres per texture repeat when `uv` is empty.
  float texture_tile_m = 0.25f;
};

}  // namespace ipsim::sensors
