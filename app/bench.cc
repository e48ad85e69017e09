#include "app/bench.h"

#include <algorithm>
#include <chrono>

#include "app/estimate.h"
#include "app/run.h"
#include "app/scenario.h"
#include "common/random.h"
#include "estimator/friction_estimator.h"
#include "robot/action.h"
#include "sensors/depth_noise.h"
#include "sensors/rgbd_renderer.h"
#include "sensors/room.h"
#include "sensors/scene_meshes.h"
#include "world/hand_object_simulation.h"

namespace ipsim::app {

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::vector<WorldBenchmark> BenchWorld(const std::vector<std::string>& scenario_files,
                                       int repetitions) {
  std::vector<WorldBenchmark> results;
  for (const std::string& file : scenario_files) {
    const Scenario scenario = LoadScenario(file);
    std::vector<double> wall_ms;
    WorldBenchmark bench;
    bench.scenario = scenario.name;
    bench.repetitions = repetitions;
    for (int r = 0; r < repetitions; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const world::SimulationResult result =
          world::Simulate(scenario.object, scenario.interactions, scenario.simulation);
      const auto stop = std::chrono::steady_clock::now();
      wall_ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
      bench.simulated_seconds = result.end_time;
      bench.steps = result.steps;
    }
    bench.median_wall_ms = Median(wall_ms);
    bench.ms_per_sim_second = bench.median_wall_ms / bench.simulated_seconds;
    results.push_back(bench);
  }
  return results;
}

nlohmann::json ToJson(const std::vector<WorldBenchmark>& results) {
  nlohmann::json scenarios = nlohmann::json::object();
  for (const WorldBenchmark& bench : results) {
    scenarios[bench.scenario] = {{"ms_per_sim_second", bench.ms_per_sim_second},
                                 {"median_wall_ms", bench.median_wall_ms},
                                 {"simulated_seconds", bench.simulated_seconds},
                                 {"repetitions", bench.repetitions},
                                 {"steps", bench.steps}};
  }
  return {{"benchmark", "world"}, {"scenarios", scenarios}};
}

RobotSceneRenderBenchmark BenchRenderRobotScene(int frames) {
  const Scenario scenario = LoadScenario(ShippedScenarioDir() + "/drawer_grasp.yaml");
  const auto fps = [&](bool noise) {
    robot::SimCamera camera = *scenario.camera;
    camera.noise.enabled = noise;
    const robot::SimBackend backend(scenario.object, scenario.robot_action->robot,
                                    scenario.simulation, camera);
    backend.GetRgbdFrame();  // llvmpipe compiles its shaders on the first draw.
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < frames; ++k) backend.GetRgbdFrame();
    const auto stop = std::chrono::steady_clock::now();
    return frames / std::chrono::duration<double>(stop - start).count();
  };
  return {fps(true), fps(false)};
}

EstimatorBenchmark BenchEstimate(int frames) {
  const Scenario scenario = LoadScenario(ShippedScenarioDir() + "/drawer_estimate.yaml");
  const world::ArticulatedObject& object = scenario.object;
  const robot::SimCamera& camera = *scenario.camera;
  const world::Joint& joint = object.joints.at(scenario.robot_action->joint_index);

  const sensors::ObjectRenderScene object_scene = sensors::MakeObjectRenderScene(object);
  const sensors::RoomScene room = sensors::MakeRoomScene();
  std::vector<sensors::RenderMesh> meshes = object_scene.meshes;
  meshes.insert(meshes.end(), room.meshes.begin(), room.meshes.end());
  sensors::RgbdRenderer renderer(camera.intrinsics);
  renderer.SetScene(meshes);
  const sensors::StructuredLightDepthNoise noise(camera.noise);

  // The frames of a drawer pulled out at 0.25 m/s, seen at 30 Hz; rendered before timing.
  constexpr double kRate = 30.0, kSpeed = 0.25;
  std::vector<common::RgbdFrame> stream;
  for (int k = 0; k < frames; ++k) {
    const double t = k / kRate;
    std::vector<double> q(object.joints.size(), 0.0);
    q[scenario.robot_action->joint_index] =
        std::min(joint.limits ? joint.limits->upper : 1.0, kSpeed * t);
    const std::vector<common::Pose> X_WL = world::LinkPoses(object, q);
    std::vector<common::Pose> X_WM = object_scene.MeshPoses(X_WL);
    X_WM.insert(X_WM.end(), room.X_WM.begin(), room.X_WM.end());
    common::RgbdFrame image = renderer.Render(camera.X_WC, X_WM);
    common::RgbdFrame frame;
    frame.time = t;
    frame.width = image.width;
    frame.height = image.height;
    frame.rgb = std::move(image.rgb);
    frame.depth_m = noise.Apply(std::move(image.depth_m), camera.intrinsics, k);
    stream.push_back(std::move(frame));
  }

  estimator::ArticulationEstimator estimator(
      common::CameraCalibration{camera.intrinsics, camera.X_WC});
  EstimatorBenchmark bench;
  bench.frames = frames;
  const auto start = std::chrono::steady_clock::now();
  for (const common::RgbdFrame& frame : stream) {
    const estimator::FrameEstimate estimate = estimator.ProcessFrame(frame);
    bench.mean_features += estimate.num_features;
    bench.mean_features_3d += estimate.num_features_3d;
  }
  const auto stop = std::chrono::steady_clock::now();
  bench.fps = frames / std::chrono::duration<double>(stop - start).count();
  bench.mean_features /= std::max(1, frames);
  bench.mean_features_3d /= std::max(1, frames);
  const estimator::Belief belief = estimator.CurrentBelief();
  bench.final_type =
      belief.joints.empty() ? "rigid" : common::ToString(belief.joints[0].most_probable);
  bench.final_probability =
      belief.joints.empty()
          ? 1.0
          : belief.joints[0].probabilities[static_cast<int>(belief.joints[0].most_probable)];

  // The friction estimate per frame: the hand on the drawer's handle, at rest and then pulling
  // it at kSpeed against 1 N, the wrist read at 500 Hz.
  const estimator::HandInertia hand =
      WristHand(scenario.robot_action->robot, scenario.simulation.gravity_W);
  estimator::FrictionEstimator friction(hand);
  friction.BeginInteraction();
  const common::Pose X_WJ = world::JointFrameInWorld(object, world::LinkPosesAtRest(object),
                                                     scenario.robot_action->joint_index);
  common::JointModel model;
  model.type = joint.type;
  model.axis_W = X_WJ.R * joint.axis_J;
  model.point_W = X_WJ.p;
  const Eigen::Vector3d p_W_handle = scenario.robot_action->action.X_WG.p;
  common::SplitMix64 rng(1);
  constexpr double kWristRate = 500.0;
  int sample = 0;
  for (int k = 0; k < frames; ++k) {
    for (; sample / kWristRate <= k / kRate; ++sample) {
      const double t = sample / kWristRate;
      const double pull_start = 0.5;  // The hand rests free first.
      const double q = std::max(0.0, kSpeed * (t - pull_start));
      estimator::WristSample s;
      s.time = t;
      s.X_WS.p = p_W_handle + q * model.axis_W;
      const Eigen::Vector3d reading_W =
          hand.mass_kg * hand.g_W + (q > 0.0 ? 1.0 : 0.0) * model.axis_W;
      s.wrench.force_S = reading_W;
      for (int i = 0; i < 3; ++i) s.wrench.force_S(i) += 0.05 * common::StandardNormal(rng);
      friction.Add(s);
    }
    const auto begin = std::chrono::steady_clock::now();
    friction.Estimate(model, 0.02, Eigen::Vector3d::Constant(0.005));
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
    bench.friction_ms_mean += ms / std::max(1, frames);
    bench.friction_ms_max = std::max(bench.friction_ms_max, ms);
  }
  bench.wrist_samples = sample;
  return bench;
}

}  // namespace ipsim::app
