#pragma once

/// @file
/// Recorded interaction logs: a binary, little-endian, chunked file holding one whole interaction
/// (RGB-D frames, the wrist wrench, the arm state, hand commands, the camera's intrinsics and its
/// pose X_WC), written by LogWriter and read back by LogReader. A lab recording (a ROS bag, say)
/// is converted into this format so that robot::ReplayBackend can play it to the estimator. The
/// byte-level layout is in docs/log-format.md. Every record carries a CRC-32, so a truncated or
/// corrupt file yields every record before the damage plus an error naming the byte offset.

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "common/camera.h"
#include "common/rgbd_frame.h"
#include "common/robot_signals.h"

namespace ipsim::sensors {

/// The format version this code writes and the newest it reads.
inline constexpr std::uint32_t kLogFormatVersion = 2;

/// How RGB-D records store depth in the file. Readers always return float metres.
enum class DepthEncoding : std::uint8_t {
  /// IEEE-754 float32 metres; NaN is "no return". Lossless, 4 bytes a pixel.
  kFloat32Metres = 0,
  /// uint16 millimetres as a Kinect or ROS 16UC1 image delivers them; 0 is "no return". 2 bytes
  /// a pixel, rounds to the nearest millimetre and cannot hold depths beyond 65.535 m.
  kUint16Millimetres = 1,
};

/// What holds for the whole log: the robot, the (static) camera and free-text provenance.
struct LogHeader {
  int num_arm_joints = 7;  ///< Size of every arm state's vectors (7 for the WAM).
  /// The camera: every RGB-D record has camera.intrinsics.width x camera.intrinsics.height.
  common::CameraCalibration camera;
  DepthEncoding depth_encoding = DepthEncoding::kFloat32Metres;
  /// Free text (UTF-8 by convention): where the recording came from, its converter, the scene.
  std::string metadata;
  /// The robot that recorded the log: a scenario's `world.robot` mapping as YAML, file paths
  /// absolute (format version 2 on); empty when unknown (a version-1 log, or one from elsewhere).
  std::string robot;
};

/// One hand actuation command, pressure in [0, 1] of the hand's working pressure.
struct HandCommandRecord {
  double time = 0.0;
  double pressure = 0.0;
};

/// Any one record of a log, as LogReader::Next() returns it.
using LogRecord =
    std::variant<common::RgbdFrame, common::Wrench, common::ArmState, HandCommandRecord>;

/// A whole log in memory: its header and each stream in file (hence time) order.
struct InteractionLog {
  LogHeader header;
  std::vector<common::RgbdFrame> rgbd_frames;
  std::vector<common::Wrench> wrenches;
  std::vector<common::ArmState> arm_states;
  std::vector<HandCommandRecord> hand_commands;
};

/// A log file that cannot be read (further): it names the file and the byte offset of the
/// record (or header field) at which reading stopped.
class LogFormatError : public std::runtime_error {
 public:
  /// `what()` becomes "<path>: byte offset <offset>: <problem>".
  LogFormatError(const std::filesystem::path& path, std::uint64_t offset,
                 const std::string& problem);

  /// The file being read.
  const std::filesystem::path& path() const { return path_; }
  /// The byte offset (from the file's start) of the first byte that could not be accepted:
  /// the start of the damaged record, or the end of the file where a record was expected.
  std::uint64_t offset() const { return offset_; }

 private:
  std::filesystem::path path_;
  std::uint64_t offset_;
};

/// What ReadInteractionLog() and LogReader::ReadAll() return: every record up to the first bad
/// one, and the error that stopped reading (none for a complete, intact log).
struct LogReadResult {
  InteractionLog log;
  std::optional<LogFormatError> error;
};

/// The CRC-32 of IEEE 802.3 (zlib's crc32, reflected polynomial 0xEDB88320) of `bytes`,
/// continuing from `crc` (0 for a fresh checksum), so that Crc32("123456789") == 0xCBF43926.
std::uint32_t Crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

/// Writes a log file: the header on construction, then records in time order, then Close().
///
/// Only Close() writes the end-of-log record; a writer destroyed without Close() (a crashed
/// recording, an exception) leaves a file whose records all read back but which the reader
/// reports as incomplete, so that a partial recording is never mistaken for a whole one.
class LogWriter {
 public:
  /// Creates (or truncates) `path` and writes the file header and `header`. Throws
  /// std::invalid_argument for an impossible header (negative joint count, intrinsics not
  /// positive or not 0 < near < far, non-finite or non-rotation X_WC) and std::runtime_error
  /// naming the path if the file cannot be written.
  LogWriter(const std::filesystem::path& path, const LogHeader& header);
  /// Closes the file without the end-of-log record if Close() was not called (see above).
  ~LogWriter() = default;
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Appends a record. Each stream (RGB-D, wrench, arm state, hand command) must be appended
  /// with finite, non-decreasing times; streams may interleave freely. Throws
  /// std::invalid_argument naming the path for a time before the stream's previous one, a
  /// non-finite value where one is not allowed, sizes that do not match the header, a pressure
  /// outside [0, 1] or a depth the header's encoding cannot hold; std::runtime_error on an I/O
  /// failure; std::logic_error after Close().
  void Append(const common::RgbdFrame& record);
  /// @copydoc Append(const common::RgbdFrame&)
  void Append(const common::Wrench& record);
  /// @copydoc Append(const common::RgbdFrame&)
  void Append(const common::ArmState& record);
  /// @copydoc Append(const common::RgbdFrame&)
  void Append(const HandCommandRecord& record);
  /// @copydoc Append(const common::RgbdFrame&)
  void Append(const LogRecord& record);

  /// Pushes buffered records to the operating system (a recording that dies later keeps them).
  void Flush();

  /// Writes the end-of-log record and closes the file; throws std::runtime_error naming the path
  /// if that fails. Further calls do nothing.
  void Close();

 private:
  void WriteChunk(std::uint32_t type, const std::vector<std::uint8_t>& payload);
  void CheckOpen() const;

  std::filesystem::path path_;
  LogHeader header_;
  std::ofstream out_;
  bool closed_ = false;
  std::uint64_t num_records_ = 0;
  /// The latest time of each stream so far (RGB-D, wrench, arm state, hand command).
  std::array<double, 4> last_times_;
};

/// Reads a log file record by record.
///
/// The reader checks each record (CRC-32, length, type, sizes against the header, per-stream
/// time order) before returning it; the first failure stops reading with a LogFormatError that
/// names the file and the byte offset of the failed record, and every record before it has
/// been returned.
class LogReader {
 public:
  /// Opens `path` and reads the file header and the log header. Throws LogFormatError (nothing
  /// of the log is usable) if the file cannot be opened, the magic is wrong, the version is
  /// unsupported, or the header record is truncated, corrupt or impossible.
  explicit LogReader(const std::filesystem::path& path);

  /// The log's header.
  const LogHeader& header() const { return header_; }

  /// The next record, or nullopt after the end-of-log record. Throws LogFormatError at a bad
  /// record, a file that ends without the end-of-log record, or bytes after it; after that,
  /// every further call throws the same error.
  std::optional<LogRecord> Next();

  /// Reads every remaining record; a bad record ends the reading and comes back as the error
  /// instead of being thrown.
  LogReadResult ReadAll();

  /// The byte offset of the next record to be read.
  std::uint64_t offset() const { return offset_; }

 private:
  [[noreturn]] void Fail(std::uint64_t offset, const std::string& problem);
  /// Reads one chunk at offset_ and returns its type; fills payload.
  std::uint32_t ReadChunk(std::vector<std::uint8_t>& payload);

  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t file_size_ = 0;
  std::uint64_t offset_ = 0;
  LogHeader header_;
  std::uint64_t num_records_ = 0;
  bool at_end_ = false;
  std::optional<LogFormatError> error_;
  /// The latest time of each stream so far (RGB-D, wrench, arm state, hand command).
  std::array<double, 4> last_times_;
};

/// Reads the whole log at `path` (LogReader(path).ReadAll()). Throws LogFormatError only if not
/// even the header can be read; damage after it comes back in LogReadResult::error.
LogReadResult ReadInteractionLog(const std::filesystem::path& path);

}  // namespace ipsim::sensors
