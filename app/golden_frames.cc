#include "app/golden_frames.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/golden_messages.h"
#include "app/png_io.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;

using golden_internal::FailureList;
using golden_internal::FormatShortest;
using golden_internal::ReadJsonFile;

constexpr const char* kFramesFormat = "ipsim golden frames 1";

std::string FrameName(const char* kind, size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%s_%04zu.png", kind, index);
  return name;
}

// The number of rgb_NNNN.png files of consecutive indices from 0 in `frames_dir`.
size_t CountFrames(const fs::path& frames_dir) {
  size_t count = 0;
  while (fs::is_regular_file(frames_dir / FrameName("rgb", count))) ++count;
  return count;
}

// Block means of an RGB image over `block` x `block` pixels (fewer at the right and bottom
// edges), rounded to the nearest integer.
std::vector<std::uint8_t> Downsample(const std::vector<std::uint8_t>& rgb, int width, int height,
                                     int block, int* out_width, int* out_height) {
  *out_width = (width + block - 1) / block;
  *out_height = (height + block - 1) / block;
  std::vector<std::uint8_t> out(static_cast<size_t>(*out_width) * *out_height * 3);
  for (int bv = 0; bv < *out_height; ++bv) {
    for (int bu = 0; bu < *out_width; ++bu) {
      unsigned sum[3] = {0, 0, 0};
      unsigned n = 0;
      for (int v = bv * block; v < std::min(height, (bv + 1) * block); ++v) {
        for (int u = bu * block; u < std::min(width, (bu + 1) * block); ++u) {
          for (int c = 0; c < 3; ++c) sum[c] += rgb[3 * (static_cast<size_t>(v) * width + u) + c];
          ++n;
        }
      }
      for (int c = 0; c < 3; ++c)
        out[3 * (static_cast<size_t>(bv) * *out_width + bu) + c] =
            static_cast<std::uint8_t>((sum[c] + n / 2) / n);
    }
  }
  return out;
}

std::string HexText(std::uint64_t value) {
  char text[24];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(value));
  return text;
}

// The hash and valid-pixel count of a depth PNG's millimetres (little-endian uint16 bytes, so
// that the hash does not depend on the host's byte order).
void DepthDigest(const fs::path& file, int* width, int* height, std::uint64_t* hash,
                 size_t* valid) {
  const std::vector<std::uint16_t> mm = ReadDepthPngMillimetres(file.string(), width, height);
  std::vector<std::uint8_t> bytes(2 * mm.size());
  *valid = 0;
  for (size_t i = 0; i < mm.size(); ++i) {
    bytes[2 * i] = static_cast<std::uint8_t>(mm[i] & 0xff);
    bytes[2 * i + 1] = static_cast<std::uint8_t>(mm[i] >> 8);
    *valid += mm[i] != 0;
  }
  *hash = Fnv1a64(bytes.data(), bytes.size());
}

// Compares one colour frame with its downsampled reference.
void CompareColourFrame(const fs::path& run_file, const fs::path& reference_file,
                        const std::string& name, const FrameTolerance& tol, FailureList* failures) {
  int width = 0, height = 0, ref_width = 0, ref_height = 0, small_width = 0, small_height = 0;
  const std::vector<std::uint8_t> rgb = ReadRgbPng(run_file.string(), &width, &height);
  const std::vector<std::uint8_t> reference =
      ReadRgbPng(reference_file.string(), &ref_width, &ref_height);
  const std::vector<std::uint8_t> small =
      Downsample(rgb, width, height, tol.downsample, &small_width, &small_height);
  if (small_width != ref_width || small_height != ref_height) {
    failures->Add(name + ": " + std::to_string(width) + "x" + std::to_string(height) +
                  " downsampled to " + std::to_string(small_width) + "x" +
                  std::to_string(small_height) + " vs golden reference " +
                  std::to_string(ref_width) + "x" + std::to_string(ref_height));
    return;
  }
  size_t beyond = 0;
  int worst = -1;
  size_t worst_index = 0;
  for (size_t i = 0; i < small.size(); i += 3) {
    int difference = 0;
    for (int c = 0; c < 3; ++c)
      difference = std::max(difference, std::abs(int{small[i + c]} - int{reference[i + c]}));
    beyond += difference > tol.tolerance;
    if (difference > worst) {
      worst = difference;
      worst_index = i;
    }
  }
  const size_t pixels = small.size() / 3;
  if (static_cast<double>(beyond) <= tol.budget * static_cast<double>(pixels)) return;
  const int u = static_cast<int>((worst_index / 3) % small_width);
  const int v = static_cast<int>((worst_index / 3) / small_width);
  const auto colour = [&](const std::vector<std::uint8_t>& image) {
    return "(" + std::to_string(image[worst_index]) + ", " +
           std::to_string(image[worst_index + 1]) + ", " + std::to_string(image[worst_index + 2]) +
           ")";
  };
  failures->Add(name + ": " + std::to_string(beyond) + " of " + std::to_string(pixels) + " " +
                std::to_string(tol.downsample) + "x" + std::to_string(tol.downsample) +
                " blocks differ by more than " + std::to_string(tol.tolerance) + " (budget " +
                FormatShortest(100.0 * tol.budget) + "%); worst pixel: the block at (u, v) = (" +
                std::to_string(u * tol.downsample) + ", " + std::to_string(v * tol.downsample) +
                "), mean RGB " + colour(small) + " vs golden " + colour(reference) +
                ", difference " + std::to_string(worst));
}

}  // namespace

std::uint64_t Fnv1a64(const std::uint8_t* bytes, size_t size) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 0x100000001b3ULL;
  return hash;
}

void WriteGoldenFrames(const std::string& run_dir, const std::string& golden_dir,
                       const FrameTolerance& tolerance) {
  const fs::path run_frames = fs::path(run_dir) / "frames";
  const fs::path golden_frames = fs::path(golden_dir) / "frames";
  fs::remove_all(golden_frames);
  fs::remove(fs::path(golden_dir) / kGoldenFramesManifest);
  const size_t count = CountFrames(run_frames);
  if (count == 0) return;
  fs::create_directories(golden_frames);
  nlohmann::json frames = nlohmann::json::array();
  for (size_t k = 0; k < count; ++k) {
    const std::string rgb_name = FrameName("rgb", k);
    const std::string depth_name = FrameName("depth", k);
    int width = 0, height = 0;
    const std::vector<std::uint8_t> rgb =
        ReadRgbPng((run_frames / rgb_name).string(), &width, &height);
    int small_width = 0, small_height = 0;
    const std::vector<std::uint8_t> small =
        Downsample(rgb, width, height, tolerance.downsample, &small_width, &small_height);
    WriteRgbPng((golden_frames / rgb_name).string(), small_width, small_height, small);
    int depth_width = 0, depth_height = 0;
    std::uint64_t depth_hash = 0;
    size_t valid = 0;
    DepthDigest(run_frames / depth_name, &depth_width, &depth_height, &depth_hash, &valid);
    frames.push_back({{"rgb", rgb_name},
                      {"width", width},
                      {"height", height},
                      {"rgb_fnv1a", HexText(Fnv1a64(rgb.data(), rgb.size()))},
                      {"reference", "frames/" + rgb_name},
                      {"depth", depth_name},
                      {"depth_mm_fnv1a", HexText(depth_hash)},
                      {"depth_valid_pixels", valid}});
  }
  const nlohmann::json manifest = {{"format", kFramesFormat},
                                   {"colour_tolerance",
                                    {{"downsample", tolerance.downsample},
                                     {"tolerance", tolerance.tolerance},
                                     {"budget", tolerance.budget}}},
                                   {"frames", frames}};
  std::ofstream out(fs::path(golden_dir) / kGoldenFramesManifest, std::ios::binary);
  out << manifest.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + golden_dir + "/" + kGoldenFramesManifest);
}

GoldenResult CompareFramesWithGolden(const std::string& run_dir, const std::string& golden_dir) {
  FailureList failures;
  const nlohmann::json manifest = ReadJsonFile(fs::path(golden_dir) / kGoldenFramesManifest);
  if (manifest.value("format", "") != kFramesFormat) {
    failures.Add("not a golden frames manifest of format '" + std::string(kFramesFormat) + "'");
    return std::move(failures).Finish();
  }
  FrameTolerance tol;
  const nlohmann::json& t = manifest.at("colour_tolerance");
  tol.downsample = t.at("downsample").get<int>();
  tol.tolerance = t.at("tolerance").get<int>();
  tol.budget = t.at("budget").get<double>();
  const nlohmann::json& frames = manifest.at("frames");
  const fs::path run_frames = fs::path(run_dir) / "frames";
  const size_t count = CountFrames(run_frames);
  if (count != frames.size())
    failures.Add("frames/: " + std::to_string(count) + " frames vs golden " +
                 std::to_string(frames.size()));
  for (size_t k = 0; k < std::min(count, frames.size()); ++k) {
    const nlohmann::json& frame = frames[k];
    const std::string rgb_name = frame.at("rgb").get<std::string>();
    const std::string depth_name = frame.at("depth").get<std::string>();
    try {
      CompareColourFrame(run_frames / rgb_name, fs::path(golden_dir) / frame.at("reference"),
                         "frames/" + rgb_name, tol, &failures);
      int width = 0, height = 0;
      std::uint64_t hash = 0;
      size_t valid = 0;
      DepthDigest(run_frames / depth_name, &width, &height, &hash, &valid);
      const size_t golden_valid = frame.at("depth_valid_pixels").get<size_t>();
      const std::string golden_hash = frame.at("depth_mm_fnv1a").get<std::string>();
      if (HexText(hash) != golden_hash || valid != golden_valid) {
        failures.Add("frames/" + depth_name + ": millimetre depth hash " + HexText(hash) +
                     " vs golden " + golden_hash + ", " + std::to_string(valid) +
                     " valid pixels vs golden " + std::to_string(golden_valid));
      }
    } catch (const std::exception& e) {
      failures.Add("frame " + std::to_string(k) + ": " + e.what());
    }
  }
  return std::move(failures).Finish();
}

}  // namespace ipsim::app
