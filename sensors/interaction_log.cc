#include "sensors/interaction_log.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <type_traits>
#include <utility>

namespace ipsim::sensors {
namespace {

// The first 8 bytes of every log. As in PNG, a byte with the high bit set catches a 7-bit
// transfer and the CR LF catches a text-mode newline conversion.
constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'I', 'P', 'S', 'I', 'M', '\r', '\n'};
constexpr std::uint64_t kFileHeaderSize = kMagic.size() + 4;  // Magic and format version.
constexpr std::uint64_t kChunkOverhead = 4 + 4 + 4;           // Type, length, CRC-32.

// Record type tags. Zero is never a tag, so a zero-filled region cannot pass for a record.
enum RecordType : std::uint32_t {
  kHeaderType = 1,
  kRgbdType = 2,
  kWrenchType = 3,
  kArmStateType = 4,
  kHandCommandType = 5,
  kEndType = 6,
};

// Stream indices into the last_times_ arrays.
enum Stream { kRgbdStream = 0, kWrenchStream, kArmStateStream, kHandCommandStream };
constexpr std::array<const char*, 4> kStreamNames = {"RGB-D", "wrench", "arm state",
                                                     "hand command"};

// The CRC table, computed at compile time (immutable, so no global mutable state).
constexpr std::array<std::uint32_t, 256> MakeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = MakeCrcTable();

std::string Hex(std::uint32_t value) {
  std::ostringstream text;
  text << "0x" << std::hex << value;
  return text.str();
}

std::string TypeName(std::uint32_t type) {
  switch (type) {
    case kHeaderType:
      return "log header";
    case kRgbdType:
      return "RGB-D";
    case kWrenchType:
      return "wrench";
    case kArmStateType:
      return "arm state";
    case kHandCommandType:
      return "hand command";
    case kEndType:
      return "end-of-log";
    default:
      return "unknown type " + std::to_string(type);
  }
}

// Little-endian encoding, written byte by byte so that the file is the same on any host.
class PayloadWriter {
 public:
  void U8(std::uint8_t v) { bytes_.push_back(v); }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void I32(int v) { U32(static_cast<std::uint32_t>(v)); }
  void F32(float v) { U32(std::bit_cast<std::uint32_t>(v)); }
  void F64(double v) { U64(std::bit_cast<std::uint64_t>(v)); }
  void Bytes(std::span<const std::uint8_t> v) { bytes_.insert(bytes_.end(), v.begin(), v.end()); }
  void Reserve(std::size_t n) { bytes_.reserve(n); }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Thrown inside decoding when a payload is too short; turned into a LogFormatError at the
// record's offset by the reader.
struct PayloadProblem {
  std::string what;
};

class PayloadReader {
 public:
  explicit PayloadReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::uint8_t U8() { return Take(1)[0]; }
  std::uint32_t U32() {
    const auto b = Take(4);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(b[i]) << (8 * i);
    return v;
  }
  std::uint64_t U64() {
    const auto b = Take(8);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[i]) << (8 * i);
    return v;
  }
  int I32() { return static_cast<int>(U32()); }
  float F32() { return std::bit_cast<float>(U32()); }
  double F64() { return std::bit_cast<double>(U64()); }
  std::span<const std::uint8_t> Take(std::size_t n) {
    if (bytes_.size() - position_ < n) {
      throw PayloadProblem{"payload too short: needs " + std::to_string(position_ + n) +
                           " bytes, has " + std::to_string(bytes_.size())};
    }
    const auto taken = bytes_.subspan(position_, n);
    position_ += n;
    return taken;
  }
  // A payload longer than its fields is as corrupt as a shorter one.
  void ExpectEnd() const {
    if (position_ != bytes_.size()) {
      throw PayloadProblem{"payload has " + std::to_string(bytes_.size()) + " bytes, fields take " +
                           std::to_string(position_)};
    }
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t position_ = 0;
};

// ---- Validation, shared by the writer (std::invalid_argument) and the reader (LogFormatError).

std::optional<std::string> HeaderProblem(const LogHeader& h) {
  const common::CameraIntrinsics& k = h.camera.intrinsics;
  if (h.num_arm_joints < 0) return "num_arm_joints is negative";
  if (k.width <= 0 || k.height <= 0) return "intrinsics: width and height must be positive";
  // Keeps width * height * 7 bytes (one frame) well inside a 32-bit payload length.
  if (static_cast<std::uint64_t>(k.width) * static_cast<std::uint64_t>(k.height) > (1u << 29)) {
    return "intrinsics: image too large for one record";
  }
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0)) {
    return "intrinsics: focal lengths must be finite and positive";
  }
  if (!(std::isfinite(k.cx) && std::isfinite(k.cy)))
    return "intrinsics: principal point not finite";
  if (!(std::isfinite(k.near) && std::isfinite(k.far) && 0 < k.near && k.near < k.far)) {
    return "intrinsics: needs 0 < near < far";
  }
  if (!h.camera.X_WC.R.allFinite() || !h.camera.X_WC.p.allFinite()) return "X_WC is not finite";
  // Calibrations come with a few digits; 1e-6 accepts them and rejects a wrong matrix.
  if (!(h.camera.X_WC.R.transpose() * h.camera.X_WC.R).isIdentity(1e-6) ||
      std::abs(h.camera.X_WC.R.determinant() - 1.0) > 1e-6) {
    return "X_WC.R is not a rotation matrix";
  }
  if (h.depth_encoding != DepthEncoding::kFloat32Metres &&
      h.depth_encoding != DepthEncoding::kUint16Millimetres) {
    return "unknown depth encoding " + std::to_string(static_cast<int>(h.depth_encoding));
  }
  if (h.metadata.size() > std::numeric_limits<std::uint32_t>::max() / 4) {
    return "metadata too long";
  }
  if (h.robot.size() > std::numeric_limits<std::uint32_t>::max() / 4) return "robot too long";
  return std::nullopt;
}

std::optional<std::string> TimeProblem(double time, double previous, Stream stream) {
  if (!std::isfinite(time)) return std::string(kStreamNames[stream]) + " time not finite";
  if (time < previous) {
    std::ostringstream text;
    text.precision(17);
    text << kStreamNames[stream] << " time " << time << " s is before the stream's previous "
         << previous << " s (times must not decrease)";
    return text.str();
  }
  return std::nullopt;
}

std::optional<std::string> RecordProblem(const common::RgbdFrame& r, const LogHeader& h) {
  if (r.width != h.camera.intrinsics.width || r.height != h.camera.intrinsics.height) {
    return "RGB-D record is " + std::to_string(r.width) + "x" + std::to_string(r.height) +
           ", the header's intrinsics say " + std::to_string(h.camera.intrinsics.width) + "x" +
           std::to_string(h.camera.intrinsics.height);
  }
  const std::size_t n = static_cast<std::size_t>(r.width) * r.height;
  if (r.rgb.size() != 3 * n) return "RGB-D record: rgb needs " + std::to_string(3 * n) + " bytes";
  if (r.depth_m.size() != n) return "RGB-D record: depth_m needs " + std::to_string(n) + " values";
  for (std::size_t i = 0; i < n; ++i) {
    const float d = r.depth_m[i];
    if (std::isnan(d)) continue;
    if (!(std::isfinite(d) && d >= 0)) {
      return "RGB-D record: depth at pixel " + std::to_string(i) + " is " + std::to_string(d) +
             " (must be NaN or finite and non-negative)";
    }
    if (h.depth_encoding == DepthEncoding::kUint16Millimetres &&
        std::round(static_cast<double>(d) * 1000.0) > 65535.0) {
      return "RGB-D record: depth " + std::to_string(d) + " m at pixel " + std::to_string(i) +
             " does not fit uint16 millimetres";
    }
  }
  return std::nullopt;
}

std::optional<std::string> RecordProblem(const common::Wrench& r, const LogHeader&) {
  if (!r.force_S.allFinite() || !r.torque_S.allFinite()) return "wrench record not finite";
  return std::nullopt;
}

std::optional<std::string> RecordProblem(const common::ArmState& r, const LogHeader& h) {
  const auto n = static_cast<Eigen::Index>(h.num_arm_joints);
  if (r.q.size() != n || r.qdot.size() != n || r.torque.size() != n) {
    return "arm state record: q, qdot and torque need " + std::to_string(n) +
           " entries (the header's num_arm_joints), have " + std::to_string(r.q.size()) + ", " +
           std::to_string(r.qdot.size()) + ", " + std::to_string(r.torque.size());
  }
  if (!r.q.allFinite() || !r.qdot.allFinite() || !r.torque.allFinite()) {
    return "arm state record not finite";
  }
  return std::nullopt;
}

std::optional<std::string> RecordProblem(const HandCommandRecord& r, const LogHeader&) {
  if (!(r.pressure >= 0.0 && r.pressure <= 1.0)) {
    return "hand command pressure " + std::to_string(r.pressure) + " is outside [0, 1]";
  }
  return std::nullopt;
}

// ---- Encoding.

std::vector<std::uint8_t> Encode(const LogHeader& h) {
  PayloadWriter w;
  w.I32(h.num_arm_joints);
  w.I32(h.camera.intrinsics.width);
  w.I32(h.camera.intrinsics.height);
  for (double v : {h.camera.intrinsics.fx, h.camera.intrinsics.fy, h.camera.intrinsics.cx,
                   h.camera.intrinsics.cy, h.camera.intrinsics.near, h.camera.intrinsics.far}) {
    w.F64(v);
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) w.F64(h.camera.X_WC.R(i, j));
  }
  for (int i = 0; i < 3; ++i) w.F64(h.camera.X_WC.p(i));
  w.U8(static_cast<std::uint8_t>(h.depth_encoding));
  w.U32(static_cast<std::uint32_t>(h.metadata.size()));
  w.Bytes({reinterpret_cast<const std::uint8_t*>(h.metadata.data()), h.metadata.size()});
  w.U32(static_cast<std::uint32_t>(h.robot.size()));
  w.Bytes({reinterpret_cast<const std::uint8_t*>(h.robot.data()), h.robot.size()});
  return std::move(w.bytes());
}

std::vector<std::uint8_t> Encode(const common::RgbdFrame& r, DepthEncoding encoding) {
  const std::size_t n = r.depth_m.size();
  PayloadWriter w;
  w.Reserve(16 + 3 * n + 4 * n);
  w.F64(r.time);
  w.I32(r.width);
  w.I32(r.height);
  w.Bytes(r.rgb);
  for (float d : r.depth_m) {
    if (encoding == DepthEncoding::kFloat32Metres) {
      w.F32(d);
    } else {
      const std::uint16_t mm =
          std::isnan(d) ? 0 : static_cast<std::uint16_t>(std::round(static_cast<double>(d) * 1e3));
      w.U8(static_cast<std::uint8_t>(mm));
      w.U8(static_cast<std::uint8_t>(mm >> 8));
    }
  }
  return std::move(w.bytes());
}

std::vector<std::uint8_t> Encode(const common::Wrench& r) {
  PayloadWriter w;
  w.F64(r.time);
  for (int i = 0; i < 3; ++i) w.F64(r.force_S(i));
  for (int i = 0; i < 3; ++i) w.F64(r.torque_S(i));
  return std::move(w.bytes());
}

std::vector<std::uint8_t> Encode(const common::ArmState& r) {
  PayloadWriter w;
  w.F64(r.time);
  w.U32(static_cast<std::uint32_t>(r.q.size()));
  for (const Eigen::VectorXd* v : {&r.q, &r.qdot, &r.torque}) {
    for (Eigen::Index i = 0; i < v->size(); ++i) w.F64((*v)(i));
  }
  return std::move(w.bytes());
}

std::vector<std::uint8_t> Encode(const HandCommandRecord& r) {
  PayloadWriter w;
  w.F64(r.time);
  w.F64(r.pressure);
  return std::move(w.bytes());
}

// ---- Decoding (structure only; RecordProblem checks the values).

LogHeader DecodeHeader(std::span<const std::uint8_t> payload, std::uint32_t version) {
  PayloadReader r(payload);
  LogHeader h;
  h.num_arm_joints = r.I32();
  h.camera.intrinsics.width = r.I32();
  h.camera.intrinsics.height = r.I32();
  for (double* v : {&h.camera.intrinsics.fx, &h.camera.intrinsics.fy, &h.camera.intrinsics.cx,
                    &h.camera.intrinsics.cy, &h.camera.intrinsics.near, &h.camera.intrinsics.far}) {
    *v = r.F64();
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) h.camera.X_WC.R(i, j) = r.F64();
  }
  for (int i = 0; i < 3; ++i) h.camera.X_WC.p(i) = r.F64();
  h.depth_encoding = static_cast<DepthEncoding>(r.U8());
  const std::uint32_t length = r.U32();
  const auto text = r.Take(length);
  h.metadata.assign(text.begin(), text.end());
  if (version >= 2) {
    const std::uint32_t robot_length = r.U32();
    const auto robot = r.Take(robot_length);
    h.robot.assign(robot.begin(), robot.end());
  }
  r.ExpectEnd();
  return h;
}

common::RgbdFrame DecodeRgbd(std::span<const std::uint8_t> payload, const LogHeader& h) {
  PayloadReader r(payload);
  common::RgbdFrame f;
  f.time = r.F64();
  f.width = r.I32();
  f.height = r.I32();
  // Checked before the sizes below are trusted for allocation.
  if (f.width != h.camera.intrinsics.width || f.height != h.camera.intrinsics.height) {
    throw PayloadProblem{*RecordProblem(f, h)};
  }
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
  const auto rgb = r.Take(3 * n);
  f.rgb.assign(rgb.begin(), rgb.end());
  f.depth_m.resize(n);
  if (h.depth_encoding == DepthEncoding::kFloat32Metres) {
    for (std::size_t i = 0; i < n; ++i) f.depth_m[i] = r.F32();
  } else {
    const auto bytes = r.Take(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned mm = bytes[2 * i] | (static_cast<unsigned>(bytes[2 * i + 1]) << 8);
      f.depth_m[i] = mm == 0 ? std::numeric_limits<float>::quiet_NaN()
                             : static_cast<float>(static_cast<double>(mm) / 1000.0);
    }
  }
  r.ExpectEnd();
  return f;
}

common::Wrench DecodeWrench(std::span<const std::uint8_t> payload) {
  PayloadReader r(payload);
  common::Wrench w;
  w.time = r.F64();
  for (int i = 0; i < 3; ++i) w.force_S(i) = r.F64();
  for (int i = 0; i < 3; ++i) w.torque_S(i) = r.F64();
  r.ExpectEnd();
  return w;
}

common::ArmState DecodeArmState(std::span<const std::uint8_t> payload, const LogHeader& h) {
  PayloadReader r(payload);
  common::ArmState a;
  a.time = r.F64();
  const std::uint32_t n = r.U32();
  if (n != static_cast<std::uint32_t>(h.num_arm_joints)) {
    throw PayloadProblem{"arm state record has " + std::to_string(n) +
                         " joints, the header's num_arm_joints is " +
                         std::to_string(h.num_arm_joints)};
  }
  // Checked before n is trusted for allocation: a short record claiming 2^31 joints would
  // otherwise allocate 48 GB.
  if (payload.size() != 12 + 24 * static_cast<std::uint64_t>(n)) {
    throw PayloadProblem{"payload has " + std::to_string(payload.size()) + " bytes, " +
                         std::to_string(n) + " joints take " +
                         std::to_string(12 + 24 * static_cast<std::uint64_t>(n))};
  }
  for (Eigen::VectorXd* v : {&a.q, &a.qdot, &a.torque}) {
    v->resize(n);
    for (std::uint32_t i = 0; i < n; ++i) (*v)(i) = r.F64();
  }
  r.ExpectEnd();
  return a;
}

HandCommandRecord DecodeHandCommand(std::span<const std::uint8_t> payload) {
  PayloadReader r(payload);
  HandCommandRecord c;
  c.time = r.F64();
  c.pressure = r.F64();
  r.ExpectEnd();
  return c;
}

std::array<double, 4> NoTimesYet() {
  std::array<double, 4> times;
  times.fill(-std::numeric_limits<double>::infinity());
  return times;
}

}  // namespace

LogFormatError::LogFormatError(const std::filesystem::path& path, std::uint64_t offset,
                               const std::string& problem)
    : std::runtime_error(path.string() + ": byte offset " + std::to_string(offset) + ": " +
                         problem),
      path_(path),
      offset_(offset) {}

std::uint32_t Crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  crc = ~crc;
  for (std::uint8_t b : bytes) crc = kCrcTable[(crc ^ b) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

// ---- LogWriter.

LogWriter::LogWriter(const std::filesystem::path& path, const LogHeader& header)
    : path_(path), header_(header), last_times_(NoTimesYet()) {
  if (const auto problem = HeaderProblem(header)) {
    throw std::invalid_argument(path.string() + ": log header: " + *problem);
  }
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error(path.string() + ": cannot create the log file");
  PayloadWriter file_header;
  file_header.Bytes(kMagic);
  file_header.U32(kLogFormatVersion);
  out_.write(reinterpret_cast<const char*>(file_header.bytes().data()),
             static_cast<std::streamsize>(file_header.bytes().size()));
  WriteChunk(kHeaderType, Encode(header));
}

void LogWriter::CheckOpen() const {
  if (closed_) throw std::logic_error(path_.string() + ": log already closed");
}

void LogWriter::WriteChunk(std::uint32_t type, const std::vector<std::uint8_t>& payload) {
  PayloadWriter head;
  head.U32(type);
  head.U32(static_cast<std::uint32_t>(payload.size()));
  const std::uint32_t crc = Crc32(payload, Crc32(head.bytes()));
  PayloadWriter tail;
  tail.U32(crc);
  out_.write(reinterpret_cast<const char*>(head.bytes().data()), 8);
  out_.write(reinterpret_cast<const char*>(payload.data()),
             static_cast<std::streamsize>(payload.size()));
  out_.write(reinterpret_cast<const char*>(tail.bytes().data()), 4);
  if (!out_) throw std::runtime_error(path_.string() + ": writing the log failed");
}

namespace {
// The common part of every Append: validate everything, then write, then advance the stream's
// clock, so that a rejected record leaves the writer as it was.
template <typename Record, typename EncodeFn>
void AppendRecord(const std::filesystem::path& path, const LogHeader& header, const Record& r,
                  Stream stream, double& last_time, EncodeFn&& write) {
  auto problem = TimeProblem(r.time, last_time, stream);
  if (!problem) problem = RecordProblem(r, header);
  if (problem) throw std::invalid_argument(path.string() + ": " + *problem);
  write();
  last_time = r.time;
}
}  // namespace

void LogWriter::Append(const common::RgbdFrame& record) {
  CheckOpen();
  AppendRecord(path_, header_, record, kRgbdStream, last_times_[kRgbdStream],
               [&] { WriteChunk(kRgbdType, Encode(record, header_.depth_encoding)); });
  ++num_records_;
}

void LogWriter::Append(const common::Wrench& record) {
  CheckOpen();
  AppendRecord(path_, header_, record, kWrenchStream, last_times_[kWrenchStream],
               [&] { WriteChunk(kWrenchType, Encode(record)); });
  ++num_records_;
}

void LogWriter::Append(const common::ArmState& record) {
  CheckOpen();
  AppendRecord(path_, header_, record, kArmStateStream, last_times_[kArmStateStream],
               [&] { WriteChunk(kArmStateType, Encode(record)); });
  ++num_records_;
}

void LogWriter::Append(const HandCommandRecord& record) {
  CheckOpen();
  AppendRecord(path_, header_, record, kHandCommandStream, last_times_[kHandCommandStream],
               [&] { WriteChunk(kHandCommandType, Encode(record)); });
  ++num_records_;
}

void LogWriter::Append(const LogRecord& record) {
  std::visit([this](const auto& r) { Append(r); }, record);
}

void LogWriter::Flush() {
  CheckOpen();
  out_.flush();
  if (!out_) throw std::runtime_error(path_.string() + ": flushing the log failed");
}

void LogWriter::Close() {
  if (closed_) return;
  closed_ = true;
  PayloadWriter end;
  end.U64(num_records_);
  WriteChunk(kEndType, end.bytes());
  out_.close();
  if (!out_) throw std::runtime_error(path_.string() + ": closing the log failed");
}

// ---- LogReader.

LogReader::LogReader(const std::filesystem::path& path) : path_(path), last_times_(NoTimesYet()) {
  std::error_code ec;
  file_size_ = std::filesystem::file_size(path, ec);
  if (ec) throw LogFormatError(path, 0, "cannot open the log file: " + ec.message());
  in_.open(path, std::ios::binary);
  if (!in_) throw LogFormatError(path, 0, "cannot open the log file");

  std::array<std::uint8_t, kFileHeaderSize> file_header{};
  in_.read(reinterpret_cast<char*>(file_header.data()),
           std::min<std::streamsize>(kFileHeaderSize, file_size_));
  if (file_size_ < kMagic.size() ||
      !std::equal(kMagic.begin(), kMagic.end(), file_header.begin())) {
    // A short file that starts like a log is a truncated log, anything else is another file.
    if (file_size_ < kMagic.size() &&
        std::equal(file_header.begin(), file_header.begin() + file_size_, kMagic.begin())) {
      Fail(file_size_,
           "truncated in the magic (file has " + std::to_string(file_size_) + " bytes)");
    }
    Fail(0, "not an ipsim interaction log (wrong magic)");
  }
  if (file_size_ < kFileHeaderSize) {
    Fail(kMagic.size(),
         "truncated in the format version (file has " + std::to_string(file_size_) + " bytes)");
  }
  const std::uint32_t version = PayloadReader({file_header.data() + kMagic.size(), 4}).U32();
  if (version == 0 || version > kLogFormatVersion) {
    Fail(kMagic.size(), "format version " + std::to_string(version) + " is not supported (this " +
                            "reader reads versions 1 to " + std::to_string(kLogFormatVersion) +
                            (version > kLogFormatVersion ? "; written by a newer ipsim?)" : ")"));
  }
  offset_ = kFileHeaderSize;

  const std::uint64_t header_offset = offset_;
  std::vector<std::uint8_t> payload;
  const std::uint32_t type = ReadChunk(payload);
  if (type != kHeaderType) {
    Fail(header_offset, "the first record is " + TypeName(type) + ", expected the log header");
  }
  try {
    header_ = DecodeHeader(payload, version);
  } catch (const PayloadProblem& problem) {
    Fail(header_offset, "log header: " + problem.what);
  }
  if (const auto problem = HeaderProblem(header_)) Fail(header_offset, "log header: " + *problem);
}

void LogReader::Fail(std::uint64_t offset, const std::string& problem) {
  error_.emplace(path_, offset, problem);
  throw *error_;
}

std::uint32_t LogReader::ReadChunk(std::vector<std::uint8_t>& payload) {
  const std::uint64_t start = offset_;
  const std::uint64_t remaining = file_size_ - start;
  if (remaining == 0) {
    Fail(start,
         "the file ends without the end-of-log record (truncated, or the writer was not "
         "closed)");
  }
  if (remaining < 8) {
    Fail(start, "truncated record: " + std::to_string(remaining) +
                    " bytes left where a record needs at least " + std::to_string(kChunkOverhead));
  }
  std::array<std::uint8_t, 8> head;
  in_.read(reinterpret_cast<char*>(head.data()), 8);
  PayloadReader head_reader(head);
  const std::uint32_t type = head_reader.U32();
  const std::uint32_t length = head_reader.U32();
  if (static_cast<std::uint64_t>(length) + 4 > remaining - 8) {
    Fail(start, "truncated " + TypeName(type) + " record: it declares a " + std::to_string(length) +
                    "-byte payload, but the file ends at byte " + std::to_string(file_size_) +
                    " (truncated file or corrupt length)");
  }
  payload.resize(length);
  std::array<std::uint8_t, 4> tail;
  in_.read(reinterpret_cast<char*>(payload.data()), length);
  in_.read(reinterpret_cast<char*>(tail.data()), 4);
  if (!in_) Fail(start, "read error");
  const std::uint32_t stored = PayloadReader(tail).U32();
  const std::uint32_t computed = Crc32(payload, Crc32(head));
  if (stored != computed) {
    Fail(start, "CRC-32 mismatch in the " + TypeName(type) + " record (stored " + Hex(stored) +
                    ", computed " + Hex(computed) + "): the record is corrupt");
  }
  offset_ = start + kChunkOverhead + length;
  return type;
}

std::optional<LogRecord> LogReader::Next() {
  if (error_) throw *error_;
  if (at_end_) return std::nullopt;
  const std::uint64_t start = offset_;
  std::vector<std::uint8_t> payload;
  const std::uint32_t type = ReadChunk(payload);

  // Decodes, checks values and the stream's time order, and advances the stream's clock.
  const auto accept = [&](auto record, Stream stream) -> LogRecord {
    auto problem = TimeProblem(record.time, last_times_[stream], stream);
    if (!problem) problem = RecordProblem(record, header_);
    if (problem) Fail(start, *problem);
    last_times_[stream] = record.time;
    ++num_records_;
    return record;
  };
  try {
    switch (type) {
      case kRgbdType:
        return accept(DecodeRgbd(payload, header_), kRgbdStream);
      case kWrenchType:
        return accept(DecodeWrench(payload), kWrenchStream);
      case kArmStateType:
        return accept(DecodeArmState(payload, header_), kArmStateStream);
      case kHandCommandType:
        return accept(DecodeHandCommand(payload), kHandCommandStream);
      case kEndType: {
        PayloadReader end(payload);
        const std::uint64_t count = end.U64();
        end.ExpectEnd();
        if (count != num_records_) {
          Fail(start, "the end-of-log record counts " + std::to_string(count) +
                          " records, the file holds " + std::to_string(num_records_));
        }
        if (offset_ != file_size_) {
          Fail(offset_, "stray data after the end-of-log record (" +
                            std::to_string(file_size_ - offset_) + " bytes)");
        }
        at_end_ = true;
        return std::nullopt;
      }
      case kHeaderType:
        Fail(start, "a second log header");
      default:
        Fail(start, "unknown record type " + std::to_string(type));
    }
  } catch (const PayloadProblem& problem) {
    Fail(start, TypeName(type) + " record: " + problem.what);
  }
}

LogReadResult LogReader::ReadAll() {
  LogReadResult result;
  result.log.header = header_;
  try {
    while (auto record = Next()) {
      std::visit(
          [&](auto&& r) {
            using T = std::decay_t<decltype(r)>;
            if constexpr (std::is_same_v<T, common::RgbdFrame>) {
              result.log.rgbd_frames.push_back(std::move(r));
            } else if constexpr (std::is_same_v<T, common::Wrench>) {
              result.log.wrenches.push_back(std::move(r));
            } else if constexpr (std::is_same_v<T, common::ArmState>) {
              result.log.arm_states.push_back(std::move(r));
            } else {
              result.log.hand_commands.push_back(std::move(r));
            }
          },
          *record);
    }
  } catch (const LogFormatError& error) {
    result.error = error;
  }
  return result;
}

LogReadResult ReadInteractionLog(const std::filesystem::path& path) {
  return LogReader(path).ReadAll();
}

}  // namespace ipsim::sensors
