#include "robot/replay_backend.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace ipsim::robot {
namespace {

/// The last record with time <= t, or nullptr if every record is later.
template <typename Record>
const Record* LatestAtOrBefore(const std::vector<Record>& records, double t) {
  const auto it = std::upper_bound(records.begin(), records.end(), t,
                                   [](double time, const Record& r) { return time < r.time; });
  return it == records.begin() ? nullptr : &*(it - 1);
}

/// Throws std::invalid_argument unless the stream's times are finite and non-decreasing.
template <typename Record>
void CheckTimeOrder(const std::vector<Record>& records, const char* stream) {
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (!std::isfinite(records[i].time) || (i > 0 && records[i].time < records[i - 1].time)) {
      throw std::invalid_argument(std::string("ReplayBackend: ") + stream + " record " +
                                  std::to_string(i) + " is out of time order or not finite");
    }
  }
}

std::string Seconds(double t) {
  std::ostringstream text;
  text.precision(17);
  text << t << " s";
  return text.str();
}

}  // namespace

ReplayBackend::ReplayBackend(const std::filesystem::path& path)
    : ReplayBackend(sensors::ReadInteractionLog(path)) {}

ReplayBackend::ReplayBackend(sensors::LogReadResult read)
    : log_(std::move(read.log)), error_(std::move(read.error)) {
  // A log assembled in memory skipped the reader's checks; the lookups need sorted streams.
  CheckTimeOrder(log_.rgbd_frames, "RGB-D");
  CheckTimeOrder(log_.wrenches, "wrench");
  CheckTimeOrder(log_.arm_states, "arm state");
  CheckTimeOrder(log_.hand_commands, "hand command");
  const int n = log_.header.num_arm_joints;
  if (n < 0) throw std::invalid_argument("ReplayBackend: num_arm_joints is negative");
  for (const auto& s : log_.arm_states) {
    if (s.q.size() != n || s.qdot.size() != n || s.torque.size() != n) {
      throw std::invalid_argument("ReplayBackend: an arm state record does not have " +
                                  std::to_string(n) + " joints");
    }
  }
  for (const auto& f : log_.rgbd_frames) {
    const auto pixels = static_cast<std::size_t>(std::max(f.width, 0)) *
                        static_cast<std::size_t>(std::max(f.height, 0));
    if (f.width <= 0 || f.height <= 0 || f.rgb.size() != 3 * pixels || f.depth_m.size() != pixels) {
      throw std::invalid_argument("ReplayBackend: an RGB-D record's sizes do not match");
    }
  }

  double first = std::numeric_limits<double>::infinity();
  double last = -std::numeric_limits<double>::infinity();
  const auto span = [&](const auto& records) {
    if (records.empty()) return;
    first = std::min(first, records.front().time);
    last = std::max(last, records.back().time);
  };
  span(log_.rgbd_frames);
  span(log_.wrenches);
  span(log_.arm_states);
  span(log_.hand_commands);
  now_ = std::isfinite(first) ? first : 0.0;
  good_until_ = std::isfinite(last) ? last : now_;
}

void ReplayBackend::AdvanceTo(double time) {
  if (!std::isfinite(time)) throw std::invalid_argument("AdvanceTo: time not finite");
  if (time < now_) throw std::invalid_argument("AdvanceTo: time runs forwards only");
  if (error_ && time > good_until_) {
    throw BackendError("replay cannot advance to " + Seconds(time) +
                       ": the log's good data ends at " + Seconds(good_until_) + ", after which " +
                       error_->what());
  }
  now_ = time;
}

common::ArmState ReplayBackend::GetArmState() const {
  const auto* r = LatestAtOrBefore(log_.arm_states, now_);
  if (r == nullptr) {
    throw BackendError("replay: the log holds no arm state at or before " + Seconds(now_));
  }
  return {r->time, r->q, r->qdot, r->torque};
}

void ReplayBackend::CommandArm(const common::ArmCommand& command) {
  const int n = num_arm_joints();
  if (command.q_desired.size() != n || command.qdot_desired.size() != n) {
    throw std::invalid_argument("CommandArm: needs " + std::to_string(n) + " joints");
  }
  if (!command.q_desired.allFinite() || !command.qdot_desired.allFinite()) {
    throw std::invalid_argument("CommandArm: set point not finite");
  }
  arm_commands_.push_back({now_, command});
}

void ReplayBackend::CommandHand(double pressure) {
  if (!(pressure >= 0.0 && pressure <= 1.0)) {
    throw std::invalid_argument("CommandHand: pressure " + std::to_string(pressure) +
                                " is outside [0, 1]");
  }
  hand_commands_.push_back({now_, pressure});
}

common::Wrench ReplayBackend::GetWristWrench() const {
  const auto* r = LatestAtOrBefore(log_.wrenches, now_);
  if (r == nullptr) {
    throw BackendError("replay: the log holds no wrench at or before " + Seconds(now_));
  }
  return {r->time, r->force_S, r->torque_S};
}

std::optional<common::RgbdFrame> ReplayBackend::GetRgbdFrame() const {
  const auto* r = LatestAtOrBefore(log_.rgbd_frames, now_);
  if (r == nullptr) return std::nullopt;
  return *r;
}

std::optional<common::CameraCalibration> ReplayBackend::GetCameraCalibration() const {
  if (log_.rgbd_frames.empty()) return std::nullopt;
  return log_.header.camera;
}

std::optional<double> ReplayBackend::recorded_hand_pressure() const {
  const auto* r = LatestAtOrBefore(log_.hand_commands, now_);
  if (r == nullptr) return std::nullopt;
  return r->pressure;
}

}  // namespace ipsim::robot
