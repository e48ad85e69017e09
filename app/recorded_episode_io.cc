#include "app/recorded_episode_io.h"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace ipsim::app {
namespace {

constexpr char kMagic[8] = {'I', 'P', 'S', 'R', 'E', 'C', '0', '2'};
// Sizes above these are damage, not recordings: they bound what a damaged file can allocate.
constexpr std::uint64_t kMaxElements = std::uint64_t{1} << 32;

struct GzCloser {
  void operator()(gzFile file) const { gzclose(file); }
};
using GzFile = std::unique_ptr<std::remove_pointer_t<gzFile>, GzCloser>;

class Writer {
 public:
  explicit Writer(gzFile file) : file_(file) {}
  void Bytes(const void* data, std::size_t size) {
    // gzwrite takes an unsigned count: write large buffers in pieces.
    const char* bytes = static_cast<const char*>(data);
    while (size > 0) {
      const unsigned piece = static_cast<unsigned>(std::min<std::size_t>(size, 1u << 30));
      if (gzwrite(file_, bytes, piece) != static_cast<int>(piece)) ok_ = false;
      bytes += piece;
      size -= piece;
    }
  }
  template <typename T>
  void Value(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    Bytes(&value, sizeof value);
  }
  void String(const std::string& text) {
    Value<std::uint64_t>(text.size());
    Bytes(text.data(), text.size());
  }
  template <typename T>
  void Array(const std::vector<T>& values) {
    Value<std::uint64_t>(values.size());
    Bytes(values.data(), values.size() * sizeof(T));
  }
  bool ok() const { return ok_; }

 private:
  gzFile file_;
  bool ok_ = true;
};

class Reader {
 public:
  explicit Reader(gzFile file) : file_(file) {}
  bool Bytes(void* data, std::size_t size) {
    char* bytes = static_cast<char*>(data);
    while (ok_ && size > 0) {
      const unsigned piece = static_cast<unsigned>(std::min<std::size_t>(size, 1u << 30));
      ok_ = gzread(file_, bytes, piece) == static_cast<int>(piece);
      bytes += piece;
      size -= piece;
    }
    return ok_;
  }
  template <typename T>
  T Value() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value{};
    Bytes(&value, sizeof value);
    return value;
  }
  std::uint64_t Count() {
    const auto count = Value<std::uint64_t>();
    if (count > kMaxElements) ok_ = false;
    return ok_ ? count : 0;
  }
  std::string String() {
    std::string text(Count(), '\0');
    Bytes(text.data(), text.size());
    return text;
  }
  template <typename T>
  std::vector<T> Array() {
    std::vector<T> values(Count());
    Bytes(values.data(), values.size() * sizeof(T));
    return values;
  }
  bool ok() const { return ok_; }

 private:
  gzFile file_;
  bool ok_ = true;
};

void WritePose(Writer& w, const common::Pose& X) {
  for (int i = 0; i < 9; ++i) w.Value(X.R.data()[i]);
  for (int i = 0; i < 3; ++i) w.Value(X.p[i]);
}

common::Pose ReadPose(Reader& r) {
  common::Pose X;
  for (int i = 0; i < 9; ++i) X.R.data()[i] = r.Value<double>();
  for (int i = 0; i < 3; ++i) X.p[i] = r.Value<double>();
  return X;
}

}  // namespace

void WriteRecordedEpisode(const std::filesystem::path& path, const RecordedEpisode& recording) {
  const std::filesystem::path temporary = path.string() + ".partial";
  {
    // Level 1: the frames' noisy depth hardly compresses further, and writing stays fast.
    GzFile file(gzopen(temporary.c_str(), "wb1"));
    if (!file) throw std::runtime_error(temporary.string() + ": cannot write");
    Writer w(file.get());
    w.Bytes(kMagic, sizeof kMagic);
    const common::CameraIntrinsics& k = recording.camera.intrinsics;
    w.Value(k.width), w.Value(k.height), w.Value(k.fx), w.Value(k.fy), w.Value(k.cx), w.Value(k.cy),
        w.Value(k.near), w.Value(k.far);
    WritePose(w, recording.camera.X_WC);
    w.Value<std::uint64_t>(recording.frames.size());
    for (size_t i = 0; i < recording.frames.size(); ++i) {
      const common::RgbdFrame& frame = recording.frames[i];
      w.Value(frame.time), w.Value(frame.width), w.Value(frame.height);
      w.Array(frame.rgb);
      w.Array(frame.depth_m);
      w.Array(i < recording.robot_pixels.size() ? recording.robot_pixels[i]
                                                : std::vector<std::uint8_t>{});
    }
    w.Value<std::uint64_t>(recording.wrist.size());
    for (const estimator::WristSample& sample : recording.wrist) {
      w.Value(sample.time);
      WritePose(w, sample.X_WS);
      for (int i = 0; i < 3; ++i) w.Value(sample.wrench.force_S[i]);
      for (int i = 0; i < 3; ++i) w.Value(sample.wrench.torque_S[i]);
    }
    w.Value<std::uint64_t>(recording.joints.size());
    for (const world::JointOutcome& joint : recording.joints) {
      w.String(joint.name);
      w.Value(static_cast<std::int32_t>(joint.type));
      w.Value(joint.final_q), w.Value(joint.final_qdot), w.Value(joint.min_q), w.Value(joint.max_q),
          w.Value(joint.max_abs_qdot);
      w.Value<std::uint8_t>(joint.breakaway_time.has_value());
      w.Value(joint.breakaway_time.value_or(0.0));
      w.Value(joint.breakaways), w.Value(joint.rests);
    }
    w.String(recording.status);
    w.String(recording.message);
    if (!w.ok() || gzclose(file.release()) != Z_OK)
      throw std::runtime_error(temporary.string() + ": write failed");
  }
  std::filesystem::rename(temporary, path);
}

std::optional<RecordedEpisode> ReadRecordedEpisode(const std::filesystem::path& path) {
  GzFile file(gzopen(path.c_str(), "rb"));
  if (!file) return std::nullopt;
  Reader r(file.get());
  char magic[sizeof kMagic];
  if (!r.Bytes(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    return std::nullopt;
  RecordedEpisode recording;
  common::CameraIntrinsics& k = recording.camera.intrinsics;
  k.width = r.Value<int>(), k.height = r.Value<int>();
  k.fx = r.Value<double>(), k.fy = r.Value<double>(), k.cx = r.Value<double>(),
  k.cy = r.Value<double>(), k.near = r.Value<double>(), k.far = r.Value<double>();
  recording.camera.X_WC = ReadPose(r);
  const std::uint64_t num_frames = r.Count();
  for (std::uint64_t i = 0; i < num_frames && r.ok(); ++i) {
    common::RgbdFrame frame;
    frame.time = r.Value<double>();
    frame.width = r.Value<int>();
    frame.height = r.Value<int>();
    frame.rgb = r.Array<std::uint8_t>();
    frame.depth_m = r.Array<float>();
    recording.robot_pixels.push_back(r.Array<std::uint8_t>());
    const std::size_t pixels = static_cast<std::size_t>(std::max(frame.width, 0)) *
                               static_cast<std::size_t>(std::max(frame.height, 0));
    const std::size_t mask = recording.robot_pixels.back().size();
    if (frame.rgb.size() != 3 * pixels || frame.depth_m.size() != pixels ||
        (mask != 0 && mask != pixels))
      return std::nullopt;
    recording.frames.push_back(std::move(frame));
  }
  const std::uint64_t num_samples = r.Count();
  for (std::uint64_t i = 0; i < num_samples && r.ok(); ++i) {
    estimator::WristSample sample;
    sample.time = r.Value<double>();
    sample.X_WS = ReadPose(r);
    for (int j = 0; j < 3; ++j) sample.wrench.force_S[j] = r.Value<double>();
    for (int j = 0; j < 3; ++j) sample.wrench.torque_S[j] = r.Value<double>();
    sample.wrench.time = sample.time;
    recording.wrist.push_back(sample);
  }
  const std::uint64_t num_joints = r.Count();
  for (std::uint64_t i = 0; i < num_joints && r.ok(); ++i) {
    world::JointOutcome joint;
    joint.name = r.String();
    const auto type = r.Value<std::int32_t>();
    if (type < 0 || type >= common::kNumJointTypes) return std::nullopt;
    joint.type = static_cast<common::JointType>(type);
    joint.final_q = r.Value<double>(), joint.final_qdot = r.Value<double>();
    joint.min_q = r.Value<double>(), joint.max_q = r.Value<double>();
    joint.max_abs_qdot = r.Value<double>();
    const bool has_breakaway = r.Value<std::uint8_t>() != 0;
    const double breakaway_time = r.Value<double>();
    if (has_breakaway) joint.breakaway_time = breakaway_time;
    joint.breakaways = r.Value<int>();
    joint.rests = r.Value<int>();
    recording.joints.push_back(std::move(joint));
  }
  recording.status = r.String();
  recording.message = r.String();
  // Anything after the message is damage too.
  char extra;
  if (!r.ok() || gzread(file.get(), &extra, 1) != 0) return std::nullopt;
  return recording;
}

}  // namespace ipsim::app
