#include "app/golden.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/csv.h"
#include "app/golden_messages.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;

using golden_internal::ReadJsonFile;
using golden_internal::ReadWholeFile;
using golden_internal::Truncate;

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
    if (name == kGoldenFramesManifest) {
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
