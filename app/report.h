#pragma once

/// @file
/// The run report: one self-contained HTML page a person opens in a browser.

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "app/plot_svg.h"
#include "world/time_series.h"

namespace ipsim::app {

/// A figure of channels against an abscissa other than time (e.g. entropy against motion):
/// column 0 of `series` is the abscissa, every other column one curve.
struct XyFigure {
  std::string title;    ///< Caption.
  std::string x_label;  ///< Abscissa label with its unit, e.g. "motion [m]".
  std::string y_label;  ///< Ordinate label with its unit.
  world::TimeSeries series;
};

/// A picture in a report: a PNG file, embedded into the page (a data URI), with its caption.
struct ReportImage {
  std::string caption;
  std::string png_file;  ///< Read when the report is written.
};

/// What a report shows.
struct ReportInput {
  std::string title;          ///< E.g. the scenario name.
  std::string scenario_yaml;  ///< The resolved scenario, shown verbatim (HTML-escaped).
  const nlohmann::json* summary = nullptr;    ///< summary.json, shown as a table.
  const world::TimeSeries* series = nullptr;  ///< Plotted as inline SVG figures.
  std::vector<XyFigure> xy_figures;           ///< Plotted after the time series.
  std::vector<ReportImage> images;            ///< Shown side by side after the summary.
  /// Interval figures (estimates with their spread against the truth), after the images.
  std::vector<std::pair<std::string, std::vector<plot::IntervalRow>>> interval_figures;
};

/// Writes `report.html` to `path`: the title, the summary as a table, one inline-SVG figure per
/// group of channels (joint positions "q_*", joint velocities "qdot_*", applied force "f_*"; any
/// other column group by the prefix before its first '_'), each against time "t", with axes, tick
/// labels, units and a legend; then the scenario text. No external resources (no scripts, fonts
/// or images from elsewhere: images are embedded). Throws std::runtime_error if the file cannot
/// be written or an image cannot be read.
void WriteReport(const std::string& path, const ReportInput& input);

}  // namespace ipsim::app
