#pragma once

/// @file
/// `ipsim estimate`: the estimator over a recorded interaction log or over a live simulated
/// scenario, and the files it writes (the estimate per frame as CSV, the final belief as JSON, the
/// entropy-vs-motion series and a report with its plot).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/scenario.h"
#include "estimator/estimator.h"
#include "robot/sim_backend.h"
#include "world/simulation.h"

namespace ipsim::app {

/// How `ipsim estimate` runs.
struct EstimateOptions {
  /// Frames per second handed to the estimator: a live scenario renders at this rate, a log is
  /// subsampled to it (0: every recorded frame).
  double frame_rate = 25.0;
  estimator::EstimatorOptions estimator;
  /// Whether a live scenario masks the robot's own pixels (robot::RobotSelfFilter) before the
  /// estimator sees a frame.
  bool self_filter = true;
  /// The robot that recorded a log (its arm, base pose, flange and hand mount): when set, its
  /// pixels are masked from the log's arm states, as in a live run, and its wrist readings (with
  /// the sensor placed by the arm's kinematics at the recorded states, the hand's weight from its
  /// description, gravity -9.81 m/s^2 along z) estimate the friction. Unset, the robot the log's
  /// header names (sensors::LogHeader::robot, format 2) is used; a header robot that cannot be
  /// read here (a URDF path of another machine) leaves the arm unmasked and says so in the
  /// evaluation's "robot_note".
  std::optional<robot::SimRobotDescription> recorded_robot;
};

/// The estimator's output over a stream, plus (for a simulated scenario only) how it compares
/// with the simulator's ground truth, computed after the fact from data the estimator never saw.
struct EstimateResult {
  std::string source;  ///< The log or scenario file.
  std::vector<estimator::FrameEstimate> frames;
  estimator::Belief belief;  ///< After the last frame.
  /// For a scenario: per movable joint of the object, keyed by its name, {"true_type", "type",
  /// "type_probability", "type_correct", "axis_error_deg", "point_error_m" (revolute),
  /// "q_true", "q_estimated", "q_error", "q_error_fraction_of_travel", "travel",
  /// "stiction_true", "stiction_estimated", "stiction_std", "stiction_error_fraction" and the
  /// same for "kinetic", "friction_note"}. For a log:
  /// null, or {"log_error"} when the log was damaged and {"robot_note"} when its header names a
  /// robot that cannot be read here.
  nlohmann::json evaluation;
  /// For a scenario: per true link that a belief joint's bodies stand for (the moving part and,
  /// for the environment, its parent), keyed by the link's name, {"body", "shape_mean_distance_m",
  /// "shape_coverage", "shape_coverage_by_shape", "mesh_vertices", "mesh_triangles",
  /// "shape_note"} (EvaluateLinkShape); null for a log.
  nlohmann::json link_evaluation;
  /// The camera the frames came from and the last frame it gave (for the report's pictures);
  /// unset without frames.
  std::optional<common::CameraCalibration> camera;
  common::RgbdFrame last_frame;
  /// For a scenario: how its episode ended ("ok", "infeasible", "failed"), and why if not ok.
  std::string episode_status;
  std::string episode_message;
};

/// The hand that `robot` carries on its wrist sensor, as the friction estimate needs it (fingers
/// straight), under gravity g_W.
estimator::HandInertia WristHand(const robot::SimRobotDescription& robot,
                                 const Eigen::Vector3d& g_W);

/// Runs the estimator over the RGB-D frames of the interaction log at `path` (read through
/// robot::ReplayBackend), with the robot's pixels masked when options.recorded_robot is set. Throws
/// sensors::LogFormatError if the log's header is unreadable and std::runtime_error if the log has
/// no camera frames; a log damaged later is estimated up to the damage (recorded in the result's
/// evaluation as {"log_error": ...}).
EstimateResult EstimateFromLog(const std::string& path, const EstimateOptions& options);

/// Runs the scenario's robot action on the simulated robot and the estimator on its camera
/// frames as they are rendered, then compares the final belief with the scenario's ground truth.
/// Throws std::invalid_argument if the scenario has no robot action or no camera.
EstimateResult EstimateFromScenario(const Scenario& scenario, const EstimateOptions& options);

/// What the estimator is handed in one simulated episode, kept so that estimators can run again on
/// the same input without simulating and rendering it again.
struct RecordedEpisode {
  common::CameraCalibration camera;
  std::vector<common::RgbdFrame> frames;  ///< At the estimator's frame rate.
  /// Per frame, the robot's own pixels (1: robot) from the self-filter; empty where none is masked.
  std::vector<std::vector<std::uint8_t>> robot_pixels;
  /// The wrist sensor's readings at every control step, with the sensor's pose from the measured
  /// arm state; empty without a robot.
  std::vector<estimator::WristSample> wrist;
  std::vector<world::JointOutcome> joints;  ///< The simulator's ground truth, for the evaluation.
  std::string status;                       ///< As EstimateResult::episode_status.
  std::string message;                      ///< As EstimateResult::episode_message.
};

/// Runs the scenario's robot action as EstimateFromScenario does and keeps the frames the
/// estimator would see, all in memory (about 2.4 MB per 640x480 frame: some 0.4 GB for a 6-s
/// episode at 25 Hz). Throws as EstimateFromScenario.
RecordedEpisode RecordScenario(const Scenario& scenario, const EstimateOptions& options);

/// The estimator (scenario.estimator, seeded from scenario.seed) over a recorded episode of
/// `scenario`, compared with its ground truth: the same result as EstimateFromScenario on the
/// scenario that was recorded.
EstimateResult EstimateFromRecording(const Scenario& scenario, const RecordedEpisode& recording);

/// The file name of tracked body `body`'s mesh in a run directory's shapes/ folder:
/// environment.ply for the environment (0), body_<id>.ply for a moving body.
std::string ShapeFileName(int body);

/// The file name of the environment's unseen-space boundary (estimator::BodyShape::unseen_W) in
/// the shapes/ folder.
std::string UnseenSpaceFileName();

/// The belief as JSON: per joint its type probabilities and each type's parameters; per tracked
/// body its mesh's size and file (shapes/..., see ShapeFileName) or why it has none.
nlohmann::json ToJson(const estimator::Belief& belief);

/// Writes `out_dir` (replacing it): estimate.csv (a row per frame), belief.json (the final
/// belief and the evaluation), shapes/*.ply (the bodies' meshes, in W where they ended),
/// entropy_motion.csv (entropy against observed motion) and report.html (the entropy-vs-motion plot
/// and the per-frame type probabilities).
void WriteEstimate(const EstimateResult& result, const std::string& out_dir);

}  // namespace ipsim::app
