#pragma once

/// @file
/// Running a scenario into a run directory, and the golden-file workflow built on it.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/golden.h"
#include "app/scenario.h"
#include "robot/wam_kinematics.h"
#include "world/simulation.h"

namespace ipsim::app {

/// The outcome of RunScenario().
struct RunOutcome {
  std::string run_dir;  ///< Where the outputs were written.
  world::SimulationResult result;
  nlohmann::json summary;  ///< As written to summary.json.
  /// For a robot action: how its execution ended, and why if it did not succeed.
  std::optional<robot::ExecutionResult::Status> action_status;
  std::string action_message;
};

/// The contents of summary.json: the scenario name, status, and per movable joint the final
/// configuration and velocity, range, maximum speed, breakaway time and switch counts, plus the
/// integrator's step, realization and event counts. Everything in it is deterministic.
nlohmann::json MakeSummary(const Scenario& scenario, const RunOutcome& outcome);

/// Simulates `scenario` and writes `out_dir`: scenario.resolved.yaml, summary.json, and as the
/// scenario's outputs ask timeseries.csv, report.html and frames/; a robot action also writes
/// interaction.log, the interaction as the robot's sensors recorded it (docs/log-format.md).
/// `progress`, if set, is called about once per simulated second. The files are first written to a
/// sibling temporary folder that then replaces `out_dir`, so a failure leaves no partial run
/// directory. A simulation that diverges is not an error: it is recorded in the summary ("status":
/// "diverged"). With a `select` section it then selects the next action on the belief the
/// demonstration gives (select/: SelectFromScenario, WriteSelection; summary.json's "selection":
/// SelectionDigest), with its progress on stderr when `progress` is set.
RunOutcome RunScenario(const Scenario& scenario, const std::string& out_dir,
                       const world::ProgressCallback& progress = nullptr);

/// Writes the output directory `out_dir` all at once: `write` fills a fresh sibling folder, which
/// then replaces `out_dir`; if `write` throws, the folder is removed and `out_dir` is left as it
/// was (no partial output). Returns the absolute, normalized path of `out_dir`.
std::filesystem::path WriteDirectoryAtomically(
    const std::string& out_dir, const std::function<void(const std::filesystem::path&)>& write);

/// Writes `text` to `path`; throws std::runtime_error if it cannot.
void WriteTextFile(const std::filesystem::path& path, const std::string& text);

/// The arm kinematics of the scenario robot (from its URDF's root to its flange link).
robot::ArmKinematics ScenarioArmKinematics(const RobotAction& task);

/// The plan of the scenario's scripted robot action: its hand poses and pressures on the joint
/// believed from the object's ground truth, over the observed range when the scenario gives one.
world::HandCommand PlanScriptedAction(const Scenario& scenario);

/// The files of a run directory that golden folders keep.
inline constexpr const char* kGoldenFiles[] = {"summary.json", "timeseries.csv"};

/// Runs `scenario` into a temporary folder and compares it with its golden folder.
GoldenResult CheckGolden(const Scenario& scenario);

/// Runs `scenario` and replaces its golden folder's files with the new outputs (those of
/// kGoldenFiles that the scenario writes, and the frames manifest and references of
/// WriteGoldenFrames when it writes frames).
void UpdateGolden(const Scenario& scenario);

/// The folder of the shipped scenarios (scenarios/ of the source tree this was built from).
std::string ShippedScenarioDir();

/// The built-in default scenario that `ipsim run` runs without an argument.
std::string DefaultScenarioPath();

}  // namespace ipsim::app
