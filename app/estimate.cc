#include "app/estimate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>

#include "app/csv.h"
#include "app/png_io.h"
#include "app/report.h"
#include "app/run.h"
#include "app/scenario_episode.h"
#include "app/shape_evaluation.h"
#include "app/shape_picture.h"
#include "common/random_streams.h"
#include "estimator/lie.h"
#include "robot/action_executor.h"
#include "robot/episode.h"
#include "robot/replay_backend.h"
#include "robot/self_filter.h"
#include "robot/sim_backend.h"
#include "robot/wam_kinematics.h"
#include "world/soft_hand_physics.h"
#include "world/urdf_import.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;
using common::JointType;

/// The camera a backend reports, or an error saying the stream cannot be estimated.
common::CameraCalibration RequireCamera(const robot::Backend& backend, const std::string& source) {
  const std::optional<common::CameraCalibration> calibration = backend.GetCameraCalibration();
  if (!calibration) throw std::runtime_error(source + ": the robot has no camera to estimate from");
  return *calibration;
}

/// The self-filter of `robot` seen by `camera`; throws std::invalid_argument naming `source` if
/// the robot's arm has not `num_arm_joints` joints (those of the arm states it will be fed).
std::unique_ptr<robot::RobotSelfFilter> MakeSelfFilter(const robot::SimRobotDescription& robot,
                                                       const common::CameraCalibration& camera,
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

/// The distance of the belief joint's moving part, where it was first seen, from the surface of
/// the true child link of joint `joint_index`, placed by the link poses at rest X_WL_rest. (The
/// distance to the shapes' centres put a drawer's features nearer to the door below it, whose
/// handle's centre is closer than the drawer box's.)
double DistanceToChild(const world::ArticulatedObject& object, int joint_index,
                       const std::vector<common::Pose>& X_WL_rest,
                       const estimator::JointBelief& joint) {
  const int child = object.FindLink(object.joints[joint_index].child);
  const world::Link& link = object.links[child];
  const Eigen::Vector3d p_L = X_WL_rest[child].inverse() * joint.p_WChild_first;
  if (link.shapes.empty()) return p_L.norm();
  return LinkSurfaceDistance(link)(p_L);
}

/// Which belief joint belongs to which of the true joints `movable`: the closest pair (moving
/// part first seen nearest the true child link) first, then the closest of the rest, and so on.
/// Returns, per entry of `movable`, the belief joint's index or -1.
std::vector<int> MatchBeliefJoints(const world::ArticulatedObject& object,
                                   const std::vector<int>& movable,
                                   const std::vector<common::Pose>& X_WL_rest,
                                   const estimator::Belief& belief) {
  struct Pair {
    double distance;
    size_t true_joint, belief_joint;
  };
  std::vector<Pair> pairs;
  for (size_t t = 0; t < movable.size(); ++t)
    for (size_t b = 0; b < belief.joints.size(); ++b)
      pairs.push_back({DistanceToChild(object, movable[t], X_WL_rest, belief.joints[b]), t, b});
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& x, const Pair& y) { return x.distance < y.distance; });
  std::vector<int> match(movable.size(), -1);
  std::vector<bool> taken(belief.joints.size(), false);
  for (const Pair& pair : pairs) {
    if (match[pair.true_joint] >= 0 || taken[pair.belief_joint]) continue;
    match[pair.true_joint] = static_cast<int>(pair.belief_joint);
    taken[pair.belief_joint] = true;
  }
  return match;
}

/// Scores one belief joint against the true joint `joint_index`, whose axis in W is taken at
/// the configuration `X_WL` of the links (the end of the run).
nlohmann::json EvaluateJoint(const world::ArticulatedObject& object, int joint_index,
                             const std::vector<common::Pose>& X_WL,
                             const world::JointOutcome* outcome,
                             const estimator::JointBelief* estimate) {
  const world::Joint& joint = object.joints.at(joint_index);
  const common::Pose X_WJ = world::JointFrameInWorld(object, X_WL, joint_index);
  const Eigen::Vector3d axis_W = X_WJ.R * joint.axis_J;
  const double q_true = outcome ? outcome->final_q - joint.q0 : 0.0;
  const double travel = outcome ? outcome->max_q - outcome->min_q : 0.0;
  nlohmann::json evaluation;
  evaluation["true_type"] = common::ToString(joint.type);
  evaluation["q_true"] = q_true;
  evaluation["travel"] = travel;
  if (estimate == nullptr) {
    evaluation["type"] = "rigid";
    evaluation["type_correct"] = false;
    return evaluation;
  }
  evaluation["type"] = common::ToString(estimate->most_probable);
  evaluation["type_probability"] =
      estimate->probabilities[static_cast<int>(estimate->most_probable)];
  evaluation["type_correct"] = estimate->most_probable == joint.type;
  if (joint.type == common::JointType::kPrismatic && estimate->prismatic_valid) {
    evaluation["axis_error_deg"] =
        estimator::AngleBetween(estimate->prismatic_axis_W, axis_W, true) * 180.0 / M_PI;
    evaluation["q_estimated"] = std::abs(estimate->prismatic_q);
    evaluation["q_error"] = std::abs(std::abs(estimate->prismatic_q) - std::abs(q_true));
  }
  if (joint.type == common::JointType::kRevolute && estimate->revolute_valid) {
    evaluation["axis_error_deg"] =
        estimator::AngleBetween(estimate->revolute_axis_W, axis_W, true) * 180.0 / M_PI;
    // Distance of the true hinge point from the estimated axis line.
    const Eigen::Vector3d n = estimate->revolute_axis_W.normalized();
    const Eigen::Vector3d d = X_WJ.p - estimate->revolute_point_W;
    evaluation["point_error_m"] = (d - d.dot(n) * n).norm();
    evaluation["q_estimated"] = std::abs(estimate->revolute_q);
    evaluation["q_error"] = std::abs(std::abs(estimate->revolute_q) - std::abs(q_true));
  }
  if (evaluation.contains("q_error") && travel > 0.0)
    evaluation["q_error_fraction_of_travel"] = evaluation["q_error"].get<double>() / travel;
  // The dynamic part, against the joint's true friction (the estimate's sign is the load's, so
  // the magnitudes compare).
  auto friction = [&](const char* name, double truth, const estimator::FrictionGaussian& g) {
    const std::string key(name);
    evaluation[key + "_true"] = truth;
    evaluation[key + "_measured"] = g.measured;
    evaluation[key + "_estimated"] = g.mean;
    evaluation[key + "_std"] = g.std;
    if (truth > 0.0 && g.measured) evaluation[key + "_error_fraction"] = (g.mean - truth) / truth;
  };
  friction("stiction", joint.friction.stiction, estimate->stiction);
  friction("kinetic", joint.friction.kinetic, estimate->kinetic);
  evaluation["friction_note"] = estimate->friction_note;
  return evaluation;
}

/// The first and the last frame the estimator saw (null without frames), with the robot's
/// pixels in each.
struct EndFrames {
  common::CameraCalibration camera;
  const common::RgbdFrame* first = nullptr;
  const std::vector<std::uint8_t>* first_robot_pixels = nullptr;
  const common::RgbdFrame* last = nullptr;
  const std::vector<std::uint8_t>* last_robot_pixels = nullptr;
};

/// The scenario's object as the run left it, with which belief joint is which true joint.
struct TruthAtEnd {
  /// Per joint of the object, its outcome (none for a rigid joint).
  std::vector<const world::JointOutcome*> outcome_of;
  std::vector<common::Pose> X_WL, X_WL_rest;  ///< Link poses at the end and at rest.
  std::vector<int> movable;                   ///< The object's movable joints.
  std::vector<int> match;  ///< Per movable joint, the belief joint's index or -1.
};

TruthAtEnd CompareTruth(const world::ArticulatedObject& object,
                        const std::vector<world::JointOutcome>& outcomes,
                        const estimator::Belief& belief) {
  TruthAtEnd truth;
  truth.outcome_of.assign(object.joints.size(), nullptr);
  std::vector<double> q_final;
  for (size_t j = 0; j < object.joints.size(); ++j) {
    for (const world::JointOutcome& outcome : outcomes)
      if (outcome.name == object.joints[j].name) truth.outcome_of[j] = &outcome;
    q_final.push_back(truth.outcome_of[j] ? truth.outcome_of[j]->final_q : object.joints[j].q0);
  }
  truth.X_WL = world::LinkPoses(object, q_final);
  truth.X_WL_rest = world::LinkPosesAtRest(object);
  truth.movable = object.MovableJoints();
  truth.match = MatchBeliefJoints(object, truth.movable, truth.X_WL_rest, belief);
  return truth;
}

/// Scores the belief against every movable joint of the scenario's object, keyed by the joint's
/// name. Only the command line sees both: the estimator never does.
nlohmann::json Evaluate(const Scenario& scenario, const TruthAtEnd& truth,
                        const estimator::Belief& belief) {
  const world::ArticulatedObject& object = scenario.object;
  nlohmann::json evaluation = nlohmann::json::object();
  for (size_t t = 0; t < truth.movable.size(); ++t) {
    const int j = truth.movable[t];
    evaluation[object.joints[j].name] =
        EvaluateJoint(object, j, truth.X_WL, truth.outcome_of[j],
                      truth.match[t] >= 0 ? &belief.joints[truth.match[t]] : nullptr);
  }
  return evaluation;
}

/// Scores the belief's meshes against the true links they belong to (the moving part of each
/// matched joint, and its parent for the environment), keyed by link name, from what the camera
/// saw in the first and the last frame.
nlohmann::json EvaluateLinks(const Scenario& scenario, const TruthAtEnd& truth,
                             const estimator::Belief& belief, const EndFrames& frames) {
  const world::ArticulatedObject& object = scenario.object;
  nlohmann::json evaluation = nlohmann::json::object();
  auto shape_of = [&](int body) -> const estimator::BodyShape* {
    for (const estimator::BodyShape& shape : belief.shapes)
      if (shape.body == body) return &shape;
    return nullptr;
  };
  auto evaluate = [&](int link, int body) {
    const std::string& name = object.links[link].name;
    if (evaluation.contains(name)) return;
    nlohmann::json entry;
    entry["body"] = body;
    const estimator::BodyShape* shape = shape_of(body);
    if (shape && frames.first && frames.last) {
      const std::vector<LinkView> views{
          {frames.first, frames.first_robot_pixels, truth.X_WL_rest[link]},
          {frames.last, frames.last_robot_pixels, truth.X_WL[link]}};
      entry.update(EvaluateLinkShape(object.links[link], truth.X_WL[link], shape->mesh_W,
                                     frames.camera, views));
      entry["shape_note"] = shape->note;
    } else {
      entry["shape_note"] = "no shape reconstructed";
    }
    evaluation[name] = entry;
  };
  for (size_t t = 0; t < truth.movable.size(); ++t) {
    if (truth.match[t] < 0) continue;
    const world::Joint& joint = object.joints[truth.movable[t]];
    const estimator::JointBelief& estimate = belief.joints[truth.match[t]];
    evaluate(object.FindLink(joint.child), estimate.child_body);
    if (estimate.parent_body == 0) evaluate(object.FindLink(joint.parent), 0);
  }
  return evaluation;
}

nlohmann::json Vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// Where the robot's wrist sensor is at a measured arm state: the arm's kinematics (from its
/// URDF), its base in the world and the sensor's mount on the flange.
class WristPlacement {
 public:
  explicit WristPlacement(const robot::SimRobotDescription& robot)
      : arm_(world::ReadUrdf(robot.arm_urdf)),
        kinematics_(arm_, arm_.links.front().name, robot.flange_link),
        X_WA_(robot.X_WA),
        X_FS_(robot.X_FH) {}
  WristPlacement(const WristPlacement&) = delete;
  WristPlacement& operator=(const WristPlacement&) = delete;

  int num_joints() const { return kinematics_.num_joints(); }
  common::Pose X_WS(const Eigen::VectorXd& q) const {
    return X_WA_ * kinematics_.ForwardKinematics(q) * X_FS_;
  }

 private:
  world::ArticulatedObject arm_;  // Before kinematics_, which is built from it.
  robot::ArmKinematics kinematics_;
  common::Pose X_WA_, X_FS_;
};

/// A log's wrist readings as estimator samples: each with the sensor placed at the arm state
/// recorded at its time or last before it (none before the first arm state).
class WristFromLog {
 public:
  WristFromLog(const robot::SimRobotDescription& robot, const sensors::InteractionLog& log)
      : placement_(robot), log_(log) {}

  /// Adds the readings up to `time` (inclusive) not added yet.
  void FeedUpTo(double time, estimator::ArticulationEstimator* estimator) {
    for (; next_wrench_ < log_.wrenches.size() && log_.wrenches[next_wrench_].time <= time;
         ++next_wrench_) {
      const common::Wrench& wrench = log_.wrenches[next_wrench_];
      while (next_state_ < log_.arm_states.size() &&
             log_.arm_states[next_state_].time <= wrench.time)
        ++next_state_;
      if (next_state_ == 0) continue;
      const common::ArmState& state = log_.arm_states[next_state_ - 1];
      if (state.q.size() != placement_.num_joints()) continue;
      estimator->AddWristSample({wrench.time, placement_.X_WS(state.q), wrench});
    }
  }

 private:
  WristPlacement placement_;
  const sensors::InteractionLog& log_;
  size_t next_wrench_ = 0, next_state_ = 0;
};

/// The box the soft hand fills in its frame H (= the wrist sensor's frame, see WristPlacement),
/// as the self-filter masks it.
Eigen::AlignedBox3d HandVolume() {
  const robot::SelfFilterOptions filter;
  return Eigen::AlignedBox3d(filter.hand_box_center_H - filter.hand_box_size / 2.0,
                             filter.hand_box_center_H + filter.hand_box_size / 2.0);
}

}  // namespace

estimator::HandInertia WristHand(const robot::SimRobotDescription& robot,
                                 const Eigen::Vector3d& g_W) {
  const world::Inertial hand = world::HandInertialStraight(robot.hand);
  return {hand.mass, hand.p_LoLcm_L, g_W};
}

EstimateResult EstimateFromLog(const std::string& path, const EstimateOptions& options_in) {
  robot::ReplayBackend backend{fs::path(path)};
  // Damage before the first frame (records that contradict the header, a truncation) is bad
  // input: the LogFormatError says where, rather than "no camera" for a log that had one.
  if (backend.log().rgbd_frames.empty() && backend.log_error()) throw *backend.log_error();
  const common::CameraCalibration camera = RequireCamera(backend, path);
  if (backend.log().rgbd_frames.empty())
    throw std::runtime_error(path + ": the log holds no RGB-D frames");
  EstimateResult result;
  // The robot as the caller names it, else as the log's header does.
  EstimateOptions options = options_in;
  if (!options.recorded_robot && !backend.log().header.robot.empty()) {
    try {
      options.recorded_robot =
          ReadRobotDescription(backend.log().header.robot, path + ": header's robot");
    } catch (const ScenarioError& e) {
      // A log from another machine may name files that are not here: estimated unmasked.
      result.evaluation["robot_note"] =
          std::string("the header's robot is not usable, so the arm is not masked: ") + e.what();
    }
  }
  estimator::ArticulationEstimator estimator(camera, options.estimator);
  const std::unique_ptr<robot::RobotSelfFilter> self_filter =
      options.recorded_robot
          ? MakeSelfFilter(*options.recorded_robot, camera, backend.num_arm_joints(), path)
          : nullptr;
  result.source = path;
  // With the robot known, its wrist readings (each with the arm state recorded with it or last
  // before it) estimate the friction too.
  std::optional<WristFromLog> wrist;
  if (options.recorded_robot) {
    wrist.emplace(*options.recorded_robot, backend.log());
    estimator.SetHand(WristHand(*options.recorded_robot, Eigen::Vector3d(0.0, 0.0, -9.81)));
    estimator.SetHandVolume(HandVolume());
    estimator.BeginInteraction();
  }
  const double period = options.frame_rate > 0.0 ? 1.0 / options.frame_rate : 0.0;
  double next_time = -1e300;
  for (const common::RgbdFrame& record : backend.log().rgbd_frames) {
    if (wrist) wrist->FeedUpTo(record.time, &estimator);
    if (record.time < next_time - 1e-9) continue;
    try {
      backend.AdvanceTo(std::max(record.time, backend.Now()));
    } catch (const robot::BackendError& error) {
      result.evaluation["log_error"] = error.what();
      break;
    }
    std::optional<common::RgbdFrame> frame = backend.GetRgbdFrame();
    if (!frame || (!result.frames.empty() && frame->time <= result.frames.back().time)) continue;
    std::vector<std::uint8_t> robot_pixels;
    if (self_filter) {
      try {
        robot_pixels = self_filter->Mask(backend.GetArmState().q, *frame);
      } catch (const robot::BackendError&) {
        // No arm state recorded yet: nothing to mask the arm from.
      }
    }
    result.frames.push_back(
        estimator.ProcessFrame(*frame, robot_pixels.empty() ? nullptr : &robot_pixels));
    next_time = frame->time + period;
    result.last_frame = std::move(*frame);  // Kept for the report; the frame is done with.
  }
  if (backend.log_error() && !result.evaluation.contains("log_error"))
    result.evaluation["log_error"] = backend.log_error()->what();
  result.belief = estimator.CurrentBelief();
  result.belief.shapes = estimator.ReconstructShapes();
  if (!result.frames.empty()) result.camera = camera;
  return result;
}

namespace {

/// Hands the backend's frames, with the robot's own pixels masked from its measured joint angles
/// as on the real robot, to `sink`.
class FrameObserver : public robot::EpisodeObserver {
 public:
  using Sink = std::function<void(const common::RgbdFrame&, const std::vector<std::uint8_t>&)>;
  FrameObserver(robot::RobotSelfFilter* self_filter, Sink sink)
      : self_filter_(self_filter), sink_(std::move(sink)) {}

  void OnStep(double, robot::Backend& backend) override {
    const std::optional<common::RgbdFrame> frame = backend.GetRgbdFrame();
    if (!frame) return;
    sink_(*frame, self_filter_ ? self_filter_->Mask(backend.GetArmState().q, *frame)
                               : std::vector<std::uint8_t>{});
  }

 private:
  robot::RobotSelfFilter* self_filter_;
  Sink sink_;
};

/// Hands the wrist sensor's reading, with the sensor frame placed by the arm's kinematics at its
/// measured joint angles, to `sink` at every step.
class WristObserver : public robot::EpisodeObserver {
 public:
  using Sink = std::function<void(const estimator::WristSample&)>;
  WristObserver(const robot::SimRobotDescription& robot, Sink sink)
      : placement_(robot), sink_(std::move(sink)) {}

  void OnStep(double time, robot::Backend& backend) override {
    sink_({time, placement_.X_WS(backend.GetArmState().q), backend.GetWristWrench()});
  }

 private:
  WristPlacement placement_;
  Sink sink_;
};

/// The hand that the scenario's robot carries on its wrist sensor, as the estimator needs it.
std::optional<estimator::HandInertia> ScenarioHand(const Scenario& scenario) {
  if (!scenario.robot_action) return std::nullopt;
  return WristHand(scenario.robot_action->robot, scenario.simulation.gravity_W);
}

/// The estimate of one frame, the robot's pixels (none where `robot_pixels` is empty) ignored.
estimator::FrameEstimate ProcessFrame(estimator::ArticulationEstimator& estimator,
                                      const common::RgbdFrame& frame,
                                      const std::vector<std::uint8_t>& robot_pixels) {
  return estimator.ProcessFrame(frame, robot_pixels.empty() ? nullptr : &robot_pixels);
}

/// The final belief, its evaluation against the episode's ground truth and how the episode
/// ended, into `result`.
void Conclude(const Scenario& scenario, const estimator::ArticulationEstimator& estimator,
              const RecordedEpisode& episode, const EndFrames& frames, EstimateResult* result) {
  result->belief = estimator.CurrentBelief();
  result->belief.shapes = estimator.ReconstructShapes();
  const TruthAtEnd truth = CompareTruth(scenario.object, episode.joints, result->belief);
  result->evaluation = Evaluate(scenario, truth, result->belief);
  result->link_evaluation = EvaluateLinks(scenario, truth, result->belief, frames);
  if (frames.last) {
    result->camera = frames.camera;
    result->last_frame = *frames.last;
  }
  result->episode_status = episode.status;
  result->episode_message = episode.message;
}

estimator::EstimatorOptions SeededEstimatorOptions(const Scenario& scenario) {
  estimator::EstimatorOptions options = scenario.estimator;
  options.bodies.seed = common::StreamSeed(scenario.seed, common::RandomStream::kRansac);
  return options;
}

/// An estimator for `scenario`'s camera frames, told of the robot's hand if it has one; the
/// interaction starts with the episode (the arm at rest, the hand free).
void StartEstimator(const Scenario& scenario, const common::CameraCalibration& camera,
                    std::optional<estimator::ArticulationEstimator>* estimator) {
  estimator->emplace(camera, SeededEstimatorOptions(scenario));
  if (const std::optional<estimator::HandInertia> hand = ScenarioHand(scenario)) {
    (*estimator)->SetHand(*hand);
    (*estimator)->SetHandVolume(HandVolume());
    (*estimator)->BeginInteraction();
  }
}

/// Runs the scenario's episode with `sink` fed at the estimator's frame rate; returns the episode's
/// status and message and the joints' outcomes through `recording` (its frames left to the sink).
void RunEpisodeFrames(const Scenario& scenario, const EstimateOptions& options,
                      const std::function<void(const common::CameraCalibration&)>& on_camera,
                      const FrameObserver::Sink& sink, const WristObserver::Sink& wrist_sink,
                      RecordedEpisode* recording) {
  if (!scenario.camera)
    throw std::invalid_argument(scenario.source_file + ": estimation needs world.camera");
  ScenarioEpisode episode(scenario);
  robot::Backend& backend = episode.backend();
  recording->camera = RequireCamera(backend, scenario.source_file);
  on_camera(recording->camera);
  const std::unique_ptr<robot::RobotSelfFilter> self_filter =
      options.self_filter && scenario.robot_action
          ? MakeSelfFilter(scenario.robot_action->robot, recording->camera,
                           backend.num_arm_joints(), scenario.source_file)
          : nullptr;
  FrameObserver frames(self_filter.get(), sink);
  robot::EveryPeriod at_frame_rate(options.frame_rate > 0.0 ? 1.0 / options.frame_rate : 0.0,
                                   frames);
  // The wrist first: a frame's estimate sees the readings up to its own step.
  std::optional<WristObserver> wrist;
  std::vector<robot::EpisodeObserver*> observers;
  if (scenario.robot_action) {
    wrist.emplace(scenario.robot_action->robot, wrist_sink);
    observers.push_back(&*wrist);
  }
  observers.push_back(&at_frame_rate);
  const robot::EpisodeResult run = episode.Run(backend, observers);
  recording->joints = episode.Result(run).joints;
  recording->status = robot::ToString(run.status);
  recording->message = run.message;
}

}  // namespace

EstimateResult EstimateFromScenario(const Scenario& scenario, const EstimateOptions& options) {
  std::optional<estimator::ArticulationEstimator> estimator;
  EstimateResult result;
  result.source = scenario.source_file;
  RecordedEpisode episode;
  // The first and the latest frame, for what of the object the camera saw.
  common::RgbdFrame first, last;
  std::vector<std::uint8_t> first_robot, last_robot;
  RunEpisodeFrames(
      scenario, options,
      [&](const common::CameraCalibration& camera) {
        StartEstimator(scenario, camera, &estimator);
      },
      [&](const common::RgbdFrame& frame, const std::vector<std::uint8_t>& robot_pixels) {
        result.frames.push_back(ProcessFrame(*estimator, frame, robot_pixels));
        if (result.frames.size() == 1) {
          first = frame;
          first_robot = robot_pixels;
        }
        last = frame;
        last_robot = robot_pixels;
      },
      [&](const estimator::WristSample& sample) { estimator->AddWristSample(sample); }, &episode);
  EndFrames frames{episode.camera};
  if (!result.frames.empty()) frames = {episode.camera, &first, &first_robot, &last, &last_robot};
  Conclude(scenario, *estimator, episode, frames, &result);
  return result;
}

RecordedEpisode RecordScenario(const Scenario& scenario, const EstimateOptions& options) {
  RecordedEpisode recording;
  RunEpisodeFrames(
      scenario, options, [](const common::CameraCalibration&) {},
      [&](const common::RgbdFrame& frame, const std::vector<std::uint8_t>& robot_pixels) {
        recording.frames.push_back(frame);
        recording.robot_pixels.push_back(robot_pixels);
      },
      [&](const estimator::WristSample& sample) { recording.wrist.push_back(sample); }, &recording);
  return recording;
}

EstimateResult EstimateFromRecording(const Scenario& scenario, const RecordedEpisode& recording) {
  if (recording.robot_pixels.size() != recording.frames.size())
    throw std::invalid_argument("a recorded episode needs one robot mask (maybe empty) per frame");
  std::optional<estimator::ArticulationEstimator> estimator;
  StartEstimator(scenario, recording.camera, &estimator);
  EstimateResult result;
  result.source = scenario.source_file;
  size_t next_sample = 0;
  for (size_t i = 0; i < recording.frames.size(); ++i) {
    // The readings up to the frame's step, as the live estimate gets them.
    while (next_sample < recording.wrist.size() &&
           recording.wrist[next_sample].time <= recording.frames[i].time)
      estimator->AddWristSample(recording.wrist[next_sample++]);
    result.frames.push_back(
        ProcessFrame(*estimator, recording.frames[i], recording.robot_pixels[i]));
  }
  EndFrames frames{recording.camera};
  if (!recording.frames.empty())
    frames = {recording.camera, &recording.frames.front(), &recording.robot_pixels.front(),
              &recording.frames.back(), &recording.robot_pixels.back()};
  Conclude(scenario, *estimator, recording, frames, &result);
  return result;
}

std::string ShapeFileName(int body) {
  return body == 0 ? "environment.ply" : "body_" + std::to_string(body) + ".ply";
}

std::string UnseenSpaceFileName() { return "environment_unseen_space.ply"; }

nlohmann::json ToJson(const estimator::Belief& belief) {
  nlohmann::json joints = nlohmann::json::array();
  for (const estimator::JointBelief& joint : belief.joints) {
    nlohmann::json j;
    j["parent_body"] = joint.parent_body;
    j["child_body"] = joint.child_body;
    j["type"] = common::ToString(joint.most_probable);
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
    auto gaussian = [](const estimator::FrictionGaussian& g) {
      return nlohmann::json{{"mean", g.mean}, {"std", g.std}, {"measured", g.measured}};
    };
    j["friction"] = {{"stiction", gaussian(joint.stiction)},
                     {"kinetic", gaussian(joint.kinetic)},
                     {"damping", gaussian(joint.damping)},
                     {"entropy", joint.friction_entropy},
                     {"note", joint.friction_note}};
    joints.push_back(j);
  }
  nlohmann::json shapes = nlohmann::json::array();
  for (const estimator::BodyShape& shape : belief.shapes) {
    nlohmann::json entry{{"body", shape.body},
                         {"points", shape.num_points},
                         {"keyframes", shape.num_keyframes},
                         {"vertices", shape.mesh_W.vertices.size()},
                         {"triangles", shape.mesh_W.triangles.size()}};
    if (!shape.mesh_W.triangles.empty())
      entry["mesh"] = "shapes/" + ShapeFileName(shape.body);
    else
      entry["note"] = shape.note;
    if (!shape.unseen_W.triangles.empty()) {
      entry["unseen_space_triangles"] = shape.unseen_W.triangles.size();
      entry["unseen_space_mesh"] = "shapes/" + UnseenSpaceFileName();
    }
    if (shape.solid_S) entry["solid_cells"] = shape.solid_S->solid_cells();
    shapes.push_back(entry);
  }
  return {
      {"time", belief.time}, {"entropy", belief.Entropy()}, {"joints", joints}, {"shapes", shapes}};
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
    if (!result.episode_status.empty()) belief["episode_status"] = result.episode_status;
    if (!result.evaluation.is_null()) belief["evaluation"] = result.evaluation;
    if (!result.link_evaluation.is_null()) belief["link_evaluation"] = result.link_evaluation;
    WriteTextFile(staging / "belief.json", belief.dump(2) + "\n");
    bool any_mesh = false;
    for (const estimator::BodyShape& shape : result.belief.shapes) {
      if (shape.mesh_W.triangles.empty()) continue;
      fs::create_directories(staging / "shapes");
      world::WriteMesh((staging / "shapes" / ShapeFileName(shape.body)).string(), shape.mesh_W);
      if (!shape.unseen_W.triangles.empty())
        world::WriteMesh((staging / "shapes" / UnseenSpaceFileName()).string(), shape.unseen_W);
      any_mesh = true;
    }
    ReportInput report;
    report.title = "estimate: " + fs::path(result.source).filename().string();
    report.summary = &belief;
    report.series = &per_frame;
    report.xy_figures.push_back({"Belief entropy against observed motion (paper, Fig. 3)",
                                 "motion [m, rotation counted as its arc at 0.4 m]",
                                 "entropy [nats]", entropy_motion});
    // The friction estimates against the truth, for a scenario.
    std::vector<plot::IntervalRow> friction_rows;
    if (result.evaluation.is_object()) {
      for (const auto& [joint, entry] : result.evaluation.items()) {
        if (!entry.is_object()) continue;
        const bool revolute = entry.value("true_type", "") == "revolute";
        for (const char* name : {"stiction", "kinetic"}) {
          const std::string key(name);
          if (!entry.contains(key + "_estimated")) continue;
          friction_rows.push_back(
              {joint + ": " + (key == "kinetic" ? "kinetic friction" : key) +
                   (revolute ? " [N m]" : " [N]"),
               entry.at(key + "_estimated").get<double>(), entry.at(key + "_std").get<double>(),
               entry.at(key + "_true").get<double>(), entry.at(key + "_measured").get<bool>()});
        }
      }
    }
    if (!friction_rows.empty())
      report.interval_figures.push_back(
          {"Friction from the wrist F/T against the truth (grey: not measured, the prior)",
           friction_rows});
    if (result.camera && !result.last_frame.rgb.empty()) {
      const fs::path camera_png = staging / "last_frame.png";
      WriteRgbPng(camera_png.string(), result.last_frame.width, result.last_frame.height,
                  result.last_frame.rgb);
      report.images.push_back({"The camera's last frame", camera_png.string()});
      if (any_mesh) {
        const common::RgbdFrame picture = RenderShapes(*result.camera, result.belief.shapes);
        const fs::path shapes_png = staging / "shapes" / "shapes.png";
        WriteRgbPng(shapes_png.string(), picture.width, picture.height, picture.rgb);
        report.images.push_back({"The reconstructed meshes from the same camera (environment grey)",
                                 shapes_png.string()});
      }
    }
    WriteReport((staging / "report.html").string(), report);
  });
}

}  // namespace ipsim::app
