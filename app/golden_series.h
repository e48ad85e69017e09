#pragma once

/// @file
/// Golden comparison of a run's numbers: summary.json documents (exact for discrete values,
/// tolerance for floating-point ones) and time series such as timeseries.csv (per-channel
/// tolerance, with the first diverging time and the worst channel on failure).

#include <nlohmann/json_fwd.hpp>

#include "app/golden_result.h"
#include "world/time_series.h"

namespace ipsim::app {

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

}  // namespace ipsim::app
