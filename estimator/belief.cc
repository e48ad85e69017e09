#include "estimator/belief.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include <Eigen/Cholesky>

#include "estimator/lie.h"
#include "world/mesh_io.h"

namespace ipsim::estimator {

double Belief::Entropy() const {
  double entropy = 0.0;
  for (const JointBelief& joint : joints) entropy += joint.entropy + joint.friction_entropy;
  return entropy;
}

namespace {

/// A draw of N(0, covariance) in 2-D, through the lower Cholesky factor (robust to a
/// semi-definite covariance through the LDLT's pivoting).
Eigen::Vector2d Draw2(const Eigen::Matrix2d& covariance, common::SplitMix64& rng) {
  const Eigen::Vector2d z(common::StandardNormal(rng), common::StandardNormal(rng));
  const Eigen::LDLT<Eigen::Matrix2d> ldlt(covariance);
  const Eigen::Vector2d d = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt();
  const Eigen::Matrix2d L = ldlt.matrixL();
  return ldlt.transpositionsP().transpose() * (L * d.asDiagonal() * z);
}

/// A rigid joint between the belief joint's bodies, named after them ("joint_<parent>_<child>",
/// links "body_<id>"), its frame at W's origin.
world::Joint NamedJoint(const JointBelief& belief) {
  world::Joint joint;
  joint.name = SampledJointName(belief);
  joint.type = common::JointType::kRigid;
  joint.parent = "body_" + std::to_string(belief.parent_body);
  joint.child = "body_" + std::to_string(belief.child_body);
  return joint;
}

}  // namespace

std::string SampledJointName(const JointBelief& belief) {
  return "joint_" + std::to_string(belief.parent_body) + "_" + std::to_string(belief.child_body);
}

std::optional<common::JointModel> MostProbableJointModel(const JointBelief& belief) {
  common::JointModel model;
  if (belief.most_probable == common::JointType::kPrismatic && belief.prismatic_valid) {
    model.type = common::JointType::kPrismatic;
    model.axis_W = belief.prismatic_axis_W.normalized();
    model.point_W = belief.p_WChild_first;
    model.q = belief.prismatic_q;
    model.range_lower = std::min(belief.prismatic_q_min, model.q);
    model.range_upper = std::max(belief.prismatic_q_max, model.q);
    return model;
  }
  if (belief.most_probable == common::JointType::kRevolute && belief.revolute_valid) {
    model.type = common::JointType::kRevolute;
    model.axis_W = belief.revolute_axis_W.normalized();
    model.point_W = belief.revolute_point_W;
    model.q = belief.revolute_q;
    model.range_lower = std::min(belief.revolute_q_min, model.q);
    model.range_upper = std::max(belief.revolute_q_max, model.q);
    return model;
  }
  return std::nullopt;
}

JointSample SampleJoint(const JointBelief& belief, common::SplitMix64& rng) {
  JointSample sample;
  const double u = rng.Uniform01();
  double cumulative = 0.0;
  sample.type = common::JointType::kDisconnected;
  for (int t = 0; t < 4; ++t) {
    cumulative += belief.probabilities[t];
    if (u < cumulative) {
      sample.type = static_cast<common::JointType>(t);
      break;
    }
  }
  // A type whose parameters were never identified cannot be simulated: fall back to rigid, the
  // hypothesis that explains an unmoved part.
  if ((sample.type == common::JointType::kPrismatic && !belief.prismatic_valid) ||
      (sample.type == common::JointType::kRevolute && !belief.revolute_valid))
    sample.type = common::JointType::kRigid;
  if (sample.type != common::JointType::kPrismatic && sample.type != common::JointType::kRevolute)
    return sample;

  world::Joint joint = NamedJoint(belief);
  if (sample.type == common::JointType::kPrismatic) {
    joint.type = common::JointType::kPrismatic;
    joint.axis_J = RetractS2(belief.prismatic_axis_W, Draw2(belief.prismatic_axis_covariance, rng));
    joint.X_PJ.p = belief.p_WChild_first;
    joint.q0 = belief.prismatic_q + belief.prismatic_q_std * common::StandardNormal(rng);
    joint.limits = common::JointLimits{std::min(belief.prismatic_q_min, joint.q0),
                                       std::max(belief.prismatic_q_max, joint.q0)};
  } else {
    joint.type = common::JointType::kRevolute;
    joint.axis_J = RetractS2(belief.revolute_axis_W, Draw2(belief.revolute_axis_covariance, rng));
    Eigen::Vector3d point = belief.revolute_point_W;
    for (int k = 0; k < 3; ++k)
      point[k] += belief.revolute_point_std[k] * common::StandardNormal(rng);
    joint.X_PJ.p = point;
    joint.q0 = belief.revolute_q + belief.revolute_q_std * common::StandardNormal(rng);
    joint.limits = common::JointLimits{std::min(belief.revolute_q_min, joint.q0),
                                       std::max(belief.revolute_q_max, joint.q0)};
  }
  // After the kinematic draws, so that those do not depend on whether friction was measured.
  auto draw = [&rng](const FrictionGaussian& g) {
    return g.mean + g.std * common::StandardNormal(rng);
  };
  // Kinetic friction first: an unmeasured stiction (its wide prior) must not wipe out a measured
  // kinetic friction, and a joint holds at least what it resists while sliding.
  joint.friction.kinetic = std::max(0.0, draw(belief.kinetic));
  joint.friction.stiction = std::max(joint.friction.kinetic, draw(belief.stiction));
  // Damping not told apart from the kinetic friction is held by it.
  joint.friction.damping = belief.damping.measured ? std::max(0.0, draw(belief.damping)) : 0.0;
  sample.joint = joint;
  return sample;
}

namespace {

/// The link shape of a reconstructed mesh given in W, expressed in the link frame at X_WL.
/// Metres behind a reconstructed surface that count as inside it: thicker than the 2-cm boards
/// of household furniture would let a finger through a drawer front unnoticed, thinner would let
/// it through at an ordinary contact speed within a step.
constexpr double kReconstructedSheetThickness = 0.02;

world::Shape MeshShape(const world::TriangleMesh& mesh_W, const common::Pose& X_WL,
                       std::string name, double sheet_thickness) {
  auto mesh_L = std::make_shared<world::TriangleMesh>(mesh_W);
  const common::Pose X_LW = X_WL.inverse();
  for (Eigen::Vector3d& v : mesh_L->vertices) v = X_LW * v;
  world::Mesh mesh;
  mesh.file = std::move(name);
  mesh.data = std::move(mesh_L);
  mesh.sheet_thickness = sheet_thickness;
  world::Shape link_shape;
  link_shape.geometry = mesh;
  return link_shape;
}

std::vector<world::Shape> MeshShapes(const BodyShape* shape, const common::Pose& X_WL,
                                     bool extended_solid) {
  if (shape == nullptr || shape->mesh_W.triangles.empty()) return {};
  // What one view reconstructs is a sheet: a hand behind it has not gone through a solid. Where
  // the keyframes bound the solid behind it, contact meets that instead.
  world::Shape link_shape =
      MeshShape(shape->mesh_W, X_WL, "reconstructed body " + std::to_string(shape->body),
                kReconstructedSheetThickness);
  const std::shared_ptr<const world::SignedDistanceGrid>& solid =
      extended_solid && shape->extended_solid_S ? shape->extended_solid_S : shape->solid_S;
  if (solid && solid->solid_cells() > 0) {
    auto& mesh = std::get<world::Mesh>(link_shape.geometry);
    mesh.solid = solid;
    mesh.X_MF = X_WL.inverse() * common::Pose::FromIsometry(shape->X_WS);
  }
  return {link_shape};
}

}  // namespace

world::ArticulatedObject SampleObject(const Belief& belief, std::uint64_t seed,
                                      const ObjectSampleOptions& options) {
  auto shape_of = [&](int body) -> const BodyShape* {
    for (const BodyShape& shape : belief.shapes)
      if (shape.body == body) return &shape;
    return nullptr;
  };
  world::ArticulatedObject object;
  object.name = "sampled";
  world::Link environment;
  environment.name = "body_0";
  const BodyShape* environment_shape = shape_of(0);
  const bool unseen_is_grid = options.unseen_space_solid && environment_shape &&
                              !environment_shape->unseen_W.triangles.empty() &&
                              environment_shape->unseen_solid_C &&
                              environment_shape->unseen_solid_C->solid_cells() > 0;
  // The unseen space's solid begins at each pixel's farthest confirmed depth, on the seen
  // surface of the environment itself: the environment's sheet would only repeat it, at the
  // cost of a closest-point query per hand primitive and step.
  if (!unseen_is_grid)
    environment.shapes = MeshShapes(environment_shape, common::Pose(), options.extended_solid);
  if (options.unseen_space_solid && environment_shape &&
      !environment_shape->unseen_W.triangles.empty()) {
    world::Shape unseen = MeshShape(environment_shape->unseen_W, common::Pose(), kUnseenSpaceName,
                                    environment_shape->unseen_depth_m);
    if (unseen_is_grid) {
      auto& mesh = std::get<world::Mesh>(unseen.geometry);
      mesh.solid = environment_shape->unseen_solid_C;
      mesh.X_MF = common::Pose::FromIsometry(environment_shape->X_WC);
    }
    environment.shapes.push_back(unseen);
  }
  environment.inertial = world::InertialFromShapes(20.0, environment.shapes);
  object.links.push_back(environment);
  // Where each included body is in W at its sampled configuration, for its children's frames.
  std::map<int, common::Pose> X_WB;
  X_WB[0] = common::Pose();
  for (size_t j = 0; j < belief.joints.size(); ++j) {
    const JointBelief& joint_belief = belief.joints[j];
    if (X_WB.count(joint_belief.child_body)) continue;  // One joint per child.
    common::SplitMix64 rng(common::DeriveSeed(seed, j));
    JointSample sample = SampleJoint(joint_belief, rng);
    if (sample.type == common::JointType::kDisconnected) continue;
    // A rigid draw welds the child where it is.
    world::Joint joint = sample.joint ? *sample.joint : NamedJoint(joint_belief);
    // The joint frame was drawn in W; a parent that is not part of the object leaves the child
    // on the environment.
    const auto parent = X_WB.find(joint_belief.parent_body);
    const common::Pose X_WP = parent != X_WB.end() ? parent->second : common::Pose();
    if (parent == X_WB.end()) joint.parent = "body_0";
    const common::Pose X_WJ = joint.X_PJ;
    joint.X_PJ = X_WP.inverse() * X_WJ;
    const common::Pose X_WL = X_WJ * world::JointMotion(joint, joint.q0);
    world::Link link;
    link.name = joint.child;
    link.shapes = MeshShapes(shape_of(joint_belief.child_body), X_WL, options.extended_solid);
    link.inertial = world::InertialFromShapes(options.link_mass, link.shapes);
    X_WB[joint_belief.child_body] = X_WL;
    object.links.push_back(std::move(link));
    object.joints.push_back(std::move(joint));
  }
  return object;
}

}  // namespace ipsim::estimator
