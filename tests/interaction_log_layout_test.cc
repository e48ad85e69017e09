// The interaction log's byte layout, pinned by fixtures built here field by field from
// docs/log-format.md: the reader must return exactly the values the fixture holds, and the writer
// must produce exactly the fixture's bytes for the same records. Nothing here calls the format's
// own encoder or CRC: the fixtures follow the document, so a change of layout in the code (or in
// the document) shows up as a failure here.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "sensors/interaction_log.h"
#include "test_support.h"

namespace ipsim::sensors {
namespace {

namespace fs = std::filesystem;

using Bytes = std::vector<std::uint8_t>;

// ---- Little-endian fields, as "Layout" says: unsigned little-endian, i32 two's complement,
// f32/f64 as their IEEE-754 bit patterns in little-endian byte order.

void PutU8(Bytes& out, std::uint8_t v) { out.push_back(v); }

void PutU32(Bytes& out, std::uint32_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>((v >> 8) & 0xFF));
  out.push_back(static_cast<std::uint8_t>((v >> 16) & 0xFF));
  out.push_back(static_cast<std::uint8_t>((v >> 24) & 0xFF));
}

void PutU64(Bytes& out, std::uint64_t v) {
  PutU32(out, static_cast<std::uint32_t>(v & 0xFFFFFFFFu));
  PutU32(out, static_cast<std::uint32_t>(v >> 32));
}

void PutI32(Bytes& out, std::int32_t v) { PutU32(out, static_cast<std::uint32_t>(v)); }

void PutF32(Bytes& out, float v) { PutU32(out, std::bit_cast<std::uint32_t>(v)); }

void PutF64(Bytes& out, double v) { PutU64(out, std::bit_cast<std::uint64_t>(v)); }

/// CRC-32 as "Records" specifies it, bit by bit (no table): reflected polynomial 0xEDB88320,
/// initial value and final XOR 0xFFFFFFFF.
std::uint32_t DocCrc32(const Bytes& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const std::uint8_t byte : bytes) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
  }
  return crc ^ 0xFFFFFFFFu;
}

/// A chunk: u32 type, u32 payload length L, the payload, then the CRC-32 of the 8 bytes of type
/// and length followed by the payload.
void PutChunk(Bytes& out, std::uint32_t type, const Bytes& payload) {
  Bytes covered;
  PutU32(covered, type);
  PutU32(covered, static_cast<std::uint32_t>(payload.size()));
  covered.insert(covered.end(), payload.begin(), payload.end());
  out.insert(out.end(), covered.begin(), covered.end());
  PutU32(out, DocCrc32(covered));
}

// ---- The fixture's values: a 2 x 1 camera and a 2-joint arm keep every record short.

constexpr int kJoints = 2;
constexpr int kWidth = 2;
constexpr int kHeight = 1;
const std::string kMetadata = "fixture from docs/log-format.md";
const std::string kRobot = "{arm_urdf: /robots/wam7.urdf, q0: [0.6, -1.6]}";

LogHeader FixtureHeader(DepthEncoding encoding) {
  LogHeader h;
  h.num_arm_joints = kJoints;
  h.camera.intrinsics = {kWidth, kHeight, 525.0, 526.5, 0.5, -0.25, 0.3, 9.0};
  // A rotation about z by 90 degrees: R = [[0, -1, 0], [1, 0, 0], [0, 0, 1]], every entry exact.
  h.camera.X_WC.R << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  h.camera.X_WC.p = {-0.6, 0.125, 0.9};
  h.depth_encoding = encoding;
  h.metadata = kMetadata;
  h.robot = kRobot;
  return h;
}

// The same values written out by hand; a version-1 header ends after the metadata.
Bytes HeaderPayload(std::uint8_t encoding, std::uint32_t version = 2) {
  Bytes p;
  PutI32(p, kJoints);
  PutI32(p, kWidth);
  PutI32(p, kHeight);
  for (const double v : {525.0, 526.5, 0.5, -0.25, 0.3, 9.0}) PutF64(p, v);
  for (const double v : {0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0}) PutF64(p, v);  // Row-major.
  for (const double v : {-0.6, 0.125, 0.9}) PutF64(p, v);
  PutU8(p, encoding);
  PutU32(p, static_cast<std::uint32_t>(kMetadata.size()));
  p.insert(p.end(), kMetadata.begin(), kMetadata.end());
  if (version >= 2) {
    PutU32(p, static_cast<std::uint32_t>(kRobot.size()));
    p.insert(p.end(), kRobot.begin(), kRobot.end());
  }
  return p;
}

constexpr double kFrameTime = 0.5;
const std::vector<std::uint8_t> kRgb = {10, 20, 30, 200, 210, 220};  // Pixels (0, 0), (1, 0).
constexpr std::uint32_t kNanBits = 0x7FC00001u;  // A NaN with a payload: must survive bit for bit.

/// Depth as float32 metres: pixel (0, 0) at 1.25 m, pixel (1, 0) no return (NaN).
Bytes FloatFramePayload() {
  Bytes p;
  PutF64(p, kFrameTime);
  PutI32(p, kWidth);
  PutI32(p, kHeight);
  p.insert(p.end(), kRgb.begin(), kRgb.end());
  PutF32(p, 1.25f);
  PutU32(p, kNanBits);
  return p;
}

/// Depth as uint16 millimetres: 750 mm, and 0 for no return.
Bytes MillimetreFramePayload() {
  Bytes p;
  PutF64(p, kFrameTime);
  PutI32(p, kWidth);
  PutI32(p, kHeight);
  p.insert(p.end(), kRgb.begin(), kRgb.end());
  PutU8(p, 750 & 0xFF);
  PutU8(p, 750 >> 8);
  PutU8(p, 0);
  PutU8(p, 0);
  return p;
}

Bytes WrenchPayload() {
  Bytes p;
  PutF64(p, 0.25);
  for (const double v : {1.5, -2.0, 9.75}) PutF64(p, v);
  for (const double v : {0.01, -0.0, 1e-300}) PutF64(p, v);
  return p;
}

Bytes ArmStatePayload() {
  Bytes p;
  PutF64(p, 0.25);
  PutU32(p, kJoints);
  for (const double v : {0.6, -1.6}) PutF64(p, v);    // q
  for (const double v : {0.125, -0.5}) PutF64(p, v);  // qdot
  for (const double v : {12.0, -3.25}) PutF64(p, v);  // torque
  return p;
}

Bytes HandCommandPayload() {
  Bytes p;
  PutF64(p, 0.75);
  PutF64(p, 0.875);
  return p;
}

/// The whole file: magic, version, the header record, the data records in the order wrench,
/// arm state, RGB-D, hand command, and the end-of-log record counting them.
Bytes FixtureFile(std::uint8_t encoding, std::uint32_t version = 2) {
  Bytes file = {0x89, 0x49, 0x50, 0x53, 0x49, 0x4D, 0x0D, 0x0A};
  PutU32(file, version);
  PutChunk(file, 1, HeaderPayload(encoding, version));
  PutChunk(file, 3, WrenchPayload());
  PutChunk(file, 4, ArmStatePayload());
  PutChunk(file, 2, encoding == 0 ? FloatFramePayload() : MillimetreFramePayload());
  PutChunk(file, 5, HandCommandPayload());
  Bytes end;
  PutU64(end, 4);
  PutChunk(file, 6, end);
  return file;
}

// The records of the fixture as the library's types (what the reader must return).
common::Wrench FixtureWrench() {
  return {0.25, Eigen::Vector3d(1.5, -2.0, 9.75), Eigen::Vector3d(0.01, -0.0, 1e-300)};
}

common::ArmState FixtureArmState() {
  common::ArmState a;
  a.time = 0.25;
  a.q = Eigen::Vector2d(0.6, -1.6);
  a.qdot = Eigen::Vector2d(0.125, -0.5);
  a.torque = Eigen::Vector2d(12.0, -3.25);
  return a;
}

common::RgbdFrame FixtureFrame(DepthEncoding encoding) {
  common::RgbdFrame f;
  f.time = kFrameTime;
  f.width = kWidth;
  f.height = kHeight;
  f.rgb = kRgb;
  if (encoding == DepthEncoding::kFloat32Metres) {
    f.depth_m = {1.25f, std::bit_cast<float>(kNanBits)};
  } else {
    f.depth_m = {0.75f, std::numeric_limits<float>::quiet_NaN()};
  }
  return f;
}

HandCommandRecord FixtureHandCommand() { return {0.75, 0.875}; }

fs::path FixturePath(const std::string& name) {
  const fs::path dir = ipsim::testing::TempRoot() / "ipsim_interaction_log_layout_test";
  fs::create_directories(dir);
  return dir / name;
}

void WriteBytes(const fs::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

Bytes ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path << " cannot be read";
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }
std::uint32_t Bits(float v) { return std::bit_cast<std::uint32_t>(v); }

void ExpectBitEqual(const Eigen::VectorXd& actual, const Eigen::VectorXd& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (Eigen::Index i = 0; i < actual.size(); ++i) {
    EXPECT_EQ(Bits(actual(i)), Bits(expected(i))) << "entry " << i;
  }
}

/// The first byte at which two byte strings differ, for messages.
std::string FirstDifference(const Bytes& actual, const Bytes& expected) {
  size_t i = 0;
  while (i < actual.size() && i < expected.size() && actual[i] == expected[i]) ++i;
  return "first difference at byte " + std::to_string(i) + " of " + std::to_string(actual.size()) +
         " (fixture has " + std::to_string(expected.size()) + ")";
}

class LogLayout : public ::testing::TestWithParam<DepthEncoding> {
 protected:
  std::uint8_t encoding_byte() const { return static_cast<std::uint8_t>(GetParam()); }
  std::string suffix() const {
    return GetParam() == DepthEncoding::kFloat32Metres ? "float32" : "uint16";
  }
};

TEST(LogLayoutFixture, DocumentedCrcMatchesItsCheckValue) {
  // The document's check value for its CRC parameters, so that the fixture's CRC is the
  // document's CRC.
  const std::string check = "123456789";
  EXPECT_EQ(DocCrc32(Bytes(check.begin(), check.end())), 0xCBF43926u);
}

TEST_P(LogLayout, PayloadLengthsAreTheDocumentedOnes) {
  // The "payload length" column of the record table, for w = 2, h = 1, n = 2, M = 31.
  EXPECT_EQ(HeaderPayload(encoding_byte()).size(), 165 + kMetadata.size() + kRobot.size());
  EXPECT_EQ(HeaderPayload(encoding_byte(), 1).size(), 161 + kMetadata.size());
  const size_t pixels = kWidth * kHeight;
  if (GetParam() == DepthEncoding::kFloat32Metres) {
    EXPECT_EQ(FloatFramePayload().size(), 16 + 3 * pixels + 4 * pixels);
  } else {
    EXPECT_EQ(MillimetreFramePayload().size(), 16 + 3 * pixels + 2 * pixels);
  }
  EXPECT_EQ(WrenchPayload().size(), 56u);
  EXPECT_EQ(ArmStatePayload().size(), 12u + 24u * kJoints);
  EXPECT_EQ(HandCommandPayload().size(), 16u);
}

TEST_P(LogLayout, ReaderReturnsExactlyTheFixturesValues) {
  const fs::path path = FixturePath("read_" + suffix() + ".log");
  WriteBytes(path, FixtureFile(encoding_byte()));
  const LogReadResult result = ReadInteractionLog(path);
  ASSERT_FALSE(result.error.has_value()) << result.error->what();
  const InteractionLog& log = result.log;

  const LogHeader expected_header = FixtureHeader(GetParam());
  EXPECT_EQ(log.header.num_arm_joints, kJoints);
  EXPECT_EQ(log.header.camera.intrinsics.width, kWidth);
  EXPECT_EQ(log.header.camera.intrinsics.height, kHeight);
  EXPECT_EQ(Bits(log.header.camera.intrinsics.fx), Bits(525.0));
  EXPECT_EQ(Bits(log.header.camera.intrinsics.fy), Bits(526.5));
  EXPECT_EQ(Bits(log.header.camera.intrinsics.cx), Bits(0.5));
  EXPECT_EQ(Bits(log.header.camera.intrinsics.cy), Bits(-0.25));
  EXPECT_EQ(Bits(log.header.camera.intrinsics.near), Bits(0.3));
  EXPECT_EQ(Bits(log.header.camera.intrinsics.far), Bits(9.0));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(Bits(log.header.camera.X_WC.R(i, j)), Bits(expected_header.camera.X_WC.R(i, j)))
          << "R(" << i << ", " << j << ")";
    }
  }
  ExpectBitEqual(log.header.camera.X_WC.p, expected_header.camera.X_WC.p);
  EXPECT_EQ(log.header.depth_encoding, GetParam());
  EXPECT_EQ(log.header.metadata, kMetadata);
  EXPECT_EQ(log.header.robot, kRobot);

  ASSERT_EQ(log.wrenches.size(), 1u);
  const common::Wrench wrench = FixtureWrench();
  EXPECT_EQ(Bits(log.wrenches[0].time), Bits(wrench.time));
  ExpectBitEqual(log.wrenches[0].force_S, wrench.force_S);
  ExpectBitEqual(log.wrenches[0].torque_S, wrench.torque_S);  // -0.0 included.

  ASSERT_EQ(log.arm_states.size(), 1u);
  const common::ArmState arm = FixtureArmState();
  EXPECT_EQ(Bits(log.arm_states[0].time), Bits(arm.time));
  ExpectBitEqual(log.arm_states[0].q, arm.q);
  ExpectBitEqual(log.arm_states[0].qdot, arm.qdot);
  ExpectBitEqual(log.arm_states[0].torque, arm.torque);

  ASSERT_EQ(log.rgbd_frames.size(), 1u);
  const common::RgbdFrame& frame = log.rgbd_frames[0];
  EXPECT_EQ(Bits(frame.time), Bits(kFrameTime));
  EXPECT_EQ(frame.width, kWidth);
  EXPECT_EQ(frame.height, kHeight);
  EXPECT_EQ(frame.rgb, kRgb);
  ASSERT_EQ(frame.depth_m.size(), 2u);
  if (GetParam() == DepthEncoding::kFloat32Metres) {
    EXPECT_EQ(Bits(frame.depth_m[0]), Bits(1.25f));
    EXPECT_EQ(Bits(frame.depth_m[1]), kNanBits) << "the NaN's payload must survive";
  } else {
    // "the reader returns mm / 1000 as float metres and 0 as NaN".
    EXPECT_EQ(Bits(frame.depth_m[0]), Bits(static_cast<float>(750.0 / 1000.0)));
    EXPECT_TRUE(std::isnan(frame.depth_m[1]));
  }

  ASSERT_EQ(log.hand_commands.size(), 1u);
  EXPECT_EQ(Bits(log.hand_commands[0].time), Bits(0.75));
  EXPECT_EQ(Bits(log.hand_commands[0].pressure), Bits(0.875));
}

TEST_P(LogLayout, AVersionOneLogReadsWithItsRobotUnknown) {
  const fs::path path = FixturePath("read_v1_" + suffix() + ".log");
  WriteBytes(path, FixtureFile(encoding_byte(), 1));
  const LogReadResult result = ReadInteractionLog(path);
  ASSERT_FALSE(result.error.has_value()) << result.error->what();
  EXPECT_EQ(result.log.header.metadata, kMetadata);
  EXPECT_TRUE(result.log.header.robot.empty());
  EXPECT_EQ(result.log.wrenches.size(), 1u);
  EXPECT_EQ(result.log.rgbd_frames.size(), 1u);
}

TEST_P(LogLayout, WriterProducesExactlyTheFixturesBytes) {
  const fs::path path = FixturePath("write_" + suffix() + ".log");
  {
    LogWriter writer(path, FixtureHeader(GetParam()));
    writer.Append(FixtureWrench());
    writer.Append(FixtureArmState());
    writer.Append(FixtureFrame(GetParam()));
    writer.Append(FixtureHandCommand());
    writer.Close();
  }
  const Bytes written = ReadBytes(path);
  const Bytes fixture = FixtureFile(encoding_byte());
  EXPECT_EQ(written.size(), fixture.size());
  EXPECT_TRUE(written == fixture) << FirstDifference(written, fixture);
}

TEST_P(LogLayout, TheEndOfLogRecordIsTwentyBytesAndNothingMayFollowIt) {
  // "the end-of-log record (type 6)" takes 20 bytes: chunk head 8, payload 8, CRC 4.
  const Bytes file = FixtureFile(encoding_byte());
  ASSERT_GE(file.size(), 20u);
  const Bytes tail(file.end() - 20, file.end());
  Bytes expected_head;
  PutU32(expected_head, 6);
  PutU32(expected_head, 8);
  EXPECT_TRUE(std::equal(expected_head.begin(), expected_head.end(), tail.begin()));
  // A byte more after it is an error at the offset where the stray data starts.
  Bytes longer = file;
  longer.push_back(0);
  const fs::path path = FixturePath("stray_" + suffix() + ".log");
  WriteBytes(path, longer);
  const LogReadResult result = ReadInteractionLog(path);
  ASSERT_TRUE(result.error.has_value());
  EXPECT_EQ(result.error->offset(), file.size());
}

INSTANTIATE_TEST_SUITE_P(BothDepthEncodings, LogLayout,
                         ::testing::Values(DepthEncoding::kFloat32Metres,
                                           DepthEncoding::kUint16Millimetres),
                         [](const auto& info) {
                           return info.param == DepthEncoding::kFloat32Metres
                                      ? std::string("Float32Metres")
                                      : std::string("Uint16Millimetres");
                         });

}  // namespace
}  // namespace ipsim::sensors
