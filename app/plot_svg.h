#pragma once

/// @file
/// Inline-SVG line plots of time series for the HTML report (report.h): channels grouped by name
/// prefix, "nice" axis ticks, thinning of long series, legends. The SVG is text to be embedded
/// in an HTML page; no external resources.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "world/time_series.h"

namespace ipsim::app::plot {

/// One figure: the channels (columns of a series) drawn against one abscissa column.
struct ChannelGroup {
  /// The channels' common name prefix ("q" for q_*), which picks the title and axis label.
  std::string prefix;
  std::vector<int> columns;
  // Set for figures against another abscissa than time (XyFigure); empty: from the prefix.
  std::string title;
  std::string x_label;
  std::string y_label;
};

/// Groups every column of `series` but `time_column` by the prefix before its first '_', in
/// order of first appearance, so that the figure order follows the CSV's column order.
std::vector<ChannelGroup> GroupChannels(const world::TimeSeries& series, int time_column);

/// Appends `group` of `series` as a <figure> holding an inline <svg> to `html`: the channels
/// against column `time_column` (the row index if negative), with axes, tick labels, units and a
/// legend; series longer than 2000 samples are thinned to the minimum and maximum of 1000 equal
/// intervals (and say so).
void AppendFigure(const world::TimeSeries& series, int time_column, const ChannelGroup& group,
                  std::string* html);

/// One row of an interval figure: an estimate with its standard deviation against the truth.
struct IntervalRow {
  std::string label;      ///< E.g. "drawer_slide: kinetic friction [N]".
  double estimate = 0.0;  ///< The estimate's mean.
  double std = 0.0;       ///< Its standard deviation.
  double truth = 0.0;     ///< The true value; rows with a truth not above 0 show no ratio.
  bool measured = true;   ///< False: the estimate is its prior (drawn, but marked so).
};

/// Appends a <figure> with an inline <svg> of `rows`: per row the estimate and its ±2σ interval
/// as multiples of the true value (1 = the truth, drawn as a vertical line), with the numbers
/// written beside it.
void AppendIntervalFigure(const std::string& title, const std::vector<IntervalRow>& rows,
                          std::string* html);

/// `text` with the five characters that HTML (and SVG) give a meaning escaped, so it shows
/// verbatim.
std::string HtmlEscape(std::string_view text);

/// The shortest text that reads back as `value` (locale-independent).
std::string FormatShortest(double value);

/// The cell of `series` at `row`, `column`: the row index for a negative column, NaN where the
/// row is short.
double Cell(const world::TimeSeries& series, size_t row, int column);

}  // namespace ipsim::app::plot
