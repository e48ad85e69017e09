#include "app/plot_svg.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <utility>

namespace ipsim::app::plot {
namespace {

// Beyond this many samples a series is thinned before plotting: a browser draws a few thousand
// path vertices instantly, while a million-row series would make the page sluggish and huge.
constexpr size_t kMaxPointsPerSeries = 2000;

// Figure geometry in SVG user units (pixels at 100 % zoom).
constexpr double kPlotWidth = 560;
constexpr double kPlotHeight = 280;
constexpr double kMarginLeft = 80;
constexpr double kMarginTop = 16;
constexpr double kMarginBottom = 52;
constexpr double kLegendGap = 20;
constexpr double kLegendRowHeight = 18;
constexpr double kLegendSwatchWidth = 22;
// Rough advance of one character of the 12 px sans-serif legend font; only sizes the legend box.
constexpr double kLegendCharWidth = 7.2;

// Formats with a fixed number of decimals. std::to_chars is locale-independent, unlike printf,
// which keeps the report's bytes the same on every machine.
std::string FormatFixed(double value, int decimals) {
  char buffer[400];  // Fits the fixed form of any double.
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  return std::string(buffer, result.ptr);
}

std::string FormatScientific(double value, int digits_after_point) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(
      buffer, buffer + sizeof(buffer), value, std::chars_format::scientific, digits_after_point);
  return std::string(buffer, result.ptr);
}

// SVG coordinates: two decimals is far below a pixel and keeps the page small.
std::string Coord(double value) { return FormatFixed(value, 2); }

// ---------------------------------------------------------------------------------------------
// Axes with "nice" ticks, after Heckbert, "Nice numbers for graph labels" (Graphics Gems, 1990).

// The number of the form {1, 2, 5} * 10^k closest to x (on a log scale, roughly).
double NiceNumber(double x) {
  const double exponent = std::floor(std::log10(x));
  const double power = std::pow(10.0, exponent);
  const double fraction = x / power;
  const double nice_fraction = fraction < 1.5 ? 1 : fraction < 3 ? 2 : fraction < 7 ? 5 : 10;
  return nice_fraction * power;
}

// One axis: its displayed range (widened to whole ticks) and the tick values with labels.
struct Axis {
  double lo = 0;
  double hi = 1;
  std::vector<std::pair<double, std::string>> ticks;
};

// Builds an axis that covers [data_lo, data_hi] with about `target_ticks` ticks.
Axis MakeAxis(double data_lo, double data_hi, int target_ticks) {
  if (!(data_lo <= data_hi)) {  // No finite data at all.
    data_lo = 0;
    data_hi = 1;
  }
  // A constant signal still deserves a readable axis around it; "constant" includes spans too
  // small for the ticks to be told apart at this magnitude.
  if (data_hi - data_lo <= 1e-12 * std::max(std::abs(data_lo), std::abs(data_hi))) {
    const double pad = data_lo == 0 ? 1.0 : 0.1 * std::abs(data_lo);
    data_lo -= pad;
    data_hi += pad;
  }
  Axis axis;
  const double span = data_hi - data_lo;
  if (!std::isfinite(span) || span <= 0) {  // Values near the limits of double.
    axis.lo = data_lo;
    axis.hi = data_hi;
    axis.ticks = {{data_lo, FormatScientific(data_lo, 2)}, {data_hi, FormatScientific(data_hi, 2)}};
    return axis;
  }
  const double step = NiceNumber(span / (target_ticks - 1));
  const double first = std::floor(data_lo / step);
  const double last = std::ceil(data_hi / step);
  axis.lo = first * step;
  axis.hi = last * step;

  const double step_exponent = std::floor(std::log10(step));
  const double magnitude = std::max(std::abs(axis.lo), std::abs(axis.hi));
  const bool use_scientific = step_exponent < -5 || magnitude >= 1e6;
  const int decimals = static_cast<int>(std::max(0.0, -step_exponent));
  const int scientific_digits =
      static_cast<int>(std::clamp(std::floor(std::log10(magnitude)) - step_exponent, 0.0, 15.0));
  // The step is derived from the span, so there are about target_ticks ticks; the bound only
  // guards against pathological rounding.
  const int tick_count = static_cast<int>(std::min(last - first, 100.0));
  for (int i = 0; i <= tick_count; ++i) {
    double value = (first + i) * step;
    // Multiplying k by a step such as 0.1 can land a hair off zero, which would print as "-0".
    if (std::abs(value) < 1e-9 * step) value = 0;
    axis.ticks.emplace_back(value, use_scientific ? FormatScientific(value, scientific_digits)
                                                  : FormatFixed(value, decimals));
  }
  return axis;
}

// ---------------------------------------------------------------------------------------------
// Series selection and thinning.

std::string GroupPrefix(const std::string& column) { return column.substr(0, column.find('_')); }

std::string GroupTitle(const std::string& prefix) {
  if (prefix == "q") return "Joint positions (q_*)";
  if (prefix == "qdot") return "Joint velocities (qdot_*)";
  if (prefix == "f") return "Applied force (f_*)";
  if (prefix == "mode") return "Stick (0) or slide direction (+1/-1) (mode_*)";
  if (prefix == "friction") return "Joint friction force (friction_*)";
  if (prefix == "arm") return "Arm joint angles, measured (arm_q_*)";
  if (prefix == "armset") return "Arm joint set points (armset_q_*)";
  if (prefix == "ee") return "End effector (hand frame) position by forward kinematics (ee_*)";
  if (prefix == "ft") return "Wrist force-torque sensor, sensor frame (ft_*)";
  if (prefix == "hand") return "Hand frame position, ground truth (hand_*)";
  if (prefix == "pressure") return "Hand actuation pressure (pressure)";
  return prefix + "_*";
}

std::string GroupAxisLabel(const std::string& prefix) {
  if (prefix == "q") return "q [m or rad]";
  if (prefix == "qdot") return "qdot [m/s or rad/s]";
  if (prefix == "f") return "f [N]";
  if (prefix == "friction") return "friction [N or N m]";
  if (prefix == "arm" || prefix == "armset") return "q [rad]";
  if (prefix == "ee" || prefix == "hand") return "position [m]";
  if (prefix == "ft") return "force [N], torque [N m]";
  if (prefix == "pressure") return "pressure [0..1]";
  return prefix;
}

// A thinned series: row indices to draw, and for each whether the line breaks before it
// (because non-finite samples were skipped there).
struct PlotPoints {
  std::vector<size_t> rows;
  std::vector<bool> break_before;
};

// Picks the rows to draw for one channel. Long series keep the minimum and the maximum of each of
// kMaxPointsPerSeries / 2 equal row buckets, so peaks and steps survive thinning; the choice
// depends only on the data, so it is deterministic.
PlotPoints SelectPoints(const world::TimeSeries& series, int time_column, int column) {
  const size_t n = series.rows.size();
  // non_finite_before[i]: samples before row i that cannot be drawn; tells where lines break.
  std::vector<size_t> non_finite_before(n + 1, 0);
  std::vector<bool> finite(n);
  for (size_t i = 0; i < n; ++i) {
    finite[i] =
        std::isfinite(Cell(series, i, time_column)) && std::isfinite(Cell(series, i, column));
    non_finite_before[i + 1] = non_finite_before[i] + (finite[i] ? 0 : 1);
  }
  std::vector<size_t> chosen;
  if (n <= kMaxPointsPerSeries) {
    for (size_t i = 0; i < n; ++i)
      if (finite[i]) chosen.push_back(i);
  } else {
    const size_t buckets = kMaxPointsPerSeries / 2;
    for (size_t b = 0; b < buckets; ++b) {
      const size_t begin = b * n / buckets;
      const size_t end = (b + 1) * n / buckets;
      size_t lowest = end;
      size_t highest = end;
      for (size_t i = begin; i < end; ++i) {
        if (!finite[i]) continue;
        const double value = Cell(series, i, column);
        if (lowest == end || value < Cell(series, lowest, column)) lowest = i;
        if (highest == end || value > Cell(series, highest, column)) highest = i;
      }
      if (lowest == end) continue;
      chosen.push_back(std::min(lowest, highest));
      if (lowest != highest) chosen.push_back(std::max(lowest, highest));
    }
  }
  PlotPoints points;
  points.rows = chosen;
  points.break_before.resize(chosen.size());
  for (size_t k = 0; k < chosen.size(); ++k)
    points.break_before[k] =
        k == 0 || non_finite_before[chosen[k]] != non_finite_before[chosen[k - 1]];
  return points;
}

// Distinct series colours: the Tableau 10 palette, then hues spaced by the golden angle, which
// never repeat and stay far apart for the next few.
std::string SeriesColour(size_t index) {
  static constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                             "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  constexpr size_t kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);
  if (index < kPaletteSize) return kPalette[index];
  const double hue = std::fmod(static_cast<double>(index - kPaletteSize) * 137.508 + 15.0, 360.0);
  return "hsl(" + FormatFixed(hue, 1) + ",70%,40%)";
}

}  // namespace

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string FormatShortest(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

double Cell(const world::TimeSeries& series, size_t row, int column) {
  const std::vector<double>& values = series.rows[row];
  if (column < 0) return static_cast<double>(row);  // No time column: plot against row index.
  if (static_cast<size_t>(column) >= values.size()) return std::numeric_limits<double>::quiet_NaN();
  return values[static_cast<size_t>(column)];
}

std::vector<ChannelGroup> GroupChannels(const world::TimeSeries& series, int time_column) {
  std::vector<ChannelGroup> groups;
  for (size_t c = 0; c < series.columns.size(); ++c) {
    if (static_cast<int>(c) == time_column) continue;
    const std::string prefix = GroupPrefix(series.columns[c]);
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const ChannelGroup& g) { return g.prefix == prefix; });
    if (it == groups.end()) {
      groups.push_back({prefix, {}, {}, {}, {}});
      it = groups.end() - 1;
    }
    it->columns.push_back(static_cast<int>(c));
  }
  return groups;
}

void AppendFigure(const world::TimeSeries& series, int time_column, const ChannelGroup& group,
                  std::string* html) {
  const size_t n = series.rows.size();
  // Data ranges over finite samples only.
  double x_lo = std::numeric_limits<double>::infinity();
  double x_hi = -x_lo;
  double y_lo = x_lo;
  double y_hi = -x_lo;
  std::vector<PlotPoints> points;
  for (const int column : group.columns) {
    points.push_back(SelectPoints(series, time_column, column));
    for (const size_t row : points.back().rows) {
      const double x = Cell(series, row, time_column);
      const double y = Cell(series, row, column);
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
  }
  const bool has_data = x_lo <= x_hi;
  const Axis x_axis = MakeAxis(x_lo, x_hi, 7);
  const Axis y_axis = MakeAxis(y_lo, y_hi, 6);

  size_t longest_name = 0;
  for (const int column : group.columns)
    longest_name = std::max(longest_name, series.columns[static_cast<size_t>(column)].size());
  // Swatch, the gaps around it and at the right end, then the text.
  const double legend_width = std::clamp(
      kLegendSwatchWidth + 22 + kLegendCharWidth * static_cast<double>(longest_name), 90.0, 360.0);
  const double legend_height = kLegendRowHeight * static_cast<double>(group.columns.size()) + 8;
  const double plot_height = std::max(kPlotHeight, legend_height);
  const double width = kMarginLeft + kPlotWidth + kLegendGap + legend_width + 8;
  const double height = kMarginTop + plot_height + kMarginBottom;
  const double left = kMarginLeft;
  const double top = kMarginTop;
  const double right = left + kPlotWidth;
  const double bottom = top + plot_height;

  auto to_px = [&](double x) {
    return left + (x - x_axis.lo) / (x_axis.hi - x_axis.lo) * kPlotWidth;
  };
  auto to_py = [&](double y) {
    return top + (y_axis.hi - y) / (y_axis.hi - y_axis.lo) * plot_height;
  };

  std::string& out = *html;
  const std::string title = group.title.empty() ? GroupTitle(group.prefix) : group.title;
  out += "<figure class=\"plot\">\n<figcaption>" + HtmlEscape(title) + "</figcaption>\n";
  out += "<svg viewBox=\"0 0 " + Coord(width) + " " + Coord(height) + "\" width=\"" + Coord(width) +
         "\" height=\"" + Coord(height) + "\" role=\"img\" aria-label=\"" + HtmlEscape(title) +
         " against " + HtmlEscape(group.x_label.empty() ? std::string("time") : group.x_label) +
         "\">\n";
  out += "<rect class=\"frame\" x=\"" + Coord(left) + "\" y=\"" + Coord(top) + "\" width=\"" +
         Coord(kPlotWidth) + "\" height=\"" + Coord(plot_height) + "\"/>\n";

  // Grid lines and tick labels.
  out += "<g class=\"grid\">\n";
  for (const auto& [value, label] : x_axis.ticks) {
    const std::string px = Coord(to_px(value));
    out += "<line x1=\"" + px + "\" y1=\"" + Coord(top) + "\" x2=\"" + px + "\" y2=\"" +
           Coord(bottom) + "\"/>\n";
  }
  for (const auto& [value, label] : y_axis.ticks) {
    const std::string py = Coord(to_py(value));
    out += "<line x1=\"" + Coord(left) + "\" y1=\"" + py + "\" x2=\"" + Coord(right) + "\" y2=\"" +
           py + "\"/>\n";
  }
  out += "</g>\n<g class=\"ticks\">\n";
  for (const auto& [value, label] : x_axis.ticks) {
    const std::string px = Coord(to_px(value));
    out += "<line x1=\"" + px + "\" y1=\"" + Coord(bottom) + "\" x2=\"" + px + "\" y2=\"" +
           Coord(bottom + 5) + "\"/>\n";
    out += "<text x=\"" + px + "\" y=\"" + Coord(bottom + 18) + "\" text-anchor=\"middle\">" +
           HtmlEscape(label) + "</text>\n";
  }
  for (const auto& [value, label] : y_axis.ticks) {
    const std::string py = Coord(to_py(value));
    out += "<line x1=\"" + Coord(left - 5) + "\" y1=\"" + py + "\" x2=\"" + Coord(left) +
           "\" y2=\"" + py + "\"/>\n";
    out += "<text x=\"" + Coord(left - 8) + "\" y=\"" + py +
           "\" text-anchor=\"end\" dy=\"0.35em\">" + HtmlEscape(label) + "</text>\n";
  }
  out += "</g>\n";

  // Axis labels with units.
  const std::string x_label = !group.x_label.empty() ? group.x_label
                              : time_column >= 0     ? "time t [s]"
                                                     : "sample";
  out += "<text class=\"axis-label\" x=\"" + Coord(left + kPlotWidth / 2) + "\" y=\"" +
         Coord(bottom + 42) + "\" text-anchor=\"middle\">" + HtmlEscape(x_label) + "</text>\n";
  const std::string label_x = Coord(18);
  const std::string label_y = Coord(top + plot_height / 2);
  out += "<text class=\"axis-label\" x=\"" + label_x + "\" y=\"" + label_y +
         "\" text-anchor=\"middle\" transform=\"rotate(-90 " + label_x + " " + label_y + ")\">" +
         HtmlEscape(group.y_label.empty() ? GroupAxisLabel(group.prefix) : group.y_label) +
         "</text>\n";

  if (!has_data) {
    out += "<text class=\"no-data\" x=\"" + Coord(left + kPlotWidth / 2) + "\" y=\"" +
           Coord(top + plot_height / 2) + "\" text-anchor=\"middle\">no finite samples</text>\n";
  }

  // The series. Modes are discrete states, drawn as steps so that a change shows as a jump
  // rather than as a ramp through values that never occurred.
  const bool draw_steps = group.prefix == "mode";
  for (size_t s = 0; s < group.columns.size(); ++s) {
    const int column = group.columns[s];
    const PlotPoints& p = points[s];
    std::string path;
    for (size_t k = 0; k < p.rows.size(); ++k) {
      const std::string px = Coord(to_px(Cell(series, p.rows[k], time_column)));
      const std::string py = Coord(to_py(Cell(series, p.rows[k], column)));
      if (p.break_before[k]) {
        if (!path.empty()) path += ' ';
        path += "M" + px + " " + py;
      } else if (draw_steps) {
        path += "H" + px + "V" + py;
      } else {
        path += "L" + px + " " + py;
      }
    }
    const std::string& name = series.columns[static_cast<size_t>(column)];
    out += "<path class=\"series\" stroke=\"" + SeriesColour(s) + "\" d=\"" + path + "\"><title>" +
           HtmlEscape(name) + "</title></path>\n";
  }

  // Legend, to the right of the plot area.
  const double legend_left = right + kLegendGap;
  out += "<g class=\"legend\">\n";
  out += "<rect x=\"" + Coord(legend_left) + "\" y=\"" + Coord(top) + "\" width=\"" +
         Coord(legend_width) + "\" height=\"" + Coord(legend_height) + "\"/>\n";
  for (size_t s = 0; s < group.columns.size(); ++s) {
    const double row_y = top + 4 + kLegendRowHeight * (static_cast<double>(s) + 0.5);
    out += "<line x1=\"" + Coord(legend_left + 6) + "\" y1=\"" + Coord(row_y) + "\" x2=\"" +
           Coord(legend_left + 6 + kLegendSwatchWidth) + "\" y2=\"" + Coord(row_y) +
           "\" stroke=\"" + SeriesColour(s) + "\"/>\n";
    out += "<text x=\"" + Coord(legend_left + 12 + kLegendSwatchWidth) + "\" y=\"" + Coord(row_y) +
           "\" dy=\"0.35em\">" + HtmlEscape(series.columns[static_cast<size_t>(group.columns[s])]) +
           "</text>\n";
  }
  out += "</g>\n</svg>\n";
  if (n > kMaxPointsPerSeries) {
    out += "<p class=\"note\">" + std::to_string(n) +
           " samples per channel, drawn as the minimum and maximum of " +
           std::to_string(kMaxPointsPerSeries / 2) + " equal intervals.</p>\n";
  }
  out += "</figure>\n";
}

void AppendIntervalFigure(const std::string& title, const std::vector<IntervalRow>& rows,
                          std::string* html) {
  constexpr double kRowHeight = 34, kLabelWidth = 250, kPlot = 360, kNumbers = 230;
  double hi = 2.0;
  for (const IntervalRow& row : rows)
    if (row.truth > 0.0 && std::isfinite(row.estimate) && std::isfinite(row.std))
      hi = std::max(hi, (std::abs(row.estimate) + 2.0 * row.std) / row.truth);
  const Axis axis = MakeAxis(0.0, std::min(hi, 10.0), 6);
  const double left = kLabelWidth, top = kMarginTop;
  const double bottom = top + kRowHeight * std::max<size_t>(rows.size(), 1);
  const double width = kLabelWidth + kPlot + kNumbers, height = bottom + kMarginBottom;
  auto to_px = [&](double ratio) {
    const double clamped = std::clamp(ratio, axis.lo, axis.hi);
    return left + (clamped - axis.lo) / (axis.hi - axis.lo) * kPlot;
  };
  std::string& out = *html;
  out += "<figure class=\"plot\">\n<figcaption>" + HtmlEscape(title) + "</figcaption>\n";
  out += "<svg viewBox=\"0 0 " + Coord(width) + " " + Coord(height) + "\" width=\"" + Coord(width) +
         "\" height=\"" + Coord(height) + "\" role=\"img\" aria-label=\"" + HtmlEscape(title) +
         "\">\n";
  out += "<rect class=\"frame\" x=\"" + Coord(left) + "\" y=\"" + Coord(top) + "\" width=\"" +
         Coord(kPlot) + "\" height=\"" + Coord(bottom - top) + "\"/>\n<g class=\"ticks\">\n";
  for (const auto& [value, label] : axis.ticks) {
    const std::string px = Coord(to_px(value));
    out += "<line x1=\"" + px + "\" y1=\"" + Coord(bottom) + "\" x2=\"" + px + "\" y2=\"" +
           Coord(bottom + 5) + "\"/>\n<text x=\"" + px + "\" y=\"" + Coord(bottom + 18) +
           "\" text-anchor=\"middle\">" + HtmlEscape(label) + "</text>\n";
  }
  out += "</g>\n<text class=\"axis-label\" x=\"" + Coord(left + kPlot / 2) + "\" y=\"" +
         Coord(bottom + 40) + "\" text-anchor=\"middle\">estimate / truth (bar: ±2σ)</text>\n";
  const std::string truth_px = Coord(to_px(1.0));
  out += "<line x1=\"" + truth_px + "\" y1=\"" + Coord(top) + "\" x2=\"" + truth_px + "\" y2=\"" +
         Coord(bottom) + "\" stroke=\"#2ca02c\" stroke-width=\"2\"/>\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    const IntervalRow& row = rows[i];
    const double y = top + kRowHeight * (i + 0.5);
    out += "<text x=\"" + Coord(left - 8) + "\" y=\"" + Coord(y) +
           "\" text-anchor=\"end\" dy=\"0.35em\">" + HtmlEscape(row.label) + "</text>\n";
    const std::string numbers = FormatFixed(row.estimate, 3) + " ± " + FormatFixed(row.std, 3) +
                                " (true " + FormatFixed(row.truth, 3) + ")" +
                                (row.measured ? "" : ", prior");
    out += "<text x=\"" + Coord(left + kPlot + 8) + "\" y=\"" + Coord(y) + "\" dy=\"0.35em\">" +
           HtmlEscape(numbers) + "</text>\n";
    if (!(row.truth > 0.0) || !std::isfinite(row.estimate) || !std::isfinite(row.std)) continue;
    const std::string colour = row.measured ? "#1f77b4" : "#999999";
    const double ratio = std::abs(row.estimate) / row.truth;
    const double spread = 2.0 * row.std / row.truth;
    out += "<line x1=\"" + Coord(to_px(ratio - spread)) + "\" y1=\"" + Coord(y) + "\" x2=\"" +
           Coord(to_px(ratio + spread)) + "\" y2=\"" + Coord(y) + "\" stroke=\"" + colour +
           "\" stroke-width=\"3\"/>\n<circle cx=\"" + Coord(to_px(ratio)) + "\" cy=\"" + Coord(y) +
           "\" r=\"5\" fill=\"" + colour + "\"/>\n";
  }
  out += "</svg>\n</figure>\n";
}

}  // namespace ipsim::app::plot
