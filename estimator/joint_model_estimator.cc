#include "estimator/joint_model_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "estimator/entropy.h"
#include "estimator/lie.h"

namespace ipsim::estimator {

JointModelEstimator::JointModelEstimator(JointModelOptions options)
    : options_(options),
      rigid_(0.0, 0.0),
      free_(options.free_speed_sigma, options.free_angular_speed_sigma),
      prismatic_(ArticulationKind::kPrismatic, options.fit),
      revolute_(ArticulationKind::kRevolute, options.fit) {}

void JointModelEstimator::Update(const JointMeasurement& measurement) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("joint measurement at t = " + std::to_string(measurement.time) +
                                ": " + what);
  };
  if (!std::isfinite(measurement.time)) fail("time is not finite");
  if (!measurement.p_AB.allFinite()) fail("position is not finite");
  if (measurement.R_AB) {
    if (!measurement.R_AB->coeffs().allFinite()) fail("orientation is not finite");
    if (measurement.R_AB->norm() < 1e-6) fail("orientation quaternion is zero");
  }
  if (!(measurement.position_sigma >= 0) || !std::isfinite(measurement.position_sigma))
    fail("position_sigma must be finite and non-negative");
  if (!(measurement.rotation_sigma >= 0) || !std::isfinite(measurement.rotation_sigma))
    fail("rotation_sigma must be finite and non-negative");
  if (num_measurements_ > 0 && measurement.time < last_.time) fail("time goes backwards");

  JointMeasurement m = measurement;
  m.position_sigma = std::max(m.position_sigma, options_.min_position_sigma);
  m.rotation_sigma = std::max(m.rotation_sigma, options_.min_rotation_sigma);
  if (m.R_AB) m.R_AB->normalize();

  if (num_measurements_ == 0) {
    use_rotation_ = m.R_AB.has_value();
    first_ = m;
  } else {
    // The first measurement's density is the same under every hypothesis and is left out.
    log_evidence_[static_cast<int>(common::JointType::kRigid)] +=
        rigid_.LogPredictive(m, use_rotation_);
    log_evidence_[static_cast<int>(common::JointType::kPrismatic)] +=
        prismatic_.LogPredictive(m, use_rotation_);
    log_evidence_[static_cast<int>(common::JointType::kRevolute)] +=
        revolute_.LogPredictive(m, use_rotation_);
    log_evidence_[static_cast<int>(common::JointType::kDisconnected)] +=
        free_.LogPredictive(m, use_rotation_);
  }
  rigid_.Update(m, use_rotation_);
  free_.Update(m, use_rotation_);
  prismatic_.Update(m, use_rotation_);
  revolute_.Update(m, use_rotation_);
  ++num_measurements_;
  last_ = m;
  motion_translation_ = std::max(motion_translation_, (m.p_AB - first_.p_AB).norm());
  if (use_rotation_ && m.R_AB)
    motion_rotation_ = std::max(motion_rotation_, m.R_AB->angularDistance(*first_.R_AB));
}

namespace {

std::array<double, 4> Posterior(const std::array<double, 4>& prior,
                                const std::array<double, 4>& log_evidence) {
  std::array<double, 4> log_post;
  double max_log = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    log_post[i] = prior[i] > 0 ? std::log(prior[i]) + log_evidence[i]
                               : -std::numeric_limits<double>::infinity();
    max_log = std::max(max_log, log_post[i]);
  }
  std::array<double, 4> p;
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    p[i] = std::exp(log_post[i] - max_log);
    sum += p[i];
  }
  for (double& pi : p) pi /= sum;
  return p;
}

}  // namespace

std::array<double, 4> JointModelEstimator::LogEvidence() const {
  std::array<double, 4> log_evidence = log_evidence_;
  log_evidence[static_cast<int>(common::JointType::kRevolute)] += revolute_.LogOffsetPrior();
  return log_evidence;
}

JointEstimate JointModelEstimator::Estimate() const {
  JointEstimate out;
  out.num_measurements = num_measurements_;
  out.motion_translation = motion_translation_;
  out.motion_rotation = motion_rotation_;
  out.log_evidence = LogEvidence();
  out.probabilities = Posterior(options_.prior, out.log_evidence);
  out.type = static_cast<common::JointType>(
      std::max_element(out.probabilities.begin(), out.probabilities.end()) -
      out.probabilities.begin());

  const ArticulationFitOptions& fit = options_.fit;
  if (num_measurements_ > 0) {
    PrismaticEstimate& pri = out.prismatic;
    pri.axis = prismatic_.axis();
    pri.covariance = prismatic_.FullCovariance();
    pri.axis_covariance = pri.covariance.topLeftCorner<2, 2>();
    pri.origin = prismatic_.origin();
    pri.q = prismatic_.q();
    pri.q_std = std::sqrt(prismatic_.q_variance());
    pri.q_min = prismatic_.q_min();
    pri.q_max = prismatic_.q_max();
    out.prismatic_valid = prismatic_.identified();

    RevoluteEstimate& rev = out.revolute;
    rev.axis = revolute_.axis();
    rev.covariance = revolute_.FullCovariance();
    rev.axis_covariance = rev.covariance.topLeftCorner<2, 2>();
    rev.origin = revolute_.origin();
    rev.point = revolute_.centre();
    const Eigen::MatrixXd Jc = revolute_.CentreJacobian();
    const Eigen::Matrix3d point_cov = Jc * revolute_.parameter_covariance() * Jc.transpose();
    rev.point_std = point_cov.diagonal().cwiseMax(0.0).cwiseSqrt();
    const Eigen::Vector2d u = revolute_.offset();
    rev.radius = u.norm();
    if (rev.radius > 0) {
      const Eigen::Vector2d g = u / rev.radius;
      rev.radius_std = std::sqrt(std::max(0.0, g.dot(rev.covariance.block<2, 2>(2, 2) * g)));
    } else {
      rev.radius_std = std::sqrt(rev.covariance.block<2, 2>(2, 2).trace());
    }
    rev.q = revolute_.q();
    rev.q_std = std::sqrt(revolute_.q_variance());
    rev.q_min = revolute_.q_min();
    rev.q_max = revolute_.q_max();
    out.revolute_valid = revolute_.identified();
  } else {
    // Before any measurement the parameters are the priors'.
    out.prismatic.axis_covariance *= fit.axis_prior_sigma * fit.axis_prior_sigma;
    out.revolute.axis_covariance *= fit.axis_prior_sigma * fit.axis_prior_sigma;
  }

  // Every hypothesis' parameter entropy is taken over the same four kinematic parameters (axis
  // tangent, centre offset), each at its prior's spread where the hypothesis does not determine
  // it: differential entropies over spaces of different dimension cannot be compared, and weight
  // moving from rigid to a joint whose axis is not yet seen would otherwise raise the entropy.
  // Until the motion identifies a joint, its parameters are as uncertain as the priors say,
  // whatever the fit to the noise suggests.
  out.type_entropy = CategoricalEntropy(out.probabilities);
  Eigen::Matrix4d prior_kinematic = Eigen::Matrix4d::Identity();
  prior_kinematic.topLeftCorner<2, 2>() *= fit.axis_prior_sigma * fit.axis_prior_sigma;
  prior_kinematic.bottomRightCorner<2, 2>() *= fit.offset_prior_sigma * fit.offset_prior_sigma;
  Eigen::Matrix4d pri_kinematic = prior_kinematic;
  if (out.prismatic_valid) pri_kinematic.topLeftCorner<2, 2>() = out.prismatic.axis_covariance;
  Eigen::Matrix4d rev_kinematic = prior_kinematic;
  if (out.revolute_valid) {
    if (revolute_.OffsetIsFitted())
      rev_kinematic = out.revolute.covariance.topLeftCorner<4, 4>();
    else
      rev_kinematic.topLeftCorner<2, 2>() = out.revolute.axis_covariance;
  }
  const double prior_entropy = GaussianEntropy(prior_kinematic);
  out.parameter_entropy[static_cast<int>(common::JointType::kRigid)] = prior_entropy;
  out.parameter_entropy[static_cast<int>(common::JointType::kPrismatic)] =
      GaussianEntropy(pri_kinematic);
  out.parameter_entropy[static_cast<int>(common::JointType::kRevolute)] =
      GaussianEntropy(rev_kinematic);
  out.parameter_entropy[static_cast<int>(common::JointType::kDisconnected)] = prior_entropy;
  out.entropy = out.type_entropy;
  for (int i = 0; i < 4; ++i) out.entropy += out.probabilities[i] * out.parameter_entropy[i];
  return out;
}

std::optional<Eigen::Isometry3d> JointModelEstimator::PredictPose(double time) const {
  if (num_measurements_ == 0) return std::nullopt;
  const std::array<double, 4> p = Posterior(options_.prior, LogEvidence());
  const common::JointType type =
      static_cast<common::JointType>(std::max_element(p.begin(), p.end()) - p.begin());
  const double t = std::max(time, last_.time);
  const auto extrapolate = [&](const ArticulationFit& fit) { return fit.PoseAt(fit.PredictQ(t)); };
  Eigen::Isometry3d latest = Eigen::Isometry3d::Identity();
  latest.translation() = last_.p_AB;
  if (last_.R_AB) latest.linear() = last_.R_AB->toRotationMatrix();
  switch (type) {
    case common::JointType::kRigid:
      return rigid_.pose();
    case common::JointType::kPrismatic:
      return prismatic_.identified() ? extrapolate(prismatic_) : latest;
    case common::JointType::kRevolute:
      return revolute_.identified() ? extrapolate(revolute_) : latest;
    case common::JointType::kDisconnected:
      return free_.pose();
  }
  return latest;
}

double EstimateJointNoise(const std::vector<JointMeasurement>& track,
                          const JointModelOptions& options, double floor) {
  const double smooth = std::max(EstimatePositionNoise(track), floor);
  if (track.size() < 3) return smooth;
  JointModelEstimator estimator(options);
  for (JointMeasurement m : track) {
    m.position_sigma = smooth;
    estimator.Update(m);
  }
  const JointEstimate e = estimator.Estimate();
  double line = 0.0, circle = 0.0;
  for (const JointMeasurement& m : track) {
    Eigen::Vector3d d = m.p_AB - e.prismatic.origin;
    line += (d - e.prismatic.axis * e.prismatic.axis.dot(d)).squaredNorm();
    d = m.p_AB - e.revolute.point;
    const double along = e.revolute.axis.dot(d);
    const double across = (d - along * e.revolute.axis).norm() - e.revolute.radius;
    circle += along * along + across * across;
  }
  // Two coordinates of each residual are perpendicular to the joint's path.
  const double rms = std::sqrt(std::min(line, circle) / (2.0 * track.size()));
  return std::isfinite(rms) ? std::max(rms, smooth) : smooth;
}

}  // namespace ipsim::estimator
