#include "app/report.h"
#include "test_support.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;

size_t CountOccurrences(const std::string& text, const std::string& needle) {
  size_t count = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
    ++count;
  return count;
}

// The text of each <figure> element, in page order.
std::vector<std::string> Figures(const std::string& html) {
  std::vector<std::string> figures;
  for (size_t at = html.find("<figure"); at != std::string::npos;
       at = html.find("<figure", at + 1)) {
    figures.push_back(html.substr(at, html.find("</figure>", at) - at));
  }
  return figures;
}

// The stroke colours of the plotted series (not the legend swatches) in one figure.
std::vector<std::string> SeriesColours(const std::string& figure) {
  std::vector<std::string> colours;
  const std::string marker = "<path class=\"series\" stroke=\"";
  for (size_t at = figure.find(marker); at != std::string::npos; at = figure.find(marker, at + 1)) {
    const size_t begin = at + marker.size();
    colours.push_back(figure.substr(begin, figure.find('"', begin) - begin));
  }
  return colours;
}

// The path data of every plotted series in the page.
std::vector<std::string> SeriesPaths(const std::string& html) {
  std::vector<std::string> paths;
  for (size_t at = html.find("<path class=\"series\""); at != std::string::npos;
       at = html.find("<path class=\"series\"", at + 1)) {
    const size_t begin = html.find(" d=\"", at) + 4;
    paths.push_back(html.substr(begin, html.find('"', begin) - begin));
  }
  return paths;
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = ipsim::testing::TempRoot() /
           (std::string("ipsim_report_test_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);

    // 101 samples over one second: a drawer opening, a door swinging, a pulling force, a
    // stick-slip mode flag and one channel without a '_' in its name.
    series_.columns = {"t",   "q_drawer", "q_door", "qdot_drawer", "qdot_door", "f_x",
                       "f_y", "f_z",      "f_norm", "mode_drawer", "energy"};
    for (int i = 0; i <= 100; ++i) {
      const double t = i / 100.0;
      const double fx = 10.0 * std::sin(3.0 * t);
      const double fy = -2.0 + t;
      const double fz = 0.5;
      series_.rows.push_back({t, 0.3 * t * t, 1.2 * t, 0.6 * t, 1.2, fx, fy, fz,
                              std::sqrt(fx * fx + fy * fy + fz * fz), t < 0.5 ? 0.0 : 1.0,
                              0.5 * t * t});
    }
    summary_ = nlohmann::json::parse(R"({
      "scenario": "drawer <basic>",
      "joints": {"drawer": {"type": "prismatic", "final_q": 0.25, "breakaway_time": 0.5}},
      "chosen_actions": [3, 1, 4],
      "counts": {"simulations": 128}
    })");
    input_.title = "drawer_basic";
    input_.scenario_yaml = "name: drawer_basic\nnote: a < b && c > d \"quoted\"\n";
    input_.summary = &summary_;
    input_.series = &series_;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string WriteAndRead(const std::string& name, const ReportInput& input) {
    const std::string path = (dir_ / name).string();
    WriteReport(path, input);
    std::ifstream file(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  }

  fs::path dir_;
  world::TimeSeries series_;
  nlohmann::json summary_;
  ReportInput input_;
};

TEST_F(ReportTest, HasOneSvgFigurePerChannelGroup) {
  const std::string html = WriteAndRead("report.html", input_);
  ASSERT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  // Groups q, qdot, f, mode and energy.
  EXPECT_EQ(CountOccurrences(html, "<svg"), 5u);
  EXPECT_EQ(CountOccurrences(html, "</svg>"), 5u);
  const std::vector<std::string> figures = Figures(html);
  ASSERT_EQ(figures.size(), 5u);
  EXPECT_NE(figures[0].find("Joint positions"), std::string::npos);
  EXPECT_NE(figures[1].find("Joint velocities"), std::string::npos);
  EXPECT_NE(figures[2].find("Applied force"), std::string::npos);
  EXPECT_NE(figures[3].find("mode"), std::string::npos);
  EXPECT_NE(figures[4].find("energy"), std::string::npos);
  // Every column except time is drawn exactly once.
  EXPECT_EQ(SeriesPaths(html).size(), series_.columns.size() - 1);
}

TEST_F(ReportTest, LegendNamesEverySeriesInItsFigure) {
  const std::vector<std::string> figures = Figures(WriteAndRead("report.html", input_));
  ASSERT_EQ(figures.size(), 5u);
  const std::vector<std::vector<std::string>> expected = {{"q_drawer", "q_door"},
                                                          {"qdot_drawer", "qdot_door"},
                                                          {"f_x", "f_y", "f_z", "f_norm"},
                                                          {"mode_drawer"},
                                                          {"energy"}};
  for (size_t f = 0; f < figures.size(); ++f) {
    const size_t legend = figures[f].find("<g class=\"legend\">");
    ASSERT_NE(legend, std::string::npos) << "figure " << f;
    for (const std::string& name : expected[f]) {
      EXPECT_NE(figures[f].find(">" + name + "</text>", legend), std::string::npos)
          << name << " missing from the legend of figure " << f;
    }
  }
  // q_drawer must not show up in the velocity figure's legend just because it shares a prefix.
  EXPECT_EQ(figures[1].find(">q_drawer</text>"), std::string::npos);
}

TEST_F(ReportTest, SeriesInOneFigureHaveDistinctColours) {
  const std::vector<std::string> figures = Figures(WriteAndRead("report.html", input_));
  ASSERT_EQ(figures.size(), 5u);
  const std::vector<std::string> force_colours = SeriesColours(figures[2]);
  ASSERT_EQ(force_colours.size(), 4u);
  EXPECT_EQ(std::set<std::string>(force_colours.begin(), force_colours.end()).size(), 4u);

  // Beyond the fixed palette colours must stay distinct too.
  world::TimeSeries many;
  many.columns = {"t"};
  for (int c = 0; c < 25; ++c) many.columns.push_back("q_j" + std::to_string(c));
  for (int i = 0; i < 5; ++i) {
    std::vector<double> row = {i * 0.1};
    for (int c = 0; c < 25; ++c) row.push_back(c + i);
    many.rows.push_back(row);
  }
  ReportInput input;
  input.series = &many;
  const std::vector<std::string> many_figures = Figures(WriteAndRead("many.html", input));
  ASSERT_EQ(many_figures.size(), 1u);
  const std::vector<std::string> colours = SeriesColours(many_figures[0]);
  ASSERT_EQ(colours.size(), 25u);
  EXPECT_EQ(std::set<std::string>(colours.begin(), colours.end()).size(), 25u);
}

TEST_F(ReportTest, AxesHaveUnitsAndNiceTicks) {
  const std::vector<std::string> figures = Figures(WriteAndRead("report.html", input_));
  ASSERT_EQ(figures.size(), 5u);
  for (const std::string& figure : figures)
    EXPECT_NE(figure.find(">time t [s]</text>"), std::string::npos);
  EXPECT_NE(figures[0].find(">q [m or rad]</text>"), std::string::npos);
  EXPECT_NE(figures[1].find(">qdot [m/s or rad/s]</text>"), std::string::npos);
  EXPECT_NE(figures[2].find(">f [N]</text>"), std::string::npos);
  // Time spans [0, 1]: ticks every 0.2 s, labelled with one decimal.
  for (const char* tick : {">0.0</text>", ">0.2</text>", ">0.4</text>", ">1.0</text>"})
    EXPECT_NE(figures[0].find(tick), std::string::npos) << tick;
  // Positions span [0, 1.2] rad: ticks every 0.2, not at odd values such as 0.24.
  EXPECT_NE(figures[0].find(">1.2</text>"), std::string::npos);
  EXPECT_NE(figures[0].find(">0.6</text>"), std::string::npos);
  EXPECT_EQ(figures[0].find(">0.24</text>"), std::string::npos);
  EXPECT_EQ(figures[0].find(">1.4</text>"), std::string::npos);
}

TEST_F(ReportTest, ScenarioAndSummaryAreEscaped) {
  const std::string html = WriteAndRead("report.html", input_);
  EXPECT_NE(html.find("<pre class=\"yaml\">name: drawer_basic\nnote: a &lt; b &amp;&amp; c &gt; d "
                      "&quot;quoted&quot;\n</pre>"),
            std::string::npos);
  EXPECT_EQ(html.find("a < b"), std::string::npos);
  EXPECT_NE(html.find("drawer &lt;basic&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<basic>"), std::string::npos);
}

TEST_F(ReportTest, SummaryIsANestedTable) {
  const std::string html = WriteAndRead("report.html", input_);
  const size_t summary = html.find("<section id=\"summary\">");
  ASSERT_NE(summary, std::string::npos);
  const std::string section = html.substr(summary, html.find("</section>", summary) - summary);
  EXPECT_GE(CountOccurrences(section, "<table class=\"json\">"), 3u);  // Root, joints, drawer.
  EXPECT_NE(section.find("<th>final_q</th><td><span class=\"value\">0.25</span>"),
            std::string::npos);
  EXPECT_NE(section.find("<th>type</th><td><span class=\"value\">prismatic</span>"),
            std::string::npos);
  EXPECT_NE(section.find("[3, 1, 4]"), std::string::npos);
  EXPECT_NE(section.find("128"), std::string::npos);
}

TEST_F(ReportTest, IsSelfContained) {
  const std::string html = WriteAndRead("report.html", input_);
  EXPECT_EQ(html.find("http"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
}

TEST_F(ReportTest, SameInputGivesSameBytes) {
  const std::string first = WriteAndRead("first.html", input_);
  const std::string second = WriteAndRead("second.html", input_);
  EXPECT_FALSE(first.empty());
  EXPECT_EQ(first, second);
}

TEST_F(ReportTest, LargeSeriesIsThinnedButKeepsItsPeak) {
  world::TimeSeries big;
  big.columns = {"t", "q_drawer"};
  const int n = 100000;
  for (int i = 0; i < n; ++i) big.rows.push_back({i * 1e-4, i == 54321 ? 5.0 : 0.001 * (i % 7)});
  ReportInput input;
  input.series = &big;
  const std::string html = WriteAndRead("big.html", input);
  const std::vector<std::string> paths = SeriesPaths(html);
  ASSERT_EQ(paths.size(), 1u);
  const size_t vertices = CountOccurrences(paths[0], "M") + CountOccurrences(paths[0], "L");
  EXPECT_LE(vertices, 2000u);
  EXPECT_GE(vertices, 1000u);
  // The single spike at 5 sets the top of the y axis only if thinning kept it.
  EXPECT_NE(html.find(">5</text>"), std::string::npos);
  EXPECT_EQ(html, WriteAndRead("big_again.html", input));
}

TEST_F(ReportTest, NonFiniteSamplesBreakTheLineInsteadOfPrintingNan) {
  world::TimeSeries gaps;
  gaps.columns = {"t", "q_drawer"};
  for (int i = 0; i < 10; ++i) gaps.rows.push_back({i * 0.1, static_cast<double>(i)});
  gaps.rows[4][1] = std::numeric_limits<double>::quiet_NaN();
  gaps.rows[7][1] = std::numeric_limits<double>::infinity();
  ReportInput input;
  input.series = &gaps;
  const std::string html = WriteAndRead("gaps.html", input);
  const std::vector<std::string> paths = SeriesPaths(html);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(paths[0].find("nan"), std::string::npos);
  EXPECT_EQ(paths[0].find("inf"), std::string::npos);
  EXPECT_EQ(CountOccurrences(paths[0], "M"), 3u);  // Rows 0-3, 5-6 and 8-9.
  EXPECT_EQ(CountOccurrences(paths[0], "L"), 5u);
}

TEST_F(ReportTest, WorksWithoutSummaryOrSeries) {
  ReportInput input;
  input.title = "empty <run>";
  const std::string html = WriteAndRead("empty.html", input);
  EXPECT_NE(html.find("<h1>empty &lt;run&gt;</h1>"), std::string::npos);
  EXPECT_EQ(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("No time series"), std::string::npos);
}

TEST_F(ReportTest, UnwritablePathIsAnError) {
  const std::string path = (dir_ / "no_such_dir" / "report.html").string();
  EXPECT_THROW(WriteReport(path, input_), std::runtime_error);
}

TEST(ReportXyFigure, PlotsAgainstItsOwnAbscissaWithItsLabels) {
  const fs::path dir = ipsim::testing::TempRoot() / "ipsim_report_xy";
  fs::create_directories(dir);
  ReportInput input;
  input.title = "estimate";
  world::TimeSeries entropy;
  entropy.columns = {"motion", "entropy"};
  for (int k = 0; k < 20; ++k) entropy.rows.push_back({0.01 * k, 3.0 - 0.4 * k});
  input.xy_figures.push_back({"Entropy against motion", "motion [m]", "entropy [nats]", entropy});
  const std::string path = (dir / "report.html").string();
  WriteReport(path, input);
  std::ifstream file(path, std::ios::binary);
  const std::string html((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  fs::remove_all(dir);
  EXPECT_EQ(CountOccurrences(html, "<svg"), 1u);
  EXPECT_NE(html.find("Entropy against motion"), std::string::npos);
  EXPECT_NE(html.find(">motion [m]<"), std::string::npos);
  EXPECT_NE(html.find(">entropy [nats]<"), std::string::npos);
  EXPECT_NE(html.find("aria-label=\"Entropy against motion against motion [m]\""),
            std::string::npos);
  EXPECT_EQ(html.find("time t [s]"), std::string::npos);
}

TEST(ReportIntervalFigure, DrawsEachEstimateWithItsSpreadAgainstTheTruth) {
  std::string html;
  plot::AppendIntervalFigure("Friction", {{"slide: kinetic friction [N]", 1.09, 0.02, 1.0, true},
                                          {"slide: stiction [N]", 0.0, 5.0, 2.9, false},
                                          {"unknown truth", 1.0, 0.1, 0.0, true}},
                             &html);
  EXPECT_EQ(CountOccurrences(html, "<svg"), 1u);
  // A dot per row with a known truth; the prior's in grey, the measured one in blue.
  EXPECT_EQ(CountOccurrences(html, "<circle"), 2u);
  EXPECT_EQ(CountOccurrences(html, "fill=\"#999999\""), 1u);
  EXPECT_EQ(CountOccurrences(html, "fill=\"#1f77b4\""), 1u);
  EXPECT_NE(html.find("1.090 ± 0.020 (true 1.000)"), std::string::npos);
  EXPECT_NE(html.find("0.000 ± 5.000 (true 2.900), prior"), std::string::npos);
  EXPECT_NE(html.find("estimate / truth"), std::string::npos);
}

TEST(ReportImages, AreEmbeddedAndAMissingOneIsAnError) {
  const fs::path dir = ipsim::testing::TempRoot() / "ipsim_report_images";
  fs::create_directories(dir);
  {
    std::ofstream png(dir / "a.png", std::ios::binary);
    png << "PNGDATA";
  }
  ReportInput input;
  input.images.push_back({"a picture", (dir / "a.png").string()});
  WriteReport((dir / "report.html").string(), input);
  std::ifstream file(dir / "report.html", std::ios::binary);
  const std::string html((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  // "PNGDATA" in base64.
  EXPECT_NE(html.find("src=\"data:image/png;base64,UE5HREFUQQ==\""), std::string::npos);
  EXPECT_NE(html.find("<figcaption>a picture</figcaption>"), std::string::npos);
  input.images.push_back({"gone", (dir / "missing.png").string()});
  EXPECT_THROW(WriteReport((dir / "report2.html").string(), input), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ipsim::app
