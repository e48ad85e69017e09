#include "app/csv.h"
#include "test_support.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;

// Gives each test its own empty directory, so tests can run in parallel under CTest.
class CsvTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = ipsim::testing::TempRoot() /
           (std::string("ipsim_csv_test_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string PathOf(const std::string& name) const { return (dir_ / name).string(); }

  static std::string ReadBytes(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  }

  static void WriteBytes(const std::string& path, const std::string& text) {
    std::ofstream file(path, std::ios::binary);
    file << text;
  }

  // Expects `function` to throw std::runtime_error whose message contains `expected`.
  template <typename Function>
  static void ExpectErrorContaining(Function function, const std::string& expected) {
    try {
      function();
      ADD_FAILURE() << "expected an error containing '" << expected << "'";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
          << "message: " << e.what() << "\nexpected to contain: " << expected;
    }
  }

  fs::path dir_;
};

TEST_F(CsvTest, RoundTripIsBitExactForAwkwardDoubles) {
  const std::vector<double> values = {
      0.1,
      0.2 + 0.1,  // 0.30000000000000004: needs all 17 digits.
      1.0 / 3.0,
      1e-300,
      -0.0,
      0.0,
      1e300,
      -2.5e-17,
      123456789.123456789,
      9007199254740993.0,  // 2^53 + 1 rounds to 2^53; must still read back identically.
      std::numeric_limits<double>::max(),
      std::numeric_limits<double>::lowest(),
      std::numeric_limits<double>::min(),
      std::numeric_limits<double>::denorm_min(),
      std::numeric_limits<double>::epsilon(),
      std::numeric_limits<double>::infinity(),
      -std::numeric_limits<double>::infinity(),
  };
  world::TimeSeries series;
  series.columns = {"t", "q_drawer"};
  for (size_t i = 0; i < values.size(); ++i)
    series.rows.push_back({static_cast<double>(i) * 0.01, values[i]});
  series.rows.push_back({1.0, std::numeric_limits<double>::quiet_NaN()});

  const std::string path = PathOf("series.csv");
  WriteCsv(path, series);
  const world::TimeSeries read = ReadCsv(path);

  ASSERT_EQ(read.columns, series.columns);
  ASSERT_EQ(read.rows.size(), series.rows.size());
  for (size_t r = 0; r + 1 < series.rows.size(); ++r) {
    for (size_t c = 0; c < 2; ++c) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(read.rows[r][c]),
                std::bit_cast<std::uint64_t>(series.rows[r][c]))
          << "row " << r << " column " << c << ": wrote " << series.rows[r][c] << ", read "
          << read.rows[r][c];
    }
  }
  EXPECT_TRUE(std::isnan(read.rows.back()[1]));
  EXPECT_TRUE(std::signbit(read.rows[4][1])) << "-0.0 must keep its sign";
}

TEST_F(CsvTest, WritesShortestTextAndRewritesByteIdentically) {
  world::TimeSeries series;
  series.columns = {"t", "q_drawer", "f_norm"};
  series.rows = {{0.0, 0.1, -0.0}, {0.01, 1e-300, 1e21}, {0.02, 0.30000000000000004, 2.5}};
  const std::string first = PathOf("first.csv");
  WriteCsv(first, series);
  EXPECT_EQ(ReadBytes(first),
            "t,q_drawer,f_norm\n"
            "0,0.1,-0\n"
            "0.01,1e-300,1e+21\n"
            "0.02,0.30000000000000004,2.5\n");

  const std::string second = PathOf("second.csv");
  WriteCsv(second, ReadCsv(first));
  EXPECT_EQ(ReadBytes(second), ReadBytes(first));
}

TEST_F(CsvTest, HeaderOnlyFileHasNoRows) {
  const std::string path = PathOf("header_only.csv");
  WriteCsv(path, world::TimeSeries{{"t", "q_a"}, {}});
  const world::TimeSeries read = ReadCsv(path);
  EXPECT_EQ(read.columns, (std::vector<std::string>{"t", "q_a"}));
  EXPECT_TRUE(read.rows.empty());
}

TEST_F(CsvTest, ReadsHandWrittenCsvWithBlanksAndCrLf) {
  const std::string path = PathOf("hand.csv");
  WriteBytes(path, "t, q_a\r\n0, +1.5\r\n\r\n0.5 ,-2e3\r\n");
  const world::TimeSeries read = ReadCsv(path);
  EXPECT_EQ(read.columns, (std::vector<std::string>{"t", "q_a"}));
  ASSERT_EQ(read.rows.size(), 2u);
  EXPECT_EQ(read.rows[0], (std::vector<double>{0.0, 1.5}));
  EXPECT_EQ(read.rows[1], (std::vector<double>{0.5, -2000.0}));
}

TEST_F(CsvTest, NonNumericCellNamesPathAndLine) {
  const std::string path = PathOf("bad_cell.csv");
  WriteBytes(path, "t,q_a\n0,1\n0.1,abc\n0.2,3\n");
  ExpectErrorContaining([&] { ReadCsv(path); }, path + ":3:");
  ExpectErrorContaining([&] { ReadCsv(path); }, "'abc'");
  ExpectErrorContaining([&] { ReadCsv(path); }, "q_a");
}

TEST_F(CsvTest, TrailingGarbageInCellIsAnError) {
  const std::string path = PathOf("trailing.csv");
  WriteBytes(path, "t,q_a\n0,1.5x\n");
  ExpectErrorContaining([&] { ReadCsv(path); }, path + ":2:");
}

TEST_F(CsvTest, EmptyCellIsAnError) {
  const std::string path = PathOf("empty_cell.csv");
  WriteBytes(path, "t,q_a\n0,\n");
  ExpectErrorContaining([&] { ReadCsv(path); }, path + ":2:");
}

TEST_F(CsvTest, RowOfWrongLengthNamesPathAndLine) {
  const std::string path = PathOf("ragged.csv");
  WriteBytes(path, "t,q_a,q_b\n0,1,2\n0.1,1,2\n0.2,1\n");
  ExpectErrorContaining([&] { ReadCsv(path); }, path + ":4:");
  ExpectErrorContaining([&] { ReadCsv(path); }, "2 cells but the header has 3 columns");
}

TEST_F(CsvTest, OutOfRangeValueIsAnError) {
  const std::string path = PathOf("range.csv");
  WriteBytes(path, "t\n1e400\n");
  ExpectErrorContaining([&] { ReadCsv(path); }, path + ":2:");
}

TEST_F(CsvTest, MissingFileNamesPath) {
  const std::string path = PathOf("does_not_exist.csv");
  ExpectErrorContaining([&] { ReadCsv(path); }, path);
  ExpectErrorContaining([&] { ReadCsv(path); }, "cannot open");
}

TEST_F(CsvTest, EmptyFileIsAnError) {
  const std::string path = PathOf("empty.csv");
  WriteBytes(path, "");
  ExpectErrorContaining([&] { ReadCsv(path); }, "expected a header line");
}

TEST_F(CsvTest, UnwritablePathIsAnError) {
  const std::string path = PathOf("no_such_dir/series.csv");
  ExpectErrorContaining([&] { WriteCsv(path, world::TimeSeries{{"t"}, {{0.0}}}); }, path);
}

TEST_F(CsvTest, RowOfWrongLengthIsNotWritten) {
  world::TimeSeries series{{"t", "q_a"}, {{0.0, 1.0}, {0.1}}};
  ExpectErrorContaining([&] { WriteCsv(PathOf("ragged.csv"), series); }, "row 1 has 1 values");
}

TEST_F(CsvTest, ColumnNameWithCommaIsNotWritten) {
  world::TimeSeries series{{"t", "q_a,b"}, {{0.0, 1.0}}};
  ExpectErrorContaining([&] { WriteCsv(PathOf("comma.csv"), series); }, "q_a,b");
}

}  // namespace
}  // namespace ipsim::app
