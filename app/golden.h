#pragma once

/// @file
/// Comparison of a run's outputs with approved ("golden") outputs, in the three tiers of
/// DESIGN.md: exact for discrete values, per-channel tolerance for continuous ones, and a report
/// of the first diverging time and the worst channel.

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "world/time_series.h"

namespace ipsim::app {

/// A value a passes against golden value b when |a - b| <= atol + rtol * |b|.
struct Tolerance {
  double atol = 1e-9;
  double rtol = 1e-6;
};

/// The outcome of a comparison: `ok`, or the reasons it failed, each a readable line.
struct GoldenResult {
  bool ok = true;
  std::vector<std::string> failures;
};

/// Compares two summary.json documents. Objects must have the same keys and arrays the same
/// length; strings, booleans, null and integer numbers must be equal exactly; floating-point
/// numbers within `tol`. Each failure names the JSON path (e.g. "joints.drawer.final_q").
GoldenResult CompareSummaries(const nlohmann::json& actual, const nlohmann::json& golden,
                              const Tolerance& tol);

/// Compares two time series: the same columns in the same order and the same number of rows
/// (exact), then every cell within `tol`. On failure it reports the first diverging time (value of
/// column "t" at the first row with any cell out of tolerance) and the worst channel (the column
/// with the largest |a - b| / (atol + rtol |b|), with its time and both values).
GoldenResult CompareSeries(const world::TimeSeries& actual, const world::TimeSeries& golden,
                           const Tolerance& tol);

/// Compares the run directory `run_dir` with the golden directory `golden_dir`: every file that
/// the golden directory holds (summary.json by CompareSummaries, *.csv by CompareSeries, any other
/// file byte for byte) must exist in the run directory and match. A missing golden directory is a
/// failure that says how to create it (`ipsim golden update`).
GoldenResult CompareRunWithGolden(const std::string& run_dir, const std::string& golden_dir,
                                  const Tolerance& tol);

}  // namespace ipsim::app
