#include "app/csv.h"

#include <charconv>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace ipsim::app {
namespace {

// Appends the shortest decimal text that reads back to exactly `value`. std::to_chars never
// consults the locale, unlike printf, so the bytes do not depend on the environment.
void AppendShortest(double value, std::string* out) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, result.ptr);
}

// Strips blanks around a cell, so that hand-written CSVs with "1, 2" read as well.
std::string_view TrimBlanks(std::string_view text) {
  const size_t first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const size_t last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

// Splits one line at commas; a line without commas is a single cell.
std::vector<std::string_view> SplitCells(std::string_view line) {
  std::vector<std::string_view> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(TrimBlanks(line.substr(start)));
      return cells;
    }
    cells.push_back(TrimBlanks(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

[[noreturn]] void ThrowAt(const std::string& path, size_t line_number, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line_number) + ": " + what);
}

}  // namespace

void WriteCsv(const std::string& path, const world::TimeSeries& series) {
  // Names that contain separators would silently shift every later column on reading.
  for (const std::string& name : series.columns) {
    if (name.empty() || name.find_first_of(",\r\n") != std::string::npos)
      throw std::runtime_error("WriteCsv(" + path + "): column name '" + name +
                               "' is empty or contains a comma or line break");
  }
  std::string text;
  for (size_t i = 0; i < series.columns.size(); ++i) {
    if (i > 0) text += ',';
    text += series.columns[i];
  }
  text += '\n';
  for (size_t r = 0; r < series.rows.size(); ++r) {
    const std::vector<double>& row = series.rows[r];
    if (row.size() != series.columns.size())
      throw std::runtime_error("WriteCsv(" + path + "): row " + std::to_string(r) + " has " +
                               std::to_string(row.size()) + " values but there are " +
                               std::to_string(series.columns.size()) + " columns");
    for (size_t i = 0; i < row.size(); ++i) {
      if (i > 0) text += ',';
      AppendShortest(row[i], &text);
    }
    text += '\n';
  }

  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw std::runtime_error(path + ": cannot open CSV file for writing");
  file.write(text.data(), static_cast<std::streamsize>(text.size()));
  file.close();
  if (!file) throw std::runtime_error(path + ": cannot write CSV file");
}

world::TimeSeries ReadCsv(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ":0: cannot open CSV file (missing or unreadable)");

  world::TimeSeries series;
  std::string line;
  size_t line_number = 0;
  bool have_header = false;
  while (std::getline(file, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // Files from Windows tools.
    if (TrimBlanks(line).empty()) continue;
    const std::vector<std::string_view> cells = SplitCells(line);
    if (!have_header) {
      for (std::string_view cell : cells) {
        if (cell.empty()) ThrowAt(path, line_number, "empty column name in header");
        series.columns.emplace_back(cell);
      }
      have_header = true;
      continue;
    }
    if (cells.size() != series.columns.size())
      ThrowAt(path, line_number,
              "row has " + std::to_string(cells.size()) + " cells but the header has " +
                  std::to_string(series.columns.size()) + " columns");
    std::vector<double> row(cells.size());
    for (size_t i = 0; i < cells.size(); ++i) {
      std::string_view cell = cells[i];
      // std::from_chars rejects a leading '+', which other writers sometimes emit.
      if (cell.size() > 1 && cell.front() == '+' && cell[1] != '-') cell.remove_prefix(1);
      const char* const end = cell.data() + cell.size();
      const std::from_chars_result result = std::from_chars(cell.data(), end, row[i]);
      if (result.ec == std::errc::result_out_of_range)
        ThrowAt(path, line_number,
                "value '" + std::string(cell) + "' in column '" + series.columns[i] +
                    "' is out of the range of a double");
      if (cell.empty() || result.ec != std::errc() || result.ptr != end)
        ThrowAt(path, line_number,
                "cell '" + std::string(cells[i]) + "' in column '" + series.columns[i] +
                    "' is not a number");
    }
    series.rows.push_back(std::move(row));
  }
  if (file.bad()) ThrowAt(path, line_number, "read error");
  if (!have_header) ThrowAt(path, line_number, "empty CSV file: expected a header line");
  return series;
}

}  // namespace ipsim::app
