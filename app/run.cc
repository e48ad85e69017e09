#include "app/run.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include "app/csv.h"
#include "app/report.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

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

nlohmann::json MakeSummary(const Scenario& scenario, const world::SimulationResult& result) {
  nlohmann::json summary;
  summary["scenario"] = scenario.name;
  summary["status"] = result.status == world::SimulationStatus::kOk ? "ok" : "diverged";
  summary["message"] = result.message;
  summary["end_time"] = result.end_time;
  summary["samples"] = result.series.rows.size();
  nlohmann::json joints = nlohmann::json::object();
  for (const world::JointOutcome& joint : result.joints) {
    joints[joint.name] = {
        {"type", world::ToString(joint.type)},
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
  return summary;
}

RunOutcome RunScenario(const Scenario& scenario, const std::string& out_dir,
                       const world::ProgressCallback& progress) {
  RunOutcome outcome;
  outcome.result =
      world::Simulate(scenario.object, scenario.interactions, scenario.simulation, progress);
  outcome.summary = MakeSummary(scenario, outcome.result);

  const fs::path target = fs::absolute(fs::path(out_dir)).lexically_normal();
  const fs::path staging = TemporarySibling(target);
  try {
    const std::string resolved = ToResolvedYaml(scenario);
    WriteText(staging / "scenario.resolved.yaml", resolved);
    WriteText(staging / "summary.json", outcome.summary.dump(2) + "\n");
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
    fs::remove_all(target);
    fs::rename(staging, target);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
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
  });
}

std::string ShippedScenarioDir() { return std::string(IPSIM_SOURCE_ROOT) + "/scenarios"; }

std::string DefaultScenarioPath() { return ShippedScenarioDir() + "/cabinet.yaml"; }

}  // namespace ipsim::app
