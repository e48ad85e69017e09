#include "app/estimate.h"

#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "app/csv.h"
#include "app/report.h"
#include "app/run.h"
#include "estimator/lie.h"
#include "robot/action_executor.h"
#include "robot/replay_backend.h"
#include "robot/self_filter.h"
#include "robot/sim_backend.h"
#include "robot/wam_kinematics.h"
#include "world/urdf_import.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;
using estimator::JointType;

estimator::RgbdView ToView(const robot::RgbdFrame& frame,
                           const std::vector<std::uint8_t>* ignore = nullptr) {
  estimator::RgbdView view;
  view.ignore = ignore != nullptr && !ignore->empty() ? ignore->data() : nullptr;
  view.time = frame.time;
  view.width = frame.width;
  view.height = frame.height;
  view.rgb = frame.rgb.data();
  view.depth_m = frame.depth_m.data();
  return view;
}

/// The camera a backend reports, or an error saying the stream cannot be estimated.
robot::CameraCalibration RequireCamera(const robot::Backend& backend, const std::string& source) {
  const std::optional<robot::CameraCalibration> calibration = backend.GetCameraCalibration();
  if (!calibration) throw std::runtime_error(source + ": the robot has no camera to estimate from");
  return *calibration;
}

/// The self-filter of `robot` seen by `camera`; throws std::invalid_argument naming `source` if
/// the robot's arm has not `num_arm_joints` joints (those of the arm states it will be fed).
std::unique_ptr<robot::RobotSelfFilter> MakeSelfFilter(const robot::SimRobotDescription& robot,
                                                       const robot::CameraCalibration& camera,
                                                       int num_arm_joints,
                                                       const std::string& source) {
  world::ArticulatedObject arm = world::ReadUrdf(robot.arm_urdf);
  arm.X_WR = robot.X_WA;
  const int joints = static_cast<int>(arm.MovableJoints().size());
  if (joints != num_arm_joints)
    throw std::invalid_argument(source + ": the recorded arm has " +
                                std::to_string(num_arm_joints) + " joints, the robot given " +
                                std::to_string(joints));
  return std::make_unique<robot::RobotSelfFilter>(arm, robot.flange_link, robot.X_FH, camera);
}

/// Scores a belief's first joint against the scenario's true joint. Only the command line sees
/// both: the estimator never does.
nlohmann::json Evaluate(const Scenario& scenario, int joint_index,
                        const std::vector<world::JointOutcome>& outcomes,
                        const estimator::Belief& belief) {
  const world::Joint& joint = scenario.object.joints.at(joint_index);
  nlohmann::json evaluation;
  evaluation["joint"] = joint.name;
  evaluation["true_type"] = world::ToString(joint.type);
  // The true axis in W is known in closed form when the joint hangs from the root link, as in
  // every shipped object; deeper joints are scored on their type only.
  const bool parent_is_root = scenario.object.FindLink(joint.parent) == scenario.object.RootLink();
  const world::Pose X_WJ = scenario.object.X_WR * joint.X_PJ;
  const Eigen::Vector3d axis_W = X_WJ.R * joint.axis_J;
  double q_true = 0.0, travel = 0.0;
  for (const world::JointOutcome& outcome : outcomes)
    if (outcome.name == joint.name) {
      q_true = outcome.final_q - joint.q0;
      travel = outcome.max_q - outcome.min_q;
    }
  evaluation["q_true"] = q_true;
  evaluation["travel"] = travel;
  if (belief.joints.empty()) {
    evaluation["type"] = "rigid";
    evaluation["type_correct"] = false;
    return evaluation;
  }
  const estimator::JointBelief& estimate = belief.joints.front();
  evaluation["type"] = estimator::ToString(estimate.most_probable);
  evaluation["type_probability"] = estimate.probabilities[static_cast<int>(estimate.most_probable)];
  evaluation["type_correct"] =
      std::string(estimator::ToString(estimate.most_probable)) == world::ToString(joint.type);
  if (!parent_is_root) return evaluation;
  if (joint.type == world::JointType::kPrismatic && estimate.prismatic_valid) {
    evaluation["axis_error_deg"] =
        estimator::AngleBetween(estimate.prismatic_axis_W, axis_W, true) * 180.0 / M_PI;
    evaluation["q_estimated"] = std::abs(estimate.prismatic_q);
    evaluation["q_error"] = std::abs(std::abs(estimate.prismatic_q) - std::abs(q_true));
  }
  if (joint.type == world::JointType::kRevolute && estimate.revolute_valid) {
    evaluation["axis_error_deg"] =
        estimator::AngleBetween(estimate.revolute_axis_W, axis_W, true) * 180.0 / M_PI;
    // Distance of the true hinge point from the estimated axis line.
    const Eigen::Vector3d n = estimate.revolute_axis_W.normalized();
    const Eigen::Vector3d d = X_WJ.p - estimate.revolute_point_W;
    evaluation["point_error_m"] = (d - d.dot(n) * n).norm();
    evaluation["q_estimated"] = std::abs(estimate.revolute_q);
    evaluation["q_error"] = std::abs(std::abs(estimate.revolute_q) - std::abs(q_true));
  }
  if (evaluation.contains("q_error") && travel > 0.0)
    evaluation["q_error_fraction_of_travel"] = evaluation["q_error"].get<double>() / travel;
  return evaluation;
}

nlohmann::json Vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

estimator::PinholeCamera ToPinhole(const sensors::CameraIntrinsics& intrinsics) {
  estimator::PinholeCamera camera;
  camera.width = intrinsics.width;
  camera.height = intrinsics.height;
  camera.fx = intrinsics.fx;
  camera.fy = intrinsics.fy;
  camera.cx = intrinsics.cx;
  camera.cy = intrinsics.cy;
  return camera;
}

EstimateResult EstimateFromLog(const std::string& path, const EstimateOptions& options) {
  robot::ReplayBackend backend{fs::path(path)};
  // Damage before the first frame (records that contradict the header, a truncation) is bad
  // input: the LogFormatError says where, rather than "no camera" for a log that had one.
  if (backend.log().rgbd_frames.empty() && backend.log_error()) throw *backend.log_error();
  const robot::CameraCalibration camera = RequireCamera(backend, path);
  if (backend.log().rgbd_frames.empty())
    throw std::runtime_error(path + ": the log holds no RGB-D frames");
  estimator::ArticulationEstimator estimator(ToPinhole(camera.intrinsics), camera.X_WC,
                                             options.estimator);
  const std::unique_ptr<robot::RobotSelfFilter> self_filter =
      options.recorded_robot
          ? MakeSelfFilter(*options.recorded_robot, camera, backend.num_arm_joints(), path)
          : nullptr;
  EstimateResult result;
  result.source = path;
  const double period = options.frame_rate > 0.0 ? 1.0 / options.frame_rate : 0.0;
  double next_time = -1e300;
  for (const sensors::RgbdRecord& record : backend.log().rgbd_frames) {
    if (record.time < next_time - 1e-9) continue;
    try {
      backend.AdvanceTo(std::max(record.time, backend.Now()));
    } catch (const robot::BackendError& error) {
      result.evaluation["log_error"] = error.what();
      break;
    }
    const std::optional<robot::RgbdFrame> frame = backend.GetRgbdFrame();
    if (!frame || (!result.frames.empty() && frame->time <= result.frames.back().time)) continue;
    std::vector<std::uint8_t> robot_pixels;
    if (self_filter) {
      try {
        robot_pixels = self_filter->Mask(backend.GetArmState().q, *frame);
      } catch (const robot::BackendError&) {
        // No arm state recorded yet: nothing to mask the arm from.
      }
    }
    result.frames.push_back(estimator.ProcessFrame(ToView(*frame, &robot_pixels)));
    next_time = frame->time + period;
  }
  if (backend.log_error() && !result.evaluation.contains("log_error"))
    result.evaluation["log_error"] = backend.log_error()->what();
  result.belief = estimator.CurrentBelief();
  return result;
}

EstimateResult EstimateFromScenario(const Scenario& scenario, const EstimateOptions& options) {
  if (!scenario.robot_action)
    throw std::invalid_argument(scenario.source_file + ": estimation needs a robot action");
  const RobotAction& task = *scenario.robot_action;
  if (!task.robot.camera)
    throw std::invalid_argument(scenario.source_file + ": estimation needs world.camera");
  robot::SimBackend backend(scenario.object, task.robot, scenario.simulation);
  const robot::ArmKinematics kinematics = ScenarioArmKinematics(task);
  // The action is scripted from the true joint; the estimator sees its frames only.
  const world::HandCommand plan = PlanScriptedAction(scenario);
  const robot::CameraCalibration camera = RequireCamera(backend, scenario.source_file);
  estimator::ArticulationEstimator estimator(ToPinhole(camera.intrinsics), camera.X_WC,
                                             options.estimator);
  // The robot's own pixels are masked from its measured joint angles, as on the real robot.
  const std::unique_ptr<robot::RobotSelfFilter> self_filter =
      options.self_filter
          ? MakeSelfFilter(task.robot, camera, backend.num_arm_joints(), scenario.source_file)
          : nullptr;
  EstimateResult result;
  result.source = scenario.source_file;
  const double period = options.frame_rate > 0.0 ? 1.0 / options.frame_rate : 0.0;
  double next_time = 0.0;
  const robot::ExecutionResult execution = robot::ExecuteAction(
      backend, kinematics, task.robot.X_WA, task.robot.X_FH, plan, task.execution, [&](double t) {
        // The ground truth is recorded for the evaluation after the run (and ObjectOutcomes).
        std::vector<double> ground_truth;
        backend.SampleObject(&ground_truth);
        if (t < next_time - 1e-9) return;
        next_time += period;
        if (const std::optional<robot::RgbdFrame> frame = backend.GetRgbdFrame()) {
          const std::vector<std::uint8_t> robot_pixels =
              self_filter ? self_filter->Mask(backend.GetArmState().q, *frame)
                          : std::vector<std::uint8_t>{};
          result.frames.push_back(estimator.ProcessFrame(ToView(*frame, &robot_pixels)));
        }
      });
  result.belief = estimator.CurrentBelief();
  result.evaluation = Evaluate(scenario, task.joint_index, backend.ObjectOutcomes(), result.belief);
  result.evaluation["action_status"] = robot::ToString(execution.status);
  return result;
}

nlohmann::json ToJson(const estimator::Belief& belief) {
  nlohmann::json joints = nlohmann::json::array();
  for (const estimator::JointBelief& joint : belief.joints) {
    nlohmann::json j;
    j["parent_body"] = joint.parent_body;
    j["child_body"] = joint.child_body;
    j["type"] = estimator::ToString(joint.most_probable);
    j["probabilities"] = {
        {"rigid", joint.probabilities[0]},
        {"prismatic", joint.probabilities[1]},
        {"revolute", joint.probabilities[2]},
        {"disconnected", joint.probabilities[3]},
    };
    j["entropy"] = joint.entropy;
    j["num_measurements"] = joint.num_measurements;
    j["motion"] = {{"translation_m", joint.motion_translation},
                   {"rotation_rad", joint.motion_rotation}};
    j["child_first_position_W"] = Vector(joint.p_WChild_first);
    if (joint.prismatic_valid) {
      const Eigen::Vector2d axis_std = joint.prismatic_axis_covariance.diagonal().cwiseSqrt();
      j["prismatic"] = {
          {"axis_W", Vector(joint.prismatic_axis_W)},
          {"axis_std_rad", {axis_std.x(), axis_std.y()}},
          {"q", joint.prismatic_q},
          {"q_std", joint.prismatic_q_std},
          {"range", {joint.prismatic_q_min, joint.prismatic_q_max}},
      };
    }
    if (joint.revolute_valid) {
      const Eigen::Vector2d axis_std = joint.revolute_axis_covariance.diagonal().cwiseSqrt();
      j["revolute"] = {
          {"axis_W", Vector(joint.revolute_axis_W)},
          {"axis_std_rad", {axis_std.x(), axis_std.y()}},
          {"point_W", Vector(joint.revolute_point_W)},
          {"point_std", Vector(joint.revolute_point_std)},
          {"radius", joint.revolute_radius},
          {"radius_std", joint.revolute_radius_std},
          {"q", joint.revolute_q},
          {"q_std", joint.revolute_q_std},
          {"range", {joint.revolute_q_min, joint.revolute_q_max}},
      };
    }
    joints.push_back(j);
  }
  return {{"time", belief.time}, {"entropy", belief.Entropy()}, {"joints", joints}};
}

void WriteEstimate(const EstimateResult& result, const std::string& out_dir) {
  world::TimeSeries per_frame;
  per_frame.columns = {"t",       "features",      "features3d", "bodies",
                       "entropy", "entropy_joint", "motion_m",   "motion_rad",
                       "p_rigid", "p_prismatic",   "p_revolute", "p_disconnected"};
  world::TimeSeries entropy_motion;
  entropy_motion.columns = {"motion", "entropy"};
  // Every estimate starts from the same prior belief (the paper's Fig. 3 starts there too): the
  // joint level's before any measurement.
  entropy_motion.rows.push_back({0.0, estimator::JointModelEstimator().Estimate().entropy});
  for (const estimator::FrameEstimate& frame : result.frames) {
    std::array<double, 4> p{1.0, 0.0, 0.0, 0.0};
    if (!frame.belief.joints.empty()) p = frame.belief.joints.front().probabilities;
    per_frame.rows.push_back({frame.time, double(frame.num_features), double(frame.num_features_3d),
                              double(frame.num_bodies), frame.entropy, frame.joint_entropy,
                              frame.motion_translation, frame.motion_rotation, p[0], p[1], p[2],
                              p[3]});
    if (!frame.belief.joints.empty())
      entropy_motion.rows.push_back(
          {frame.motion_translation + 0.4 * frame.motion_rotation, frame.joint_entropy});
  }

  WriteDirectoryAtomically(out_dir, [&](const fs::path& staging) {
    WriteCsv((staging / "estimate.csv").string(), per_frame);
    WriteCsv((staging / "entropy_motion.csv").string(), entropy_motion);
    nlohmann::json belief = ToJson(result.belief);
    belief["source"] = result.source;
    belief["frames"] = result.frames.size();
    if (!result.evaluation.is_null()) belief["evaluation"] = result.evaluation;
    WriteTextFile(staging / "belief.json", belief.dump(2) + "\n");
    ReportInput report;
    report.title = "estimate: " + fs::path(result.source).filename().string();
    report.summary = &belief;
    report.series = &per_frame;
    report.xy_figures.push_back({"Belief entropy against observed motion (paper, Fig. 3)",
                                 "motion [m, rotation counted as its arc at 0.4 m]",
                                 "entropy [nats]", entropy_motion});
    WriteReport((staging / "report.html").string(), report);
  });
}

}  // namespace ipsim::app
