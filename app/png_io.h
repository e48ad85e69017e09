#pragma once

/// @file
/// PNG images of RGB-D frames: colour as 8-bit RGB, depth as 16-bit grey in millimetres (0 where
/// there is no return), the convention of RGB-D datasets.

#include <cstdint>
#include <string>
#include <vector>

namespace ipsim::app {

/// Writes a width x height 8-bit RGB image (row-major, top row first). Throws std::runtime_error
/// naming the file if it cannot be written.
void WriteRgbPng(const std::string& path, int width, int height,
                 const std::vector<std::uint8_t>& rgb);

/// Writes depth in metres as 16-bit millimetres (rounded; NaN, non-positive or beyond 65.535 m
/// become 0). Throws std::runtime_error naming the file if it cannot be written.
void WriteDepthPng(const std::string& path, int width, int height,
                   const std::vector<float>& depth_m);

/// Reads an 8-bit RGB PNG (as WriteRgbPng writes it) into width * height * 3 bytes, top row
/// first. Throws std::runtime_error naming the file if it cannot be read.
std::vector<std::uint8_t> ReadRgbPng(const std::string& path, int* width, int* height);

/// Reads back a 16-bit grey PNG written by WriteDepthPng as millimetres (for tests and tools).
std::vector<std::uint16_t> ReadDepthPngMillimetres(const std::string& path, int* width,
                                                   int* height);

}  // namespace ipsim::app
