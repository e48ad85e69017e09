#include "fuzz/fuzz_targets.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "robot/backend.h"
#include "robot/replay_backend.h"
#include "sensors/interaction_log.h"

namespace ipsim::fuzz {
namespace {

std::uint32_t LoadU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

void StoreU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

/// Recomputes the CRC-32 of every chunk after the 12-byte file header (docs/log-format.md)
/// whose declared payload and CRC fit inside `bytes`; stops at the first that does not.
void FixChunkCrcs(std::vector<std::uint8_t>& bytes) {
  std::size_t at = 12;
  while (at + 12 <= bytes.size()) {
    const std::uint64_t length = LoadU32(&bytes[at + 4]);
    if (length + 12 > bytes.size() - at) break;
    const std::uint32_t crc = sensors::Crc32(std::span<const std::uint8_t>(&bytes[at + 8], length),
                                             sensors::Crc32({&bytes[at], 8}));
    StoreU32(&bytes[at + 8 + length], crc);
    at += 12 + length;
  }
}

/// An anonymous in-memory file (memfd), reused for every input of the process, and a path that
/// opens it.
class MemoryFile {
 public:
  MemoryFile() : fd_(memfd_create("ipsim-fuzz-log", 0)) {
    if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "memfd_create");
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~MemoryFile() { close(fd_); }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;

  /// Replaces the file's content with `bytes`; returns the path to open it by.
  const std::string& Hold(std::span<const std::uint8_t> bytes) {
    if (ftruncate(fd_, 0) != 0)
      throw std::system_error(errno, std::generic_category(), "ftruncate");
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n =
          pwrite(fd_, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
      if (n <= 0) throw std::system_error(errno, std::generic_category(), "pwrite");
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }

 private:
  int fd_;
  std::string path_;
};

/// Plays every stream of `backend` forwards to the time of each of its records in turn.
void Replay(robot::ReplayBackend& backend) {
  std::vector<double> times;
  const sensors::InteractionLog& log = backend.log();
  for (const auto& r : log.rgbd_frames) times.push_back(r.time);
  for (const auto& r : log.wrenches) times.push_back(r.time);
  for (const auto& r : log.arm_states) times.push_back(r.time);
  for (const auto& r : log.hand_commands) times.push_back(r.time);
  std::sort(times.begin(), times.end());
  (void)backend.GetCameraCalibration();
  for (double t : times) {
    if (t < backend.Now()) continue;
    try {
      backend.AdvanceTo(t);
    } catch (const robot::BackendError&) {
      return;  // Beyond the damage of a damaged log.
    }
    (void)backend.GetRgbdFrame();
    (void)backend.recorded_hand_pressure();
    try {
      (void)backend.GetArmState();
    } catch (const robot::BackendError&) {
    }
    try {
      (void)backend.GetWristWrench();
    } catch (const robot::BackendError&) {
    }
  }
}

}  // namespace

void InteractionLogTarget(std::span<const std::uint8_t> bytes) {
  static MemoryFile file;
  std::vector<std::uint8_t> fixed(bytes.begin(), bytes.end());
  FixChunkCrcs(fixed);
  const std::string& path = file.Hold(fixed);
  std::optional<sensors::LogReadResult> read;
  try {
    read = sensors::ReadInteractionLog(path);
  } catch (const sensors::LogFormatError&) {
    return;
  }
  // A log the reader accepted (up to its damage) is one the replay must accept.
  robot::ReplayBackend backend(std::move(*read));
  Replay(backend);
}

}  // namespace ipsim::fuzz
