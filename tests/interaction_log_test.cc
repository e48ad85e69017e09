// Recorded interaction logs: the file format's round trip, its error reporting on truncated and
// corrupt files, and their replay through robot::Backend.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "robot/replay_backend.h"
#include "sensors/interaction_log.h"
#include "test_support.h"
#include "tiny_log_header.h"

namespace ipsim::sensors {
namespace {

namespace fs = std::filesystem;

/// A fresh path under the temporary folder, unique to the running test.
fs::path TempLog(const std::string& suffix = "") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = ipsim::testing::TempRoot() / "ipsim_interaction_log_test";
  fs::create_directories(dir);
  const fs::path path =
      dir / (std::string(info->test_suite_name()) + "." + info->name() + suffix + ".log");
  fs::remove(path);
  return path;
}

std::vector<char> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const fs::path& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// A tiny 3 x 2 camera so that frames stay small enough to cut a log at every byte.
LogHeader SmallHeader() {
  LogHeader h = ipsim::testing::TinyLogHeader();
  h.metadata = "lab run 7, WAM + RBO hand, \xC3\xA9t\xC3\xA9\n";
  h.metadata += '\0';  // Free text is bytes: not even a NUL ends it.
  h.metadata += "tail";
  return h;
}

common::RgbdFrame Frame(double time, float base) {
  common::RgbdFrame f;
  f.time = time;
  f.width = 3;
  f.height = 2;
  // Wrapped into a byte in integers: converting a float above 255 to uint8_t is undefined.
  for (int i = 0; i < 18; ++i)
    f.rgb.push_back(static_cast<std::uint8_t>((i * 14 + static_cast<int>(base)) % 256));
  f.depth_m = {base,
               1.0f / 3.0f,
               std::numeric_limits<float>::quiet_NaN(),
               -0.0f,  // Bit-exact: the sign of zero must survive.
               std::numeric_limits<float>::denorm_min(),
               7.5f};
  return f;
}

common::Wrench MakeWrench(double time, double scale) {
  return {time, Eigen::Vector3d(1.0, -2.0, 0.1) * scale, Eigen::Vector3d(0.01, 1e-300, -3.0)};
}

common::ArmState Arm(double time, double q0) {
  common::ArmState a;
  a.time = time;
  a.q = Eigen::Vector3d(q0, std::numbers::pi / 7.0, -1e-12);
  a.qdot = Eigen::Vector3d(0.5, -0.25, 0.0);
  a.torque = Eigen::Vector3d(10.0 / 3.0, 0.0, -2.0);
  return a;
}

bool SameBits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

void ExpectBitExact(const common::RgbdFrame& a, const common::RgbdFrame& b) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.time), std::bit_cast<std::uint64_t>(b.time));
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.rgb, b.rgb);
  ASSERT_EQ(a.depth_m.size(), b.depth_m.size());
  for (std::size_t i = 0; i < a.depth_m.size(); ++i) {
    EXPECT_TRUE(SameBits(a.depth_m[i], b.depth_m[i])) << "pixel " << i;
  }
}

/// Writes a small log with every record type, interleaved, and returns the byte offset at which
/// each record (the header first, the end-of-log record last) starts, plus the file size.
std::vector<std::uint64_t> WriteSmallLog(const fs::path& path) {
  std::vector<std::uint64_t> starts = {12};  // The header record follows magic and version.
  LogWriter writer(path, SmallHeader());
  const auto mark = [&] {
    writer.Flush();
    starts.push_back(fs::file_size(path));
  };
  mark();  // Start of the first data record.
  writer.Append(Arm(0.0, 0.1));
  mark();
  writer.Append(MakeWrench(0.0, 1.0));
  mark();
  writer.Append(Frame(0.033, 10.0f));
  mark();
  writer.Append(HandCommandRecord{0.04, 0.5});
  mark();
  writer.Append(Arm(0.05, 0.2));
  mark();
  writer.Append(MakeWrench(0.05, 2.0));
  mark();
  writer.Append(Frame(0.066, 20.0f));
  mark();
  writer.Close();
  starts.push_back(fs::file_size(path));
  return starts;
}

TEST(Crc32Test, MatchesTheStandardCheckValue) {
  const std::string text = "123456789";
  const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()),
                                            text.size());
  EXPECT_EQ(Crc32(bytes), 0xCBF43926u);
  // Continuing a checksum equals checksumming the concatenation.
  EXPECT_EQ(Crc32(bytes.subspan(4), Crc32(bytes.first(4))), 0xCBF43926u);
  EXPECT_EQ(Crc32({}), 0u);
}

TEST(InteractionLogTest, EveryRecordTypeAndTheHeaderRoundTripBitExact) {
  const fs::path path = TempLog();
  WriteSmallLog(path);
  const LogReadResult read = ReadInteractionLog(path);
  ASSERT_FALSE(read.error) << read.error->what();

  const LogHeader expected = SmallHeader();
  const LogHeader& h = read.log.header;
  EXPECT_EQ(h.num_arm_joints, 3);
  EXPECT_EQ(h.camera.intrinsics.width, 3);
  EXPECT_EQ(h.camera.intrinsics.height, 2);
  EXPECT_EQ(h.camera.intrinsics.fx, 100.0);
  EXPECT_EQ(h.camera.intrinsics.fy, 101.0);
  EXPECT_EQ(h.camera.intrinsics.cx, 1.25);
  EXPECT_EQ(h.camera.intrinsics.cy, 0.75);
  EXPECT_EQ(h.camera.intrinsics.near, 0.2);
  EXPECT_EQ(h.camera.intrinsics.far, 8.0);
  EXPECT_EQ(h.camera.X_WC.R, expected.camera.X_WC.R);  // Exact: every bit of the rotation survives.
  EXPECT_EQ(h.camera.X_WC.p, expected.camera.X_WC.p);
  EXPECT_EQ(h.depth_encoding, DepthEncoding::kFloat32Metres);
  EXPECT_EQ(h.metadata, expected.metadata);
  EXPECT_NE(h.metadata.find('\0'), std::string::npos);  // The embedded NUL survives.

  ASSERT_EQ(read.log.rgbd_frames.size(), 2u);
  ExpectBitExact(read.log.rgbd_frames[0], Frame(0.033, 10.0f));
  ExpectBitExact(read.log.rgbd_frames[1], Frame(0.066, 20.0f));
  EXPECT_TRUE(std::isnan(read.log.rgbd_frames[0].depth_m[2]));

  ASSERT_EQ(read.log.wrenches.size(), 2u);
  EXPECT_EQ(read.log.wrenches[1].time, 0.05);
  EXPECT_EQ(read.log.wrenches[1].force_S, MakeWrench(0.05, 2.0).force_S);
  EXPECT_EQ(read.log.wrenches[1].torque_S, MakeWrench(0.05, 2.0).torque_S);

  ASSERT_EQ(read.log.arm_states.size(), 2u);
  EXPECT_EQ(read.log.arm_states[0].q, Arm(0.0, 0.1).q);
  EXPECT_EQ(read.log.arm_states[0].qdot, Arm(0.0, 0.1).qdot);
  EXPECT_EQ(read.log.arm_states[0].torque, Arm(0.0, 0.1).torque);
  EXPECT_EQ(read.log.arm_states[1].time, 0.05);

  ASSERT_EQ(read.log.hand_commands.size(), 1u);
  EXPECT_EQ(read.log.hand_commands[0].time, 0.04);
  EXPECT_EQ(read.log.hand_commands[0].pressure, 0.5);
}

TEST(InteractionLogTest, IteratingReturnsRecordsInFileOrder) {
  const fs::path path = TempLog();
  WriteSmallLog(path);
  LogReader reader(path);
  EXPECT_EQ(reader.header().num_arm_joints, 3);
  std::vector<std::size_t> kinds;
  while (auto record = reader.Next()) kinds.push_back(record->index());
  // Arm, wrench, frame, hand, arm, wrench, frame as written.
  EXPECT_EQ(kinds, (std::vector<std::size_t>{2, 1, 0, 3, 2, 1, 0}));
  EXPECT_FALSE(reader.Next());  // The end stays the end.
  EXPECT_EQ(reader.offset(), fs::file_size(path));
}

TEST(InteractionLogTest, Uint16MillimetreDepthRoundsAndKeepsNoReturn) {
  const fs::path path = TempLog();
  LogHeader header = SmallHeader();
  header.depth_encoding = DepthEncoding::kUint16Millimetres;
  common::RgbdFrame frame = Frame(0.0, 1.0f);
  frame.depth_m = {1.0f, 1.23449f, std::numeric_limits<float>::quiet_NaN(), 0.0f, 65.535f, 2.0006f};
  {
    LogWriter writer(path, header);
    writer.Append(frame);
    common::RgbdFrame too_far = frame;
    too_far.time = 1.0;
    too_far.depth_m[0] = 65.6f;
    EXPECT_THROW(writer.Append(too_far), std::invalid_argument);
    writer.Close();
  }
  const LogReadResult read = ReadInteractionLog(path);
  ASSERT_FALSE(read.error) << read.error->what();
  EXPECT_EQ(read.log.header.depth_encoding, DepthEncoding::kUint16Millimetres);
  ASSERT_EQ(read.log.rgbd_frames.size(), 1u);
  const auto& d = read.log.rgbd_frames[0].depth_m;
  EXPECT_EQ(d[0], 1.0f);
  EXPECT_EQ(d[1], static_cast<float>(1.234));
  EXPECT_TRUE(std::isnan(d[2]));
  EXPECT_TRUE(std::isnan(d[3]));  // 0 mm is the encoding's "no return".
  EXPECT_EQ(d[4], static_cast<float>(65.535));
  EXPECT_EQ(d[5], static_cast<float>(2.001));
  EXPECT_EQ(read.log.rgbd_frames[0].rgb, frame.rgb);
}

TEST(InteractionLogTest, TimesMustNotDecreaseWithinAStream) {
  const fs::path path = TempLog();
  LogWriter writer(path, SmallHeader());
  writer.Append(MakeWrench(1.0, 1.0));
  writer.Append(MakeWrench(1.0, 2.0));  // Equal times are allowed.
  writer.Append(Arm(0.5, 0.0));         // Another stream has its own clock.
  try {
    writer.Append(MakeWrench(0.9, 3.0));
    FAIL() << "a wrench before the previous one was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must not decrease"), std::string::npos) << e.what();
  }
  EXPECT_THROW(writer.Append(Arm(0.4, 0.0)), std::invalid_argument);
  EXPECT_THROW(writer.Append(MakeWrench(std::nan(""), 1.0)), std::invalid_argument);
  writer.Append(MakeWrench(2.0, 1.0));  // The rejected records left the writer usable.
  writer.Close();
  EXPECT_THROW(writer.Append(MakeWrench(3.0, 1.0)), std::logic_error);

  const LogReadResult read = ReadInteractionLog(path);
  ASSERT_FALSE(read.error) << read.error->what();
  EXPECT_EQ(read.log.wrenches.size(), 3u);
  EXPECT_EQ(read.log.arm_states.size(), 1u);
}

TEST(InteractionLogTest, WriterRejectsRecordsThatDoNotMatchTheHeader) {
  const fs::path path = TempLog();
  LogHeader bad = SmallHeader();
  bad.camera.X_WC.R(0, 0) = 2.0;
  EXPECT_THROW(LogWriter(path, bad), std::invalid_argument);
  bad = SmallHeader();
  bad.camera.intrinsics.near = 0.0;
  EXPECT_THROW(LogWriter(path, bad), std::invalid_argument);
  EXPECT_THROW(LogWriter("/nonexistent-folder/x.log", SmallHeader()), std::runtime_error);

  LogWriter writer(path, SmallHeader());
  common::ArmState arm = Arm(0.0, 0.0);
  arm.q.resize(7);
  arm.q.setZero();
  EXPECT_THROW(writer.Append(arm), std::invalid_argument);
  common::RgbdFrame frame = Frame(0.0, 1.0f);
  frame.width = 4;
  EXPECT_THROW(writer.Append(frame), std::invalid_argument);
  frame = Frame(0.0, 1.0f);
  frame.depth_m.pop_back();
  EXPECT_THROW(writer.Append(frame), std::invalid_argument);
  frame = Frame(0.0, 1.0f);
  frame.depth_m[0] = -1.0f;
  EXPECT_THROW(writer.Append(frame), std::invalid_argument);
  EXPECT_THROW(writer.Append(HandCommandRecord{0.0, 1.5}), std::invalid_argument);
  writer.Close();
  const LogReadResult read = ReadInteractionLog(path);
  EXPECT_FALSE(read.error);
  EXPECT_TRUE(read.log.arm_states.empty());
  EXPECT_TRUE(read.log.rgbd_frames.empty());
}

TEST(InteractionLogTest, ATruncatedLogNamesTheOffsetAndKeepsEveryRecordBeforeIt) {
  const fs::path whole = TempLog();
  const std::vector<std::uint64_t> starts = WriteSmallLog(whole);
  const std::vector<char> bytes = ReadBytes(whole);
  ASSERT_EQ(starts.back(), bytes.size());
  const fs::path cut = TempLog(".cut");
  // Every cut position: in the magic, the version, the header record, each data record and the
  // end-of-log record.
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    SCOPED_TRACE("cut at byte " + std::to_string(n));
    WriteBytes(cut, std::vector<char>(bytes.begin(), bytes.begin() + n));
    if (n < starts[1]) {
      // Nothing of the log is usable without its header.
      const std::uint64_t expected = n < 8 ? n : n < 12 ? 8 : 12;
      try {
        LogReader reader(cut);
        ADD_FAILURE() << "a log cut in its header opened";
      } catch (const LogFormatError& e) {
        EXPECT_EQ(e.offset(), expected) << e.what();
        EXPECT_EQ(e.path(), cut);
        EXPECT_NE(std::string(e.what()).find("byte offset " + std::to_string(expected)),
                  std::string::npos)
            << e.what();
      }
      continue;
    }
    const LogReadResult read = ReadInteractionLog(cut);
    ASSERT_TRUE(read.error);
    // The damaged record is the last one that starts at or before the cut.
    std::size_t complete = 0;  // Data records that end at or before the cut.
    while (complete + 2 < starts.size() - 1 && starts[complete + 2] <= n) ++complete;
    EXPECT_EQ(read.error->offset(), starts[complete + 1]) << read.error->what();
    EXPECT_NE(std::string(read.error->what()).find(cut.string()), std::string::npos);
    const std::size_t got = read.log.rgbd_frames.size() + read.log.wrenches.size() +
                            read.log.arm_states.size() + read.log.hand_commands.size();
    EXPECT_EQ(got, complete);
    EXPECT_EQ(read.log.header.metadata, SmallHeader().metadata);
  }
}

TEST(InteractionLogTest, AFlippedPayloadByteFailsTheCrcAtThatRecord) {
  const fs::path path = TempLog();
  const std::vector<std::uint64_t> starts = WriteSmallLog(path);
  std::vector<char> bytes = ReadBytes(path);
  // starts[3] is the third data record, the first RGB-D frame; damage one of its depth bytes.
  const std::uint64_t frame_start = starts[3];
  bytes[frame_start + 8 + 16 + 18 + 5] ^= 0x10;
  WriteBytes(path, bytes);
  const LogReadResult read = ReadInteractionLog(path);
  ASSERT_TRUE(read.error);
  EXPECT_EQ(read.error->offset(), frame_start);
  const std::string what = read.error->what();
  EXPECT_NE(what.find("CRC-32 mismatch"), std::string::npos) << what;
  EXPECT_NE(what.find("byte offset " + std::to_string(frame_start)), std::string::npos) << what;
  EXPECT_EQ(read.log.arm_states.size(), 1u);
  EXPECT_EQ(read.log.wrenches.size(), 1u);
  EXPECT_TRUE(read.log.rgbd_frames.empty());

  // Iterating stops at the same record and keeps throwing the same error.
  LogReader reader(path);
  EXPECT_TRUE(reader.Next());
  EXPECT_TRUE(reader.Next());
  EXPECT_THROW(reader.Next(), LogFormatError);
  try {
    reader.Next();
  } catch (const LogFormatError& e) {
    EXPECT_EQ(e.offset(), frame_start);
  }
}

/// A chunk (type, length, payload, CRC-32) built by hand, with a valid checksum.
std::vector<char> Chunk(std::uint32_t type, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t v : {type, static_cast<std::uint32_t>(payload.size())}) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  bytes.insert(bytes.end(), payload.begin(), payload.end());
  const std::uint32_t crc = Crc32(bytes);
  for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
  return {bytes.begin(), bytes.end()};
}

TEST(InteractionLogTest, AnUnknownRecordTypeIsAClearError) {
  const fs::path path = TempLog();
  const std::vector<std::uint64_t> starts = WriteSmallLog(path);
  std::vector<char> bytes = ReadBytes(path);
  const std::uint64_t end_record = starts[starts.size() - 2];
  const std::vector<char> unknown = Chunk(99, {1, 2, 3});
  bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(end_record), unknown.begin(),
               unknown.end());
  WriteBytes(path, bytes);
  const LogReadResult read = ReadInteractionLog(path);
  ASSERT_TRUE(read.error);
  EXPECT_EQ(read.error->offset(), end_record);
  EXPECT_NE(std::string(read.error->what()).find("unknown record type 99"), std::string::npos)
      << read.error->what();
  EXPECT_EQ(read.log.rgbd_frames.size(), 2u);
}

TEST(InteractionLogTest, WrongMagicAndFutureVersionAreClearErrors) {
  const fs::path path = TempLog();
  WriteSmallLog(path);
  const std::vector<char> good = ReadBytes(path);

  std::vector<char> bytes = good;
  bytes[1] = 'X';
  WriteBytes(path, bytes);
  try {
    LogReader reader(path);
    ADD_FAILURE() << "wrong magic accepted";
  } catch (const LogFormatError& e) {
    EXPECT_EQ(e.offset(), 0u);
    EXPECT_NE(std::string(e.what()).find("wrong magic"), std::string::npos) << e.what();
  }

  bytes = good;
  bytes[8] = 3;  // Version 3, little-endian.
  WriteBytes(path, bytes);
  try {
    LogReader reader(path);
    ADD_FAILURE() << "future version accepted";
  } catch (const LogFormatError& e) {
    EXPECT_EQ(e.offset(), 8u);
    EXPECT_NE(std::string(e.what()).find("format version 3 is not supported"), std::string::npos)
        << e.what();
  }

  EXPECT_THROW(LogReader(TempLog(".missing")), LogFormatError);
}

TEST(InteractionLogTest, AnUnclosedLogReadsButIsReportedIncomplete) {
  const fs::path path = TempLog();
  {
    LogWriter writer(path, SmallHeader());
    writer.Append(MakeWrench(0.0, 1.0));
    writer.Append(Arm(0.0, 0.0));
  }  // No Close(): a recording that died.
  const LogReadResult read = ReadInteractionLog(path);
  ASSERT_TRUE(read.error);
  EXPECT_EQ(read.error->offset(), fs::file_size(path));
  EXPECT_NE(std::string(read.error->what()).find("without the end-of-log record"),
            std::string::npos);
  EXPECT_EQ(read.log.wrenches.size(), 1u);
  EXPECT_EQ(read.log.arm_states.size(), 1u);
}

TEST(InteractionLogTest, BytesAfterTheEndRecordAreAnError) {
  const fs::path path = TempLog();
  WriteSmallLog(path);
  std::vector<char> bytes = ReadBytes(path);
  const std::uint64_t size = bytes.size();
  bytes.push_back('x');
  WriteBytes(path, bytes);
  const LogReadResult read = ReadInteractionLog(path);
  ASSERT_TRUE(read.error);
  EXPECT_EQ(read.error->offset(), size);
  EXPECT_EQ(read.log.rgbd_frames.size(), 2u);
}

}  // namespace
}  // namespace ipsim::sensors

namespace ipsim::robot {
namespace {

namespace fs = std::filesystem;
using common::ArmState;
using common::RgbdFrame;
using common::Wrench;
using sensors::HandCommandRecord;
using sensors::InteractionLog;
using sensors::LogReadResult;

fs::path TempLog() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = ipsim::testing::TempRoot() / "ipsim_interaction_log_test";
  fs::create_directories(dir);
  return dir / (std::string(info->test_suite_name()) + "." + info->name() + ".log");
}

sensors::LogHeader Header() {
  sensors::LogHeader h;
  h.num_arm_joints = 2;
  h.camera.intrinsics.width = 2;
  h.camera.intrinsics.height = 1;
  return h;
}

common::RgbdFrame Frame(double time) {
  return {time, 2, 1, {1, 2, 3, 4, 5, 6}, {static_cast<float>(time), 1.0f}};
}

common::ArmState Arm(double time) {
  return {time, Eigen::Vector2d(time, -time), Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones()};
}

/// Arm states at 1.0, 1.1, 1.2; wrenches at 1.05, 1.15; frames at 1.1 and 1.2; a hand command
/// at 1.0 and 1.15.
fs::path WriteLog() {
  const fs::path path = TempLog();
  sensors::LogWriter writer(path, Header());
  writer.Append(Arm(1.0));
  writer.Append(HandCommandRecord{1.0, 0.0});
  writer.Append(common::Wrench{1.05, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero()});
  writer.Append(Arm(1.1));
  writer.Append(Frame(1.1));
  writer.Append(common::Wrench{1.15, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d::Zero()});
  writer.Append(HandCommandRecord{1.15, 0.8});
  writer.Append(Arm(1.2));
  writer.Append(Frame(1.2));
  writer.Close();
  return path;
}

TEST(ReplayBackendTest, PlaysTheLatestRecordAtOrBeforeNow) {
  ReplayBackend replay(WriteLog());
  EXPECT_EQ(replay.num_arm_joints(), 2);
  EXPECT_EQ(replay.Now(), 1.0);  // The first record's time.
  EXPECT_FALSE(replay.log_error());

  EXPECT_EQ(replay.GetArmState().time, 1.0);
  EXPECT_EQ(replay.GetArmState().q, Eigen::Vector2d(1.0, -1.0));
  EXPECT_FALSE(replay.GetRgbdFrame());                  // No frame before the first one.
  EXPECT_THROW(replay.GetWristWrench(), BackendError);  // No wrench recorded yet.
  EXPECT_EQ(replay.recorded_hand_pressure(), 0.0);

  replay.AdvanceTo(1.1);  // Exactly at a record: that record is "at or before".
  EXPECT_EQ(replay.GetArmState().time, 1.1);
  EXPECT_EQ(replay.GetWristWrench().time, 1.05);
  ASSERT_TRUE(replay.GetRgbdFrame());
  EXPECT_EQ(replay.GetRgbdFrame()->time, 1.1);
  EXPECT_EQ(replay.GetRgbdFrame()->rgb, Frame(1.1).rgb);
  EXPECT_EQ(replay.GetRgbdFrame()->depth_m, Frame(1.1).depth_m);

  replay.AdvanceTo(1.19);
  EXPECT_EQ(replay.Now(), 1.19);
  EXPECT_EQ(replay.GetArmState().time, 1.1);
  EXPECT_EQ(replay.GetWristWrench().force_S, Eigen::Vector3d(2, 0, 0));
  EXPECT_EQ(replay.GetRgbdFrame()->time, 1.1);
  EXPECT_EQ(replay.recorded_hand_pressure(), 0.8);

  // An intact log may be played past its end; the last records stay the latest.
  replay.AdvanceTo(5.0);
  EXPECT_EQ(replay.GetArmState().time, 1.2);
  EXPECT_EQ(replay.GetRgbdFrame()->time, 1.2);
  EXPECT_THROW(replay.AdvanceTo(4.0), std::invalid_argument);
  EXPECT_EQ(replay.Now(), 5.0);
}

TEST(ReplayBackendTest, CommandsAreKeptButChangeNothing) {
  ReplayBackend replay(WriteLog());
  replay.AdvanceTo(1.1);
  replay.CommandArm({Eigen::Vector2d(0.3, 0.4), Eigen::Vector2d::Zero()});
  replay.CommandHand(0.25);
  EXPECT_THROW(replay.CommandArm({Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)}),
               std::invalid_argument);
  EXPECT_THROW(replay.CommandHand(1.5), std::invalid_argument);
  ASSERT_EQ(replay.received_arm_commands().size(), 1u);
  EXPECT_EQ(replay.received_arm_commands()[0].time, 1.1);
  EXPECT_EQ(replay.received_arm_commands()[0].command.q_desired, Eigen::Vector2d(0.3, 0.4));
  ASSERT_EQ(replay.received_hand_commands().size(), 1u);
  EXPECT_EQ(replay.received_hand_commands()[0].pressure, 0.25);
  // The recording is what it is.
  EXPECT_EQ(replay.GetArmState().q, Eigen::Vector2d(1.1, -1.1));
  EXPECT_EQ(replay.recorded_hand_pressure(), 0.0);
}

TEST(ReplayBackendTest, AdvancingPastACorruptTailThrowsNamingTheOffset) {
  const fs::path path = WriteLog();
  LogReadResult whole = sensors::ReadInteractionLog(path);
  ASSERT_FALSE(whole.error);
  // Cut the file in the middle of its last record (the frame at 1.2).
  const auto size = fs::file_size(path);
  fs::resize_file(path, size - 30);
  const LogReadResult read = sensors::ReadInteractionLog(path);
  ASSERT_TRUE(read.error);
  const std::uint64_t offset = read.error->offset();

  ReplayBackend replay(read);  // The in-memory log from the reader.
  ASSERT_TRUE(replay.log_error());
  replay.AdvanceTo(1.2);  // The arm state at 1.2 is still good.
  EXPECT_EQ(replay.GetArmState().time, 1.2);
  EXPECT_EQ(replay.GetRgbdFrame()->time, 1.1);
  try {
    replay.AdvanceTo(1.21);
    FAIL() << "advanced past the damage";
  } catch (const BackendError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("byte offset " + std::to_string(offset)), std::string::npos) << what;
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
  }
  EXPECT_EQ(replay.Now(), 1.2);
}

TEST(ReplayBackendTest, AnEmptyLogStartsAtZeroAndInconsistentLogsAreRejected) {
  LogReadResult empty;
  empty.log.header = Header();
  ReplayBackend replay(empty);
  EXPECT_EQ(replay.Now(), 0.0);
  EXPECT_FALSE(replay.GetRgbdFrame());
  EXPECT_THROW(replay.GetArmState(), BackendError);
  replay.AdvanceTo(3.0);
  EXPECT_EQ(replay.Now(), 3.0);

  LogReadResult unsorted = empty;
  unsorted.log.arm_states = {Arm(2.0), Arm(1.0)};
  EXPECT_THROW(ReplayBackend{unsorted}, std::invalid_argument);
  LogReadResult wrong_size = empty;
  wrong_size.log.arm_states = {Arm(1.0)};
  wrong_size.log.arm_states[0].q.resize(3);
  EXPECT_THROW(ReplayBackend{wrong_size}, std::invalid_argument);
}

}  // namespace
}  // namespace ipsim::robot
