#include "app/golden_series.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/golden_messages.h"

namespace ipsim::app {
namespace {

using golden_internal::DescribeNumericMismatch;
using golden_internal::FailureList;
using golden_internal::FormatShortest;
using golden_internal::ToleranceRatio;
using golden_internal::Truncate;
using golden_internal::WithinTolerance;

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

}  // namespace ipsim::app
