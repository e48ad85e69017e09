#pragma once

/// @file
/// Benchmarks of the testbed (`ipsim bench ...`): wall-clock figures, never asserted in tests.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ipsim::app {

/// The median of `values` (the mean of the middle two for an even count); 0 for none.
double Median(std::vector<double> values);

/// Wall time of simulating one scenario, median over repetitions.
struct WorldBenchmark {
  std::string scenario;
  double simulated_seconds = 0.0;
  double median_wall_ms = 0.0;
  double ms_per_sim_second = 0.0;  ///< median_wall_ms / simulated_seconds.
  int repetitions = 0;
  long steps = 0;  ///< Integrator steps of one run.
};

/// Simulates each scenario file (no outputs written) `repetitions` times on this thread.
std::vector<WorldBenchmark> BenchWorld(const std::vector<std::string>& scenario_files,
                                       int repetitions);

/// {"benchmark": "world", "scenarios": {name: {"ms_per_sim_second": ..., ...}}}.
nlohmann::json ToJson(const std::vector<WorldBenchmark>& results);

/// Frame rate of the simulated robot's camera (colour + depth, 640 x 480, one thread).
struct RobotSceneRenderBenchmark {
  double fps = 0.0;                ///< With the structured-light depth noise.
  double fps_without_noise = 0.0;  ///< Rendering and read-back only.
};

/// Renders drawer_grasp's camera view (the drawer, the WAM and the hand) `frames` times.
RobotSceneRenderBenchmark BenchRenderRobotScene(int frames);

/// Throughput of the whole estimator (features, rigid bodies, joints) on one thread.
struct EstimatorBenchmark {
  int frames = 0;
  double fps = 0.0;            ///< Frames estimated per second of wall time (rendering excluded).
  double mean_features = 0.0;  ///< Features tracked per frame, mean over the frames.
  double mean_features_3d = 0.0;
  std::string final_type;  ///< The belief's most probable type after the last frame.
  double final_probability = 0.0;
  /// The friction estimate a frame's belief makes (FrictionEstimator::Estimate on the wrist
  /// samples so far, 500 Hz, with the axis and point uncertainty), milliseconds: mean and
  /// largest over the frames.
  double friction_ms_mean = 0.0;
  double friction_ms_max = 0.0;
  int wrist_samples = 0;  ///< At the last frame.
};

/// Renders `frames` 640 x 480 RGB-D frames (depth noise on) of drawer_estimate's camera view of
/// the drawer opening at 0.25 m/s in its room, without the robot, then times the estimator over
/// them; and times the friction estimate of each frame on a 500 Hz wrist stream of a hand pulling
/// the drawer (its weight and a 1 N friction on the sensor, noise of the F/T model).
EstimatorBenchmark BenchEstimate(int frames);

}  // namespace ipsim::app
