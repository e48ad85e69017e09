#pragma once

/// @file
/// Scenario files: a strict, typed YAML description of one run (world, scripted interaction,
/// simulation settings, golden folder). See docs/scenario-format.md for every key.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/golden.h"
#include "common/name_value.h"
#include "estimator/estimator.h"
#include "robot/action.h"
#include "robot/action_executor.h"
#include "robot/sim_backend.h"
#include "selector/samplers.h"
#include "world/articulated_object.h"
#include "world/scripted_interaction.h"
#include "world/simulation.h"

namespace ipsim::app {

/// Where a scenario's outputs are compared with approved ones.
struct GoldenSettings {
  std::string dir;  ///< Absolute path of the golden folder.
  Tolerance tolerance;

  /// Declares every field once; the tolerance's fields sit next to `dir`.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(
        common::Field("dir", &dir)
            .Path()
            .Doc("Folder of approved summary.json and timeseries.csv; default ../golden/<name>."));
    tolerance.Serialize(a);
  }
};

/// Which files a run writes besides scenario.resolved.yaml and summary.json.
struct OutputSettings {
  bool timeseries = true;  ///< timeseries.csv, sampled every simulation.report_interval.
  bool report = true;      ///< report.html.
  /// RGB-D frames per second written to frames/ (colour and 16-bit depth PNGs) when the world
  /// has a camera; 0 writes none.
  double frame_rate = 0.0;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("timeseries", &timeseries).Doc("Write timeseries.csv."));
    a->Visit(Field("report", &report).Doc("Write report.html."));
    a->Visit(
        Field("frame_rate", &frame_rate)
            .Unit("1/s")
            .NonNegative()
            .Doc(
                "RGB-D frames per second written to frames/ (needs world.camera); 0 writes none."));
  }
};

/// A Gaussian a user states for a friction of the joint acted on (N or N m).
struct FrictionPrior {
  double mean = 0.0;
  double std = 0.0;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("mean", &mean).NonNegative().Doc("Mean, N (prismatic) or N m (revolute)."));
    a->Visit(Field("std", &std).NonNegative().Doc("Standard deviation, same unit."));
  }
};

/// A scenario's `select` section: after its demonstration, `ipsim run` estimates the belief and
/// selects the next action on it (Algorithm 1), as `ipsim select` does with these settings.
struct SelectSettings {
  selector::SamplerKind sampler = selector::SamplerKind::kBayesianOptimization;
  int models = 3;            ///< N_model.
  int batches = 10;          ///< N_batches.
  int batch_size = 100;      ///< N_batchsize.
  double time_step = 1e-3;   ///< The reduced world's fixed step, seconds.
  double mesh_cell = 0.008;  ///< The sampled models' mesh coarsening, metres.
  /// Act on the part put back where the estimator first saw it (see SelectorOptions).
  bool from_first_observation = false;
  /// Replace the belief's friction of the joint acted on; absent, the belief's own.
  std::optional<FrictionPrior> stiction, kinetic;
  /// Execute a* with the whole robot afterwards (needs from_first_observation).
  bool execute = false;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("sampler", &sampler)
                 .Choices({{"random", selector::SamplerKind::kRandom},
                           {"es", selector::SamplerKind::kEvolutionStrategy},
                           {"bo", selector::SamplerKind::kBayesianOptimization}},
                          "sampler")
                 .Doc("random, es (evolution strategy) or bo (batch Bayesian optimization)."));
    a->Visit(Field("models", &models).AtLeast(1).Doc("N_model: models sampled from the belief."));
    a->Visit(Field("batches", &batches).AtLeast(1).Doc("N_batches."));
    a->Visit(Field("batch_size", &batch_size).AtLeast(1).Doc("N_batchsize."));
    a->Visit(Field("time_step", &time_step)
                 .Unit("s")
                 .Positive()
                 .Doc("Fixed step of the reduced world's simulate(a, o)."));
    a->Visit(Field("mesh_cell", &mesh_cell)
                 .Unit("m")
                 .Positive()
                 .Doc("Vertex clustering cell of the sampled models' meshes."));
    a->Visit(Field("from_first_observation", &from_first_observation)
                 .Doc("Act on the part put back where the estimator first saw it."));
    a->Visit(Field("stiction", &stiction)
                 .Doc("Replaces the belief's stiction of the joint acted on; absent: the "
                      "belief's."));
    a->Visit(Field("kinetic", &kinetic)
                 .Doc("Replaces the belief's kinetic friction of that joint; absent: the "
                      "belief's."));
    a->Visit(Field("execute", &execute)
                 .Doc("Execute a* with the whole robot afterwards (needs "
                      "from_first_observation)."));
  }
};

/// A scripted robot action: the simulated robot executes it on the object (instead of scripted
/// interactions), with the believed joint taken from the object's ground truth.
struct RobotAction {
  robot::SimRobotDescription robot;
  int joint_index = -1;  ///< The object's joint the action actuates.
  /// The range of the joint observed so far, which the move phase drives to the far border of
  /// (paper, III-B); the joint's limits when not given.
  std::optional<std::pair<double, double>> observed_range;
  robot::Action action;
  robot::ActionTiming timing;
  robot::ExecutionOptions execution;

  /// Declares the keys of `action` that have a schema: `timing` and the execution options, whose
  /// fields sit directly in `action`. `joint`, `observed_range` and `grasp` are read by hand:
  /// they name the object's joints and the grasp has several forms.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(
        common::Field("timing", &timing).Doc("Durations and pressure of the action's phases."));
    execution.Serialize(a);
  }
};

/// A fully resolved scenario: every default filled in, every file read.
struct Scenario {
  std::string name;
  std::string description;
  std::uint64_t seed = 0;
  std::string source_file;  ///< Absolute path of the file it was loaded from.
  world::ArticulatedObject object;
  std::vector<world::Interaction> interactions;
  std::optional<RobotAction> robot_action;  ///< world.robot and action, when given.
  /// world.camera: it watches the robot's action, or the scripted interactions (a person's
  /// demonstration); a robot action's SimRobotDescription carries the same camera.
  std::optional<robot::SimCamera> camera;
  world::SimulationSettings simulation;
  /// The estimator's options (`ipsim estimate` on this scenario).
  estimator::EstimatorOptions estimator;
  /// `select`: what `ipsim run` selects after the demonstration; absent, it only runs it.
  std::optional<SelectSettings> select;
  OutputSettings outputs;
  GoldenSettings golden;
};

/// A scenario that cannot be loaded. what() reads "file:line:column: key.path: message" (line and
/// column 1-based), e.g. "scenarios/drawer.yaml:12:5: world.object.joints[0].limits: lower (0.4)
/// above upper (0.1)".
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, int line, int column, std::string key_path, std::string message);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& key_path() const { return key_path_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string key_path_;
  std::string message_;
};

/// Loads the scenario file at `path`. Relative file names inside it (URDF, meshes, golden folder)
/// are relative to the file's folder. Throws ScenarioError for malformed YAML, an unknown key, a
/// wrong type, a missing file or a physically impossible value.
Scenario LoadScenario(const std::string& path);

/// The robot description as the `world.robot` mapping of a resolved scenario (YAML, file paths
/// absolute): what a log's header carries to name the robot that recorded it.
std::string RobotDescriptionYaml(const robot::SimRobotDescription& robot);

/// Reads back RobotDescriptionYaml's text; `source` names it in errors (e.g. "LOG: header"). Throws
/// ScenarioError for malformed YAML, an unknown key, a missing URDF or one that does not match.
robot::SimRobotDescription ReadRobotDescription(const std::string& yaml_text,
                                                const std::string& source);

/// Parses scenario text as if it were the file `file_name` (used in messages and to resolve
/// relative paths). Throws ScenarioError as LoadScenario does.
Scenario ParseScenario(const std::string& yaml_text, const std::string& file_name);

/// The scenario as YAML with every default written out and the object inlined (a URDF object
/// becomes links and joints, file names become absolute). Loading it again gives the same run.
std::string ToResolvedYaml(const Scenario& scenario);

/// The scenario with settings changed, each "key.path=value" as a scenario file would set it (the
/// value read as YAML: `estimator.features.motion_features=300`, `seed=7`). Throws ScenarioError
/// naming the setting for an assignment without "=", an unknown key or a value the key cannot
/// take.
Scenario WithSettings(const Scenario& scenario, const std::vector<std::string>& assignments);

}  // namespace ipsim::app
