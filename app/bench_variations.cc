#include "app/bench_variations.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>

#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>

#include "common/camera.h"

#include "app/estimate.h"
#include "app/recorded_episode_io.h"
#include "app/run.h"

namespace ipsim::app {
namespace {

constexpr double kDegree = M_PI / 180.0;
// What a joint's estimate must meet (VariationBenchmark::meets_targets_fraction).
constexpr double kTargetAxisErrorDeg = 2.0;
constexpr double kTargetPointErrorM = 0.01;
constexpr double kTargetQErrorFraction = 0.05;

/// Uniform in [lo, hi) from a 64-bit engine, the same on every standard library.
double Uniform(std::mt19937_64& random, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(random() >> 11) * 0x1.0p-53;
}

Eigen::Matrix3d RotationZ(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// Turns the whole scene (object, robot, grasp, scripted interactions) by `yaw` about the
/// vertical through the object's origin.
void TurnScene(Scenario* s, double yaw) {
  const Eigen::Vector3d pivot = s->object.X_WR.p;
  const common::Pose X_turn{RotationZ(yaw), pivot - RotationZ(yaw) * pivot};
  s->object.X_WR = X_turn * s->object.X_WR;
  if (s->robot_action) {
    s->robot_action->robot.X_WA = X_turn * s->robot_action->robot.X_WA;
    s->robot_action->action.X_WG = X_turn * s->robot_action->action.X_WG;
    s->robot_action->action.approach_W = X_turn.R * s->robot_action->action.approach_W;
  }
  for (world::Interaction& interaction : s->interactions) {
    if (auto* force = std::get_if<world::PointForce>(&interaction))
      force->direction_W = X_turn.R * force->direction_W;
    if (auto* spring = std::get_if<world::PulledSpring>(&interaction))
      for (Eigen::Vector3d& p : spring->p_WA) p = X_turn * p;
  }
}

/// Raises the object by `dz`, with the grasp and the scripted interactions on it; the robot's
/// base stays where it stands.
void Raise(Scenario* s, double dz) {
  const Eigen::Vector3d up(0.0, 0.0, dz);
  s->object.X_WR.p += up;
  if (s->robot_action) s->robot_action->action.X_WG.p += up;
  for (world::Interaction& interaction : s->interactions)
    if (auto* spring = std::get_if<world::PulledSpring>(&interaction))
      for (Eigen::Vector3d& p : spring->p_WA) p += up;
}

/// The grasp's pose in the frame of the object's root.
common::Pose GraspInObject(const Scenario& s) {
  return s.object.X_WR.inverse() * s.robot_action->action.X_WG;
}

/// Rescales the object across its front (its frames' y) by `width`, and every link's handle (its
/// cylinders) about their centroid by `handle`; the grasp follows the handle it holds.
void Rescale(Scenario* s, double width, double handle) {
  world::ArticulatedObject& object = s->object;
  // Where the grasp sits on its link at rest, before and after.
  std::optional<std::pair<int, Eigen::Vector3d>> grasp_on_link;
  const std::vector<common::Pose> X_WL_before = world::LinkPosesAtRest(object);
  if (s->robot_action) {
    const int child = object.FindLink(object.joints[s->robot_action->joint_index].child);
    grasp_on_link = {child, X_WL_before[child].inverse() * s->robot_action->action.X_WG.p};
  }
  std::vector<Eigen::Vector3d> handle_centroids(object.links.size(), Eigen::Vector3d::Zero());
  std::vector<std::vector<Eigen::Vector3d>> cylinders_before(object.links.size());
  for (size_t l = 0; l < object.links.size(); ++l) {
    world::Link& link = object.links[l];
    int cylinders = 0;
    for (const world::Shape& shape : link.shapes)
      if (std::holds_alternative<world::Cylinder>(shape.geometry)) {
        handle_centroids[l] += shape.X_LG.p;
        cylinders_before[l].push_back(shape.X_LG.p);
        ++cylinders;
      }
    if (cylinders > 0) handle_centroids[l] /= cylinders;
    const Eigen::Vector3d c = handle_centroids[l];
    const Eigen::Vector3d c_new(c.x(), width * c.y(), c.z());
    for (world::Shape& shape : link.shapes) {
      if (auto* box = std::get_if<world::Box>(&shape.geometry)) {
        // A box's extent along y of the link frame, whatever its rotation.
        const Eigen::Vector3d y_S = shape.X_LG.R.transpose().col(1).cwiseAbs();
        const int along =
            static_cast<int>(std::max_element(y_S.data(), y_S.data() + 3) - y_S.data());
        box->size[along] *= width;
        shape.X_LG.p.y() *= width;
      } else if (auto* cylinder = std::get_if<world::Cylinder>(&shape.geometry)) {
        cylinder->length *= handle;
        shape.X_LG.p = c_new + handle * (shape.X_LG.p - c);
      } else {
        throw std::invalid_argument("variation: a mesh shape cannot be rescaled");
      }
    }
    if (link.inertial.mass > 0.0)
      link.inertial = world::InertialFromShapes(link.inertial.mass, link.shapes);
  }
  for (world::Joint& joint : object.joints) joint.X_PJ.p.y() *= width;
  if (grasp_on_link) {
    // The hand moves rigidly with the cylinder it holds (the nearest).
    const auto& [link, p_L] = *grasp_on_link;
    const Eigen::Vector3d c = handle_centroids[link];
    const Eigen::Vector3d c_new(c.x(), width * c.y(), c.z());
    double nearest = std::numeric_limits<double>::infinity();
    Eigen::Vector3d shift = c_new - c;
    for (const Eigen::Vector3d& before : cylinders_before[link]) {
      if ((before - p_L).norm() >= nearest) continue;
      nearest = (before - p_L).norm();
      shift = c_new + handle * (before - c) - before;
    }
    s->robot_action->action.X_WG.p = world::LinkPosesAtRest(object)[link] * (p_L + shift);
  }
}

/// Mirrors the object in its root frame's x-z plane (a door hinged on the other side), with the
/// robot's base and the grasp.
void Mirror(Scenario* s) {
  const Eigen::Matrix3d M = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();
  const auto mirror_pose = [&](common::Pose X) {
    X.p = M * X.p;
    X.R = M * X.R * M;
    return X;
  };
  const common::Pose X_WR = s->object.X_WR;
  const auto mirror_world = [&](const common::Pose& X_W) {
    return X_WR * mirror_pose(X_WR.inverse() * X_W);
  };
  for (world::Link& link : s->object.links) {
    for (world::Shape& shape : link.shapes) shape.X_LG = mirror_pose(shape.X_LG);
    link.inertial.p_LoLcm_L = M * link.inertial.p_LoLcm_L;
    link.inertial.I_Lcm_L = M * link.inertial.I_Lcm_L * M;
  }
  for (world::Joint& joint : s->object.joints) {
    joint.X_PJ = mirror_pose(joint.X_PJ);
    // A rotation axis is a pseudo-vector: it turns the other way in the mirror, so that a
    // positive angle still opens the door outwards.
    joint.axis_J = joint.type == common::JointType::kRevolute ? Eigen::Vector3d(-(M * joint.axis_J))
                                                              : Eigen::Vector3d(M * joint.axis_J);
  }
  if (s->robot_action) {
    s->robot_action->robot.X_WA.p = mirror_world(s->robot_action->robot.X_WA).p;
    // The hand is chiral: mirror the approach (z) and the fingers (y), reverse x along the bar.
    common::Pose X_OG = GraspInObject(*s);
    const Eigen::Matrix3d R = X_OG.R;
    X_OG.p = M * X_OG.p;
    X_OG.R.col(2) = M * R.col(2);
    X_OG.R.col(1) = M * R.col(1);
    X_OG.R.col(0) = X_OG.R.col(1).cross(X_OG.R.col(2));
    s->robot_action->action.X_WG = X_WR * X_OG;
    s->robot_action->action.approach_W =
        X_WR.R * (M * (X_WR.R.transpose() * s->robot_action->action.approach_W));
  }
}

/// The part the camera watches, and the object's front normal (horizontal, out of the front).
void WatchedPart(const Scenario& s, Eigen::Vector3d* p_WT, Eigen::Vector3d* front_W) {
  if (s.robot_action) {
    *p_WT = s.robot_action->action.X_WG.p;
    *front_W = -s.robot_action->action.approach_W;
  } else {
    const std::vector<common::Pose> X_WL = world::LinkPosesAtRest(s.object);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const world::Interaction& interaction : s.interactions)
      sum += X_WL[s.object.FindLink(world::InteractionLink(interaction))] *
             world::InteractionPoint(interaction);
    *p_WT = s.interactions.empty()
                ? s.object.X_WR.p
                : Eigen::Vector3d(sum / static_cast<double>(s.interactions.size()));
    *front_W = -s.object.X_WR.R.col(0);  // The shipped objects' fronts face their -x.
  }
  front_W->z() = 0.0;
  front_W->normalize();
}

/// The robot base poses tried when the scenario's own cannot reach: shifted back, sideways and
/// both, by 10 cm.
std::vector<Eigen::Vector3d> BaseShifts(const Eigen::Vector3d& front_W) {
  const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(front_W);
  std::vector<Eigen::Vector3d> shifts{Eigen::Vector3d::Zero()};
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(0.1 * front_W), Eigen::Vector3d(0.1 * side),
                                   Eigen::Vector3d(-0.1 * side), Eigen::Vector3d(-0.1 * front_W)})
    shifts.push_back(d);
  return shifts;
}

/// A recording's file name: a hash of the resolved scenario without its estimator options (which
/// do not change what the camera sees), so that a change of anything else records anew.
std::string RecordingFileName(const Scenario& scenario) {
  Scenario key = scenario;
  key.source_file.clear();
  YAML::Node root = YAML::Load(ToResolvedYaml(key));
  root.remove("name");
  root.remove("estimator");
  std::uint64_t hash = 0xcbf29ce484222325ull;  // FNV-1a, 64 bits.
  for (const unsigned char c : YAML::Dump(root)) hash = (hash ^ c) * 0x100000001b3ull;
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.rec", static_cast<unsigned long long>(hash));
  return name;
}

double Number(const nlohmann::json& entry, const char* key) {
  return entry.contains(key) && entry[key].is_number() ? entry[key].get<double>() : 0.0;
}

/// The median of `sorted` (ascending, not empty): the mean of the middle two for an even count.
double MedianOfSorted(const std::vector<double>& sorted) {
  const size_t n = sorted.size();
  return n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
}

}  // namespace

std::vector<Variation> SampleVariations(int count, std::uint64_t seed) {
  static const char* const kBases[] = {"drawer_estimate", "door_estimate", "cabinet_demo"};
  std::mt19937_64 random(seed);
  std::vector<Variation> variations;
  for (int i = 0; i < count; ++i) {
    Variation v;
    v.base = kBases[i % 3];
    v.camera_distance = Uniform(random, 1.0, 2.5);
    v.camera_azimuth_deg = Uniform(random, -60.0, 60.0);
    v.camera_elevation_deg = Uniform(random, 10.0, 45.0);
    v.qvga = Uniform(random, 0.0, 1.0) < 0.3;
    v.object_yaw_deg = Uniform(random, -30.0, 30.0);
    const bool robot = v.base != "cabinet_demo";  // The URDF cabinet keeps its shapes.
    v.width_scale = robot ? Uniform(random, 0.65, 1.0) : 1.0;
    v.handle_scale = robot ? Uniform(random, 0.7, 1.3) : 1.0;
    v.hinge_mirrored = v.base == "door_estimate" && Uniform(random, 0.0, 1.0) < 0.5;
    v.object_raise_m = Uniform(random, 0.0, 0.25);
    v.light_ambient = Uniform(random, 0.15, 0.5);
    v.light_diffuse = Uniform(random, 0.35, 0.85);
    v.light_off_axis_deg = Uniform(random, 0.0, 60.0);
    v.light_turn_deg = Uniform(random, -180.0, 180.0);
    variations.push_back(v);
  }
  return variations;
}

Scenario ApplyVariation(const Scenario& base, const Variation& variation) {
  Scenario s = base;
  s.name = base.name + "_variation";
  if (variation.width_scale != 1.0 || variation.handle_scale != 1.0)
    Rescale(&s, variation.width_scale, variation.handle_scale);
  if (variation.hinge_mirrored) Mirror(&s);
  TurnScene(&s, variation.object_yaw_deg * kDegree);
  Raise(&s, variation.object_raise_m);
  if (!s.camera) throw std::invalid_argument(base.source_file + ": a variation needs world.camera");
  if (s.camera->room) {
    sensors::Lighting& light = s.camera->room->lighting;
    const double off = variation.light_off_axis_deg * kDegree;
    const double turn = variation.light_turn_deg * kDegree;
    light.direction_C = {std::sin(off) * std::cos(turn), std::sin(off) * std::sin(turn),
                         std::cos(off)};
    light.ambient = variation.light_ambient;
    light.diffuse = variation.light_diffuse;
  }
  Eigen::Vector3d p_WT, front_W;
  WatchedPart(s, &p_WT, &front_W);
  const double azimuth = variation.camera_azimuth_deg * kDegree;
  const double elevation = variation.camera_elevation_deg * kDegree;
  const Eigen::Vector3d direction = std::cos(elevation) * (RotationZ(azimuth) * front_W) +
                                    std::sin(elevation) * Eigen::Vector3d::UnitZ();
  s.camera->X_WC = common::LookAt(p_WT + variation.camera_distance * direction, p_WT);
  if (variation.qvga) {
    common::CameraIntrinsics& k = s.camera->intrinsics;
    k.width = 320;
    k.height = 240;
    k.fx = 262.5;
    k.fy = 262.5;
    k.cx = 159.5;
    k.cy = 119.5;
  }
  return s;
}

VariationBenchmark BenchVariations(const VariationBenchOptions& options) {
  if (!options.scenario_dir.empty()) std::filesystem::create_directories(options.scenario_dir);
  if (!options.recording_dir.empty()) std::filesystem::create_directories(options.recording_dir);
  VariationBenchmark bench;
  std::vector<double> axis_errors, coverages;
  int correct = 0, meeting = 0;
  const std::vector<Variation> variations = SampleVariations(options.count, options.seed);
  for (size_t i = 0; i < variations.size(); ++i) {
    if (!options.only.empty() && std::find(options.only.begin(), options.only.end(),
                                           static_cast<int>(i)) == options.only.end())
      continue;
    const Variation& variation = variations[i];
    const Scenario base = LoadScenario(ShippedScenarioDir() + "/" + variation.base + ".yaml");
    Scenario scenario = ApplyVariation(base, variation);
    if (options.adjust) options.adjust(&scenario);
    VariationOutcome outcome;
    outcome.index = static_cast<int>(i);
    outcome.variation = variation;
    Eigen::Vector3d p_WT, front_W;
    WatchedPart(scenario, &p_WT, &front_W);
    const common::Pose X_WA =
        scenario.robot_action ? scenario.robot_action->robot.X_WA : common::Pose{};
    RecordedEpisode recording;
    for (const Eigen::Vector3d& shift : BaseShifts(front_W)) {
      if (scenario.robot_action) scenario.robot_action->robot.X_WA.p = X_WA.p + shift;
      const std::filesystem::path file =
          options.recording_dir.empty()
              ? std::filesystem::path{}
              : std::filesystem::path(options.recording_dir) / RecordingFileName(scenario);
      std::optional<RecordedEpisode> kept;
      if (!file.empty()) kept = ReadRecordedEpisode(file);
      outcome.recorded = kept.has_value();
      if (kept) {
        recording = std::move(*kept);
      } else {
        recording = RecordScenario(scenario, EstimateOptions{});
        if (!file.empty()) WriteRecordedEpisode(file, recording);
      }
      if (recording.status != "infeasible" || !scenario.robot_action) break;
      ++outcome.base_moves;
    }
    const EstimateResult result = EstimateFromRecording(scenario, recording);
    if (!options.scenario_dir.empty()) {
      scenario.name = variation.base + "_variation_" + std::to_string(i);
      std::ofstream(options.scenario_dir + "/variation_" + std::to_string(i) + ".yaml")
          << ToResolvedYaml(scenario);
    }
    outcome.status = result.episode_status;
    outcome.evaluation = result.evaluation;
    if (outcome.status == "ok") {
      for (auto& [joint, entry] : outcome.evaluation.items()) {
        ++bench.scored;
        const int joint_index = scenario.object.FindJoint(joint);
        const std::string link =
            joint_index >= 0 ? scenario.object.joints[joint_index].child : std::string();
        const nlohmann::json* shape =
            result.link_evaluation.is_object() && result.link_evaluation.contains(link)
                ? &result.link_evaluation.at(link)
                : nullptr;
        if (shape && shape->contains("shape_mean_distance_m")) {
          entry["shape_mean_distance_m"] = shape->at("shape_mean_distance_m");
          entry["shape_coverage"] = shape->at("shape_coverage");
          coverages.push_back(Number(*shape, "shape_coverage"));
          bench.max_shape_mean_distance_m =
              std::max(bench.max_shape_mean_distance_m, Number(*shape, "shape_mean_distance_m"));
        } else {
          ++bench.shapes_missing;
        }
        correct += entry.value("type_correct", false) ? 1 : 0;
        // A joint's errors are those of its true type's hypothesis wherever that is identified,
        // also when another type is the most probable: a wrong type fails twice.
        if (entry.contains("axis_error_deg"))
          axis_errors.push_back(Number(entry, "axis_error_deg"));
        bench.max_point_error_m = std::max(bench.max_point_error_m, Number(entry, "point_error_m"));
        bench.max_q_error_fraction = std::max(
            bench.max_q_error_fraction, std::abs(Number(entry, "q_error_fraction_of_travel")));
        const bool meets =
            entry.value("type_correct", false) && entry.contains("axis_error_deg") &&
            Number(entry, "axis_error_deg") <= kTargetAxisErrorDeg &&
            Number(entry, "point_error_m") <= kTargetPointErrorM &&
            entry.contains("q_error_fraction_of_travel") &&
            std::abs(Number(entry, "q_error_fraction_of_travel")) <= kTargetQErrorFraction;
        entry["meets_targets"] = meets;
        meeting += meets ? 1 : 0;
      }
    }
    if (options.progress)
      options.progress("variation " + std::to_string(i) + " (" + variation.base +
                       "): " + outcome.status + " " + result.evaluation.dump());
    bench.outcomes.push_back(outcome);
  }
  bench.correct_fraction = bench.scored > 0 ? static_cast<double>(correct) / bench.scored : 0.0;
  bench.meets_targets_fraction =
      bench.scored > 0 ? static_cast<double>(meeting) / bench.scored : 0.0;
  if (!coverages.empty()) {
    std::sort(coverages.begin(), coverages.end());
    bench.median_shape_coverage = MedianOfSorted(coverages);
  }
  if (!axis_errors.empty()) {
    std::sort(axis_errors.begin(), axis_errors.end());
    bench.median_axis_error_deg = MedianOfSorted(axis_errors);
    bench.max_axis_error_deg = axis_errors.back();
  }
  return bench;
}

nlohmann::json ToJson(const VariationBenchmark& bench) {
  nlohmann::json variations = nlohmann::json::array();
  int infeasible = 0;
  for (const VariationOutcome& outcome : bench.outcomes) {
    const Variation& v = outcome.variation;
    infeasible += outcome.status == "infeasible";
    variations.push_back({{"index", outcome.index},
                          {"base", v.base},
                          {"camera_distance_m", v.camera_distance},
                          {"camera_azimuth_deg", v.camera_azimuth_deg},
                          {"camera_elevation_deg", v.camera_elevation_deg},
                          {"resolution", v.qvga ? "320x240" : "640x480"},
                          {"object_yaw_deg", v.object_yaw_deg},
                          {"width_scale", v.width_scale},
                          {"handle_scale", v.handle_scale},
                          {"hinge_mirrored", v.hinge_mirrored},
                          {"object_raise_m", v.object_raise_m},
                          {"light_ambient", v.light_ambient},
                          {"light_diffuse", v.light_diffuse},
                          {"light_off_axis_deg", v.light_off_axis_deg},
                          {"light_turn_deg", v.light_turn_deg},
                          {"status", outcome.status},
                          {"base_moves", outcome.base_moves},
                          {"evaluation", outcome.evaluation}});
  }
  return {{"benchmark", "variations"},
          {"count", bench.outcomes.size()},
          {"infeasible", infeasible},
          {"scored_joints", bench.scored},
          {"correct_fraction", bench.correct_fraction},
          {"median_axis_error_deg", bench.median_axis_error_deg},
          {"max_axis_error_deg", bench.max_axis_error_deg},
          {"max_point_error_m", bench.max_point_error_m},
          {"max_q_error_fraction", bench.max_q_error_fraction},
          {"meets_targets_fraction", bench.meets_targets_fraction},
          {"median_shape_coverage", bench.median_shape_coverage},
          {"max_shape_mean_distance_m", bench.max_shape_mean_distance_m},
          {"shapes_missing", bench.shapes_missing},
          {"variations", variations}};
}

std::string ToTable(const VariationBenchmark& bench) {
  std::string table;
  char line[400];
  std::snprintf(line, sizeof line,
                "%3s %-16s %-7s %5s %4s %4s %4s %5s %3s  %-12s %-9s %-9s %7s %8s %6s %6s %5s %s\n",
                "#", "base", "camera", "d_m", "az", "el", "yaw", "width", "mir", "joint", "true",
                "estimated", "axis_deg", "hinge_m", "q_%", "mesh_mm", "cover", "targets");
  table += line;
  auto format = [](const nlohmann::json& entry, const char* key, const char* format, double scale) {
    if (!entry.contains(key) || !entry[key].is_number()) return std::string("-");
    char text[32];
    std::snprintf(text, sizeof text, format, scale * entry[key].get<double>());
    return std::string(text);
  };
  for (const VariationOutcome& outcome : bench.outcomes) {
    const Variation& v = outcome.variation;
    char head[160];
    std::snprintf(head, sizeof head, "%3d %-16s %-7s %5.2f %+4.0f %4.0f %+4.0f %5.2f %3s",
                  outcome.index, v.base.c_str(), v.qvga ? "320x240" : "640x480", v.camera_distance,
                  v.camera_azimuth_deg, v.camera_elevation_deg, v.object_yaw_deg, v.width_scale,
                  v.hinge_mirrored ? "yes" : "no");
    if (outcome.status != "ok") {
      table += std::string(head) + "  " + outcome.status + "\n";
      continue;
    }
    for (const auto& [joint, entry] : outcome.evaluation.items()) {
      std::snprintf(line, sizeof line, "%s  %-12s %-9s %-9s %7s %8s %6s %6s %5s %s\n", head,
                    joint.c_str(), entry.value("true_type", "?").c_str(),
                    entry.value("type", "?").c_str(),
                    format(entry, "axis_error_deg", "%.2f", 1.0).c_str(),
                    format(entry, "point_error_m", "%.3f", 1.0).c_str(),
                    format(entry, "q_error_fraction_of_travel", "%.0f", 100.0).c_str(),
                    format(entry, "shape_mean_distance_m", "%.1f", 1000.0).c_str(),
                    format(entry, "shape_coverage", "%.2f", 1.0).c_str(),
                    entry.value("meets_targets", false) ? "met" : "missed");
      table += line;
    }
  }
  std::snprintf(
      line, sizeof line,
      "%zu variations, %d joints scored: correct type %.1f %%, axis error median %.2f deg, "
      "max %.2f deg; hinge line max %.3f m; q error max %.0f %% of travel; every target "
      "met by %.1f %% of joints; moving links' meshes: coverage median %.2f, mean distance "
      "max %.1f mm, %d without a mesh\n",
      bench.outcomes.size(), bench.scored, 100.0 * bench.correct_fraction,
      bench.median_axis_error_deg, bench.max_axis_error_deg, bench.max_point_error_m,
      100.0 * bench.max_q_error_fraction, 100.0 * bench.meets_targets_fraction,
      bench.median_shape_coverage, 1000.0 * bench.max_shape_mean_distance_m, bench.shapes_missing);
  table += line;
  return table;
}

}  // namespace ipsim::app
