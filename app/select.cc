#include "app/select.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

#include "app/csv.h"
#include "app/png_io.h"
#include "app/report.h"
#include "app/run.h"
#include "app/shape_picture.h"
#include "common/parallel_for.h"
#include "robot/action_executor.h"
#include "robot/sim_backend.h"
#include "robot/wrist_reach.h"
#include "world/contact_geometry.h"

namespace ipsim::app {
namespace fs = std::filesystem;

namespace {

constexpr double kEdgeBand = 0.025;  // Metres from two faces of a box: its edge.

}  // namespace

std::string GraspType(const world::ArticulatedObject& object, const std::vector<common::Pose>& X_WL,
                      const std::vector<world::HandObjectContact>& contacts) {
  // The most specific thing touched: a bar the fingers close round is held whatever else the
  // hand leans on; a front's edge over a face.
  const std::vector<std::string> priority{"handle", "edge", "surface", "environment"};
  size_t best = priority.size();
  for (const world::HandObjectContact& contact : contacts) {
    if (contact.object_link < 0 || contact.object_link >= static_cast<int>(object.links.size()) ||
        contact.object_link >= static_cast<int>(X_WL.size()))
      continue;
    const world::Link& link = object.links[contact.object_link];
    if (contact.object_shape < 0 || contact.object_shape >= static_cast<int>(link.shapes.size()))
      continue;
    const world::Shape& shape = link.shapes[contact.object_shape];
    std::string kind = "surface";
    if (std::holds_alternative<world::Cylinder>(shape.geometry)) {
      kind = "handle";
    } else if (const auto* box = std::get_if<world::Box>(&shape.geometry)) {
      const Eigen::Vector3d p_G =
          (X_WL[contact.object_link] * shape.X_LG).inverse() * contact.contact.p_W;
      int near_faces = 0;
      for (int i = 0; i < 3; ++i)
        if (std::abs(p_G[i]) > 0.5 * box->size[i] - kEdgeBand) ++near_faces;
      if (near_faces >= 2) kind = "edge";
    }
    if (contact.object_link == 0) kind = "environment";
    const size_t rank =
        static_cast<size_t>(std::find(priority.begin(), priority.end(), kind) - priority.begin());
    best = std::min(best, rank);
  }
  return best < priority.size() ? priority[best] : "none";
}

std::vector<std::string> GraspTypes(const world::ArticulatedObject& object,
                                    const world::SoftHandDescription& hand,
                                    const selector::Selection& selection,
                                    const robot::ActionTiming& timing,
                                    const world::SimulationSettings& settings, int threads) {
  const std::vector<common::Pose> X_WL = world::LinkPosesAtRest(object);
  world::SimulationSettings closing = settings;
  closing.integrator.type = world::IntegratorType::kImplicitEuler;
  std::vector<std::string> types(selection.actions.size());
  common::ParallelFor(static_cast<int>(types.size()), threads, [&](int k) {
    const world::ActionRollout rollout =
        robot::PlanRollout(selection.actions[k].action, selection.joint, 0, timing);
    std::vector<double> times;
    for (double t = timing.reach + 0.02; t <= rollout.closed_time + 0.25 * timing.move; t += 0.02)
      times.push_back(t);
    std::vector<world::HandObjectContact> touched;
    for (const auto& now : world::ContactsAlong(object, hand, rollout, closing, times))
      touched.insert(touched.end(), now.begin(), now.end());
    types[k] = GraspType(object, X_WL, touched);
  });
  return types;
}

selector::ArmReach ScenarioReach(const Scenario& scenario) {
  if (!scenario.robot_action)
    throw std::invalid_argument(scenario.name + ": select needs a scenario with world.robot");
  const RobotAction& task = *scenario.robot_action;
  selector::ArmReach reach{ScenarioArmKinematics(task), task.robot.X_WA, task.robot.X_FH,
                           task.robot.q0, task.execution.ik};
  reach.max_joint_jump = task.execution.max_joint_jump;
  reach.ik.max_restarts = 3;
  reach.ik.solutions_to_compare = 1;
  reach.ik.seed = common::DeriveSeed(scenario.seed, 0x5E1EC7ULL);
  reach.gains = robot::ArmGains(task.robot);
  reach.wrist = robot::FindWristReach(reach.arm);
  return reach;
}

SelectResult SelectOnEstimate(const Scenario& scenario, const EstimateResult& estimate,
                              const selector::SelectorOptions& options, std::uint64_t seed,
                              const std::function<void(const std::string&)>& progress) {
  SelectResult result;
  result.scenario = scenario.name;
  result.options = options;
  result.estimate = estimate;
  result.selection = selector::SelectAction(estimate.belief, ScenarioReach(scenario),
                                            scenario.robot_action->robot.hand, options,
                                            common::DeriveSeed(seed, 0x5E1EC7ULL + 1), progress);
  // The true object where the selection acts on it, for naming what each action grasps: where
  // the demonstration left it, or where it started.
  std::vector<double> q;
  for (const world::Joint& joint : scenario.object.joints) {
    double value = joint.q0;
    if (!options.from_first_observation && estimate.evaluation.is_object() &&
        estimate.evaluation.contains(joint.name))
      value = estimate.evaluation[joint.name].value("q_true", joint.q0);
    q.push_back(value);
  }
  world::ArticulatedObject truth = scenario.object;
  for (size_t j = 0; j < truth.joints.size(); ++j) truth.joints[j].q0 = q[j];
  result.grasp_types = GraspTypes(truth, scenario.robot_action->robot.hand, result.selection,
                                  options.timing, options.simulation, options.threads);
  result.q_true = q;
  return result;
}

std::optional<SelectedExecution> ExecuteSelected(const Scenario& scenario,
                                                 const SelectResult& result) {
  const selector::Selection& selection = result.selection;
  if (selection.best < 0 || !scenario.robot_action) return std::nullopt;
  const selector::EvaluatedAction& best = selection.actions[selection.best];
  const RobotAction& task = *scenario.robot_action;
  // The true object where the selection acted on it.
  world::ArticulatedObject object = scenario.object;
  for (size_t j = 0; j < object.joints.size() && j < result.q_true.size(); ++j)
    object.joints[j].q0 = result.q_true[j];
  // The true joint the belief stands for: the one whose world axis the believed one is nearest.
  int truth = -1;
  double alignment = -1.0;
  for (size_t j = 0; j < object.joints.size(); ++j) {
    if (object.joints[j].type != selection.joint.type) continue;
    const common::JointModel model = robot::GroundTruthJointModel(object, static_cast<int>(j));
    if (std::abs(model.axis_W.dot(selection.joint.axis_W)) > alignment) {
      alignment = std::abs(model.axis_W.dot(selection.joint.axis_W));
      truth = static_cast<int>(j);
    }
  }
  SelectedExecution execution;
  execution.predicted_delta_q = best.expected_delta_q;
  if (!result.options.from_first_observation) {
    // The scenario's robot starts at its initial configuration, which the part left open by the
    // demonstration may occupy.
    execution.status = "not_executed";
    execution.message =
        "a* acts on the part where the demonstration left it, but the scenario's robot starts "
        "from its initial configuration: select from the first observation to execute";
    return execution;
  }
  if (truth < 0) {
    execution.status = "failed";
    execution.message = "no joint of the true object has the believed type";
    return execution;
  }
  const common::JointModel true_joint = robot::GroundTruthJointModel(object, truth);
  const double move_sign = robot::MoveTarget(selection.joint) >= selection.joint.q ? 1.0 : -1.0;
  const double sign =
      move_sign * (true_joint.axis_W.dot(selection.joint.axis_W) >= 0.0 ? 1.0 : -1.0);

  // A hand stuck in the object must end as a failure, not as hours of tiny steps: a budget of
  // 20 times the steps the demonstration took per simulated second.
  world::SimulationSettings settings = scenario.simulation;
  settings.integrator.max_steps = std::min<long>(settings.integrator.max_steps, 2'000'000);
  // What the selector's own simulate says on the true object: tells the models' error from the
  // reduced world's. The rollout runs in the true joint's coordinates (the move's goal mapped
  // from the belief's), the hand held by the arm's impedance along the arm's path through the
  // action, as the selector's models had it.
  const selector::ArmReach reach = ScenarioReach(scenario);
  const double q_goal =
      true_joint.q + sign * std::abs(robot::MoveTarget(selection.joint) - selection.joint.q);
  const auto true_rollout = [&](const robot::Action& action, const selector::ReachCheck& path,
                                const robot::ActionTiming& timing) {
    world::ActionRollout rollout = robot::PlanRollout(action, selection.joint, truth, timing);
    rollout.q_goal = q_goal;
    selector::AttachArmImpedance(reach, path, result.options.reach_timing.reach - timing.reach,
                                 &rollout.command);
    return rollout;
  };
  const auto path_of = [&](const robot::Action& action) {
    return selector::CheckReach(
        reach, robot::PlanAction(action, selection.joint, result.options.reach_timing));
  };
  world::SimulationSettings reduced = result.options.simulation;
  reduced.duration = result.options.timing.Duration();
  {
    const selector::ReachCheck path = path_of(best.action);
    const world::ActionOutcome outcome = world::SimulateAction(
        object, task.robot.hand, true_rollout(best.action, path, result.options.timing), reduced,
        result.options.decision);
    execution.true_model_status = world::ToString(outcome.status);
    execution.true_model_delta_q = outcome.goal_delta_q;
    execution.true_model_message = outcome.message;
    // ... and with the reach from the pre-grasp pose that the robot makes and the models skip.
    robot::ActionTiming with_reach = result.options.reach_timing;
    with_reach.hold = 0.0;
    world::SimulationSettings reaching = reduced;
    reaching.duration = with_reach.Duration();
    const world::ActionOutcome reached =
        world::SimulateAction(object, task.robot.hand, true_rollout(best.action, path, with_reach),
                              reaching, result.options.decision);
    execution.true_model_with_reach_status = world::ToString(reached.status);
    execution.true_model_with_reach_delta_q = reached.goal_delta_q;
    // Recorded with CPodes: the fixed-step stepper only answers SimulateAction's question.
    world::SimulationSettings recorded = reaching;
    recorded.integrator.type = world::IntegratorType::kCpodes;
    recorded.integrator.accuracy = 1e-4;
    recorded.report_interval = 0.002;
    execution.true_model_series =
        world::SimulateHandOnObject(object, task.robot.hand,
                                    true_rollout(best.action, path, with_reach).command, recorded)
            .series;
  }
  // The models' best actions on the true object: how far the models' ranking holds.
  std::vector<int> ranked;
  for (size_t i = 0; i < selection.actions.size(); ++i)
    if (selection.actions[i].feasibility != selector::Feasibility::kDropped &&
        selection.actions[i].expected_delta_q > 0.0)
      ranked.push_back(static_cast<int>(i));
  std::stable_sort(ranked.begin(), ranked.end(), [&](int a, int b) {
    return selection.actions[a].expected_delta_q > selection.actions[b].expected_delta_q;
  });
  if (ranked.size() > kTopOnTrueObject) ranked.resize(kTopOnTrueObject);
  std::vector<world::ActionRollout> top_rollouts;
  for (int i : ranked)
    top_rollouts.push_back(true_rollout(
        selection.actions[i].action, path_of(selection.actions[i].action), result.options.timing));
  const std::vector<world::ActionOutcome> top_outcomes =
      world::SimulateActions(object, task.robot.hand, top_rollouts, reduced,
                             result.options.decision, result.options.threads);
  for (size_t r = 0; r < ranked.size(); ++r)
    execution.top_on_true_model.push_back({ranked[r], world::ToString(top_outcomes[r].status),
                                           top_outcomes[r].goal_delta_q, top_outcomes[r].message});
  robot::SimBackend backend(object, task.robot, settings);
  const robot::ArmKinematics arm = ScenarioArmKinematics(task);
  const world::HandCommand plan =
      robot::PlanAction(best.action, selection.joint, result.options.reach_timing);
  execution.q_start = backend.ObjectJointQ(truth);
  std::vector<std::vector<double>> truth_rows;
  const robot::ExecutionResult executed = robot::ExecuteAction(
      backend, arm, task.robot.X_WA, task.robot.X_FH, plan, task.execution, [&](double) {
        std::vector<double> row;
        backend.SampleObject(&row);
        const Eigen::Vector3d p = backend.HandPose().p;
        row.insert(row.end(), {p.x(), p.y(), p.z()});
        truth_rows.push_back(std::move(row));
      });
  execution.series = executed.series;
  std::vector<std::string> columns = backend.ObjectColumns();
  columns.insert(columns.end(), {"hand_x", "hand_y", "hand_z"});
  execution.series.columns.insert(execution.series.columns.end(), columns.begin(), columns.end());
  for (size_t r = 0; r < execution.series.rows.size(); ++r) {
    if (r < truth_rows.size())
      execution.series.rows[r].insert(execution.series.rows[r].end(), truth_rows[r].begin(),
                                      truth_rows[r].end());
    else
      execution.series.rows[r].resize(execution.series.columns.size(), 0.0);
  }
  execution.status = robot::ToString(executed.status);
  execution.message = executed.message;
  execution.q_end = backend.ObjectJointQ(truth);
  execution.achieved_delta_q = sign * (execution.q_end - execution.q_start);
  return execution;
}

SelectResult SelectFromScenario(const Scenario& scenario, const selector::SelectorOptions& options,
                                const std::function<void(const std::string&)>& progress,
                                std::optional<std::uint64_t> selection_seed) {
  if (!scenario.robot_action)
    throw std::invalid_argument(scenario.name + ": select needs a scenario with world.robot");
  if (progress) progress("estimating from the demonstration of " + scenario.name);
  const EstimateResult estimate = EstimateFromScenario(scenario, EstimateOptions{});
  if (estimate.episode_status == "infeasible")
    throw std::invalid_argument(scenario.name +
                                ": the demonstration is infeasible: " + estimate.episode_message);
  return SelectOnEstimate(scenario, estimate, options, selection_seed.value_or(scenario.seed),
                          progress);
}

selector::SelectorOptions SelectorOptionsFrom(const SelectSettings& settings) {
  selector::SelectorOptions options;
  options.sampler = settings.sampler;
  options.models = settings.models;
  options.batches = settings.batches;
  options.batch_size = settings.batch_size;
  options.simulation.integrator.max_step = settings.time_step;
  options.mesh_cell = settings.mesh_cell;
  options.from_first_observation = settings.from_first_observation;
  const auto gaussian = [](const FrictionPrior& prior) {
    estimator::FrictionGaussian g;
    g.mean = prior.mean;
    g.std = prior.std;
    g.measured = true;
    return g;
  };
  if (settings.stiction) options.stiction = gaussian(*settings.stiction);
  if (settings.kinetic) options.kinetic = gaussian(*settings.kinetic);
  return options;
}

nlohmann::json SelectionDigest(const SelectResult& result,
                               const std::optional<SelectedExecution>& execution) {
  nlohmann::json digest = SelectionJson(result, execution);
  // Wall times differ from run to run; the digest is compared with goldens.
  for (nlohmann::json& batch : digest["batches"])
    for (const char* key : {"seconds", "propose_seconds", "constrain_seconds", "simulate_seconds"})
      batch.erase(key);
  return digest;
}

nlohmann::json SelectionJson(const SelectResult& result,
                             const std::optional<SelectedExecution>& execution) {
  const selector::Selection& s = result.selection;
  nlohmann::json json;
  json["scenario"] = result.scenario;
  json["sampler"] = selector::ToString(result.options.sampler);
  json["models"] = result.options.models;
  json["batches_planned"] = result.options.batches;
  json["batch_size"] = result.options.batch_size;
  json["model_joint_types"] = s.model_joint_types;
  json["message"] = s.message;
  json["joint"] = {{"type", common::ToString(s.joint.type)},
                   {"axis_W", {s.joint.axis_W.x(), s.joint.axis_W.y(), s.joint.axis_W.z()}},
                   {"point_W", {s.joint.point_W.x(), s.joint.point_W.y(), s.joint.point_W.z()}},
                   {"q", s.joint.q},
                   {"move_target", robot::MoveTarget(s.joint)}};
  int feasible = 0, repaired = 0, dropped = 0;
  for (const selector::EvaluatedAction& a : s.actions) {
    feasible += a.feasibility == selector::Feasibility::kFeasible;
    repaired += a.feasibility == selector::Feasibility::kRepaired;
    dropped += a.feasibility == selector::Feasibility::kDropped;
  }
  json["feasible"] = feasible;
  json["repaired"] = repaired;
  json["dropped"] = dropped;
  nlohmann::json batches = nlohmann::json::array();
  for (const selector::BatchSummary& b : s.batches)
    batches.push_back({{"best", b.best},
                       {"top100_mean", b.top100_mean},
                       {"tenth_best", b.tenth_best},
                       {"feasible", b.feasible},
                       {"repaired", b.repaired},
                       {"dropped", b.dropped},
                       {"seconds", b.seconds},
                       {"propose_seconds", b.propose_seconds},
                       {"constrain_seconds", b.constrain_seconds},
                       {"simulate_seconds", b.simulate_seconds}});
  json["batches"] = batches;
  if (s.best >= 0) {
    const selector::EvaluatedAction& a = s.actions[s.best];
    const common::Pose& X = a.action.X_WG;
    const Eigen::Quaterniond quaternion(X.R);
    json["best"] = {
        {"index", s.best},
        {"batch", a.batch},
        {"index_in_batch", a.index},
        {"expected_delta_q", a.expected_delta_q},
        {"delta_q_std", a.delta_q_std},
        {"delta_q", a.delta_q},
        {"feasibility", selector::ToString(a.feasibility)},
        {"grasp_type", result.grasp_types.at(s.best)},
        {"grasp_point_W", {a.surface.p_W.x(), a.surface.p_W.y(), a.surface.p_W.z()}},
        {"X_WG",
         {{"xyz", {X.p.x(), X.p.y(), X.p.z()}},
          {"quaternion_wxyz", {quaternion.w(), quaternion.x(), quaternion.y(), quaternion.z()}}}},
        {"approach_W", {a.action.approach_W.x(), a.action.approach_W.y(), a.action.approach_W.z()}},
        {"parameters", std::vector<double>(a.x.data(), a.x.data() + a.x.size())}};
    json["grasp_type"] = result.grasp_types.at(s.best);
  } else {
    json["best"] = nullptr;
    json["grasp_type"] = "none";
  }
  // The best 100 by expected Δq (earlier first on ties), and how many of them grasp an edge.
  std::vector<size_t> order(s.actions.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return s.actions[a].expected_delta_q > s.actions[b].expected_delta_q;
  });
  int edges = 0;
  std::map<std::string, int> top_types;
  for (size_t i = 0; i < std::min<size_t>(100, order.size()); ++i) {
    ++top_types[result.grasp_types.at(order[i])];
    edges += result.grasp_types.at(order[i]) == "edge";
  }
  json["edge_grasps_in_top100"] = edges;
  json["grasp_types_in_top100"] = top_types;
  json["from_first_observation"] = result.options.from_first_observation;
  if (execution) {
    nlohmann::json top = nlohmann::json::array();
    int held = 0;
    for (const SelectedExecution::TrueModelOutcome& outcome : execution->top_on_true_model) {
      const selector::EvaluatedAction& a = s.actions.at(outcome.action);
      top.push_back({{"index", outcome.action},
                     {"grasp_type", result.grasp_types.at(outcome.action)},
                     {"expected_delta_q", a.expected_delta_q},
                     {"true_model_status", outcome.status},
                     {"true_model_delta_q", outcome.delta_q}});
      if (!outcome.message.empty()) top.back()["true_model_message"] = outcome.message;
      held += outcome.delta_q >= 0.8 * a.expected_delta_q;
    }
    json["top_on_true_model"] = top;
    json["top_on_true_model_held"] = held;
    json["execution"] = {
        {"status", execution->status},
        {"message", execution->message},
        {"predicted_delta_q", execution->predicted_delta_q},
        {"achieved_delta_q", execution->achieved_delta_q},
        {"achieved_fraction", execution->predicted_delta_q != 0.0
                                  ? execution->achieved_delta_q / execution->predicted_delta_q
                                  : 0.0},
        {"true_model_status", execution->true_model_status},
        {"true_model_delta_q", execution->true_model_delta_q},
        {"true_model_message", execution->true_model_message},
        {"true_model_with_reach_status", execution->true_model_with_reach_status},
        {"true_model_with_reach_delta_q", execution->true_model_with_reach_delta_q},
        {"q_start", execution->q_start},
        {"q_end", execution->q_end}};
  }
  return json;
}

namespace {

/// Marks a* on an RGB picture from `camera`: a ring around the grasp point and a line 10 cm back
/// along the approach, in red.
void MarkGrasp(const common::CameraCalibration& camera, const Eigen::Vector3d& p_W,
               const Eigen::Vector3d& approach_W, common::RgbdFrame* picture) {
  const common::Pose X_CW = camera.X_WC.inverse();
  auto paint = [&](const Eigen::Vector3d& q_W) {
    const Eigen::Vector3d q_C = X_CW * q_W;
    if (!(q_C.z() > 0.0)) return std::optional<Eigen::Vector2d>();
    return std::optional<Eigen::Vector2d>(camera.intrinsics.Project(q_C));
  };
  auto set = [&](int u, int v) {
    if (u < 0 || v < 0 || u >= picture->width || v >= picture->height) return;
    const size_t k = 3 * (static_cast<size_t>(v) * picture->width + u);
    picture->rgb[k] = 255;
    picture->rgb[k + 1] = 0;
    picture->rgb[k + 2] = 0;
  };
  const std::optional<Eigen::Vector2d> centre = paint(p_W);
  const std::optional<Eigen::Vector2d> back = paint(p_W - 0.1 * approach_W.normalized());
  if (!centre) return;
  for (int a = 0; a < 360; ++a)
    for (double r : {6.0, 7.0, 8.0})
      set(static_cast<int>(std::lround(centre->x() + r * std::cos(a * M_PI / 180.0))),
          static_cast<int>(std::lround(centre->y() + r * std::sin(a * M_PI / 180.0))));
  if (!back) return;
  for (int i = 0; i <= 200; ++i) {
    const Eigen::Vector2d p = *centre + (*back - *centre) * (i / 200.0);
    for (int du = -1; du <= 1; ++du)
      set(static_cast<int>(std::lround(p.x())) + du, static_cast<int>(std::lround(p.y())));
  }
}

/// report.html: the selection's summary, its batches (the paper's Fig. 6 for this one
/// selection), and a* marked on the camera's last frame and on the meshes.
void WriteSelectionReport(const SelectResult& result, const nlohmann::json& summary,
                          const fs::path& dir) {
  ReportInput report;
  report.title =
      result.scenario + ": action selection (" + selector::ToString(result.options.sampler) + ")";
  report.summary = &summary;
  XyFigure batches;
  batches.title =
      "Expected joint motion per batch (paper, Fig. 6): best, mean of the best 100, "
      "10th best, over every action so far";
  batches.x_label = "batch";
  batches.y_label = "expected dq [m or rad]";
  batches.series.columns = {"batch", "best", "top100_mean", "tenth_best"};
  for (size_t b = 0; b < result.selection.batches.size(); ++b) {
    const selector::BatchSummary& s = result.selection.batches[b];
    batches.series.rows.push_back(
        {static_cast<double>(b + 1), s.best, s.top100_mean, s.tenth_best});
  }
  if (!batches.series.rows.empty()) report.xy_figures.push_back(std::move(batches));
  const EstimateResult& estimate = result.estimate;
  if (estimate.camera && result.selection.best >= 0) {
    const selector::EvaluatedAction& best = result.selection.actions[result.selection.best];
    if (!result.options.from_first_observation && !estimate.last_frame.rgb.empty()) {
      common::RgbdFrame frame = estimate.last_frame;
      MarkGrasp(*estimate.camera, best.surface.p_W, best.action.approach_W, &frame);
      WriteRgbPng((dir / "best_on_camera.png").string(), frame.width, frame.height, frame.rgb);
      report.images.push_back(
          {"a* on the camera's last frame", (dir / "best_on_camera.png").string()});
    }
    // The meshes where the selection acted on them: the moving part put back, if it was.
    std::vector<estimator::BodyShape> shapes = estimate.belief.shapes;
    if (result.options.from_first_observation && !estimate.belief.joints.empty()) {
      const estimator::JointBelief& joint = estimate.belief.joints.front();
      if (const auto model = estimator::MostProbableJointModel(joint)) {
        const common::Pose X_shift = common::JointMotion(*model, -model->q);
        for (estimator::BodyShape& shape : shapes)
          if (shape.body == joint.child_body)
            for (Eigen::Vector3d& v : shape.mesh_W.vertices) v = X_shift * v;
      }
    }
    bool any_mesh = false;
    for (const estimator::BodyShape& shape : shapes) any_mesh |= !shape.mesh_W.triangles.empty();
    if (any_mesh) {
      common::RgbdFrame picture = RenderShapes(*estimate.camera, shapes);
      MarkGrasp(*estimate.camera, best.surface.p_W, best.action.approach_W, &picture);
      WriteRgbPng((dir / "best_on_meshes.png").string(), picture.width, picture.height,
                  picture.rgb);
      report.images.push_back({"a* on the reconstructed meshes, where the selection acted on them",
                               (dir / "best_on_meshes.png").string()});
    }
  }
  WriteReport((dir / "report.html").string(), report);
}

}  // namespace

void WriteSelection(const SelectResult& result, const std::string& out_dir,
                    const std::optional<SelectedExecution>& execution) {
  const fs::path dir(out_dir);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const nlohmann::json summary = SelectionJson(result, execution);
  {
    std::ofstream out(dir / "selection.json");
    out << summary.dump(2) << "\n";
    if (!out) throw std::runtime_error("cannot write " + (dir / "selection.json").string());
  }
  WriteSelectionReport(result, summary, dir);
  if (execution && !execution->series.columns.empty())
    WriteCsv((dir / "execution.csv").string(), execution->series);
  if (execution && !execution->true_model_series.columns.empty())
    WriteCsv((dir / "true_model.csv").string(), execution->true_model_series);
  std::ofstream csv(dir / "actions.csv");
  csv << "batch,index,feasibility,reason,grasp_type,x0,x1,x2,x3,x4,x5,px,py,pz,expected_delta_q,"
         "delta_q_std";
  for (size_t m = 0; m < result.selection.model_joint_types.size(); ++m)
    csv << ",delta_q_model_" << m << ",status_model_" << m;
  csv << "\n";
  csv.precision(17);
  for (size_t i = 0; i < result.selection.actions.size(); ++i) {
    const selector::EvaluatedAction& a = result.selection.actions[i];
    std::string reason = a.reason;
    for (char& c : reason)
      if (c == ',' || c == '"' || c == '\n') c = ';';
    csv << a.batch << "," << a.index << "," << selector::ToString(a.feasibility) << "," << reason
        << "," << result.grasp_types.at(i);
    for (int k = 0; k < selector::kActionDimension; ++k) csv << "," << a.x[k];
    csv << "," << a.surface.p_W.x() << "," << a.surface.p_W.y() << "," << a.surface.p_W.z() << ","
        << a.expected_delta_q << "," << a.delta_q_std;
    for (size_t m = 0; m < a.delta_q.size(); ++m)
      csv << "," << a.delta_q[m] << ","
          << (a.outcomes[m] ? world::ToString(a.outcomes[m]->status) : "not_simulated");
    csv << "\n";
  }
  if (!csv) throw std::runtime_error("cannot write " + (dir / "actions.csv").string());
}

}  // namespace ipsim::app
