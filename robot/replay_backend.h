#pragma once

/// @file
/// A robot::Backend that plays a recorded interaction log (sensors/interaction_log.h), so that
/// the estimator can run on a lab recording exactly as it runs on the simulator or the robot.

#include <filesystem>
#include <optional>
#include <vector>

#include "robot/backend.h"
#include "sensors/interaction_log.h"

namespace ipsim::robot {

/// An arm command that a ReplayBackend received, with the replay time at which it came.
struct ReceivedArmCommand {
  double time = 0.0;
  common::ArmCommand command;
};

/// A hand command that a ReplayBackend received, with the replay time at which it came.
struct ReceivedHandCommand {
  double time = 0.0;
  double pressure = 0.0;
};

/// Plays a recorded log through the Backend interface.
///
/// The clock starts at the earliest record's time (0 for a log without records) and moves only
/// when AdvanceTo() is called, at once (a replay never waits on wall time). The getters return
/// the latest record of their stream at or before Now(), with the record's own time stamp.
///
/// A replay cannot act: the recorded robot did what it did. CommandArm() and CommandHand()
/// therefore change nothing that is played back; they are checked and kept (received_*()) so
/// that a test can compare what an estimator or selector would have commanded with what the
/// operator did (recorded_hand_pressure()).
///
/// A log that LogReader reported as damaged (truncated or corrupt) plays up to its last good
/// record; the data after it is unknown, so AdvanceTo() to a time later than the latest good
/// record of any stream throws BackendError naming the file and byte offset of the damage. The
/// alternative, holding the last values forever, would let an estimator read a stale world as a
/// still one. An intact log may be advanced past its end: its last records stay the latest.
class ReplayBackend : public Backend {
 public:
  /// Reads the log at `path` (sensors::ReadInteractionLog). Throws sensors::LogFormatError if
  /// not even the log's header can be read; damage after the header is handled as above.
  explicit ReplayBackend(const std::filesystem::path& path);

  /// Plays a log already read (by LogReader, or assembled in memory with no error). Throws
  /// std::invalid_argument if a stream is not in non-decreasing time order or a record's sizes
  /// do not match the header.
  explicit ReplayBackend(sensors::LogReadResult read);

  /// From the log's header.
  int num_arm_joints() const override { return log_.header.num_arm_joints; }

  double Now() const override { return now_; }

  /// Moves the clock to `time` without blocking. Throws std::invalid_argument if `time` is not
  /// finite or before Now(), and BackendError if `time` lies beyond the last good record of a
  /// damaged log (see the class comment); the clock does not move then.
  void AdvanceTo(double time) override;

  /// The latest recorded arm state at or before Now(). Throws BackendError if there is none
  /// yet: a replay does not invent a state the log does not hold.
  common::ArmState GetArmState() const override;

  /// Kept in received_arm_commands(), otherwise ignored. Throws std::invalid_argument unless
  /// both vectors have num_arm_joints() finite entries.
  void CommandArm(const common::ArmCommand& command) override;

  /// Kept in received_hand_commands(), otherwise ignored. Throws std::invalid_argument unless
  /// `pressure` is in [0, 1].
  void CommandHand(double pressure) override;

  /// The latest recorded wrench at or before Now(). Throws BackendError if there is none yet.
  common::Wrench GetWristWrench() const override;

  /// The latest recorded RGB-D frame at or before Now(); none before the log's first frame.
  std::optional<common::RgbdFrame> GetRgbdFrame() const override;

  /// The log header's intrinsics and X_WC if the log holds RGB-D frames; none otherwise (the
  /// format's header always has camera fields, which mean nothing in a log without frames).
  std::optional<common::CameraCalibration> GetCameraCalibration() const override;

  /// Does nothing: a recording holds the readings as they were taken (tared or not).
  void TareWristSensor() override {}

  /// The latest hand pressure that the log recorded as commanded at or before Now(), if any.
  std::optional<double> recorded_hand_pressure() const;

  /// The log being played.
  const sensors::InteractionLog& log() const { return log_; }

  /// The damage that ended the log early, if any.
  const std::optional<sensors::LogFormatError>& log_error() const { return error_; }

  /// Arm commands received so far, in order.
  const std::vector<ReceivedArmCommand>& received_arm_commands() const { return arm_commands_; }

  /// Hand commands received so far, in order.
  const std::vector<ReceivedHandCommand>& received_hand_commands() const { return hand_commands_; }

 private:
  sensors::InteractionLog log_;
  std::optional<sensors::LogFormatError> error_;
  double now_ = 0.0;
  /// The latest time a damaged log holds good data for (the latest record of any stream).
  double good_until_ = 0.0;
  std::vector<ReceivedArmCommand> arm_commands_;
  std::vector<ReceivedHandCommand> hand_commands_;
};

}  // namespace ipsim::robot
