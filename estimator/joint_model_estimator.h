#pragma once

/// @file
/// The joint-model level of the estimator (issue 5, level 3): for one pair of bodies A and B,
/// four hypotheses about the joint between them (rigid, prismatic, revolute, disconnected) are
/// filtered side by side from the relative pose X_AB measured frame by frame, and weighed by
/// their marginal likelihoods.

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/joint.h"
#include "estimator/joint_filters.h"
#include "estimator/joint_measurement.h"
#include "estimator/track_io.h"

namespace ipsim::estimator {

/// Priors and noise models of the four hypotheses. The defaults suit a hand or a tracked part
/// moving at up to about half a metre per second, observed at tens of hertz.
struct JointModelOptions {
  /// Prior probabilities, indexed by common::JointType (normalized on use).
  std::array<double, 4> prior = {0.25, 0.25, 0.25, 0.25};
  /// Lower bounds on the measurement standard deviations (m, rad), so that an overconfident
  /// sensor cannot make the likelihoods degenerate.
  double min_position_sigma = 1e-4;
  double min_rotation_sigma = 1e-4;
  /// The shared parameters of the prismatic and revolute fits (process noise, priors, window).
  ArticulationFitOptions fit;
  /// Random-walk process noise of the disconnected hypothesis (m/√s, rad/√s): the free motion of
  /// B. Broader than the joints' configuration noise (ArticulationFitOptions::speed_sigma): a
  /// free body (a slipping grasp, a separate object) is not held to a steady pace, and with
  /// equal noise a random walk would follow a joint's small deviations from its path about as
  /// well as the joint itself, leaving only a fraction of a nat per frame between them.
  double free_speed_sigma = 0.15;
  double free_angular_speed_sigma = 0.6;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("prior", &prior)
                 .NonNegative()
                 .Doc("Prior probabilities of rigid, prismatic, revolute, disconnected (normalized "
                      "on use)."));
    a->Check(
        "prior", [this] { return prior[0] + prior[1] + prior[2] + prior[3] > 0.0; },
        "needs a positive entry");
    a->Visit(Field("min_position_sigma", &min_position_sigma)
                 .Unit("m")
                 .Positive()
                 .Doc("Lower bound on the position measurement noise."));
    a->Visit(Field("min_rotation_sigma", &min_rotation_sigma)
                 .Unit("rad")
                 .Positive()
                 .Doc("Lower bound on the rotation measurement noise."));
    a->Visit(Field("fit", &fit).Doc("The prismatic and revolute fits."));
    a->Visit(Field("free_speed_sigma", &free_speed_sigma)
                 .Unit("m/s^0.5")
                 .Positive()
                 .Doc("Random walk of a disconnected body's position."));
    a->Visit(Field("free_angular_speed_sigma", &free_angular_speed_sigma)
                 .Unit("rad/s^0.5")
                 .Positive()
                 .Doc("Random walk of a disconnected body's orientation."));
  }
};

/// The prismatic hypothesis: p_AB(q) = p0 + axis q with constant orientation R0.
struct PrismaticEstimate {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< Unit direction of positive q, in A.
  /// Covariance of the axis in the tangent plane of S² at `axis`, basis TangentBasisS2(axis).
  Eigen::Matrix2d axis_covariance = Eigen::Matrix2d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< p0: B's origin at q = 0, in A.
  double q = 0.0;      ///< Latest configuration (m), 0 at the first measurement.
  double q_std = 0.0;  ///< Its marginal standard deviation.
  double q_min = 0.0;  ///< Range of q seen.
  double q_max = 0.0;
  /// Full covariance of the parameter vector, in order [axis tangent (2), p0 (3),
  /// rotation of R0 (3, only for tracks with orientations, right-perturbation), q (1)].
  Eigen::MatrixXd covariance;
};

/// The revolute hypothesis: B rotates by q about the line through `point` along `axis`.
struct RevoluteEstimate {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< Unit direction, positive q right-handed.
  /// Covariance of the axis in the tangent plane of S² at `axis`, basis TangentBasisS2(axis).
  Eigen::Matrix2d axis_covariance = Eigen::Matrix2d::Identity();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      ///< On the axis, closest to p0, in A.
  Eigen::Vector3d point_std = Eigen::Vector3d::Zero();  ///< Per coordinate of `point`.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();     ///< p0: B's origin at q = 0, in A.
  double radius = 0.0;                                  ///< Distance of p0 from the axis (m).
  double radius_std = 0.0;
  double q = 0.0;      ///< Latest angle (rad), 0 at the first measurement.
  double q_std = 0.0;  ///< Its marginal standard deviation.
  double q_min = 0.0;  ///< Range of q seen.
  double q_max = 0.0;
  /// Full covariance of the parameter vector, in order [axis tangent (2), centre offset u (2,
  /// point = p0 + TangentBasisS2(axis) u), p0 (3), rotation of R0 (3, only for tracks with
  /// orientations, right-perturbation), q (1)].
  Eigen::MatrixXd covariance;
};

/// The belief of the joint level about one pair of bodies.
struct JointEstimate {
  common::JointType type = common::JointType::kRigid;  ///< The most probable hypothesis.
  /// Posterior probabilities indexed by common::JointType; they sum to 1.
  std::array<double, 4> probabilities = {0.25, 0.25, 0.25, 0.25};
  PrismaticEstimate prismatic;
  RevoluteEstimate revolute;
  /// Whether the motion seen so far determines the axis (its tangent standard deviation is below
  /// ArticulationFitOptions::identified_axis_std); before that the parameters are the prior's.
  bool prismatic_valid = false;
  bool revolute_valid = false;
  /// Entropy of the belief in nats: H(type) + Σ_m p(m) H(N_m), where N_m is hypothesis m's
  /// Gaussian over the same four kinematic parameters, the axis tangent (2, rad) and the centre
  /// offset (2, m): revolute determines all four, prismatic the axis, rigid and disconnected
  /// none; a parameter a hypothesis does not determine, or has not identified yet, keeps its
  /// prior's spread. So the entropy never exceeds the prior's and does not rise when weight moves
  /// to a hypothesis that has seen nothing yet.
  double entropy = 0.0;
  /// The parts of `entropy`: H(type), and the differential entropies H(N_m) per common::JointType.
  double type_entropy = 0.0;
  std::array<double, 4> parameter_entropy = {0.0, 0.0, 0.0, 0.0};
  /// log p(measurements | m) per common::JointType, up to a common constant (the first
  /// measurement's likelihood, the same under every hypothesis, is left out): the sum of the
  /// one-step predictive densities, with the revolute centre offset's prior density
  /// (ArticulationFit::LogOffsetPrior).
  std::array<double, 4> log_evidence = {0.0, 0.0, 0.0, 0.0};
  int num_measurements = 0;
  double motion_translation = 0.0;  ///< Largest |p_AB - p_AB(first)| seen (m).
  double motion_rotation = 0.0;     ///< Largest angle between R_AB and R_AB(first) seen (rad).
};

/// Recursive Bayesian selection among the four joint hypotheses for one body pair. Each
/// hypothesis h keeps its own filter and accumulates log p(y_t | y_1..t-1, h), its one-step
/// predictive density of every new measurement; their sum is the marginal likelihood
/// p(y_1..t | h), which weighs the hypotheses with Bayes' rule and carries the Occam penalty
/// of the richer ones (their predictions stay broad until their extra parameters are pinned
/// down). Rigid and disconnected are Kalman filters on B's pose (constant, random walk);
/// prismatic and revolute are windowed Gauss-Newton fits of their static parameters
/// (ArticulationFit) with a random-walk configuration.
class JointModelEstimator {
 public:
  /// An estimator that has seen nothing yet.
  explicit JointModelEstimator(JointModelOptions options = {});

  /// Incorporates one measurement. Measurements must come in non-decreasing time; a NaN or
  /// infinite value throws std::invalid_argument and leaves the estimator unchanged.
  void Update(const JointMeasurement& m);

  /// The current belief (all fields finite, also before any motion).
  JointEstimate Estimate() const;

  /// The predicted pose of B in A at `time` under the most probable model (the feedback the
  /// rigid-body level uses as its motion model): its configuration extrapolated at the smoothed
  /// rate seen. The latest measured pose when that model has not identified its axis yet;
  /// nullopt before any measurement.
  std::optional<Eigen::Isometry3d> PredictPose(double time) const;

  /// Number of measurements incorporated.
  int num_measurements() const { return num_measurements_; }

 private:
  // The predictive sums with the revolute fit's offset prior term (LogOffsetPrior).
  std::array<double, 4> LogEvidence() const;

  JointModelOptions options_;
  PoseRandomWalkFilter rigid_;
  PoseRandomWalkFilter free_;
  ArticulationFit prismatic_;
  ArticulationFit revolute_;
  std::array<double, 4> log_evidence_ = {0.0, 0.0, 0.0, 0.0};
  int num_measurements_ = 0;
  bool use_rotation_ = false;  // Whether the first measurement had an orientation.
  JointMeasurement first_;
  JointMeasurement last_;
  double motion_translation_ = 0.0;
  double motion_rotation_ = 0.0;
};

/// The position noise to assume for a track whose sensor noise is unknown (real tracks, such as
/// the TUM data's): the per-coordinate RMS distance of its positions from the better of the
/// prismatic line and the revolute circle, as fitted with the smoothness estimate
/// EstimatePositionNoise (at least `floor`), and never below that estimate. Real grasps deviate
/// from the ideal joint slowly and systematically (compliance, slip); the smoothness estimate
/// misses that, and a random walk (disconnected) would then explain the deviations better than
/// any joint. The price: free motion is then judged against noise as large as its own
/// deviation from a line or circle, so this is for tracks known to come from a mechanism.
double EstimateJointNoise(const std::vector<JointMeasurement>& track,
                          const JointModelOptions& options = {}, double floor = 0.001);

}  // namespace ipsim::estimator
