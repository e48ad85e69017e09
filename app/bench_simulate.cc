#include "app/bench_simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <Eigen/Geometry>

#include "app/bench.h"
#include "app/run.h"
#include "app/scenario.h"
#include "common/random.h"
#include "robot/action.h"

namespace ipsim::app {
namespace {

/// Where a shipped object offers itself to the hand (world frame, closed): its bar handle, the
/// free edge of its front, and the front face (x = front_x, facing -x towards the robot).
struct BenchObject {
  const char* name;
  Eigen::Vector3d p_W_bar;     ///< The handle bar's centre.
  Eigen::Vector3d bar_axis_W;  ///< Along the bar.
  double bar_half_length;
  Eigen::Vector3d p_W_edge;     ///< The middle of the front's free edge.
  Eigen::Vector3d edge_axis_W;  ///< Along that edge.
  double edge_half_length;
  double front_x;
  Eigen::Vector2d front_y, front_z;  ///< The front face's extent.
};

// The drawer's front (x = 0.98, 0.46 x 0.19 m) with its bar along y and its top edge; the door's
// leaf (x = 0.98, 0.48 x 0.76 m) with its vertical bar and its free vertical edge. See
// scenarios/drawer.yaml and scenarios/door.yaml.
const BenchObject kObjects[] = {
    {"drawer",
     {0.94, 0.0, 0.675},
     Eigen::Vector3d::UnitY(),
     0.07,
     {0.99, 0.0, 0.77},
     Eigen::Vector3d::UnitY(),
     0.2,
     0.98,
     {-0.23, 0.23},
     {0.58, 0.77}},
    {"door",
     {0.95, -0.17, 0.4},
     Eigen::Vector3d::UnitZ(),
     0.07,
     {0.99, -0.23, 0.4},
     Eigen::Vector3d::UnitZ(),
     0.3,
     0.98,
     {-0.23, 0.25},
     {0.02, 0.78}},
};

/// `v` turned by `angle` about a random axis perpendicular to it.
Eigen::Vector3d Tilt(const Eigen::Vector3d& v, double angle, common::SplitMix64& rng) {
  const Eigen::Vector3d any =
      std::abs(v.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d a = v.cross(any).normalized();
  const Eigen::Vector3d b = v.cross(a);
  const double phi = rng.Uniform(0.0, 2.0 * M_PI);
  const Eigen::Vector3d axis = std::cos(phi) * a + std::sin(phi) * b;
  return Eigen::AngleAxisd(angle, axis) * v;
}

constexpr double kDegree = M_PI / 180.0;

/// The bench's actions on `object`: `nominal` hook grasps of the handle (5 heights in the hand
/// by as many positions along the handle as needed), then `sampled` actions drawn from a stream
/// fixed per object.
std::vector<robot::Action> ActionsOn(const BenchObject& object, int nominal, int sampled,
                                     std::uint64_t seed) {
  std::vector<robot::Action> actions;
  const Eigen::Vector3d approach = Eigen::Vector3d::UnitX();  // Into the front.
  for (int a = 0; a < nominal; ++a) {
    const double height = 0.055 + 0.005 * (a % 5);
    const double along = -0.01 + 0.02 / 3.0 * ((a / 5) % 4);
    actions.push_back(robot::HookGrasp(object.p_W_bar + along * object.bar_axis_W,
                                       object.bar_axis_W, approach, 0.01, height));
  }
  common::SplitMix64 rng(seed);
  const Eigen::Vector3d across = object.bar_axis_W.cross(approach);  // In the front's plane.
  for (int a = 0; a < sampled; ++a) {
    const double kind = rng.Uniform01();
    if (kind < 0.6) {
      // Around the handle: off its centre, tilted, rolled, at any height in the hand.
      const Eigen::Vector3d p =
          object.p_W_bar + rng.Uniform(-1.3, 1.3) * object.bar_half_length * object.bar_axis_W +
          rng.Uniform(-0.04, 0.04) * across + rng.Uniform(-0.01, 0.01) * approach;
      const Eigen::Vector3d z = Tilt(approach, rng.Uniform(0.0, 35.0 * kDegree), rng);
      const Eigen::Vector3d x =
          Eigen::AngleAxisd(rng.Uniform(-40.0, 40.0) * kDegree, z) * object.bar_axis_W;
      actions.push_back(robot::HookGrasp(p, x, z, 0.01, rng.Uniform(0.045, 0.085)));
    } else if (kind < 0.8) {
      // An edge grasp: the fingers over the front's free edge.
      const Eigen::Vector3d p =
          object.p_W_edge + rng.Uniform(-1.0, 1.0) * object.edge_half_length * object.edge_axis_W;
      const Eigen::Vector3d z = Tilt(approach, rng.Uniform(0.0, 20.0 * kDegree), rng);
      const Eigen::Vector3d x =
          Eigen::AngleAxisd(rng.Uniform(-20.0, 20.0) * kDegree, z) * object.edge_axis_W;
      actions.push_back(robot::HookGrasp(p, x, z, 0.01, rng.Uniform(0.05, 0.08)));
    } else if (kind < 0.9) {
      // Beside the front, 5 to 15 cm off its edge: the hand closes on nothing.
      const double side = rng.Uniform01() < 0.5 ? -1.0 : 1.0;
      const double off = rng.Uniform(0.05, 0.15);
      const Eigen::Vector3d p(object.front_x - rng.Uniform(0.0, 0.03),
                              side > 0.0 ? object.front_y[1] + off : object.front_y[0] - off,
                              rng.Uniform(object.front_z[0], object.front_z[1]));
      const Eigen::Vector3d z = Tilt(approach, rng.Uniform(0.0, 35.0 * kDegree), rng);
      const Eigen::Vector3d x =
          Eigen::AngleAxisd(rng.Uniform(-40.0, 40.0) * kDegree, z) * object.bar_axis_W;
      actions.push_back(robot::HookGrasp(p, x, z, 0.01, rng.Uniform(0.045, 0.085)));
    } else {
      // Anywhere on the front, any roll: mostly pushes that slip or miss.
      const Eigen::Vector3d p(object.front_x, rng.Uniform(object.front_y[0], object.front_y[1]),
                              rng.Uniform(object.front_z[0], object.front_z[1]));
      const Eigen::Vector3d z = Tilt(approach, rng.Uniform(0.0, 35.0 * kDegree), rng);
      const Eigen::Vector3d x =
          Eigen::AngleAxisd(rng.Uniform(0.0, 180.0) * kDegree, z) * object.bar_axis_W;
      actions.push_back(robot::HookGrasp(p, x, z, 0.0, 0.065));
    }
  }
  return actions;
}

bool HeldToTheEnd(world::ActionStatus status) {
  return status == world::ActionStatus::kMoved || status == world::ActionStatus::kStuck;
}

bool SameOutcome(const world::ActionOutcome& a, const world::ActionOutcome& b) {
  return a.status == b.status && a.goal_delta_q == b.goal_delta_q && a.end_time == b.end_time &&
         a.realizations == b.realizations;
}

std::string Describe(const world::IntegratorSettings& integrator) {
  if (integrator.type == world::IntegratorType::kImplicitEuler)
    return std::string(world::ToString(integrator.type)) + " step " +
           nlohmann::json(integrator.max_step).dump() + " s";
  return std::string(world::ToString(integrator.type)) + " " +
         nlohmann::json(integrator.accuracy).dump();
}

}  // namespace

world::IntegratorSettings SelectorIntegrator() {
  world::IntegratorSettings selector;
  selector.type = world::IntegratorType::kImplicitEuler;
  selector.max_step = 1e-3;
  return selector;
}

std::vector<robot::Action> BenchActions(const std::string& object, int nominal, int sampled) {
  for (size_t k = 0; k < std::size(kObjects); ++k)
    if (object == kObjects[k].name)
      return ActionsOn(kObjects[k], nominal, sampled, common::DeriveSeed(20261216, k));
  throw std::invalid_argument("bench actions: no object '" + object + "'");
}

SimulateBenchmark BenchSimulate(int nominal_hooks, int sampled, bool reference, int threads,
                                const std::function<void(const std::string&)>& progress,
                                const world::IntegratorSettings& selector) {
  const auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  robot::ActionTiming timing;
  timing.reach = 0.0;  // The selector's reduced world starts at the grasp pose.
  timing.hold = 0.0;
  world::SimulationSettings settings;
  settings.duration = timing.Duration();
  settings.report_interval = 0.05;
  world::SimulationSettings reference_settings = settings;
  reference_settings.integrator.type = world::IntegratorType::kCpodes;
  reference_settings.integrator.accuracy = 1e-6;
  settings.integrator = selector;
  world::ActionDecisionOptions run_to_the_end;
  run_to_the_end.decide_early = false;
  const world::SoftHandDescription hand;

  SimulateBenchmark bench;
  bench.integrator = Describe(settings.integrator);
  bench.reference = reference ? Describe(reference_settings.integrator) : "none";
  double one_thread_seconds = 0.0, two_thread_seconds = 0.0;
  bench.threads_identical = true;
  for (const BenchObject& target : kObjects) {
    const world::ArticulatedObject object =
        LoadScenario(ShippedScenarioDir() + "/" + target.name + ".yaml").object;
    const common::JointModel belief = robot::GroundTruthJointModel(object, 0);
    std::vector<world::ActionRollout> rollouts;
    for (const robot::Action& action : BenchActions(target.name, nominal_hooks, sampled))
      rollouts.push_back(robot::PlanRollout(action, belief, 0, timing));

    ActionBenchmark result;
    result.object = target.name;
    result.actions = static_cast<int>(rollouts.size());
    result.nominal_hooks = nominal_hooks;
    result.simulated_seconds_per_action = settings.duration;
    for (const char* status : {"moved", "stuck", "slipped_off", "missed", "infeasible", "diverged"})
      result.outcomes[status] = 0;
    std::vector<world::ActionOutcome> outcomes;
    std::vector<double> wall_ms, steps, realizations, delta_q, simulated;
    for (const world::ActionRollout& rollout : rollouts) {
      const auto start = std::chrono::steady_clock::now();
      outcomes.push_back(world::SimulateAction(object, hand, rollout, settings));
      const auto stop = std::chrono::steady_clock::now();
      wall_ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
      const world::ActionOutcome& outcome = outcomes.back();
      steps.push_back(static_cast<double>(outcome.steps));
      realizations.push_back(static_cast<double>(outcome.realizations));
      delta_q.push_back(outcome.goal_delta_q);
      simulated.push_back(outcome.end_time);
      ++result.outcomes[world::ToString(outcome.status)];
      if (wall_ms.back() > 1000.0)
        say(std::string(target.name) + ": action " + std::to_string(outcomes.size() - 1) +
            " took " + std::to_string(wall_ms.back()) + " ms (" + world::ToString(outcome.status) +
            ", " + std::to_string(outcome.realizations) + " realizations)");
    }
    say(std::string(target.name) + ": " + std::to_string(outcomes.size()) +
        " actions simulated at the selector's settings");
    one_thread_seconds += std::accumulate(wall_ms.begin(), wall_ms.end(), 0.0) / 1000.0;
    const auto start = std::chrono::steady_clock::now();
    const std::vector<world::ActionOutcome> on_two =
        world::SimulateActions(object, hand, rollouts, settings, {}, 2);
    two_thread_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (size_t i = 0; i < outcomes.size(); ++i)
      bench.threads_identical = bench.threads_identical && SameOutcome(outcomes[i], on_two[i]);

    result.median_ms_per_action = Median(wall_ms);
    result.mean_ms_per_action =
        std::accumulate(wall_ms.begin(), wall_ms.end(), 0.0) / std::max<size_t>(1, wall_ms.size());
    result.max_ms_per_action = *std::max_element(wall_ms.begin(), wall_ms.end());
    result.mean_simulated_seconds = std::accumulate(simulated.begin(), simulated.end(), 0.0) /
                                    std::max<size_t>(1, simulated.size());
    result.median_steps = Median(steps);
    result.median_realizations = Median(realizations);
    result.median_goal_delta_q = Median(delta_q);
    for (size_t i = 0; i < outcomes.size(); ++i)
      result.per_action.push_back({world::ToString(outcomes[i].status), outcomes[i].goal_delta_q,
                                   wall_ms[i], outcomes[i].realizations, "", 0.0});

    if (reference) {
      say(std::string(target.name) + ": reference integration on " + std::to_string(threads) +
          " threads");
      const std::vector<world::ActionOutcome> truth = world::SimulateActions(
          object, hand, rollouts, reference_settings, run_to_the_end, threads);
      const bool revolute = object.joints[0].type == common::JointType::kRevolute;
      int agree = 0;
      for (size_t i = 0; i < outcomes.size(); ++i) {
        const double travel = std::abs(rollouts[i].q_goal - object.joints[0].q0);
        const double tolerance = std::max(revolute ? 0.01 : 0.001, 0.05 * travel);
        agree += outcomes[i].status == truth[i].status &&
                 std::abs(outcomes[i].goal_delta_q - truth[i].goal_delta_q) <= tolerance;
        result.hold_mismatches += HeldToTheEnd(outcomes[i].status) != HeldToTheEnd(truth[i].status);
        result.per_action[i].reference_status = world::ToString(truth[i].status);
        result.per_action[i].reference_goal_delta_q = truth[i].goal_delta_q;
      }
      result.reference_agreement = static_cast<double>(agree) / outcomes.size();
    }
    bench.objects.push_back(result);
  }
  bench.speedup_2_threads =
      two_thread_seconds > 0.0 ? one_thread_seconds / two_thread_seconds : 0.0;
  return bench;
}

nlohmann::json ToJson(const SimulateBenchmark& bench) {
  nlohmann::json objects = nlohmann::json::object();
  std::vector<double> medians;
  int actions = 0;
  for (const ActionBenchmark& object : bench.objects) {
    objects[object.object] = {{"median_ms_per_action", object.median_ms_per_action},
                              {"mean_ms_per_action", object.mean_ms_per_action},
                              {"max_ms_per_action", object.max_ms_per_action},
                              {"actions", object.actions},
                              {"nominal_hooks", object.nominal_hooks},
                              {"simulated_seconds_per_action", object.simulated_seconds_per_action},
                              {"mean_simulated_seconds", object.mean_simulated_seconds},
                              {"median_steps", object.median_steps},
                              {"median_realizations", object.median_realizations},
                              {"median_goal_delta_q", object.median_goal_delta_q},
                              {"outcomes", object.outcomes},
                              {"reference_agreement", object.reference_agreement},
                              {"hold_mismatches", object.hold_mismatches}};
    nlohmann::json actions_json = nlohmann::json::array();
    for (const ActionBenchmark::Action& action : object.per_action) {
      nlohmann::json entry = {{"status", action.status},
                              {"goal_delta_q", action.goal_delta_q},
                              {"ms", action.ms},
                              {"realizations", action.realizations}};
      if (!action.reference_status.empty()) {
        entry["reference_status"] = action.reference_status;
        entry["reference_goal_delta_q"] = action.reference_goal_delta_q;
      }
      actions_json.push_back(entry);
    }
    objects[object.object]["per_action"] = actions_json;
    medians.push_back(object.median_ms_per_action);
    actions += object.actions;
  }
  return {{"benchmark", "simulate"},
          {"median_ms_per_action", Median(medians)},
          {"actions", actions},
          {"integrator", bench.integrator},
          {"reference", bench.reference},
          {"speedup_2_threads", bench.speedup_2_threads},
          {"threads_identical", bench.threads_identical},
          {"objects", objects}};
}

}  // namespace ipsim::app
