#pragma once

/// @file
/// A table of sampled signals: the value type that simulations produce and that run directories
/// store as CSV.

#include <string>
#include <vector>

namespace ipsim::world {

/// Samples of named channels at increasing times. Column 0 is the time "t" in seconds; every row
/// has one value per column.
struct TimeSeries {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;

  /// The index of the column named `name`, or -1.
  int FindColumn(const std::string& name) const {
    for (size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return static_cast<int>(i);
    return -1;
  }
};

}  // namespace ipsim::world
