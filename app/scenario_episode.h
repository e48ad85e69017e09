#pragma once

/// @file
/// A scenario's episode on the episode loop: the simulated backend it describes (the robot
/// executing its action, or a demonstration the camera watches), the plan, and the ground truth
/// recorded alongside for the outputs. `ipsim run` and `ipsim estimate` add their observers.

#include <memory>
#include <optional>
#include <vector>

#include "app/scenario.h"
#include "robot/backend.h"
#include "robot/episode.h"
#include "world/simulation.h"

namespace ipsim::app {

/// One scenario's simulated episode.
class ScenarioEpisode {
 public:
  /// Builds the scenario's world. Throws std::invalid_argument or std::runtime_error as the
  /// backends do.
  explicit ScenarioEpisode(const Scenario& scenario);
  ~ScenarioEpisode();
  ScenarioEpisode(const ScenarioEpisode&) = delete;
  ScenarioEpisode& operator=(const ScenarioEpisode&) = delete;

  /// The simulated robot as its consumers see it.
  robot::Backend& backend();

  /// Runs the plan on `backend` (this episode's backend(), or a wrapper of it such as a
  /// recorder), the ground truth recorded first and then `observers` at every step.
  robot::EpisodeResult Run(robot::Backend& backend,
                           const std::vector<robot::EpisodeObserver*>& observers,
                           const world::ProgressCallback& progress = nullptr);

  /// The simulation's result after Run(): status (an infeasible action is recorded by the
  /// episode result instead), ground-truth series (the robot's measurements, then the object's
  /// joints and the hand position, for a robot action), joint outcomes and integrator counts.
  world::SimulationResult Result(const robot::EpisodeResult& episode) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::app
