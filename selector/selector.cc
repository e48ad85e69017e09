#include "selector/selector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "common/parallel_for.h"
#include "selector/hand_fit.h"
#include "world/contact_geometry.h"
#include "world/hand_clearance.h"
#include "world/mesh_simplification.h"

namespace ipsim::selector {
namespace {

// Stream ids under the selection's seed: models, batches and repairs never share a stream.
constexpr std::uint64_t kModelStreams = 0x100;
constexpr std::uint64_t kBatchStreams = 0x200;
constexpr std::uint64_t kRepairStreams = 0x300;

/// `object` with every in-memory mesh coarsened to `cell`, but the unseen space's boundary: it
/// lies on a grid of about a centimetre already, and its place is what keeps fingers out of
/// the gaps the camera never saw into.
void CoarsenMeshes(world::ArticulatedObject* object, double cell) {
  for (world::Link& link : object->links)
    for (world::Shape& shape : link.shapes)
      if (auto* mesh = std::get_if<world::Mesh>(&shape.geometry);
          mesh && mesh->data && mesh->file != estimator::kUnseenSpaceName)
        mesh->data =
            std::make_shared<const world::TriangleMesh>(world::ClusterVertices(*mesh->data, cell));
}

double Mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

}  // namespace

SelectorOptions::SelectorOptions() {
  timing.reach = 0.0;  // The reduced world starts at the grasp pose.
  timing.hold = 0.0;
  simulation.duration = timing.Duration();
  simulation.report_interval = 0.05;
  simulation.integrator.type = world::IntegratorType::kImplicitEuler;
  simulation.integrator.max_step = 1e-3;
}

const char* ToString(Feasibility feasibility) {
  switch (feasibility) {
    case Feasibility::kFeasible:
      return "feasible";
    case Feasibility::kRepaired:
      return "repaired";
    case Feasibility::kDropped:
      return "dropped";
  }
  return "unknown";
}

Selection SelectAction(const estimator::Belief& belief, const std::optional<ArmReach>& reach,
                       const world::SoftHandDescription& hand, const SelectorOptions& options,
                       std::uint64_t seed,
                       const std::function<void(const std::string&)>& progress) {
  Selection selection;
  if (belief.joints.empty()) {
    selection.message = "the belief has no joint to act on";
    return selection;
  }
  // The belief as the selection sees it: its first joint's friction replaced where asked.
  estimator::Belief acted_on = belief;
  estimator::JointBelief& joint_belief = acted_on.joints.front();
  if (options.stiction) joint_belief.stiction = *options.stiction;
  if (options.kinetic) joint_belief.kinetic = *options.kinetic;
  std::optional<common::JointModel> joint = estimator::MostProbableJointModel(joint_belief);
  if (!joint) {
    selection.message = "the belief's joint is most probably not movable";
    return selection;
  }
  // Put back to where it was first seen, the part (and its mesh) moves by -q along the joint.
  const double q_shift = options.from_first_observation ? -joint->q : 0.0;
  const common::Pose X_shift = common::JointMotion(*joint, q_shift);
  joint->q += q_shift;
  selection.joint = *joint;
  const estimator::BodyShape* child_shape = nullptr;
  for (const estimator::BodyShape& shape : belief.shapes)
    if (shape.body == joint_belief.child_body) child_shape = &shape;
  if (!child_shape || child_shape->mesh_W.triangles.empty()) {
    selection.message = "the moving link has no mesh to grasp";
    return selection;
  }
  world::TriangleMesh grasped = world::ClusterVertices(child_shape->mesh_W, options.mesh_cell);
  for (Eigen::Vector3d& v : grasped.vertices) v = X_shift * v;
  if (reach) {
    grasped = WithinReach(*reach, grasped,
                          std::hypot(options.space.height_in_hand, options.space.clearance));
    if (grasped.triangles.empty()) {
      selection.message = "the moving link lies beyond the arm's reach";
      return selection;
    }
  }
  // The models, and where each has the joint the moves drive.
  std::vector<world::ArticulatedObject> models;
  std::vector<int> goal_joint;
  for (int m = 0; m < options.models; ++m) {
    world::ArticulatedObject model =
        estimator::SampleObject(acted_on, common::DeriveSeed(seed, kModelStreams + m));
    CoarsenMeshes(&model, options.mesh_cell);
    world::PrepareContactMeshes(&model);
    int index = -1;
    std::string type = "disconnected";
    for (size_t j = 0; j < model.joints.size(); ++j)
      if (model.joints[j].name == estimator::SampledJointName(joint_belief)) {
        model.joints[j].q0 += q_shift;
        if (model.joints[j].limits)
          model.joints[j].limits =
              common::JointLimits{std::min(model.joints[j].limits->lower, model.joints[j].q0),
                                  std::max(model.joints[j].limits->upper, model.joints[j].q0)};
        type = common::ToString(model.joints[j].type);
        if (model.joints[j].type == common::JointType::kPrismatic ||
            model.joints[j].type == common::JointType::kRevolute)
          index = static_cast<int>(j);
      }
    selection.model_joint_types.push_back(type);
    models.push_back(std::move(model));
    goal_joint.push_back(index);
  }

  // Proposals only where the arm's wrist can be along the whole action: most uniform draws
  // elsewhere are out of reach.
  std::function<bool(const robot::Action&)> admissible;
  if (reach && reach->wrist)
    admissible = [&](const robot::Action& action) {
      return WristAdmits(*reach, robot::PlanAction(action, *joint, options.reach_timing));
    };
  const ActionSpace space(std::move(grasped), options.space, admissible);
  // The reduced world refuses an action whose open hand starts inside the object: one that does
  // in every model that can move is worth no simulation.
  std::vector<world::HandClearance> clearances;
  for (size_t m = 0; m < models.size(); ++m)
    if (goal_joint[m] >= 0) clearances.emplace_back(models[m], hand);
  HandFitOptions fit;
  fit.tolerance = options.decision.max_initial_penetration;

  SamplerOptions sampling = options.sampling;
  sampling.batches = options.batches;
  const std::unique_ptr<Sampler> sampler = MakeSampler(options.sampler, space, sampling);
  world::SimulationSettings settings = options.simulation;
  settings.duration = options.timing.Duration();
  History history;

  for (int b = 0; b < options.batches; ++b) {
    const auto start = std::chrono::steady_clock::now();
    const std::uint64_t batch_seed = common::DeriveSeed(seed, kBatchStreams + b);
    const std::vector<ActionVector> proposals =
        sampler->ProposeBatch(b, options.batch_size, history, batch_seed);
    const auto proposed = std::chrono::steady_clock::now();
    const int n = static_cast<int>(proposals.size());
    std::vector<EvaluatedAction> batch(n);
    std::vector<ReachCheck> paths(n);  // The arm's path through each kept action.

    // constrain(a): the open hand must fit at the grasp in some model and the arm must reach the
    // whole action; an action that fails moves to the nearest parameters found around it that
    // pass, or is dropped.
    common::ParallelFor(n, options.threads, [&](int k) {
      EvaluatedAction& a = batch[k];
      a.batch = b;
      a.index = k;
      a.proposed = proposals[k];
      a.x = proposals[k];
      auto reachable = [&](const ActionVector& x, std::string* reason) {
        if (!HandFits(space, clearances, x, fit.tolerance)) {
          if (reason) *reason = "the open hand starts inside every model at its grasp pose";
          return false;
        }
        if (!reach) return true;
        ReachCheck check =
            CheckReach(*reach, robot::PlanAction(space.ToAction(x), *joint, options.reach_timing));
        if (reason) *reason = check.reason;
        if (!check.feasible) return false;
        paths[k] = std::move(check);
        return true;
      };
      if (reachable(a.x, &a.reason)) return;
      // The hand out of the object first, turned about the grasp point; then the arm's reach
      // around where it fits.
      ActionVector around = a.x;
      if (const std::optional<ActionVector> fitted = FitHand(space, clearances, a.x, fit)) {
        std::string unreachable;
        if (reachable(*fitted, &unreachable)) {
          a.x = *fitted;
          a.feasibility = Feasibility::kRepaired;
          return;
        }
        // Where the repair fails, the turned hand's reason is the one that stands.
        a.reason = unreachable;
        around = *fitted;
      }
      const std::uint64_t repair_seed =
          common::DeriveSeed(common::DeriveSeed(seed, kRepairStreams + b), k);
      int draw = 0;
      for (double radius : {0.03, 0.06, 0.12}) {
        std::optional<ActionVector> nearest;
        for (int d = 0; d < options.repair_draws; ++d, ++draw) {
          common::SplitMix64 rng(common::DeriveSeed(repair_seed, draw));
          ActionVector trial = around;
          for (int i = 0; i < kActionDimension; ++i)
            trial[i] += radius * common::StandardNormal(rng) / std::sqrt(kActionDimension);
          trial = space.Project(trial);
          if (nearest && (trial - around).norm() >= (*nearest - around).norm()) continue;
          if (reachable(trial, nullptr)) nearest = trial;
        }
        if (nearest) {
          a.x = *nearest;
          a.feasibility = Feasibility::kRepaired;
          return;
        }
      }
      a.feasibility = Feasibility::kDropped;
    });

    const auto constrained = std::chrono::steady_clock::now();
    // simulate(a, o) on every model.
    for (EvaluatedAction& a : batch) {
      a.surface = space.Surface(a.x);
      a.action = space.ToAction(a.x, a.surface);
      a.outcomes.assign(models.size(), std::nullopt);
      a.delta_q.assign(models.size(), 0.0);
    }
    // Each kept action's plan, held by the arm along its path: the same for every model but
    // for the joint it drives.
    std::vector<world::ActionRollout> planned;
    std::vector<int> which;
    for (int k = 0; k < n; ++k) {
      if (batch[k].feasibility == Feasibility::kDropped) continue;
      planned.push_back(robot::PlanRollout(batch[k].action, *joint, 0, options.timing));
      if (reach)
        AttachArmImpedance(*reach, paths[k], options.reach_timing.reach - options.timing.reach,
                           &planned.back().command);
      which.push_back(k);
    }
    for (size_t m = 0; m < models.size(); ++m) {
      if (goal_joint[m] < 0) continue;  // This model's part does not move.
      std::vector<world::ActionRollout> rollouts = planned;
      for (world::ActionRollout& rollout : rollouts) rollout.goal_joint = goal_joint[m];
      const std::vector<world::ActionOutcome> outcomes = world::SimulateActions(
          models[m], hand, rollouts, settings, options.decision, options.threads);
      for (size_t r = 0; r < outcomes.size(); ++r) {
        EvaluatedAction& a = batch[which[r]];
        a.outcomes[m] = outcomes[r];
        if (a.reason.empty() && !outcomes[r].message.empty())
          a.reason = "model " + std::to_string(m) + ": " + outcomes[r].message;
        a.delta_q[m] = outcomes[r].status == world::ActionStatus::kDiverged ||
                               outcomes[r].status == world::ActionStatus::kInfeasible
                           ? 0.0
                           : outcomes[r].goal_delta_q;
      }
    }
    BatchSummary summary;
    const auto simulated = std::chrono::steady_clock::now();
    summary.propose_seconds = std::chrono::duration<double>(proposed - start).count();
    summary.constrain_seconds = std::chrono::duration<double>(constrained - proposed).count();
    summary.simulate_seconds = std::chrono::duration<double>(simulated - constrained).count();
    for (EvaluatedAction& a : batch) {
      a.expected_delta_q = a.feasibility == Feasibility::kDropped ? 0.0 : Mean(a.delta_q);
      double variance = 0.0;
      for (double dq : a.delta_q) variance += (dq - a.expected_delta_q) * (dq - a.expected_delta_q);
      a.delta_q_std = a.delta_q.size() > 1 ? std::sqrt(variance / (a.delta_q.size() - 1)) : 0.0;
      if (a.feasibility == Feasibility::kFeasible) ++summary.feasible;
      if (a.feasibility == Feasibility::kRepaired) ++summary.repaired;
      if (a.feasibility == Feasibility::kDropped) ++summary.dropped;
      history.x.push_back(a.x);
      history.value.push_back(a.expected_delta_q);
      selection.actions.push_back(std::move(a));
    }
    std::vector<double> sorted = history.value;
    std::sort(sorted.begin(), sorted.end(), std::greater<double>());
    summary.best = sorted.front();
    const size_t top = std::min<size_t>(100, sorted.size());
    summary.top100_mean = Mean(std::vector<double>(sorted.begin(), sorted.begin() + top));
    summary.tenth_best = sorted[std::min<size_t>(9, sorted.size() - 1)];
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    selection.batches.push_back(summary);
    if (progress) {
      std::ostringstream line;
      line << "batch " << b + 1 << "/" << options.batches << " (" << ToString(options.sampler)
           << "): best " << summary.best << ", 10th best " << summary.tenth_best
           << ", top-100 mean " << summary.top100_mean << "; " << summary.feasible << " feasible, "
           << summary.repaired << " repaired, " << summary.dropped << " dropped; "
           << summary.seconds << " s (propose " << summary.propose_seconds << ", constrain "
           << summary.constrain_seconds << ", simulate " << summary.simulate_seconds << ")";
      progress(line.str());
    }
  }
  for (size_t i = 0; i < selection.actions.size(); ++i) {
    const EvaluatedAction& a = selection.actions[i];
    if (a.feasibility == Feasibility::kDropped) continue;
    if (selection.best < 0 ||
        a.expected_delta_q > selection.actions[selection.best].expected_delta_q)
      selection.best = static_cast<int>(i);
  }
  if (selection.best >= 0 && !(selection.actions[selection.best].expected_delta_q > 0.0)) {
    selection.message = "no action moved the joint in any model";
    selection.best = -1;
  }
  return selection;
}

}  // namespace ipsim::selector
