#include "app/run.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <random>
#include <stdexcept>

#include "app/csv.h"
#include "app/png_io.h"
#include "app/report.h"
#include "app/scenario_episode.h"
#include "app/select.h"
#include "robot/recording_backend.h"
#include "world/urdf_import.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;

/// A fresh folder next to `target` whose name cannot collide with another run's.
fs::path TemporarySibling(const fs::path& target) {
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  fs::create_directories(parent);
  // The name only needs to be unique, not reproducible: nothing of it reaches the outputs.
  std::random_device entropy;
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string name = target.filename().string();
    name.insert(0, 1, '.');
    name.append(".partial-").append(std::to_string(entropy()));
    const fs::path candidate = parent / name;
    if (fs::create_directory(candidate)) return candidate;
  }
  throw std::runtime_error("cannot create a temporary folder next to " + target.string());
}

nlohmann::json OptionalTime(const std::optional<double>& t) {
  return t ? nlohmann::json(*t) : nlohmann::json(nullptr);
}

}  // namespace

fs::path WriteDirectoryAtomically(const std::string& out_dir,
                                  const std::function<void(const fs::path&)>& write) {
  const fs::path target = fs::absolute(fs::path(out_dir)).lexically_normal();
  const fs::path staging = TemporarySibling(target);
  try {
    write(staging);
    fs::remove_all(target);
    fs::rename(staging, target);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
  return target;
}

void WriteTextFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

robot::ArmKinematics ScenarioArmKinematics(const RobotAction& task) {
  const world::ArticulatedObject arm = world::ReadUrdf(task.robot.arm_urdf);
  return robot::ArmKinematics(arm, arm.links.at(0).name, task.robot.flange_link);
}

world::HandCommand PlanScriptedAction(const Scenario& scenario) {
  const RobotAction& task = *scenario.robot_action;
  common::JointModel belief = robot::GroundTruthJointModel(scenario.object, task.joint_index);
  if (task.observed_range) {
    belief.range_lower = task.observed_range->first;
    belief.range_upper = task.observed_range->second;
  }
  return robot::PlanAction(task.action, belief, task.timing);
}

nlohmann::json MakeSummary(const Scenario& scenario, const RunOutcome& outcome) {
  const world::SimulationResult& result = outcome.result;
  nlohmann::json summary;
  summary["scenario"] = scenario.name;
  summary["status"] = result.status == world::SimulationStatus::kOk ? "ok" : "diverged";
  if (outcome.action_status == robot::ExecutionResult::Status::kInfeasible)
    summary["status"] = "infeasible";
  summary["message"] = result.message;
  summary["end_time"] = result.end_time;
  summary["samples"] = result.series.rows.size();
  nlohmann::json joints = nlohmann::json::object();
  for (const world::JointOutcome& joint : result.joints) {
    joints[joint.name] = {
        {"type", common::ToString(joint.type)},
        {"final_q", joint.final_q},
        {"final_qdot", joint.final_qdot},
        {"min_q", joint.min_q},
        {"max_q", joint.max_q},
        {"travel", joint.max_q - joint.min_q},
        {"max_abs_qdot", joint.max_abs_qdot},
        {"breakaway_time", OptionalTime(joint.breakaway_time)},
        {"breakaways", joint.breakaways},
        {"rests", joint.rests},
    };
  }
  summary["joints"] = joints;
  summary["integrator"] = {
      {"type", world::ToString(scenario.simulation.integrator.type)},
      {"accuracy", scenario.simulation.integrator.accuracy},
      {"steps", result.steps},
      {"realizations", result.realizations},
      {"events", result.events},
  };
  if (scenario.robot_action) {
    const world::JointOutcome* actuated = nullptr;
    const world::Joint& joint = scenario.object.joints[scenario.robot_action->joint_index];
    const std::string& joint_name = joint.name;
    for (const world::JointOutcome& joint : result.joints)
      if (joint.name == joint_name) actuated = &joint;
    summary["action"] = nlohmann::json{
        {"status", robot::ToString(*outcome.action_status)},
        {"message", outcome.action_message},
        {"joint", joint_name},
        {"opening", actuated ? actuated->final_q - joint.q0 : 0.0},
    };
  }
  return summary;
}

namespace {

/// Takes the backend's RGB-D frame (which the recorder then holds).
class FrameGrabber : public robot::EpisodeObserver {
 public:
  void OnStep(double, robot::Backend& backend) override { backend.GetRgbdFrame(); }
};

}  // namespace

RunOutcome RunScenario(const Scenario& scenario, const std::string& out_dir,
                       const world::ProgressCallback& progress) {
  RunOutcome outcome;
  // Everything the robot's consumers saw goes into the log through a RecordingBackend, as a lab
  // recording of the same interaction would hold it: the arm state and the wrist wrench at every
  // set point of a robot action (command_period, 50 Hz by default), the RGB-D frames at
  // outputs.frame_rate and the hand commands as they change.
  ScenarioEpisode episode(scenario);
  robot::RecordingBackend recorder(
      episode.backend(),
      "ipsim run: scenario " + scenario.name + ", seed " + std::to_string(scenario.seed) +
          ", simulated",
      scenario.robot_action ? RobotDescriptionYaml(scenario.robot_action->robot) : "");
  FrameGrabber grabber;
  robot::EveryPeriod frames_at_rate(
      scenario.outputs.frame_rate > 0.0 ? 1.0 / scenario.outputs.frame_rate : 0.0, grabber);
  std::vector<robot::EpisodeObserver*> observers;
  if (scenario.outputs.frame_rate > 0.0 && scenario.camera) observers.push_back(&frames_at_rate);
  const robot::EpisodeResult result = episode.Run(recorder, observers, progress);
  outcome.result = episode.Result(result);
  if (scenario.robot_action) {
    outcome.action_status = result.status;
    outcome.action_message = result.message;
  }
  // A log holds what a robot's sensors gave: a run without a robot action and without a camera
  // recorded nothing worth replaying.
  std::optional<sensors::InteractionLog> log;
  if (scenario.robot_action || scenario.camera) log = recorder.TakeLog();
  outcome.summary = MakeSummary(scenario, outcome);
  // The scenario's `select` section: the next action, selected on the belief the demonstration
  // gives and, when asked, executed by the robot.
  std::optional<SelectResult> selected;
  std::optional<SelectedExecution> execution;
  if (scenario.select) {
    if (outcome.action_status == robot::ExecutionResult::Status::kOk &&
        outcome.result.status == world::SimulationStatus::kOk) {
      std::function<void(const std::string&)> select_progress;
      if (progress)
        select_progress = [&](const std::string& line) {
          std::cerr << scenario.name << ": " << line << "\n";
        };
      selected =
          SelectFromScenario(scenario, SelectorOptionsFrom(*scenario.select), select_progress);
      if (scenario.select->execute) execution = ExecuteSelected(scenario, *selected);
      outcome.summary["selection"] = SelectionDigest(*selected, execution);
    } else {
      outcome.summary["selection"] = {
          {"message", "not selected: the demonstration did not run to its end"}};
    }
  }
  const std::vector<common::RgbdFrame> no_frames;
  const std::vector<common::RgbdFrame>& frames = log ? log->rgbd_frames : no_frames;
  if (!frames.empty()) outcome.summary["frames"] = frames.size();

  const fs::path target = WriteDirectoryAtomically(out_dir, [&](const fs::path& staging) {
    const std::string resolved = ToResolvedYaml(scenario);
    WriteTextFile(staging / "scenario.resolved.yaml", resolved);
    WriteTextFile(staging / "summary.json", outcome.summary.dump(2) + "\n");
    if (!frames.empty()) {
      fs::create_directories(staging / "frames");
      for (size_t k = 0; k < frames.size(); ++k) {
        char index[32];
        std::snprintf(index, sizeof(index), "%04zu", k);
        const common::RgbdFrame& frame = frames[k];
        WriteRgbPng((staging / "frames" / ("rgb_" + std::string(index) + ".png")).string(),
                    frame.width, frame.height, frame.rgb);
        WriteDepthPng((staging / "frames" / ("depth_" + std::string(index) + ".png")).string(),
                      frame.width, frame.height, frame.depth_m);
      }
    }
    if (log) robot::WriteInteractionLog(staging / "interaction.log", *log);
    if (selected) WriteSelection(*selected, (staging / "select").string(), execution);
    if (scenario.outputs.timeseries)
      WriteCsv((staging / "timeseries.csv").string(), outcome.result.series);
    if (scenario.outputs.report) {
      ReportInput report;
      report.title = scenario.name;
      report.scenario_yaml = resolved;
      report.summary = &outcome.summary;
      report.series = &outcome.result.series;
      WriteReport((staging / "report.html").string(), report);
    }
  });
  outcome.run_dir = target.string();
  return outcome;
}

namespace {

/// Runs `scenario` into a scratch folder, hands the run directory to `use`, then removes it.
template <typename Use>
auto WithScratchRun(const Scenario& scenario, Use use) {
  const fs::path scratch = TemporarySibling(fs::temp_directory_path() / ("ipsim-" + scenario.name));
  struct Cleanup {
    fs::path path;
    ~Cleanup() {
      std::error_code ignored;
      fs::remove_all(path, ignored);
    }
  } cleanup{scratch};
  const RunOutcome outcome = RunScenario(scenario, (scratch / "run").string());
  return use(fs::path(outcome.run_dir));
}

}  // namespace

GoldenResult CheckGolden(const Scenario& scenario) {
  return WithScratchRun(scenario, [&](const fs::path& run_dir) {
    return CompareRunWithGolden(run_dir.string(), scenario.golden.dir, scenario.golden.tolerance);
  });
}

void UpdateGolden(const Scenario& scenario) {
  WithScratchRun(scenario, [&](const fs::path& run_dir) {
    fs::create_directories(scenario.golden.dir);
    for (const char* file : kGoldenFiles) {
      const fs::path golden_file = fs::path(scenario.golden.dir) / file;
      if (fs::exists(run_dir / file))
        fs::copy_file(run_dir / file, golden_file, fs::copy_options::overwrite_existing);
      else
        fs::remove(golden_file);
    }
    WriteGoldenFrames(run_dir.string(), scenario.golden.dir);
  });
}

std::string ShippedScenarioDir() { return std::string(IPSIM_SOURCE_ROOT) + "/scenarios"; }

std::string DefaultScenarioPath() { return ShippedScenarioDir() + "/drawer_grasp.yaml"; }

}  // namespace ipsim::app
