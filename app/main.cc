// The ipsim command line: run scenarios, keep their golden files, and benchmark.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "app/bench.h"
#include "app/bench_select.h"
#include "app/bench_simulate.h"
#include "app/bench_variations.h"
#include "app/estimate.h"
#include "app/estimate_joint.h"
#include "app/run.h"
#include "app/scenario.h"
#include "app/schema_docs.h"
#include "app/select.h"
#include "common/parallel_for.h"
#include "sensors/interaction_log.h"
#include "sensors/render_benchmark.h"

namespace {

namespace fs = std::filesystem;
using namespace ipsim::app;

/// Exit statuses, documented in README.md.
constexpr int kExitOk = 0;
constexpr int kExitInfeasible = 4;  // The robot action is infeasible (recorded in summary.json).
constexpr int kExitFailure = 1;     // A golden mismatch, an I/O error.
constexpr int kExitBadInput = 2;    // A scenario that cannot be loaded.
constexpr int kExitDiverged = 3;    // The simulation diverged (recorded in summary.json).

std::vector<std::string> ShippedScenarios() {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(ShippedScenarioDir()))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml")
      files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

/// `ipsim schema-docs [--write FILE]`.
int SchemaDocsCommand(const std::string& file) {
  if (file.empty()) {
    std::cout << SchemaDocsMarkdown();
    return kExitOk;
  }
  std::stringstream text;
  text << std::ifstream(file).rdbuf();
  const std::string updated = WithSchemaDocs(text.str());
  std::ofstream(file) << updated;
  std::cout << "wrote the schema tables into " << file << "\n";
  return kExitOk;
}

int Run(const std::string& scenario_file, const std::string& out_dir, bool progress) {
  const Scenario scenario = LoadScenario(scenario_file);
  const std::string dir = out_dir.empty() ? "runs/" + scenario.name : out_dir;
  ipsim::world::ProgressCallback report_progress;
  if (progress || isatty(STDERR_FILENO)) {
    report_progress = [&](double t) {
      std::cerr << scenario.name << ": t = " << t << " s of " << scenario.simulation.duration
                << " s\n";
    };
  }
  const RunOutcome outcome = RunScenario(scenario, dir, report_progress);
  std::cout << "scenario " << scenario.name << ": " << outcome.summary["status"].get<std::string>()
            << "\nrun directory: " << outcome.run_dir << "\nreport: " << outcome.run_dir
            << "/report.html\n";
  if (outcome.action_status == ipsim::robot::ExecutionResult::Status::kInfeasible) {
    std::cerr << "action infeasible: " << outcome.action_message << "\n";
    return kExitInfeasible;
  }
  if (outcome.result.status != ipsim::world::SimulationStatus::kOk) {
    std::cerr << "simulation diverged: " << outcome.result.message << "\n";
    return kExitDiverged;
  }
  return kExitOk;
}

int Golden(bool update, std::vector<std::string> files) {
  if (files.empty()) files = ShippedScenarios();
  int status = kExitOk;
  for (const std::string& file : files) {
    const Scenario scenario = LoadScenario(file);
    if (update) {
      UpdateGolden(scenario);
      std::cout << "updated " << scenario.golden.dir << "\n";
      continue;
    }
    const GoldenResult result = CheckGolden(scenario);
    std::cout << (result.ok ? "PASS " : "FAIL ") << scenario.name << "\n";
    for (const std::string& failure : result.failures) std::cout << "  " << failure << "\n";
    if (!result.ok) status = kExitFailure;
  }
  return status;
}

int BenchWorldCommand(bool json, int repetitions) {
  const std::vector<std::string> files = {ShippedScenarioDir() + "/drawer.yaml",
                                          ShippedScenarioDir() + "/cabinet.yaml"};
  const std::vector<WorldBenchmark> results = BenchWorld(files, repetitions);
  if (json) {
    std::cout << ToJson(results).dump() << "\n";
    return kExitOk;
  }
  for (const WorldBenchmark& bench : results)
    std::cout << bench.scenario << ": " << bench.ms_per_sim_second << " ms per simulated second ("
              << bench.median_wall_ms << " ms median for " << bench.simulated_seconds << " s, "
              << bench.steps << " steps, " << bench.repetitions << " runs)\n";
  return kExitOk;
}

int BenchSimulateCommand(bool json, int nominal, int sampled, bool reference, int threads,
                         bool show_progress, const std::string& integrator_name, double time_step) {
  ipsim::world::IntegratorSettings integrator = ipsim::app::SelectorIntegrator();
  if (!ipsim::world::ParseIntegratorType(integrator_name, &integrator.type)) {
    std::cerr << "bench simulate: unknown integrator '" << integrator_name << "'\n";
    return kExitBadInput;
  }
  if (integrator.type == ipsim::world::IntegratorType::kImplicitEuler)
    integrator.max_step = time_step;
  else
    integrator.accuracy = 1e-2;
  std::function<void(const std::string&)> progress;
  if (isatty(STDERR_FILENO) || show_progress)
    progress = [](const std::string& line) { std::cerr << "bench simulate: " << line << "\n"; };
  const SimulateBenchmark bench =
      BenchSimulate(nominal, sampled, reference, threads, progress, integrator);
  if (json) {
    std::cout << ToJson(bench).dump() << "\n";
    return kExitOk;
  }
  std::cout << "selector settings " << bench.integrator << ", reference " << bench.reference
            << "\n";
  for (const ActionBenchmark& object : bench.objects) {
    std::cout << object.object << ": " << object.actions << " actions (" << object.nominal_hooks
              << " nominal hooks), ms per action median " << object.median_ms_per_action
              << ", mean " << object.mean_ms_per_action << ", max " << object.max_ms_per_action
              << "; median realizations " << object.median_realizations << "; outcomes";
    for (const auto& [status, count] : object.outcomes) std::cout << " " << status << " " << count;
    if (object.reference_agreement >= 0.0)
      std::cout << "; reference agreement " << object.reference_agreement << " ("
                << object.hold_mismatches << " hold mismatches)";
    std::cout << "\n";
  }
  std::cout << "speedup on 2 threads " << bench.speedup_2_threads
            << (bench.threads_identical ? " (identical outcomes)" : " (OUTCOMES DIFFER)") << "\n";
  return kExitOk;
}

int BenchVariationsCommand(bool json, int count, std::uint64_t seed, bool show_progress,
                           const std::string& scenario_dir, const std::string& recording_dir,
                           const std::vector<std::string>& settings, const std::vector<int>& only) {
  ipsim::app::VariationBenchOptions options;
  options.count = count;
  options.seed = seed;
  if (isatty(STDERR_FILENO) || show_progress)
    options.progress = [](const std::string& line) {
      std::cerr << "bench variations: " << line << "\n";
    };
  options.scenario_dir = scenario_dir;
  options.recording_dir = recording_dir;
  options.only = only;
  if (!settings.empty())
    options.adjust = [&settings](ipsim::app::Scenario* scenario) {
      *scenario = ipsim::app::WithSettings(*scenario, settings);
    };
  const ipsim::app::VariationBenchmark bench = ipsim::app::BenchVariations(options);
  if (json) {
    std::cout << ToJson(bench).dump() << "\n";
    return kExitOk;
  }
  std::cout << ipsim::app::ToTable(bench);
  return kExitOk;
}

int BenchRenderCommand(bool json, int frames) {
  const double cabinet_fps = ipsim::sensors::BenchmarkRenderFps(frames);
  const RobotSceneRenderBenchmark robot = BenchRenderRobotScene(frames);
  if (json) {
    std::cout << nlohmann::json{{"benchmark", "render"},
                                {"fps", robot.fps},
                                {"fps_without_noise", robot.fps_without_noise},
                                {"cabinet_fps", cabinet_fps},
                                {"frames", frames},
                                {"width", 640},
                                {"height", 480}}
                     .dump()
              << "\n";
    return kExitOk;
  }
  std::cout << "colour + depth at 640x480, " << frames << " frames each:\n"
            << "  drawer, arm and hand (drawer_grasp's camera), depth noise on: " << robot.fps
            << " frames per second\n"
            << "  the same without depth noise: " << robot.fps_without_noise
            << " frames per second\n"
            << "  the cabinet alone: " << cabinet_fps << " frames per second\n";
  return kExitOk;
}

/// `ipsim estimate`: a recorded log, or a scenario simulated live, through the estimator.
int EstimateCommand(const std::string& input, const std::string& out_dir, double frame_rate,
                    const std::string& robot_scenario) {
  EstimateOptions options;
  options.frame_rate = frame_rate;
  if (!robot_scenario.empty()) {
    const Scenario with_robot = LoadScenario(robot_scenario);
    if (!with_robot.robot_action) {
      std::cerr << robot_scenario << ": --robot needs a scenario with world.robot\n";
      return kExitBadInput;
    }
    options.recorded_robot = with_robot.robot_action->robot;
  }
  const bool is_scenario =
      fs::path(input).extension() == ".yaml" || fs::path(input).extension() == ".yml";
  if (!fs::exists(input)) {
    std::cerr << input << ": no such file\n";
    return kExitBadInput;
  }
  EstimateResult result;
  std::string name = fs::path(input).stem().string();
  if (is_scenario) {
    const Scenario scenario = LoadScenario(input);
    name = scenario.name;
    try {
      result = EstimateFromScenario(scenario, options);
    } catch (const std::invalid_argument& e) {  // No robot action or no camera in the scenario.
      std::cerr << e.what() << "\n";
      return kExitBadInput;
    }
    // As `ipsim run`: an action the robot cannot execute is status 4. Nothing moved, so there is
    // nothing to estimate and nothing is written.
    if (result.episode_status == "infeasible") {
      std::cerr << "action infeasible: " << result.episode_message << "\n";
      return kExitInfeasible;
    }
  } else {
    try {
      result = EstimateFromLog(input, options);
    } catch (const std::invalid_argument& e) {  // --robot names an arm the log did not record.
      std::cerr << e.what() << "\n";
      return kExitBadInput;
    }
  }
  const std::string dir = out_dir.empty() ? "runs/" + name + "-estimate" : out_dir;
  WriteEstimate(result, dir);
  const nlohmann::json belief = ToJson(result.belief);
  std::cout << "estimate of " << input << ": " << result.frames.size() << " frames\n";
  for (const nlohmann::json& joint : belief["joints"])
    std::cout << "  body " << joint["child_body"] << " on body " << joint["parent_body"] << ": "
              << joint["type"].get<std::string>()
              << " (p = " << joint["probabilities"][joint["type"].get<std::string>()].get<double>()
              << ")\n";
  if (!result.evaluation.is_null()) std::cout << "evaluation: " << result.evaluation.dump() << "\n";
  std::cout << "output directory: " << fs::absolute(dir).lexically_normal().string()
            << "\nreport: " << fs::absolute(dir).lexically_normal().string() << "/report.html\n";
  return kExitOk;
}

/// `ipsim select SCENARIO`: Algorithm 1 on the belief the scenario's demonstration gives.
/// "MEAN:STD" (or "MEAN", a known value) as a measured friction Gaussian in `*g`; false for
/// text that is not two finite, non-negative numbers.
bool ParseFriction(const std::string& text, ipsim::estimator::FrictionGaussian* g) {
  const size_t colon = text.find(':');
  try {
    size_t used = 0;
    const std::string mean = text.substr(0, colon);
    g->mean = std::stod(mean, &used);
    if (used != mean.size()) return false;
    g->std = 0.0;
    if (colon != std::string::npos) {
      const std::string std = text.substr(colon + 1);
      g->std = std::stod(std, &used);
      if (used != std.size()) return false;
    }
  } catch (const std::exception&) {
    return false;
  }
  g->measured = true;
  return std::isfinite(g->mean) && std::isfinite(g->std) && g->mean >= 0.0 && g->std >= 0.0;
}

/// The command line's settings of `ipsim select`; `given(flag)` tells which were on it.
struct SelectFlags {
  std::string sampler;
  int models = 0, batches = 0, batch_size = 0, threads = 2;
  bool from_first = false, execute = false;
  std::string stiction, kinetic;
  double time_step = 0.0, mesh_cell = 0.0;
  std::uint64_t seed = 0;
  std::function<bool(const char*)> given;
};

int SelectCommand(const std::string& input, const std::string& out_dir, const SelectFlags& flags) {
  if (!fs::exists(input)) {
    std::cerr << input << ": no such file\n";
    return kExitBadInput;
  }
  if (fs::is_directory(input)) {
    std::cerr << input
              << ": selecting from an estimate run directory is not supported yet; give the "
                 "scenario file\n";
    return kExitBadInput;
  }
  const Scenario scenario = LoadScenario(input);
  // The scenario's `select` section, with what the command line gives on top.
  SelectSettings settings = scenario.select.value_or(SelectSettings{});
  if (flags.given("--sampler")) {
    const std::optional<ipsim::selector::SamplerKind> kind =
        ipsim::selector::ParseSamplerKind(flags.sampler);
    if (!kind) {
      std::cerr << "--sampler: '" << flags.sampler << "' is not one of random, es, bo\n";
      return kExitBadInput;
    }
    settings.sampler = *kind;
  }
  if (flags.given("--models")) settings.models = flags.models;
  if (flags.given("--batches")) settings.batches = flags.batches;
  if (flags.given("--batch-size")) settings.batch_size = flags.batch_size;
  if (flags.given("--time-step")) settings.time_step = flags.time_step;
  if (flags.given("--mesh-cell")) settings.mesh_cell = flags.mesh_cell;
  if (flags.given("--from-first-observation")) settings.from_first_observation = flags.from_first;
  if (flags.given("--execute")) settings.execute = flags.execute;
  ipsim::selector::SelectorOptions options = SelectorOptionsFrom(settings);
  options.threads = flags.threads;
  for (const auto& [text, flag, target] :
       {std::tuple{flags.stiction, "--stiction", &options.stiction},
        std::tuple{flags.kinetic, "--kinetic", &options.kinetic}}) {
    if (text.empty()) continue;
    ipsim::estimator::FrictionGaussian g;
    if (!ParseFriction(text, &g)) {
      std::cerr << flag << ": '" << text
                << "' is not MEAN:STD with a finite, non-negative mean and spread\n";
      return kExitBadInput;
    }
    *target = g;
  }
  const bool execute = settings.execute;
  SelectResult result;
  try {
    result = SelectFromScenario(
        scenario, options, [](const std::string& line) { std::cerr << line << "\n"; },
        flags.given("--seed") ? std::optional<std::uint64_t>(flags.seed) : std::nullopt);
  } catch (const std::invalid_argument& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  }
  std::optional<SelectedExecution> execution;
  if (execute) {
    std::cerr << "executing a* with the whole robot\n";
    execution = ExecuteSelected(scenario, result);
  }
  const std::string dir = out_dir.empty() ? "runs/" + scenario.name + "-select" : out_dir;
  WriteSelection(result, dir, execution);
  const nlohmann::json json = SelectionJson(result, execution);
  if (json["best"].is_null()) {
    std::cout << "no action selected: " << result.selection.message << "\n";
  } else {
    std::cout << "a*: action " << json["best"]["index"] << " ("
              << json["grasp_type"].get<std::string>() << " grasp), expected dq "
              << json["best"]["expected_delta_q"] << " +- " << json["best"]["delta_q_std"] << "\n";
  }
  if (execution)
    std::cout << "a* executed by the robot: " << execution->status << ", dq "
              << execution->achieved_delta_q << " (predicted " << execution->predicted_delta_q
              << ")" << (execution->message.empty() ? "" : ": " + execution->message) << "\n";
  std::cout << "output directory: " << fs::absolute(dir).lexically_normal().string()
            << "\nreport: " << fs::absolute(dir).lexically_normal().string() << "/report.html\n";
  return kExitOk;
}

int BenchSelectCommand(bool json, int seeds, int models, int batches, int batch_size, int threads,
                       bool show_progress) {
  ipsim::selector::SelectorOptions options;
  options.models = models;
  options.batches = batches;
  options.batch_size = batch_size;
  options.threads = threads;
  std::function<void(const std::string&)> progress;
  if (isatty(STDERR_FILENO) || show_progress)
    progress = [](const std::string& line) { std::cerr << "bench select: " << line << "\n"; };
  const nlohmann::json result = ToJson(BenchSelect(seeds, options, progress));
  if (json) {
    std::cout << result.dump() << "\n";
    return kExitOk;
  }
  for (const auto& [sampler, data] : result["samplers"].items()) {
    std::cout << sampler << ": top-100 mean per batch";
    for (const auto& b : data["batches"]) std::cout << " " << b["top100_mean"].get<double>();
    std::cout << "\n";
  }
  std::cout << "BO batches to 95 % of the best: " << result["bo_batches_to_95"]
            << "\nseconds per selection: " << result["seconds_per_selection"] << "\n";
  return kExitOk;
}

int BenchEstimateCommand(bool json, int frames) {
  const EstimatorBenchmark bench = BenchEstimate(frames);
  if (json) {
    std::cout << nlohmann::json{{"benchmark", "estimate"},
                                {"fps", bench.fps},
                                {"frames", bench.frames},
                                {"width", 640},
                                {"height", 480},
                                {"mean_features", bench.mean_features},
                                {"mean_features_3d", bench.mean_features_3d},
                                {"final_type", bench.final_type},
                                {"final_probability", bench.final_probability},
                                {"friction_ms_per_frame_mean", bench.friction_ms_mean},
                                {"friction_ms_per_frame_max", bench.friction_ms_max},
                                {"wrist_samples", bench.wrist_samples}}
                     .dump()
              << "\n";
    return kExitOk;
  }
  std::cout << "estimator (features, rigid bodies, joints) on " << bench.frames
            << " frames of 640x480 RGB-D, one thread: " << bench.fps << " frames per second\n"
            << "  features per frame: " << bench.mean_features << " (" << bench.mean_features_3d
            << " with depth)\n  final belief: " << bench.final_type
            << " (p = " << bench.final_probability
            << ")\n  friction estimate per frame: " << bench.friction_ms_mean << " ms mean, "
            << bench.friction_ms_max << " ms at most (" << bench.wrist_samples
            << " wrist samples at 500 Hz)\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ipsim: a simulation testbed for interactive perception of articulated objects"};
  app.require_subcommand(1);

  std::string scenario_file;
  std::string out_dir;
  CLI::App* run = app.add_subcommand("run", "Simulate a scenario and write its run directory");
  run->add_option("scenario", scenario_file, "Scenario file (default: the built-in default)");
  run->add_option("--out", out_dir, "Run directory (default: runs/<scenario name>)");
  bool progress = false;
  run->add_flag("--progress", progress,
                "Progress on stderr per simulated second even when stderr is not a terminal");

  CLI::App* golden = app.add_subcommand("golden", "Check or rewrite golden files");
  golden->require_subcommand(1);
  std::vector<std::string> golden_files;
  CLI::App* update = golden->add_subcommand("update", "Rewrite golden files from new runs");
  update->add_option("scenarios", golden_files, "Scenario files (default: all shipped)");
  CLI::App* check = golden->add_subcommand("check", "Compare new runs with golden files");
  check->add_option("scenarios", golden_files, "Scenario files (default: all shipped)");

  CLI::App* bench = app.add_subcommand("bench", "Benchmarks");
  bench->require_subcommand(1);
  bool json = false;
  int repetitions = 5;
  CLI::App* bench_world =
      bench->add_subcommand("world", "Wall time per simulated second of the shipped mechanisms");
  bench_world->add_flag("--json", json, "Print one JSON object");
  bench_world->add_option("--repetitions", repetitions, "Runs per scenario (median reported)")
      ->check(CLI::PositiveNumber);

  int nominal_hooks = 20;
  int sampled_actions = 40;
  bool no_reference = false;
  int bench_threads = ipsim::common::DefaultThreadCount();
  CLI::App* bench_simulate = bench->add_subcommand(
      "simulate",
      "Wall time of the selector's simulate(a, o) (close + move in the hand-object world) on "
      "nominal hook grasps and sampler-like actions, against a tight reference");
  bench_simulate->add_flag("--json", json, "Print one JSON object");
  bench_simulate->add_option("--nominal", nominal_hooks, "Nominal hook grasps per object")
      ->check(CLI::NonNegativeNumber);
  bench_simulate->add_option("--sampled", sampled_actions, "Sampler-like actions per object")
      ->check(CLI::NonNegativeNumber);
  bench_simulate->add_flag("--no-reference", no_reference,
                           "Skip the reference integration (accuracy 1e-6) and its agreement");
  bench_simulate
      ->add_option("--threads", bench_threads,
                   "Threads for the reference integration (default: the cores)")
      ->check(CLI::PositiveNumber);
  std::string bench_integrator = ipsim::world::ToString(ipsim::app::SelectorIntegrator().type);
  bench_simulate->add_option("--integrator", bench_integrator,
                             "The selector's integrator: implicit-euler (default), or one of "
                             "the error-controlled ones at accuracy 1e-2 (cpodes, cvode, ...)");
  double bench_time_step = ipsim::app::SelectorIntegrator().max_step;
  bench_simulate->add_option("--time-step", bench_time_step, "implicit-euler's step, seconds")
      ->check(CLI::PositiveNumber);
  bool bench_progress = false;
  bench_simulate->add_flag("--progress", bench_progress,
                           "Progress on stderr even when it is not a terminal");

  int variation_count = 42;
  std::uint64_t variation_seed = 1;
  bool variation_progress = false;
  CLI::App* bench_variations = bench->add_subcommand(
      "variations",
      "The estimator on seeded variations of the shipped estimate scenarios (camera, resolution, "
      "object yaw and height, width, handle, hinge side, lighting) against their ground truth");
  bench_variations->add_flag("--json", json, "Print one JSON object");
  bench_variations
      ->add_option("--count", variation_count,
                   "Variations (cycling drawer, door, "
                   "two-joint cabinet)")
      ->check(CLI::PositiveNumber);
  bench_variations->add_option("--seed", variation_seed, "Seed of the variations");
  bench_variations->add_flag("--progress", variation_progress,
                             "Progress on stderr even when it is not a terminal");
  std::vector<int> variation_only;
  bench_variations
      ->add_option("--only", variation_only,
                   "Run only the variations of these indices (into the sample of --count)")
      ->delimiter(',')
      ->check(CLI::NonNegativeNumber);
  std::vector<std::string> variation_settings;
  bench_variations->add_option("--set", variation_settings,
                               "KEY=VALUE: a scenario setting for every variation, e.g. "
                               "estimator.features.motion_features=300 (repeatable)");
  std::string variation_dir;
  bench_variations->add_option("--write-scenarios", variation_dir,
                               "Write each variation's scenario to this folder "
                               "(variation_<i>.yaml, for ipsim estimate)");
  std::string variation_recordings;
  bench_variations->add_option(
      "--recordings", variation_recordings,
      "Keep each episode's frames in this folder and read them back on later runs, so that "
      "estimator changes compare on the same frames (delete it after a change of the world, "
      "robot or sensors)");

  int frames = 200;
  CLI::App* bench_render =
      bench->add_subcommand("render", "Offscreen RGB-D frames per second (OSMesa, one core)");
  bench_render->add_flag("--json", json, "Print one JSON object");
  bench_render->add_option("--frames", frames, "Frames to render")->check(CLI::PositiveNumber);

  int estimate_frames = 150;
  CLI::App* bench_estimate = bench->add_subcommand(
      "estimate", "Frames per second of the whole estimator on 640x480 RGB-D (one core)");
  bench_estimate->add_flag("--json", json, "Print one JSON object");
  bench_estimate->add_option("--frames", estimate_frames, "Frames to estimate")
      ->check(CLI::PositiveNumber);

  int select_seeds = 5, bench_select_models = 3, bench_select_batches = 10,
      bench_select_batch_size = 100, bench_select_threads = 2;
  bool bench_select_progress = false;
  CLI::App* bench_select = bench->add_subcommand(
      "select",
      "Fig. 6: the three samplers on the drawer over several seeds, and the time of a "
      "selection");
  bench_select->add_flag("--json", json, "Print one JSON object");
  bench_select->add_option("--seeds", select_seeds, "Seeds per sampler")
      ->check(CLI::PositiveNumber);
  bench_select->add_option("--models", bench_select_models, "N_model")->check(CLI::PositiveNumber);
  bench_select->add_option("--batches", bench_select_batches, "N_batches")
      ->check(CLI::PositiveNumber);
  bench_select->add_option("--batch-size", bench_select_batch_size, "N_batchsize")
      ->check(CLI::PositiveNumber);
  bench_select->add_option("--threads", bench_select_threads, "Simulation threads")
      ->check(CLI::PositiveNumber);
  bench_select->add_flag("--progress", bench_select_progress, "Progress on stderr");

  std::string estimate_input;
  std::string estimate_out;
  double estimate_rate = 25.0;
  CLI::App* estimate = app.add_subcommand(
      "estimate", "Estimate the articulated object from a recorded log or a live scenario");
  estimate->add_option("input", estimate_input, "Interaction log, or scenario file (.yaml)")
      ->required();
  estimate->add_option("--out", estimate_out,
                       "Output directory (default: runs/<scenario or log name>-estimate)");
  estimate->add_option("--rate", estimate_rate, "Frames per second to estimate (0: every frame)")
      ->check(CLI::NonNegativeNumber);
  std::string estimate_robot;
  estimate->add_option("--robot", estimate_robot,
                       "For a log: a scenario whose world.robot recorded it, to mask the arm "
                       "(overrides the robot the log's header names)");

  // `ipsim estimate-joint TRACK`: the joint-model level alone on a track file.
  std::string joint_track;
  EstimateJointOptions joint_options;
  double joint_sigma = 0.0;
  CLI::App* estimate_joint = app.add_subcommand(
      "estimate-joint", "Joint type and parameters of a moving part's track (prints JSON)");
  estimate_joint->add_option("track", joint_track, "Lines of 'x y z' or 'x y z qx qy qz qw'")
      ->required();
  estimate_joint->add_option("--sigma", joint_sigma,
                             "Position noise per coordinate in m (default: from the track)");
  estimate_joint->add_option("--period", joint_options.period, "Seconds between samples");

  std::string select_input, select_out, select_sampler = "bo";
  int select_models = 3, select_batches = 10, select_batch_size = 100, select_threads = 2;
  CLI::App* select = app.add_subcommand(
      "select", "Select the action that maximizes the expected joint motion (Algorithm 1)");
  select->add_option("input", select_input, "Scenario file (.yaml) with a robot demonstration")
      ->required();
  select->add_option("--sampler", select_sampler, "random, es or bo (default bo)");
  select->add_option("--out", select_out, "Output directory (default: runs/<scenario>-select)");
  select->add_option("--models", select_models, "N_model")->check(CLI::PositiveNumber);
  select->add_option("--batches", select_batches, "N_batches")->check(CLI::PositiveNumber);
  select->add_option("--batch-size", select_batch_size, "N_batchsize")->check(CLI::PositiveNumber);
  select->add_option("--threads", select_threads, "Simulation threads")->check(CLI::PositiveNumber);
  bool select_from_first = false;
  std::string select_stiction, select_kinetic;
  double select_time_step = 1e-3, select_mesh_cell = 0.008;
  select
      ->add_option("--time-step", select_time_step,
                   "Implicit-Euler step of simulate(a, o), seconds (default 0.001)")
      ->check(CLI::PositiveNumber);
  select
      ->add_option("--mesh-cell", select_mesh_cell,
                   "Grid cell the models' meshes are coarsened to, metres (default 0.008)")
      ->check(CLI::PositiveNumber);
  bool select_execute = false;
  select->add_flag("--execute", select_execute,
                   "Execute a* with the whole robot in the scenario's world and record its dq");
  select->add_flag("--from-first-observation", select_from_first,
                   "Act on the part put back where the estimator first saw it");
  select->add_option("--stiction", select_stiction,
                     "MEAN:STD replacing the belief's stiction of the joint (N or N m)");
  select->add_option("--kinetic", select_kinetic,
                     "MEAN:STD replacing the belief's kinetic friction of the joint");
  std::uint64_t select_seed = 0;
  select->add_option("--seed", select_seed,
                     "Seed of the selection's streams (default: the scenario's; the "
                     "demonstration keeps the scenario's seed, as `bench select` does)");

  std::string schema_docs_file;
  CLI::App* schema_docs = app.add_subcommand(
      "schema-docs", "Print the scenario key tables generated from the schema (Markdown)");
  schema_docs->add_option("--write", schema_docs_file,
                          "Replace the generated part of this file (docs/scenario-format.md)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run)
      return Run(scenario_file.empty() ? DefaultScenarioPath() : scenario_file, out_dir, progress);
    if (*update) return Golden(true, golden_files);
    if (*check) return Golden(false, golden_files);
    if (*bench_world) return BenchWorldCommand(json, repetitions);
    if (*bench_simulate)
      return BenchSimulateCommand(json, nominal_hooks, sampled_actions, !no_reference,
                                  bench_threads, bench_progress, bench_integrator, bench_time_step);
    if (*bench_render) return BenchRenderCommand(json, frames);
    if (*bench_variations)
      return BenchVariationsCommand(json, variation_count, variation_seed, variation_progress,
                                    variation_dir, variation_recordings, variation_settings,
                                    variation_only);
    if (*bench_estimate) return BenchEstimateCommand(json, estimate_frames);
    if (*bench_select)
      return BenchSelectCommand(json, select_seeds, bench_select_models, bench_select_batches,
                                bench_select_batch_size, bench_select_threads,
                                bench_select_progress);
    if (*estimate)
      return EstimateCommand(estimate_input, estimate_out, estimate_rate, estimate_robot);
    if (*select)
      return SelectCommand(
          select_input, select_out,
          SelectFlags{select_sampler, select_models, select_batches, select_batch_size,
                      select_threads, select_from_first, select_execute, select_stiction,
                      select_kinetic, select_time_step, select_mesh_cell, select_seed,
                      [select](const char* flag) { return select->count(flag) > 0; }});
    if (*schema_docs) return SchemaDocsCommand(schema_docs_file);
    if (*estimate_joint) {
      if (estimate_joint->count("--sigma")) joint_options.position_sigma = joint_sigma;
      return RunEstimateJoint(joint_track, joint_options, std::cout, std::cerr);
    }
  } catch (const ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const ipsim::sensors::LogFormatError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitFailure;
}
