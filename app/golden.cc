#include "app/golden.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "app/csv.h"
#include "app/png_io.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;

// A comparison lists this many differences in full and counts the rest: the first few say what
// went wrong, hundreds more would only bury them.
constexpr size_t kMaxListedFailures = 10;

// Values quoted in messages are cut to this length so that a huge array stays one readable line.
constexpr size_t kMaxQuotedLength = 80;

// Collects failure lines, keeping the first kMaxListedFailures and counting the others.
class FailureList {
 public:
  void Add(std::string line) {
    ++count_;
    if (lines_.size() < kMaxListedFailures) lines_.push_back(std::move(line));
  }

  GoldenResult Finish() && {
    GoldenResult result;
    result.ok = count_ == 0;
    result.failures = std::move(lines_);
    if (count_ > kMaxListedFailures)
      result.failures.push_back("... and " + std::to_string(count_ - kMaxListedFailures) +
                                " more differences");
    return result;
  }

 private:
  std::vector<std::string> lines_;
  size_t count_ = 0;
};

// The shortest text that reads back as `value`, so a message never hides a difference in the
// last digit.
std::string FormatShortest(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// Two significant digits: enough to judge how far out of tolerance a value is.
std::string FormatMagnitude(double value) {
  char buffer[64];
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::scientific, 1);
  return std::string(buffer, result.ptr);
}

std::string Truncate(std::string text) {
  if (text.size() > kMaxQuotedLength) text = text.substr(0, kMaxQuotedLength - 3) + "...";
  return text;
}

// How far `actual` is from `golden` in units of the allowed difference: <= 1 passes. NaN matches
// only NaN; equal infinities match.
double ToleranceRatio(double actual, double golden, const Tolerance& tol) {
  const bool actual_nan = std::isnan(actual);
  const bool golden_nan = std::isnan(golden);
  if (actual_nan || golden_nan)
    return actual_nan && golden_nan ? 0.0 : std::numeric_limits<double>::infinity();
  if (actual == golden) return 0.0;
  const double difference = std::abs(actual - golden);
  const double allowed = tol.atol + tol.rtol * std::abs(golden);
  if (!(allowed > 0)) return std::numeric_limits<double>::infinity();
  return difference / allowed;
}

bool WithinTolerance(double actual, double golden, const Tolerance& tol) {
  return ToleranceRatio(actual, golden, tol) <= 1.0;
}

// "0.1234 vs golden 0.12 (|diff| 3.4e-03 > tol 1.2e-07)".
std::string DescribeNumericMismatch(double actual, double golden, const Tolerance& tol) {
  std::string text = FormatShortest(actual) + " vs golden " + FormatShortest(golden);
  if (!std::isnan(actual) && !std::isnan(golden)) {
    text += " (|diff| " + FormatMagnitude(std::abs(actual - golden)) + " > tol " +
            FormatMagnitude(tol.atol + tol.rtol * std::abs(golden)) + ")";
  }
  return text;
}

// ---------------------------------------------------------------------------------------------
// Summaries.

std::string JsonTypeName(const nlohmann::json& value) {
  if (value.is_number()) return "a number";
  if (value.is_string()) return "a string";
  if (value.is_boolean()) return "a boolean";
  if (value.is_null()) return "null";
  if (value.is_array()) return "an array";
  if (value.is_object()) return "an object";
  return "a binary value";
}

std::string JsonValueText(const nlohmann::json& value) {
  if (value.is_number_float()) return FormatShortest(value.get<double>());
  // Replacing invalid UTF-8 keeps a message from throwing over a corrupt string.
  return Truncate(value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

std::string PathText(const std::string& path) { return path.empty() ? "(root)" : path; }

void CompareJson(const nlohmann::json& actual, const nlohmann::json& golden,
                 const std::string& path, const Tolerance& tol, FailureList* failures) {
  if (actual.is_number() && golden.is_number()) {
    if (actual.is_number_integer() && golden.is_number_integer()) {
      // Counts and indices are discrete outcomes: the exact tier. json's == compares signed and
      // unsigned integers by value.
      if (actual != golden)
        failures->Add(PathText(path) + ": " + actual.dump() + " vs golden " + golden.dump());
      return;
    }
    const double a = actual.get<double>();
    const double b = golden.get<double>();
    if (!WithinTolerance(a, b, tol))
      failures->Add(PathText(path) + ": " + DescribeNumericMismatch(a, b, tol));
    return;
  }
  if (actual.type() != golden.type()) {
    failures->Add(PathText(path) + ": " + JsonTypeName(actual) + " (" + JsonValueText(actual) +
                  ") but golden has " + JsonTypeName(golden) + " (" + JsonValueText(golden) + ")");
    return;
  }
  if (golden.is_object()) {
    // nlohmann::json keeps keys sorted, so the messages come in a stable order.
    for (auto it = golden.begin(); it != golden.end(); ++it) {
      const std::string child = path.empty() ? it.key() : path + "." + it.key();
      const auto found = actual.find(it.key());
      if (found == actual.end()) {
        failures->Add(child + ": missing (golden has " + JsonValueText(it.value()) + ")");
      } else {
        CompareJson(*found, it.value(), child, tol, failures);
      }
    }
    for (auto it = actual.begin(); it != actual.end(); ++it) {
      if (!golden.contains(it.key())) {
        const std::string child = path.empty() ? it.key() : path + "." + it.key();
        failures->Add(child + ": unexpected key, not in golden (" + JsonValueText(it.value()) +
                      ")");
      }
    }
    return;
  }
  if (golden.is_array()) {
    if (actual.size() != golden.size())
      failures->Add(PathText(path) + ": array of " + std::to_string(actual.size()) +
                    " elements vs golden " + std::to_string(golden.size()));
    // The common elements still tell whether the arrays drifted apart or only grew.
    const size_t common = std::min(actual.size(), golden.size());
    for (size_t i = 0; i < common; ++i)
      CompareJson(actual[i], golden[i], path + "[" + std::to_string(i) + "]", tol, failures);
    return;
  }
  if (actual != golden)
    failures->Add(PathText(path) + ": " + JsonValueText(actual) + " vs golden " +
                  JsonValueText(golden));
}

// ---------------------------------------------------------------------------------------------
// Series.

std::string ColumnList(const std::vector<std::string>& columns) {
  std::string text = "[";
  for (size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) text += ", ";
    text += columns[i];
  }
  return Truncate(text + "]");
}

// Where a cell is, for messages: "t=0.35 s (row 35)", or "row 35" without a time column.
std::string WhereText(const world::TimeSeries& golden, int time_column, size_t row) {
  const std::string row_text = "row " + std::to_string(row);
  if (time_column < 0) return "at " + row_text;
  return "at t=" + FormatShortest(golden.rows[row][static_cast<size_t>(time_column)]) + " s (" +
         row_text + ")";
}

// The worst cell of a channel, or of a row.
struct WorstCell {
  double ratio = 0;
  size_t row = 0;
  int column = -1;
};

// Per-channel tallies of cells out of tolerance.
struct ChannelDivergence {
  size_t rows_out = 0;
  size_t first_row = 0;
  WorstCell worst;
};

}  // namespace

GoldenResult CompareSummaries(const nlohmann::json& actual, const nlohmann::json& golden,
                              const Tolerance& tol) {
  FailureList failures;
  CompareJson(actual, golden, "", tol, &failures);
  return std::move(failures).Finish();
}

GoldenResult CompareSeries(const world::TimeSeries& actual, const world::TimeSeries& golden,
                           const Tolerance& tol) {
  FailureList failures;
  // Structure first (the exact tier): cells of different channels cannot be compared.
  if (actual.columns != golden.columns) {
    std::string line =
        "columns " + ColumnList(actual.columns) + " vs golden " + ColumnList(golden.columns);
    const size_t common = std::min(actual.columns.size(), golden.columns.size());
    size_t i = 0;
    while (i < common && actual.columns[i] == golden.columns[i]) ++i;
    if (i < common) {
      line += " (first difference at column " + std::to_string(i) + ": '" + actual.columns[i] +
              "' vs golden '" + golden.columns[i] + "')";
    } else {
      line += " (" + std::to_string(actual.columns.size()) + " columns vs golden " +
              std::to_string(golden.columns.size()) + ")";
    }
    failures.Add(line);
    return std::move(failures).Finish();
  }
  if (actual.rows.size() != golden.rows.size())
    failures.Add("row count " + std::to_string(actual.rows.size()) + " vs golden " +
                 std::to_string(golden.rows.size()));

  const size_t column_count = golden.columns.size();
  const int time_column = golden.FindColumn("t");
  const size_t common_rows = std::min(actual.rows.size(), golden.rows.size());
  std::vector<ChannelDivergence> channels(column_count);
  bool diverged = false;
  WorstCell first_divergence;  // The worst cell of the first row that diverges.
  WorstCell worst;
  for (size_t r = 0; r < common_rows; ++r) {
    const std::vector<double>& a = actual.rows[r];
    const std::vector<double>& b = golden.rows[r];
    if (a.size() != column_count || b.size() != column_count) {
      failures.Add("row " + std::to_string(r) + " has " + std::to_string(a.size()) +
                   " values vs golden " + std::to_string(b.size()) + " for " +
                   std::to_string(column_count) + " columns");
      continue;
    }
    WorstCell row_worst;
    for (size_t c = 0; c < column_count; ++c) {
      const double ratio = ToleranceRatio(a[c], b[c], tol);
      if (ratio <= 1.0) continue;
      ChannelDivergence& channel = channels[c];
      if (channel.rows_out++ == 0) channel.first_row = r;
      const WorstCell cell{ratio, r, static_cast<int>(c)};
      if (channel.worst.column < 0 || ratio > channel.worst.ratio) channel.worst = cell;
      if (row_worst.column < 0 || ratio > row_worst.ratio) row_worst = cell;
      if (worst.column < 0 || ratio > worst.ratio) worst = cell;
    }
    if (!diverged && row_worst.column >= 0) {
      diverged = true;
      first_divergence = row_worst;
    }
  }

  if (diverged) {
    auto describe_cell = [&](const WorstCell& cell) {
      const size_t c = static_cast<size_t>(cell.column);
      return DescribeNumericMismatch(actual.rows[cell.row][c], golden.rows[cell.row][c], tol);
    };
    const std::string& first_name = golden.columns[static_cast<size_t>(first_divergence.column)];
    const std::string& worst_name = golden.columns[static_cast<size_t>(worst.column)];
    std::string where_first = WhereText(golden, time_column, first_divergence.row);
    // "at t=0.35 s (row 35)" reads as "at t=0.35 s in q_drawer (row 35)" in the headline.
    const size_t paren = where_first.find(" (");
    if (paren != std::string::npos) {
      where_first.insert(paren, " in " + first_name);
    } else {
      where_first += " in " + first_name;
    }
    failures.Add("first divergence " + where_first + ": " + describe_cell(first_divergence) +
                 "; worst channel " + worst_name + " " + WhereText(golden, time_column, worst.row) +
                 ": " + describe_cell(worst));
    for (size_t c = 0; c < column_count; ++c) {
      const ChannelDivergence& channel = channels[c];
      if (channel.rows_out == 0) continue;
      failures.Add(golden.columns[c] + ": " + std::to_string(channel.rows_out) + " of " +
                   std::to_string(common_rows) + " rows out of tolerance, first " +
                   WhereText(golden, time_column, channel.first_row) + ", largest " +
                   WhereText(golden, time_column, channel.worst.row) + ": " +
                   describe_cell(channel.worst));
    }
  }
  return std::move(failures).Finish();
}

namespace {

std::string ReadWholeFile(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot open " + path.string());
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw std::runtime_error("cannot read " + path.string());
  return text;
}

// One line of a text file for a message, with control characters made visible as '?'.
std::string QuotedLine(const std::string& text, size_t line_start) {
  const size_t end = std::min(text.find('\n', line_start), text.size());
  std::string line = text.substr(line_start, end - line_start);
  for (char& c : line)
    if (static_cast<unsigned char>(c) < 0x20 && c != '\t') c = '?';
  std::string quoted(1, '\'');
  quoted += Truncate(std::move(line));
  quoted += '\'';
  return quoted;
}

// Byte-for-byte comparison with a message that points at the first differing line.
GoldenResult CompareBytes(const std::string& actual, const std::string& golden) {
  GoldenResult result;
  if (actual == golden) return result;
  result.ok = false;
  const auto mismatch = std::mismatch(actual.begin(), actual.end(), golden.begin(), golden.end());
  const size_t offset = static_cast<size_t>(mismatch.first - actual.begin());
  const size_t line_number =
      1 + static_cast<size_t>(std::count(actual.begin(), actual.begin() + offset, '\n'));
  const size_t previous_newline = offset == 0 ? std::string::npos : actual.rfind('\n', offset - 1);
  const size_t line_start = previous_newline == std::string::npos ? 0 : previous_newline + 1;
  std::string line = "differs from golden at byte " + std::to_string(offset) + " (line " +
                     std::to_string(line_number) + "; " + std::to_string(actual.size()) +
                     " bytes vs golden " + std::to_string(golden.size()) +
                     "): " + QuotedLine(actual, line_start) + " vs golden " +
                     QuotedLine(golden, line_start);
  result.failures.push_back(std::move(line));
  return result;
}

nlohmann::json ReadJsonFile(const fs::path& path) {
  const std::string text = ReadWholeFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Frames.

constexpr const char* kFramesManifest = "frames.json";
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

GoldenResult CompareFile(const fs::path& run_file, const fs::path& golden_file,
                         const Tolerance& tol) {
  const std::string name = golden_file.filename().string();
  if (name == "summary.json")
    return CompareSummaries(ReadJsonFile(run_file), ReadJsonFile(golden_file), tol);
  if (golden_file.extension() == ".csv")
    return CompareSeries(ReadCsv(run_file.string()), ReadCsv(golden_file.string()), tol);
  return CompareBytes(ReadWholeFile(run_file), ReadWholeFile(golden_file));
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
  fs::remove(fs::path(golden_dir) / kFramesManifest);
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
  std::ofstream out(fs::path(golden_dir) / kFramesManifest, std::ios::binary);
  out << manifest.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + golden_dir + "/" + kFramesManifest);
}

GoldenResult CompareFramesWithGolden(const std::string& run_dir, const std::string& golden_dir) {
  FailureList failures;
  const nlohmann::json manifest = ReadJsonFile(fs::path(golden_dir) / kFramesManifest);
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

GoldenResult CompareRunWithGolden(const std::string& run_dir, const std::string& golden_dir,
                                  const Tolerance& tol) {
  GoldenResult result;
  auto fail = [&result](std::string line) {
    result.ok = false;
    result.failures.push_back(std::move(line));
  };
  std::error_code error;
  if (!fs::is_directory(golden_dir, error)) {
    fail("golden directory '" + golden_dir +
         "' does not exist; create it from an approved run with `ipsim golden update`");
    return result;
  }
  std::vector<fs::path> golden_files;
  for (fs::directory_iterator it(golden_dir, error), end; !error && it != end;
       it.increment(error)) {
    if (it->is_regular_file(error)) golden_files.push_back(it->path());
  }
  if (error) {
    fail("golden directory '" + golden_dir + "' cannot be listed: " + error.message());
    return result;
  }
  // Directory order depends on the file system; sorting makes the messages reproducible.
  std::sort(golden_files.begin(), golden_files.end());
  if (golden_files.empty()) {
    // An empty golden directory would let any run pass, which is never what a test means.
    fail("golden directory '" + golden_dir +
         "' holds no files; fill it from an approved run with `ipsim golden update`");
    return result;
  }
  if (!fs::is_directory(run_dir, error)) {
    fail("run directory '" + run_dir + "' does not exist");
    return result;
  }
  for (const fs::path& golden_file : golden_files) {
    const std::string name = golden_file.filename().string();
    const fs::path run_file = fs::path(run_dir) / golden_file.filename();
    if (name == kFramesManifest) {
      // The manifest describes the run's frames/, not a file of the run.
      GoldenResult frames_result;
      try {
        frames_result = CompareFramesWithGolden(run_dir, golden_dir);
      } catch (const std::exception& e) {
        fail(name + ": " + e.what());
        continue;
      }
      for (const std::string& line : frames_result.failures) fail(name + ": " + line);
      continue;
    }
    if (!fs::is_regular_file(run_file, error)) {
      fail(name + ": missing from run directory '" + run_dir + "' (the golden directory has it)");
      continue;
    }
    GoldenResult file_result;
    try {
      file_result = CompareFile(run_file, golden_file, tol);
    } catch (const std::exception& e) {
      fail(name + ": " + e.what());
      continue;
    }
    if (file_result.ok) continue;
    for (const std::string& line : file_result.failures) fail(name + ": " + line);
  }
  return result;
}

}  // namespace ipsim::app
