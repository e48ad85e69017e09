#pragma once

/// @file
/// Procedural textures for the RGB-D renderer: deterministic functions of integer arithmetic and
/// a few libm calls, so that the same build always produces the same texels and no image file is
/// needed. Every texture tiles seamlessly (it is periodic in both directions).

#include <cstdint>
#include <vector>

#include "sensors/render_mesh.h"

namespace ipsim::sensors {

/// A square RGB texture image.
struct TextureImage {
  int size = 0;              ///< Width and height, texels.
  std::vector<uint8_t> rgb;  ///< Row-major RGB triples, row 0 at texture coordinate t = 0.
};

/// The texture `texture` at `size` x `size` texels (size a power of two, at least 8). kNone gives
/// a white image.
TextureImage MakeTexture(RenderMesh::Texture texture, int size = 256);

/// Half-resolution box-filtered copy of `image` (its next mipmap level); requires size >= 2.
TextureImage Downsample(const TextureImage& image);

}  // namespace ipsim::sensors
