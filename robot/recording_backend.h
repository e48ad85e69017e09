#pragma once

/// @file
/// A robot::Backend that records what passes through it as an interaction log
/// (sensors/interaction_log.h): the simulator's runs write the same logs that a lab recording is
/// converted into, and robot::ReplayBackend plays either.

#include <filesystem>
#include <optional>
#include <string>

#include "robot/backend.h"
#include "sensors/interaction_log.h"

namespace ipsim::robot {

/// Passes every call through to another backend and keeps, as an interaction log, what its
/// caller saw and did: each arm state, wrist wrench and RGB-D frame it read and each change of
/// the hand command it gave, stamped with the inner backend's times.
///
/// A log holds what the consumer had, no more: readings are recorded at the rate the caller
/// reads them (an estimator reading the arm at every set point gets a log at that rate), and a
/// second reading at the same time as the previous one of its stream is not recorded again (the
/// sensors sample and hold, so it holds nothing new). A hand command is recorded when it differs
/// from the previous one, since the hand's valves act on changes only. Arm commands are not
/// recorded: the format has no record for them (the arm states show what the arm did).
class RecordingBackend : public Backend {
 public:
  /// Records the interaction with `inner`, which must outlive this. The log's header takes the
  /// joint count and the camera calibration from `inner` (default intrinsics and identity X_WC
  /// without a camera, which a log without frames leaves unused), `metadata` as its free text,
  /// `robot` as the description of the robot (sensors::LogHeader::robot; empty: unknown) and
  /// float32 depth, which keeps the depth bit for bit.
  RecordingBackend(Backend& inner, std::string metadata, std::string robot = "");

  int num_arm_joints() const override { return inner_.num_arm_joints(); }
  double Now() const override { return inner_.Now(); }
  void AdvanceTo(double time) override { inner_.AdvanceTo(time); }
  /// The inner backend's state, recorded.
  common::ArmState GetArmState() const override;
  void CommandArm(const common::ArmCommand& command) override { inner_.CommandArm(command); }
  /// Passed on; recorded (with the pressure clamped to [0, 1], as a hand takes it) if it changes.
  void CommandHand(double pressure) override;
  /// The inner backend's wrench, recorded.
  common::Wrench GetWristWrench() const override;
  void TareWristSensor() override { inner_.TareWristSensor(); }
  /// The inner backend's frame, recorded.
  std::optional<common::RgbdFrame> GetRgbdFrame() const override;
  std::optional<common::CameraCalibration> GetCameraCalibration() const override {
    return inner_.GetCameraCalibration();
  }

  /// The log so far.
  const sensors::InteractionLog& log() const { return log_; }

  /// Takes the log out (the recorder then starts an empty one with the same header).
  sensors::InteractionLog TakeLog();

 private:
  Backend& inner_;
  // Mutable: reading a sensor through the recorder is const for the caller, as for the inner
  // backend, while the recording grows.
  mutable sensors::InteractionLog log_;
};

/// Writes `log` to `path` with sensors::LogWriter, end-of-log record included. Throws what
/// LogWriter throws (std::invalid_argument for a record it refuses, std::runtime_error on I/O).
void WriteInteractionLog(const std::filesystem::path& path, const sensors::InteractionLog& log);

}  // namespace ipsim::robot
