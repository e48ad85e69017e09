#include "estimator/belief.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "estimator/lie.h"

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

}  // namespace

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

  world::Joint joint;
  joint.name =
      "joint_" + std::to_string(belief.parent_body) + "_" + std::to_string(belief.child_body);
  joint.parent = "body_" + std::to_string(belief.parent_body);
  joint.child = "body_" + std::to_string(belief.child_body);
  if (sample.type == common::JointType::kPrismatic) {
    joint.type = common::JointType::kPrismatic;
    joint.axis_J = RetractS2(belief.prismatic_axis_W, Draw2(belief.prismatic_axis_covariance, rng));
    joint.X_PJ.p = belief.p_WChild_first;
    joint.q0 = belief.prismatic_q + belief.prismatic_q_std * common::StandardNormal(rng);
  } else {
    joint.type = common::JointType::kRevolute;
    joint.axis_J = RetractS2(belief.revolute_axis_W, Draw2(belief.revolute_axis_covariance, rng));
    Eigen::Vector3d point = belief.revolute_point_W;
    for (int k = 0; k < 3; ++k)
      point[k] += belief.revolute_point_std[k] * common::StandardNormal(rng);
    joint.X_PJ.p = point;
    joint.q0 = belief.revolute_q + belief.revolute_q_std * common::StandardNormal(rng);
  }
  // After the kinematic draws, so that those do not depend on whether friction was measured.
  auto draw = [&rng](const FrictionGaussian& g) {
    return g.mean + g.std * common::StandardNormal(rng);
  };
  joint.friction.stiction = std::max(0.0, draw(belief.stiction));
  joint.friction.kinetic = std::clamp(draw(belief.kinetic), 0.0, joint.friction.stiction);
  // Damping not told apart from the kinetic friction is held by it.
  joint.friction.damping = belief.damping.measured ? std::max(0.0, draw(belief.damping)) : 0.0;
  sample.joint = joint;
  return sample;
}

}  // namespace ipsim::estimator
