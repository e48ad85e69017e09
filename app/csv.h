#pragma once

/// @file
/// CSV files of time series, written so that the same values always give the same bytes.

#include <string>

#include "world/time_series.h"

namespace ipsim::app {

/// Writes `series` as CSV: a header line of column names, then one line per row. Numbers use the
/// shortest decimal form that reads back to the same double (std::to_chars), so files are
/// byte-identical for identical values and lossless. Throws std::runtime_error if the file cannot
/// be written.
void WriteCsv(const std::string& path, const world::TimeSeries& series);

/// Reads a CSV written by WriteCsv (or any CSV of a header and numeric rows). Throws
/// std::runtime_error naming `path:line` for a missing file, a non-numeric cell or a row of the
/// wrong length.
world::TimeSeries ReadCsv(const std::string& path);

}  // namespace ipsim::app
