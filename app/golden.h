#pragma once

/// @file
/// Comparison of a run's outputs with approved ("golden") outputs, in the three tiers of
/// DESIGN.md: exact for discrete values, per-channel tolerance for continuous ones, and a report
/// of the first diverging time and the worst channel.

#include <string>

#include "app/golden_frames.h"
#include "app/golden_result.h"
#include "app/golden_series.h"

namespace ipsim::app {

/// Compares the run directory `run_dir` with the golden directory `golden_dir`: every file that
/// the golden directory holds (summary.json by CompareSummaries, *.csv by CompareSeries,
/// frames.json by CompareFramesWithGolden, any other file byte for byte) must exist in the run
/// directory and match. A missing golden directory is a
/// failure that says how to create it (`ipsim golden update`).
GoldenResult CompareRunWithGolden(const std::string& run_dir, const std::string& golden_dir,
                                  const Tolerance& tol);

}  // namespace ipsim::app
