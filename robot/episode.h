#pragma once

/// @file
/// The one episode loop: a plan (a robot action, or a demonstration in which the robot only
/// watches) run on any Backend, with observers that see the backend after every step. Recording
/// a run, estimating from it, and the selector's and the closed loop's episodes are observers and
/// plans on this loop.

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "common/pose.h"
#include "robot/action_executor.h"
#include "robot/backend.h"
#include "robot/wam_kinematics.h"
#include "world/soft_hand.h"

namespace ipsim::robot {

/// Sees an episode as it runs. Observers are called in the order given, after the backend
/// reached each step's time; they may read the backend (frames, arm state, wrench) but not
/// command it.
class EpisodeObserver {
 public:
  virtual ~EpisodeObserver() = default;
  /// After every step, the backend at `time` (the first call is at the episode's start).
  virtual void OnStep(double time, Backend& backend) = 0;
};

/// Calls an observer only every `period` seconds of backend time (a camera's frame rate, say),
/// from the episode's first step on.
class EveryPeriod : public EpisodeObserver {
 public:
  /// `period` 0 forwards every step.
  EveryPeriod(double period, EpisodeObserver& inner) : period_(period), inner_(inner) {}
  void OnStep(double time, Backend& backend) override;

 private:
  double period_;
  EpisodeObserver& inner_;
  std::optional<double> next_;
};

/// The robot executes an action: the hand plan (see PlanAction) through the arm's kinematics.
struct RobotActionPlan {
  const ArmKinematics* arm = nullptr;  ///< The arm's kinematics (not owned; outlives the run).
  common::Pose X_WA;                   ///< The arm's base in the world.
  common::Pose X_FH;                   ///< The hand frame on the arm's tip (flange).
  world::HandCommand hand_plan;
  ExecutionOptions execution;
};

/// The robot only watches: time passes for `duration` seconds in steps of `step` (what moves
/// the world is in the backend, e.g. a person's scripted demonstration).
struct WatchPlan {
  double duration = 1.0;  ///< Seconds.
  double step = 0.01;     ///< Seconds between steps; the last step ends at `duration`.
};

/// What an episode does.
using EpisodePlan = std::variant<RobotActionPlan, WatchPlan>;

/// How an episode ended.
struct EpisodeResult {
  /// kOk, kInfeasible (a robot action out of reach: nothing ran), or kFailed (the backend could
  /// not go on; `message` says why).
  ExecutionResult::Status status = ExecutionResult::Status::kOk;
  std::string message;
  /// For a robot action, what the robot measured at every set point (ExecutionResult::series).
  world::TimeSeries robot_series;
  double end_time = 0.0;  ///< Backend time reached, seconds.
};

/// Runs `plan` on `backend`, calling every observer after every step. Never throws for a
/// backend that cannot go on (that is recorded in the result); throws std::invalid_argument for
/// an invalid plan.
EpisodeResult RunEpisode(Backend& backend, const EpisodePlan& plan,
                         const std::vector<EpisodeObserver*>& observers);

}  // namespace ipsim::robot
