#pragma once

/// @file
/// Internal to the golden comparisons (golden.cc, golden_series.cc, golden_frames.cc): the
/// failure list that builds a GoldenResult, the number formatting of their messages, the
/// tolerance test and file reading. Not for other callers.

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "app/golden_result.h"

namespace ipsim::app::golden_internal {

// A comparison lists this many differences in full and counts the rest: the first few say what
// went wrong, hundreds more would only bury them.
inline constexpr size_t kMaxListedFailures = 10;

// Values quoted in messages are cut to this length so that a huge array stays one readable line.
inline constexpr size_t kMaxQuotedLength = 80;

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

/// The shortest text that reads back as `value`, so a message never hides a difference in the
/// last digit.
std::string FormatShortest(double value);

/// Two significant digits: enough to judge how far out of tolerance a value is.
std::string FormatMagnitude(double value);

/// `text` cut to kMaxQuotedLength characters (ending in "...") if it is longer.
std::string Truncate(std::string text);

/// How far `actual` is from `golden` in units of the allowed difference: <= 1 passes. NaN
/// matches only NaN; equal infinities match.
double ToleranceRatio(double actual, double golden, const Tolerance& tol);

/// ToleranceRatio(actual, golden, tol) <= 1.
bool WithinTolerance(double actual, double golden, const Tolerance& tol);

/// "0.1234 vs golden 0.12 (|diff| 3.4e-03 > tol 1.2e-07)".
std::string DescribeNumericMismatch(double actual, double golden, const Tolerance& tol);

/// The whole content of `path`; throws std::runtime_error if it cannot be opened or read.
std::string ReadWholeFile(const std::filesystem::path& path);

/// The JSON document in `path`; throws std::runtime_error naming the file if it cannot be read
/// or is not valid JSON.
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

}  // namespace ipsim::app::golden_internal
