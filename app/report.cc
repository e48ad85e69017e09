#include "app/report.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/plot_svg.h"

namespace ipsim::app {
namespace {

using plot::AppendFigure;
using plot::AppendIntervalFigure;
using plot::Cell;
using plot::ChannelGroup;
using plot::FormatShortest;
using plot::GroupChannels;
using plot::HtmlEscape;

// ---------------------------------------------------------------------------------------------
// The summary as nested tables.

std::string JsonScalarText(const nlohmann::json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) return FormatShortest(value.get<double>());
  return value.dump();  // Integers, booleans and null have one obvious spelling.
}

void AppendJson(const nlohmann::json& value, std::string* html) {
  std::string& out = *html;
  if (value.is_object()) {
    if (value.empty()) {
      out += "<span class=\"empty\">{}</span>";
      return;
    }
    out += "<table class=\"json\">\n";
    for (auto it = value.begin(); it != value.end(); ++it) {
      out += "<tr><th>" + HtmlEscape(it.key()) + "</th><td>";
      AppendJson(it.value(), html);
      out += "</td></tr>\n";
    }
    out += "</table>";
    return;
  }
  if (value.is_array()) {
    if (value.empty()) {
      out += "<span class=\"empty\">[]</span>";
      return;
    }
    // Short lists of plain values (a pose, a few indices) read best on one line.
    const bool all_scalar = std::all_of(value.begin(), value.end(),
                                        [](const nlohmann::json& e) { return !e.is_structured(); });
    if (all_scalar && value.size() <= 16) {
      out += "<span class=\"value\">[";
      for (size_t i = 0; i < value.size(); ++i) {
        if (i > 0) out += ", ";
        out += HtmlEscape(JsonScalarText(value[i]));
      }
      out += "]</span>";
      return;
    }
    out += "<table class=\"json\">\n";
    for (size_t i = 0; i < value.size(); ++i) {
      out += "<tr><th>[" + std::to_string(i) + "]</th><td>";
      AppendJson(value[i], html);
      out += "</td></tr>\n";
    }
    out += "</table>";
    return;
  }
  out += "<span class=\"value\">" + HtmlEscape(JsonScalarText(value)) + "</span>";
}

// ---------------------------------------------------------------------------------------------

constexpr const char* kStyle =
    R"(body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif;
  margin: 0 auto; max-width: 1100px; padding: 1.5em 2em; color: #222; background: #fafafa; }
h1 { font-size: 1.6em; margin: 0 0 0.2em; }
h2 { font-size: 1.25em; border-bottom: 2px solid #ddd; padding-bottom: 0.2em; margin-top: 1.6em; }
p.meta, p.note { color: #666; font-size: 0.9em; margin: 0.3em 0; }
nav a { margin-right: 1em; color: #1f5fa8; text-decoration: none; }
figure.plot { background: #fff; border: 1px solid #ddd; border-radius: 6px; margin: 1em 0;
  padding: 0.6em 1em; overflow-x: auto; }
figure.plot figcaption { font-weight: 600; margin-bottom: 0.3em; }
svg { font-size: 12px; font-family: inherit; max-width: 100%; height: auto; }
svg .frame { fill: #fff; stroke: #888; stroke-width: 1; }
svg .grid line { stroke: #e6e6e6; stroke-width: 1; }
svg .ticks line { stroke: #888; stroke-width: 1; }
svg .ticks text { fill: #444; }
svg .axis-label { fill: #222; font-size: 13px; }
svg .no-data { fill: #999; font-style: italic; }
svg .series { fill: none; stroke-width: 1.5; stroke-linejoin: round; stroke-linecap: round; }
svg .legend rect { fill: #fff; stroke: #ccc; }
svg .legend line { stroke-width: 2.5; }
table.json { border-collapse: collapse; background: #fff; font-size: 0.92em; }
table.json th, table.json td { border: 1px solid #ddd; padding: 0.25em 0.6em; text-align: left;
  vertical-align: top; }
table.json th { background: #f2f4f7; font-weight: 600; white-space: nowrap; }
table.json table.json { margin: 0; width: 100%; }
span.value { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, monospace; }
span.empty { color: #999; }
div.images { display: flex; flex-wrap: wrap; gap: 1em; margin: 1em 0; }
div.images figure { margin: 0; }
div.images img { max-width: 100%; width: 480px; border: 1px solid #ddd; border-radius: 4px; }
pre.yaml { background: #fff; border: 1px solid #ddd; border-radius: 6px; padding: 1em;
  overflow-x: auto; font-size: 0.88em; line-height: 1.35; }
)";

/// The bytes of `data` in base64 (RFC 4648, with padding), for data URIs.
std::string Base64(const std::string& data) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (size_t i = 0; i < data.size(); i += 3) {
    const size_t n = std::min<size_t>(3, data.size() - i);
    std::uint32_t chunk = 0;
    for (size_t k = 0; k < 3; ++k)
      chunk = (chunk << 8) | (k < n ? static_cast<unsigned char>(data[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? kDigits[(chunk >> (18 - 6 * k)) & 0x3f] : '=';
  }
  return out;
}

void AppendImages(const std::vector<ReportImage>& images, std::string* html) {
  if (images.empty()) return;
  *html += "<div class=\"images\">\n";
  for (const ReportImage& image : images) {
    std::ifstream file(image.png_file, std::ios::binary);
    if (!file) throw std::runtime_error(image.png_file + ": cannot read image for the report");
    const std::string bytes((std::istreambuf_iterator<char>(file)),
                            std::istreambuf_iterator<char>());
    *html += "<figure><img alt=\"" + HtmlEscape(image.caption) + "\" src=\"data:image/png;base64," +
             Base64(bytes) + "\"><figcaption>" + HtmlEscape(image.caption) +
             "</figcaption></figure>\n";
  }
  *html += "</div>\n";
}

std::string BuildReport(const ReportInput& input) {
  const std::string title = input.title.empty() ? "ipsim run" : input.title;
  std::string html;
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>" + HtmlEscape(title) + " \xe2\x80\x94 ipsim report</title>\n";
  html += "<style>\n" + std::string(kStyle) + "</style>\n</head>\n<body>\n";
  html += "<header>\n<h1>" + HtmlEscape(title) + "</h1>\n";

  const world::TimeSeries* series = input.series;
  int time_column = -1;
  if (series != nullptr) {
    time_column = series->FindColumn("t");
    std::string meta = std::to_string(series->rows.size()) + " samples of " +
                       std::to_string(series->columns.size()) + " columns";
    if (time_column >= 0 && !series->rows.empty()) {
      meta += ", t from " + FormatShortest(Cell(*series, 0, time_column)) + " s to " +
              FormatShortest(Cell(*series, series->rows.size() - 1, time_column)) + " s";
    }
    html += "<p class=\"meta\">" + HtmlEscape(meta) + "</p>\n";
  }
  html +=
      "<nav><a href=\"#summary\">Summary</a><a href=\"#figures\">Time series</a>"
      "<a href=\"#scenario\">Scenario</a></nav>\n</header>\n";

  html += "<section id=\"summary\">\n<h2>Summary</h2>\n";
  if (input.summary != nullptr) {
    AppendJson(*input.summary, &html);
    html += "\n";
  } else {
    html += "<p class=\"note\">No summary.</p>\n";
  }
  AppendImages(input.images, &html);
  for (const auto& [title, rows] : input.interval_figures) AppendIntervalFigure(title, rows, &html);
  html += "</section>\n";

  html += "<section id=\"figures\">\n<h2>Time series</h2>\n";
  const std::vector<ChannelGroup> groups =
      series != nullptr ? GroupChannels(*series, time_column) : std::vector<ChannelGroup>{};
  if (groups.empty()) html += "<p class=\"note\">No time series recorded.</p>\n";
  for (const ChannelGroup& group : groups) AppendFigure(*series, time_column, group, &html);
  for (const XyFigure& figure : input.xy_figures) {
    ChannelGroup group{"xy", {}, figure.title, figure.x_label, figure.y_label};
    for (size_t c = 1; c < figure.series.columns.size(); ++c)
      group.columns.push_back(static_cast<int>(c));
    AppendFigure(figure.series, 0, group, &html);
  }
  html += "</section>\n";

  html += "<section id=\"scenario\">\n<h2>Scenario</h2>\n";
  if (input.scenario_yaml.empty()) {
    html += "<p class=\"note\">No scenario text.</p>\n";
  } else {
    html += "<pre class=\"yaml\">" + HtmlEscape(input.scenario_yaml) + "</pre>\n";
  }
  html += "</section>\n</body>\n</html>\n";
  return html;
}

}  // namespace

void WriteReport(const std::string& path, const ReportInput& input) {
  const std::string html = BuildReport(input);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw std::runtime_error(path + ": cannot open report for writing");
  file.write(html.data(), static_cast<std::streamsize>(html.size()));
  file.close();
  if (!file) throw std::runtime_error(path + ": cannot write report");
}

}  // namespace ipsim::app
