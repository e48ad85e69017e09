#include "app/golden.h"

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/csv.h"
#include "app/png_io.h"
#include "test_support.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// Assertion helpers that print the whole message when they fail.
::testing::AssertionResult HasSubstr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

::testing::AssertionResult StartsWith(const std::string& text, const std::string& prefix) {
  if (text.rfind(prefix, 0) == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not start with '" << prefix << "'";
}

// All failure lines joined, for readable assertion messages and substring checks.
std::string Joined(const GoldenResult& result) {
  std::string text;
  for (const std::string& line : result.failures) text += line + "\n";
  return text;
}

Json Summary() {
  return Json::parse(R"({
    "scenario": "drawer_basic",
    "joints": {"drawer": {"type": "prismatic", "final_q": 0.25, "breakaway_time": 0.5}},
    "chosen_actions": [3, 1, 4],
    "counts": {"simulations": 128, "rounds": 3},
    "converged": true,
    "note": null
  })");
}

// ---------------------------------------------------------------------------------------------
// Summaries.

TEST(CompareSummariesTest, IdenticalSummariesPass) {
  const GoldenResult result = CompareSummaries(Summary(), Summary(), Tolerance{});
  EXPECT_TRUE(result.ok) << Joined(result);
  EXPECT_TRUE(result.failures.empty());
}

TEST(CompareSummariesTest, FloatWithinTolerancePasses) {
  Json actual = Summary();
  actual["joints"]["drawer"]["final_q"] = 0.25 * (1 + 1e-7);  // rtol 1e-6 allows 2.5e-7.
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{});
  EXPECT_TRUE(result.ok) << Joined(result);
}

TEST(CompareSummariesTest, FloatBeyondToleranceFailsNamingThePath) {
  Json actual = Summary();
  actual["joints"]["drawer"]["breakaway_time"] = 0.51;
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_TRUE(StartsWith(result.failures[0], "joints.drawer.breakaway_time: 0.51 vs golden 0.5"));
  EXPECT_TRUE(HasSubstr(result.failures[0], "|diff| 1.0e-02 > tol"));
}

TEST(CompareSummariesTest, ToleranceIsAbsolutePlusRelative) {
  Json actual = Summary();
  actual["joints"]["drawer"]["final_q"] = 0.35;  // |diff| 0.1.
  EXPECT_TRUE(CompareSummaries(actual, Summary(), Tolerance{0.1 - 0.25 * 0.1 + 1e-12, 0.1}).ok);
  EXPECT_FALSE(CompareSummaries(actual, Summary(), Tolerance{0.05, 0.1}).ok);
}

TEST(CompareSummariesTest, IntegerDifferingByOneFailsWhateverTheTolerance) {
  Json actual = Summary();
  actual["counts"]["simulations"] = 129;
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{1000.0, 1.0});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_EQ(result.failures[0], "counts.simulations: 129 vs golden 128");
}

TEST(CompareSummariesTest, SignedAndUnsignedIntegersCompareByValue) {
  const Json golden = {{"n", static_cast<unsigned>(7)}};
  EXPECT_TRUE(CompareSummaries(Json{{"n", 7}}, golden, Tolerance{}).ok);
  EXPECT_FALSE(CompareSummaries(Json{{"n", -7}}, golden, Tolerance{}).ok);
}

TEST(CompareSummariesTest, IntegerAgainstFloatComparesWithTolerance) {
  EXPECT_TRUE(CompareSummaries(Json{{"x", 3}}, Json{{"x", 3.0}}, Tolerance{}).ok);
  EXPECT_FALSE(CompareSummaries(Json{{"x", 3}}, Json{{"x", 3.5}}, Tolerance{}).ok);
}

TEST(CompareSummariesTest, ArrayElementDifferenceNamesTheIndex) {
  Json actual = Summary();
  actual["chosen_actions"][1] = 2;
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{});
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_EQ(result.failures[0], "chosen_actions[1]: 2 vs golden 1");
}

TEST(CompareSummariesTest, StringMismatchFails) {
  Json actual = Summary();
  actual["joints"]["drawer"]["type"] = "revolute";
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_EQ(result.failures[0], "joints.drawer.type: \"revolute\" vs golden \"prismatic\"");
}

TEST(CompareSummariesTest, BooleanAndNullMismatchFail) {
  Json actual = Summary();
  actual["converged"] = false;
  actual["note"] = "x";
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{});
  EXPECT_FALSE(result.ok);
  const std::string text = Joined(result);
  EXPECT_TRUE(HasSubstr(text, "converged: false vs golden true"));
  EXPECT_TRUE(HasSubstr(text, "note: a string (\"x\") but golden has null"));
}

TEST(CompareSummariesTest, TypeMismatchFails) {
  Json actual = Summary();
  actual["joints"]["drawer"]["final_q"] = "0.25";
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{});
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_TRUE(StartsWith(result.failures[0],
                         "joints.drawer.final_q: a string (\"0.25\") but golden has a number"));
}

TEST(CompareSummariesTest, MissingKeyFails) {
  Json actual = Summary();
  actual["joints"]["drawer"].erase("breakaway_time");
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_EQ(result.failures[0], "joints.drawer.breakaway_time: missing (golden has 0.5)");
}

TEST(CompareSummariesTest, ExtraKeyFails) {
  Json actual = Summary();
  actual["counts"]["retries"] = 2;
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_EQ(result.failures[0], "counts.retries: unexpected key, not in golden (2)");
}

TEST(CompareSummariesTest, ArrayLengthMismatchFails) {
  Json actual = Summary();
  actual["chosen_actions"].push_back(5);
  const GoldenResult result = CompareSummaries(actual, Summary(), Tolerance{});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_EQ(result.failures[0], "chosen_actions: array of 4 elements vs golden 3");
}

TEST(CompareSummariesTest, NanEqualsOnlyNan) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(CompareSummaries(Json{{"x", nan}}, Json{{"x", nan}}, Tolerance{}).ok);
  EXPECT_FALSE(CompareSummaries(Json{{"x", nan}}, Json{{"x", 1.0}}, Tolerance{}).ok);
  EXPECT_FALSE(CompareSummaries(Json{{"x", 1.0}}, Json{{"x", nan}}, Tolerance{}).ok);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(CompareSummaries(Json{{"x", inf}}, Json{{"x", inf}}, Tolerance{}).ok);
  EXPECT_FALSE(CompareSummaries(Json{{"x", -inf}}, Json{{"x", inf}}, Tolerance{}).ok);
}

TEST(CompareSummariesTest, ListsTenFailuresAndCountsTheRest) {
  Json actual = Json::object();
  Json golden = Json::object();
  for (int i = 0; i < 25; ++i) {
    const std::string key = std::string("k") + std::to_string(100 + i);
    actual[key] = i;
    golden[key] = i + 1;
  }
  const GoldenResult result = CompareSummaries(actual, golden, Tolerance{});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 11u) << Joined(result);
  EXPECT_EQ(result.failures[0], "k100: 0 vs golden 1");
  EXPECT_EQ(result.failures[10], "... and 15 more differences");
}

// ---------------------------------------------------------------------------------------------
// Series.

// 100 rows at t = 0, 0.01, ..., 0.99 of a drawer opening at constant speed.
world::TimeSeries DrawerSeries() {
  world::TimeSeries series;
  series.columns = {"t", "q_drawer", "qdot_drawer"};
  for (int i = 0; i < 100; ++i) series.rows.push_back({i / 100.0, i / 1000.0, 0.1});
  return series;
}

TEST(CompareSeriesTest, IdenticalSeriesPass) {
  const GoldenResult result = CompareSeries(DrawerSeries(), DrawerSeries(), Tolerance{});
  EXPECT_TRUE(result.ok) << Joined(result);
  EXPECT_TRUE(result.failures.empty());
}

TEST(CompareSeriesTest, CellsWithinTolerancePass) {
  world::TimeSeries actual = DrawerSeries();
  for (auto& row : actual.rows) row[1] += 5e-10;  // Below atol 1e-9.
  EXPECT_TRUE(CompareSeries(actual, DrawerSeries(), Tolerance{}).ok);
}

TEST(CompareSeriesTest, ColumnMismatchFails) {
  world::TimeSeries actual = DrawerSeries();
  actual.columns[2] = "qdot_door";
  const GoldenResult result = CompareSeries(actual, DrawerSeries(), Tolerance{});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_TRUE(HasSubstr(result.failures[0],
                        "first difference at column 2: 'qdot_door' vs golden 'qdot_drawer'"));

  world::TimeSeries fewer = DrawerSeries();
  fewer.columns.pop_back();
  for (auto& row : fewer.rows) row.pop_back();
  const GoldenResult fewer_result = CompareSeries(fewer, DrawerSeries(), Tolerance{});
  EXPECT_FALSE(fewer_result.ok);
  EXPECT_TRUE(HasSubstr(Joined(fewer_result), "2 columns vs golden 3"));
}

TEST(CompareSeriesTest, RowCountMismatchFails) {
  world::TimeSeries actual = DrawerSeries();
  actual.rows.pop_back();
  const GoldenResult result = CompareSeries(actual, DrawerSeries(), Tolerance{});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_EQ(result.failures[0], "row count 99 vs golden 100");
}

TEST(CompareSeriesTest, LateDivergenceReportsFirstTimeAndWorstChannel) {
  world::TimeSeries golden = DrawerSeries();
  world::TimeSeries actual = DrawerSeries();
  // q_drawer drifts slightly from row 35 on; qdot_drawer jumps far later, at row 60.
  for (int i = 35; i < 100; ++i) actual.rows[i][1] += 1e-3;
  for (int i = 60; i < 100; ++i) actual.rows[i][2] += 1.0;
  const GoldenResult result = CompareSeries(actual, golden, Tolerance{});
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 3u) << Joined(result);
  EXPECT_TRUE(
      StartsWith(result.failures[0], "first divergence at t=0.35 s in q_drawer (row 35): "));
  EXPECT_TRUE(HasSubstr(result.failures[0], " vs golden 0.035 (|diff| 1.0e-03 > tol "));
  EXPECT_TRUE(HasSubstr(result.failures[0],
                        "; worst channel qdot_drawer at t=0.6 s (row 60): 1.1 vs golden 0.1"));
  EXPECT_TRUE(StartsWith(result.failures[1],
                         "q_drawer: 65 of 100 rows out of tolerance, first at "
                         "t=0.35 s (row 35)"));
  EXPECT_TRUE(StartsWith(result.failures[2],
                         "qdot_drawer: 40 of 100 rows out of tolerance, first "
                         "at t=0.6 s (row 60)"));
}

TEST(CompareSeriesTest, NanCellsMatchOnlyNan) {
  world::TimeSeries golden = DrawerSeries();
  golden.rows[10][2] = std::numeric_limits<double>::quiet_NaN();
  world::TimeSeries actual = golden;
  EXPECT_TRUE(CompareSeries(actual, golden, Tolerance{}).ok);
  actual.rows[10][2] = 0.1;
  const GoldenResult result = CompareSeries(actual, golden, Tolerance{});
  EXPECT_FALSE(result.ok);
  EXPECT_TRUE(HasSubstr(Joined(result), "first divergence at t=0.1 s in qdot_drawer (row 10)"));
}

TEST(CompareSeriesTest, RaggedRowFails) {
  world::TimeSeries actual = DrawerSeries();
  actual.rows[5].pop_back();
  const GoldenResult result = CompareSeries(actual, DrawerSeries(), Tolerance{});
  EXPECT_FALSE(result.ok);
  EXPECT_TRUE(HasSubstr(Joined(result), "row 5 has 2 values vs golden 3"));
}

// ---------------------------------------------------------------------------------------------
// Run directories.

class CompareRunWithGoldenTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = ipsim::testing::TempRoot() / (std::string("ipsim_golden_test_") + info->name());
    fs::remove_all(root_);
    run_ = root_ / "run";
    golden_ = root_ / "golden";
    for (const fs::path& dir : {run_, golden_}) {
      fs::create_directories(dir);
      WriteText(dir / "summary.json", Summary().dump(2));
      WriteCsv((dir / "timeseries.csv").string(), DrawerSeries());
      WriteText(dir / "scenario.resolved.yaml", "name: drawer_basic\nseed: 7\nduration: 1.0\n");
    }
  }
  void TearDown() override { fs::remove_all(root_); }

  static void WriteText(const fs::path& path, const std::string& text) {
    std::ofstream file(path, std::ios::binary);
    file << text;
  }

  GoldenResult Compare() const {
    return CompareRunWithGolden(run_.string(), golden_.string(), Tolerance{});
  }

  fs::path root_;
  fs::path run_;
  fs::path golden_;
};

TEST_F(CompareRunWithGoldenTest, IdenticalRunPasses) {
  const GoldenResult result = Compare();
  EXPECT_TRUE(result.ok) << Joined(result);
  EXPECT_TRUE(result.failures.empty());
}

TEST_F(CompareRunWithGoldenTest, ExtraRunFilesAreIgnored) {
  WriteText(run_ / "report.html", "<html></html>");
  EXPECT_TRUE(Compare().ok);
}

TEST_F(CompareRunWithGoldenTest, SummaryJsonIsComparedWithTolerance) {
  Json summary = Summary();
  summary["joints"]["drawer"]["final_q"] = 0.25 * (1 + 1e-8);
  WriteText(run_ / "summary.json", summary.dump());  // Other formatting, same values.
  EXPECT_TRUE(Compare().ok) << Joined(Compare());

  summary["joints"]["drawer"]["breakaway_time"] = 0.51;
  WriteText(run_ / "summary.json", summary.dump());
  const GoldenResult result = Compare();
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_TRUE(StartsWith(result.failures[0],
                         "summary.json: joints.drawer.breakaway_time: 0.51 vs golden 0.5"));
}

TEST_F(CompareRunWithGoldenTest, CsvIsComparedAsSeries) {
  world::TimeSeries series = DrawerSeries();
  series.rows[42][1] += 0.01;
  WriteCsv((run_ / "timeseries.csv").string(), series);
  const GoldenResult result = Compare();
  EXPECT_FALSE(result.ok);
  ASSERT_FALSE(result.failures.empty());
  EXPECT_TRUE(StartsWith(result.failures[0],
                         "timeseries.csv: first divergence at t=0.42 s in q_drawer (row 42)"));
}

TEST_F(CompareRunWithGoldenTest, OtherFilesAreComparedByteForByte) {
  WriteText(run_ / "scenario.resolved.yaml", "name: drawer_basic\nseed: 8\nduration: 1.0\n");
  const GoldenResult result = Compare();
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_TRUE(StartsWith(result.failures[0], "scenario.resolved.yaml: differs from golden"));
  EXPECT_TRUE(HasSubstr(result.failures[0], "line 2"));
  EXPECT_TRUE(HasSubstr(result.failures[0], "'seed: 8' vs golden 'seed: 7'"));
}

TEST_F(CompareRunWithGoldenTest, FailuresComeInSortedFileOrder) {
  WriteText(golden_ / "b.txt", "b");
  WriteText(golden_ / "a.txt", "a");
  WriteText(run_ / "b.txt", "B");
  WriteText(run_ / "a.txt", "A");
  const GoldenResult result = Compare();
  ASSERT_EQ(result.failures.size(), 2u) << Joined(result);
  EXPECT_TRUE(StartsWith(result.failures[0], "a.txt: "));
  EXPECT_TRUE(StartsWith(result.failures[1], "b.txt: "));
}

TEST_F(CompareRunWithGoldenTest, MissingRunFileFails) {
  fs::remove(run_ / "timeseries.csv");
  const GoldenResult result = Compare();
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_TRUE(StartsWith(result.failures[0], "timeseries.csv: missing from run directory"));
}

TEST_F(CompareRunWithGoldenTest, MalformedRunFileFailsInsteadOfThrowing) {
  WriteText(run_ / "timeseries.csv", "t,q_drawer,qdot_drawer\n0,0,oops\n");
  WriteText(run_ / "summary.json", "{\"scenario\": ");
  const GoldenResult result = Compare();
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 2u) << Joined(result);
  EXPECT_TRUE(StartsWith(result.failures[0], "summary.json: "));
  EXPECT_TRUE(HasSubstr(result.failures[0], "not valid JSON"));
  EXPECT_TRUE(StartsWith(result.failures[1], "timeseries.csv: "));
  EXPECT_TRUE(HasSubstr(result.failures[1], "timeseries.csv:2:"));
}

TEST_F(CompareRunWithGoldenTest, MissingGoldenDirectorySaysHowToCreateIt) {
  fs::remove_all(golden_);
  const GoldenResult result = Compare();
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_TRUE(HasSubstr(result.failures[0], golden_.string()));
  EXPECT_TRUE(HasSubstr(result.failures[0], "ipsim golden update"));
}

TEST_F(CompareRunWithGoldenTest, EmptyGoldenDirectoryFails) {
  for (const auto& entry : fs::directory_iterator(golden_)) fs::remove(entry.path());
  const GoldenResult result = Compare();
  EXPECT_FALSE(result.ok);
  EXPECT_TRUE(HasSubstr(Joined(result), "holds no files"));
}

TEST_F(CompareRunWithGoldenTest, MissingRunDirectoryFails) {
  fs::remove_all(run_);
  const GoldenResult result = Compare();
  EXPECT_FALSE(result.ok);
  ASSERT_EQ(result.failures.size(), 1u) << Joined(result);
  EXPECT_TRUE(HasSubstr(result.failures[0], "run directory"));
}

// ---------------------------------------------------------------------------------------------
// Frames.

TEST(GoldenFramesTest, Fnv1aMatchesTheReferenceValues) {
  EXPECT_EQ(Fnv1a64(nullptr, 0), 0xcbf29ce484222325ULL);
  const std::uint8_t a[] = {'a'};
  EXPECT_EQ(Fnv1a64(a, 1), 0xaf63dc4c8601ec8cULL);
}

constexpr int kFrameWidth = 64;
constexpr int kFrameHeight = 48;

// A textured colour frame k (contrast at every scale, like the rendered wood and labels).
std::vector<std::uint8_t> TestColour(int k) {
  std::vector<std::uint8_t> rgb(3 * kFrameWidth * kFrameHeight);
  for (int v = 0; v < kFrameHeight; ++v)
    for (int u = 0; u < kFrameWidth; ++u)
      for (int c = 0; c < 3; ++c)
        rgb[3 * (v * kFrameWidth + u) + c] =
            static_cast<std::uint8_t>((u * 37 + v * 11 + c * 60 + k * 5) % 200 + 20);
  return rgb;
}

std::vector<float> TestDepth(int k) {
  std::vector<float> depth(kFrameWidth * kFrameHeight);
  for (size_t i = 0; i < depth.size(); ++i)
    depth[i] = i % 17 == 0 ? std::numeric_limits<float>::quiet_NaN()
                           : 1.0f + 0.001f * static_cast<float>((i * 7 + k) % 300);
  return depth;
}

std::string FramePath(const fs::path& run, const char* kind, int k) {
  char name[32];
  std::snprintf(name, sizeof(name), "%s_%04d.png", kind, k);
  return (run / "frames" / name).string();
}

// A run directory with three frames, and a golden folder made from it.
struct FramesFixture {
  fs::path run;
  fs::path golden;
  FramesFixture() {
    // One folder per test: CTest runs the tests of this file side by side.
    const fs::path root =
        ipsim::testing::TempRoot() /
        ("ipsim_test_golden_frames_" +
         std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root);
    run = root / "run";
    golden = root / "golden";
    fs::create_directories(run / "frames");
    fs::create_directories(golden);
    for (int k = 0; k < 3; ++k) {
      WriteRgbPng(FramePath(run, "rgb", k), kFrameWidth, kFrameHeight, TestColour(k));
      WriteDepthPng(FramePath(run, "depth", k), kFrameWidth, kFrameHeight, TestDepth(k));
    }
    WriteGoldenFrames(run.string(), golden.string());
  }
  GoldenResult Check() const {
    return CompareRunWithGolden(run.string(), golden.string(), Tolerance{});
  }
};

TEST(GoldenFramesTest, ManifestAndSmallReferencesAreWritten) {
  const FramesFixture f;
  const Json manifest = Json::parse(std::ifstream(f.golden / "frames.json"));
  ASSERT_EQ(manifest["frames"].size(), 3u);
  EXPECT_EQ(manifest["frames"][1]["depth_valid_pixels"],
            kFrameWidth * kFrameHeight - (kFrameWidth * kFrameHeight + 16) / 17);
  int width = 0, height = 0;
  ReadRgbPng((f.golden / "frames" / "rgb_0002.png").string(), &width, &height);
  EXPECT_EQ(width, kFrameWidth / 4);
  EXPECT_EQ(height, kFrameHeight / 4);
  EXPECT_TRUE(f.Check().ok) << Joined(f.Check());
}

TEST(GoldenFramesTest, ColourWithinTheToleranceEverywherePasses) {
  const FramesFixture f;
  std::vector<std::uint8_t> rgb = TestColour(1);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(rgb[i] + i % 7 - 3);
  WriteRgbPng(FramePath(f.run, "rgb", 1), kFrameWidth, kFrameHeight, rgb);
  const GoldenResult result = f.Check();
  EXPECT_TRUE(result.ok) << Joined(result);
}

TEST(GoldenFramesTest, PerturbedColourFrameFailsNamingTheFrameAndWorstPixel) {
  const FramesFixture f;
  std::vector<std::uint8_t> rgb = TestColour(1);
  // An 8 x 8 white patch at (16, 8): four blocks of the reference move far.
  for (int v = 8; v < 16; ++v)
    for (int u = 16; u < 24; ++u)
      for (int c = 0; c < 3; ++c) rgb[3 * (v * kFrameWidth + u) + c] = 255;
  WriteRgbPng(FramePath(f.run, "rgb", 1), kFrameWidth, kFrameHeight, rgb);
  const GoldenResult result = f.Check();
  ASSERT_FALSE(result.ok);
  const std::string text = Joined(result);
  EXPECT_NE(text.find("frames.json: frames/rgb_0001.png: 4 of 192"), std::string::npos) << text;
  EXPECT_NE(text.find("worst pixel"), std::string::npos) << text;
  EXPECT_EQ(text.find("rgb_0000"), std::string::npos) << text;
  EXPECT_EQ(text.find("rgb_0002"), std::string::npos) << text;
}

TEST(GoldenFramesTest, OneChangedDepthPixelFailsNamingTheFrame) {
  const FramesFixture f;
  std::vector<float> depth = TestDepth(2);
  depth[100] += 0.002f;
  WriteDepthPng(FramePath(f.run, "depth", 2), kFrameWidth, kFrameHeight, depth);
  const std::string text = Joined(f.Check());
  EXPECT_NE(text.find("frames/depth_0002.png: millimetre depth hash"), std::string::npos) << text;
  EXPECT_EQ(text.find("rgb_"), std::string::npos) << text;
}

TEST(GoldenFramesTest, AMissingFrameFails) {
  const FramesFixture f;
  fs::remove(FramePath(f.run, "rgb", 2));
  const std::string text = Joined(f.Check());
  EXPECT_NE(text.find("2 frames vs golden 3"), std::string::npos) << text;
}

}  // namespace
}  // namespace ipsim::app
