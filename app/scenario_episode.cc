#include "app/scenario_episode.h"

#include <cmath>

#include "app/run.h"
#include "robot/demonstration_backend.h"
#include "robot/sim_backend.h"

namespace ipsim::app {
namespace {

/// The object's ground truth (and for a robot action the hand position) at every step.
class GroundTruthRecorder : public robot::EpisodeObserver {
 public:
  GroundTruthRecorder(robot::SimBackend* robot, robot::DemonstrationBackend* demonstration)
      : robot_(robot), demonstration_(demonstration) {}

  void OnStep(double, robot::Backend&) override {
    if (demonstration_ != nullptr) {
      rows.push_back(demonstration_->SampleObject());
      return;
    }
    std::vector<double> row;
    robot_->SampleObject(&row);
    const common::Pose X_WH = robot_->HandPose();
    row.insert(row.end(), {X_WH.p.x(), X_WH.p.y(), X_WH.p.z()});
    rows.push_back(std::move(row));
  }

  std::vector<std::vector<double>> rows;

 private:
  robot::SimBackend* robot_;
  robot::DemonstrationBackend* demonstration_;
};

/// Progress about once per simulated second.
class ProgressReporter : public robot::EpisodeObserver {
 public:
  explicit ProgressReporter(world::ProgressCallback progress) : progress_(std::move(progress)) {}
  void OnStep(double time, robot::Backend&) override {
    if (progress_ && time >= next_) {
      progress_(time);
      next_ = std::floor(time) + 1.0;
    }
  }

 private:
  world::ProgressCallback progress_;
  double next_ = 1.0;
};

}  // namespace

struct ScenarioEpisode::Impl {
  const Scenario& scenario;
  std::unique_ptr<robot::SimBackend> robot;
  std::unique_ptr<robot::DemonstrationBackend> demonstration;
  std::optional<robot::ArmKinematics> kinematics;
  robot::EpisodePlan plan;
  GroundTruthRecorder ground_truth{nullptr, nullptr};

  explicit Impl(const Scenario& s) : scenario(s) {
    if (s.robot_action) {
      const RobotAction& task = *s.robot_action;
      robot = std::make_unique<robot::SimBackend>(s.object, task.robot, s.simulation, s.camera);
      kinematics.emplace(ScenarioArmKinematics(task));
      plan = robot::RobotActionPlan{&*kinematics, task.robot.X_WA, task.robot.X_FH,
                                    PlanScriptedAction(s), task.execution};
    } else {
      demonstration = std::make_unique<robot::DemonstrationBackend>(s.object, s.interactions,
                                                                    s.simulation, s.camera);
      plan = robot::WatchPlan{s.simulation.duration, s.simulation.report_interval};
    }
    ground_truth = GroundTruthRecorder(robot.get(), demonstration.get());
  }
};

ScenarioEpisode::ScenarioEpisode(const Scenario& scenario)
    : impl_(std::make_unique<Impl>(scenario)) {}

ScenarioEpisode::~ScenarioEpisode() = default;

robot::Backend& ScenarioEpisode::backend() {
  if (impl_->robot) return *impl_->robot;
  return *impl_->demonstration;
}

robot::EpisodeResult ScenarioEpisode::Run(robot::Backend& backend,
                                          const std::vector<robot::EpisodeObserver*>& observers,
                                          const world::ProgressCallback& progress) {
  ProgressReporter reporter(progress);
  std::vector<robot::EpisodeObserver*> all{&impl_->ground_truth};
  all.insert(all.end(), observers.begin(), observers.end());
  all.push_back(&reporter);
  return robot::RunEpisode(backend, impl_->plan, all);
}

world::SimulationResult ScenarioEpisode::Result(const robot::EpisodeResult& episode) const {
  const Impl& s = *impl_;
  if (s.demonstration) {
    world::SimulationResult result = s.demonstration->Outcome();
    result.series.columns = s.demonstration->ObjectColumns();
    result.series.rows = s.ground_truth.rows;
    return result;
  }
  world::SimulationResult result;
  result.series = episode.robot_series;
  std::vector<std::string> columns = s.robot->ObjectColumns();
  columns.insert(columns.end(), {"hand_x", "hand_y", "hand_z"});
  result.series.columns.insert(result.series.columns.end(), columns.begin(), columns.end());
  const std::vector<std::vector<double>>& object_rows = s.ground_truth.rows;
  for (size_t r = 0; r < result.series.rows.size() && r < object_rows.size(); ++r)
    result.series.rows[r].insert(result.series.rows[r].end(), object_rows[r].begin(),
                                 object_rows[r].end());
  result.joints = s.robot->ObjectOutcomes();
  for (const world::JointOutcome& joint : result.joints)
    result.events += joint.breakaways + joint.rests;
  result.end_time = s.robot->Now();
  result.steps = s.robot->steps();
  result.realizations = s.robot->realizations();
  if (episode.status == robot::ExecutionResult::Status::kFailed) {
    result.status = world::SimulationStatus::kDiverged;
    result.message = episode.message;
  }
  return result;
}

}  // namespace ipsim::app
