#include "robot/recording_backend.h"

#include <algorithm>
#include <limits>
#include <utility>

namespace ipsim::robot {
namespace {

/// Whether a reading at `time` is new for a stream whose records are `records`.
template <typename Record>
bool IsNew(const std::vector<Record>& records, double time) {
  return records.empty() || time > records.back().time;
}

}  // namespace

RecordingBackend::RecordingBackend(Backend& inner, std::string metadata, std::string robot)
    : inner_(inner) {
  log_.header.num_arm_joints = inner.num_arm_joints();
  if (const std::optional<common::CameraCalibration> camera = inner.GetCameraCalibration()) {
    log_.header.camera = *camera;
  }
  log_.header.depth_encoding = sensors::DepthEncoding::kFloat32Metres;
  log_.header.metadata = std::move(metadata);
  log_.header.robot = std::move(robot);
}

common::ArmState RecordingBackend::GetArmState() const {
  common::ArmState state = inner_.GetArmState();
  if (IsNew(log_.arm_states, state.time))
    log_.arm_states.push_back({state.time, state.q, state.qdot, state.torque});
  return state;
}

void RecordingBackend::CommandHand(double pressure) {
  inner_.CommandHand(pressure);
  // The inner backend has accepted it, so it is finite.
  const double taken = std::clamp(pressure, 0.0, 1.0);
  if (log_.hand_commands.empty() || log_.hand_commands.back().pressure != taken)
    log_.hand_commands.push_back({inner_.Now(), taken});
}

common::Wrench RecordingBackend::GetWristWrench() const {
  common::Wrench wrench = inner_.GetWristWrench();
  if (IsNew(log_.wrenches, wrench.time))
    log_.wrenches.push_back({wrench.time, wrench.force_S, wrench.torque_S});
  return wrench;
}

std::optional<common::RgbdFrame> RecordingBackend::GetRgbdFrame() const {
  std::optional<common::RgbdFrame> frame = inner_.GetRgbdFrame();
  if (frame && IsNew(log_.rgbd_frames, frame->time))
    log_.rgbd_frames.push_back(
        {frame->time, frame->width, frame->height, frame->rgb, frame->depth_m});
  return frame;
}

sensors::InteractionLog RecordingBackend::TakeLog() {
  sensors::InteractionLog taken = std::move(log_);
  log_ = sensors::InteractionLog{};
  log_.header = taken.header;
  return taken;
}

void WriteInteractionLog(const std::filesystem::path& path, const sensors::InteractionLog& log) {
  sensors::LogWriter writer(path, log.header);
  // Streams in time order, interleaved as they happened: a reader that streams the file (or a
  // lab tool that cuts it) meets the records in the order of the interaction.
  constexpr double kNone = std::numeric_limits<double>::infinity();  // A stream's end.
  size_t f = 0, w = 0, a = 0, h = 0;
  const auto time_of = [](const auto& records, size_t i) {
    return i < records.size() ? records[i].time : kNone;
  };
  while (true) {
    const double tf = time_of(log.rgbd_frames, f), tw = time_of(log.wrenches, w);
    const double ta = time_of(log.arm_states, a), th = time_of(log.hand_commands, h);
    const double t = std::min({tf, tw, ta, th});
    if (t == kNone) break;
    if (th == t) {
      writer.Append(log.hand_commands[h++]);
    } else if (ta == t) {
      writer.Append(log.arm_states[a++]);
    } else if (tw == t) {
      writer.Append(log.wrenches[w++]);
    } else {
      writer.Append(log.rgbd_frames[f++]);
    }
  }
  writer.Close();
}

}  // namespace ipsim::robot
