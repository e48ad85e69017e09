#pragma once

/// @file
/// The per-hypothesis filters of the joint-model level: a Kalman filter on B's pose under a
/// random walk (rigid with zero process noise, disconnected with free-motion noise), and a
/// windowed Gauss-Newton fit of a one-degree-of-freedom joint (prismatic or revolute). Each
/// gives the one-step predictive density of the next measurement, whose running sum is the
/// hypothesis' log marginal likelihood.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/name_value.h"
#include "estimator/joint_measurement.h"

namespace ipsim::estimator {

/// Kalman filter of B's pose in A under an isotropic random walk: position noise
/// speed_sigma² dt per coordinate, rotation noise angular_speed_sigma² dt per axis (right
/// perturbation). With both zero it estimates a constant pose: the rigid hypothesis. The
/// covariances stay isotropic because the measurement noise is, so they are kept as scalars.
class PoseRandomWalkFilter {
 public:
  /// A filter with the given process noise (m/√s, rad/√s).
  PoseRandomWalkFilter(double speed_sigma, double angular_speed_sigma);

  /// Whether a first measurement has been seen.
  bool initialized() const { return initialized_; }

  /// log of the predictive density of `m` given the measurements so far (position, and the
  /// rotation when `use_rotation` and m has one). Requires initialized().
  double LogPredictive(const JointMeasurement& m, bool use_rotation) const;

  /// Incorporates `m` (the first call initializes the filter on it).
  void Update(const JointMeasurement& m, bool use_rotation);

  /// The estimated pose X_AB.
  Eigen::Isometry3d pose() const;

  /// Variance of each position coordinate (m²) and of each rotation axis (rad²).
  double position_variance() const { return var_p_; }
  double rotation_variance() const { return var_r_; }

 private:
  double speed_sigma_;
  double angular_speed_sigma_;
  bool initialized_ = false;
  double time_ = 0.0;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  double var_p_ = 0.0;
  double var_r_ = 0.0;
};

/// Which one-degree-of-freedom joint an ArticulationFit models.
enum class ArticulationKind { kPrismatic, kRevolute };

/// Parameters of ArticulationFit: process noise of the configuration, weak priors that keep the
/// parameters defined before motion, and the keyframe window that bounds the cost per update.
struct ArticulationFitOptions {
  /// Random walk of the configuration: m/√s along a prismatic axis; for revolute joints the same
  /// speed along the arc (angle noise speed_sigma / radius), at most angular_speed_sigma rad/√s.
  double speed_sigma = 0.03;
  double angular_speed_sigma = 0.3;
  /// Prior standard deviations of the static parameters (rad for the axis tangent and the
  /// reference rotation, m for the reference position). They act at the current estimate, like
  /// Levenberg damping, so that the normal equations stay invertible and an unobserved parameter
  /// keeps the prior's spread instead of an infinite one.
  double axis_prior_sigma = 1.0;
  /// Prior standard deviation of each coordinate of a revolute centre's offset from B's origin
  /// (m). A proper prior centred on B's origin: the hinge of a mechanism is within about a
  /// metre of the part that moves, so a fit with radius r pays r²/(2 offset_prior_sigma²) nats
  /// of evidence (ArticulationFit::LogOffsetPrior). That decides a straight track against a
  /// circle of a few metres' radius fitted to its wobble.
  double offset_prior_sigma = 1.0;
  double origin_prior_sigma = 1.0;
  double rotation_prior_sigma = 1.0;
  /// Prior standard deviation of every keyframe's configuration about 0 (m, rad).
  double prismatic_q_prior_sigma = 2.0;
  double revolute_q_prior_sigma = 6.283185307179586;
  /// The radius a revolute fit assumes while the track shows no curvature (m).
  double initial_radius = 1.0;
  /// At most this many keyframes; beyond, adjacent keyframes are merged pairwise.
  int max_keyframes = 48;
  /// A measurement closer than this many standard deviations (in position and rotation) to the
  /// latest keyframe is merged into it instead of starting a new one.
  double keyframe_spacing = 2.0;
  /// Gauss-Newton iterations per update (per candidate when a fresh initialization is tried).
  int iterations = 3;
  /// The axis counts as identified once its largest tangent standard deviation is below this
  /// (rad) and the configurations seen span more than identified_motion_sigmas standard
  /// deviations of the measurements (along the axis or the arc, or in rotation). Before, the
  /// covariance the fit reports and predicts with keeps the prior's spread for the axis (a
  /// Laplace approximation about a line fitted to noise would be overconfident), no closed-form
  /// initialization is tried, and a revolute fit keeps its initial radius.
  double identified_axis_std = 0.35;
  double identified_motion_sigmas = 6.0;
  /// A revolute fit frees its radius once the track's spread across its principal line exceeds
  /// this many times its spread out of its plane ...
  double curvature_ratio = 3.0;
  /// ... or once the orientation has turned by this many rotation standard deviations.
  double curvature_rotation_sigmas = 3.0;
  /// Seconds of recent keyframes that PredictQ fits its line to.
  double rate_window = 0.25;
  /// A fresh closed-form initialization competes with the warm start on every this many
  /// updates (and on each of the first few).
  int reinitialize_every = 4;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("speed_sigma", &speed_sigma)
                 .Unit("m/s^0.5")
                 .Positive()
                 .Doc("Random walk of the configuration along the axis or the arc."));
    a->Visit(Field("angular_speed_sigma", &angular_speed_sigma)
                 .Unit("rad/s^0.5")
                 .Positive()
                 .Doc("Cap on a revolute configuration's random walk."));
    a->Visit(Field("axis_prior_sigma", &axis_prior_sigma)
                 .Unit("rad")
                 .Positive()
                 .Doc("Prior standard deviation of the axis tangent."));
    a->Visit(Field("offset_prior_sigma", &offset_prior_sigma)
                 .Unit("m")
                 .Positive()
                 .Doc("Prior standard deviation of each coordinate of the revolute centre's "
                      "offset from the moving body's origin (a proper prior, in the evidence)."));
    a->Visit(Field("origin_prior_sigma", &origin_prior_sigma)
                 .Unit("m")
                 .Positive()
                 .Doc("Prior standard deviation of the reference position."));
    a->Visit(Field("rotation_prior_sigma", &rotation_prior_sigma)
                 .Unit("rad")
                 .Positive()
                 .Doc("Prior standard deviation of the reference rotation."));
    a->Visit(Field("prismatic_q_prior_sigma", &prismatic_q_prior_sigma)
                 .Unit("m")
                 .Positive()
                 .Doc("Prior standard deviation of every prismatic keyframe configuration."));
    a->Visit(Field("revolute_q_prior_sigma", &revolute_q_prior_sigma)
                 .Unit("rad")
                 .Positive()
                 .Doc("Prior standard deviation of every revolute keyframe configuration."));
    a->Visit(Field("initial_radius", &initial_radius)
                 .Unit("m")
                 .Positive()
                 .Doc("Radius a revolute fit assumes while the track shows no curvature."));
    a->Visit(Field("max_keyframes", &max_keyframes)
                 .AtLeast(2)
                 .Doc("Most keyframes; beyond, adjacent ones are merged pairwise."));
    a->Visit(Field("keyframe_spacing", &keyframe_spacing)
                 .NonNegative()
                 .Doc("Standard deviations from the latest keyframe below which a measurement "
                      "merges into it."));
    a->Visit(
        Field("iterations", &iterations).AtLeast(1).Doc("Gauss-Newton iterations per update."));
    a->Visit(Field("identified_axis_std", &identified_axis_std)
                 .Unit("rad")
                 .Positive()
                 .Doc("The axis counts as identified below this tangent standard deviation."));
    a->Visit(
        Field("identified_motion_sigmas", &identified_motion_sigmas)
            .NonNegative()
            .Doc("...and once the configurations span this many measurement standard deviations."));
    a->Visit(Field("curvature_ratio", &curvature_ratio)
                 .Positive()
                 .Doc("In-plane over out-of-plane spread that frees a revolute fit's radius."));
    a->Visit(Field("curvature_rotation_sigmas", &curvature_rotation_sigmas)
                 .Positive()
                 .Doc("Rotation standard deviations turned that free a revolute fit's radius."));
    a->Visit(Field("rate_window", &rate_window)
                 .Unit("s")
                 .Positive()
                 .Doc("Recent keyframes that PredictQ fits its line to."));
    a->Visit(Field("reinitialize_every", &reinitialize_every)
                 .AtLeast(1)
                 .Doc("A fresh closed-form initialization competes every this many updates."));
  }
};

/// Windowed Gauss-Newton fit of a prismatic or revolute joint between A and B with a random-walk
/// configuration q (q = 0 at the first measurement).
///
/// Prismatic: p_AB(q) = p0 + a q, R_AB(q) = R0. Revolute: p_AB(q) = c + Exp(a q)(p0 - c),
/// R_AB(q) = Exp(a q) R0 with the centre c = p0 + B(a) u, B = TangentBasisS2, so c is the point
/// of the axis closest to p0 and |u| the radius. The axis a is a unit vector updated by
/// retraction on S² with a 2-D tangent covariance; R0 is perturbed on the right.
///
/// The static parameters θ = (a, [u,] p0, [R0]) are fitted over a bounded set of keyframes (each
/// the information-weighted merge of nearby measurements) with every keyframe's q as a nuisance
/// variable eliminated by the Schur complement; θ's covariance is the inverse of the reduced
/// information. Each update warm-starts from the previous solution and, when a keyframe is
/// added, also from a closed-form initialization (principal line; circle through plane fit and
/// Kåsa's fit, or the rotation axis when orientations are measured), keeping the lower cost.
class ArticulationFit {
 public:
  /// An empty fit of the given kind.
  ArticulationFit(ArticulationKind kind, ArticulationFitOptions options);

  /// Whether a first measurement has been seen.
  bool initialized() const { return !keyframes_.empty(); }

  /// log of the predictive density of `m`: the joint's prediction with the configuration
  /// random-walked from the latest estimate and the parameter covariance propagated through a
  /// three-point Gauss-Hermite rule in q (which keeps the predictions isotropic, hence fair,
  /// while the axis is unknown). Requires initialized().
  double LogPredictive(const JointMeasurement& m, bool use_rotation) const;

  /// Incorporates `m`; `use_rotation` must be the same on every call.
  void Update(const JointMeasurement& m, bool use_rotation);

  /// Dimension of the tangent of θ: 5 prismatic, 7 revolute, 3 more with orientations.
  int parameter_dimension() const;

  /// The unit axis a (sign: q of the latest keyframe non-negative when initialized).
  const Eigen::Vector3d& axis() const { return params_.a; }
  /// The revolute centre offset u (zero for prismatic).
  const Eigen::Vector2d& offset() const { return params_.u; }
  /// p0, B's origin at q = 0.
  const Eigen::Vector3d& origin() const { return params_.p0; }
  /// The revolute centre c = p0 + B(a) u (p0 for prismatic).
  Eigen::Vector3d centre() const;
  /// Jacobian of centre() with respect to the tangent of θ (3 x parameter_dimension()).
  Eigen::MatrixXd CentreJacobian() const;

  /// The latest configuration, its marginal variance, and the range over the keyframes.
  double q() const;
  double q_variance() const;
  double q_min() const;
  double q_max() const;
  /// The configuration extrapolated to `time` along a line fitted to the configurations of
  /// the latest keyframes (the latest q when there are too few).
  double PredictQ(double time) const;

  /// Covariance of θ's tangent (parameter_dimension() square); with the prior's spread added
  /// on the axis while no motion beyond the noise has been seen.
  Eigen::MatrixXd parameter_covariance() const;
  /// Joint covariance of [θ tangent, latest q].
  Eigen::MatrixXd FullCovariance() const;
  /// Whether the axis' largest tangent standard deviation is below identified_axis_std.
  bool identified() const;
  /// Whether the revolute centre offset is a free parameter of the fit (a bend or a rotation has
  /// been seen); before, it is held at the initial radius, and its covariance says nothing.
  bool OffsetIsFitted() const { return kind_ == ArticulationKind::kRevolute && curvature_seen_; }

  /// The pose X_AB at configuration q.
  Eigen::Isometry3d PoseAt(double q) const;

  /// The log prior density of the fitted centre offset relative to its value at the prior's
  /// mean, −|u|²/(2 offset_prior_sigma²); 0 while the offset is held (no curvature seen yet) and
  /// for prismatic fits. The one-step predictive densities, whose sum is the fit's evidence, are
  /// made with the offset's prior spread taken at each estimate; this is the term by which the
  /// Laplace approximation of the evidence charges a centre far from p0.
  double LogOffsetPrior() const;

  /// Number of keyframes in the window.
  int num_keyframes() const { return static_cast<int>(keyframes_.size()); }

  /// A merged group of measurements: information-weighted mean position and rotation.
  struct Keyframe {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    bool has_rotation = false;
    double info_p = 0.0;  ///< Σ 1/σ_p² of the merged measurements.
    double info_r = 0.0;  ///< Σ 1/σ_r² of those with a rotation.
    double time = 0.0;    ///< Of the latest merged measurement.
    double q = 0.0;       ///< Current estimate of its configuration.
  };

  /// The static parameters θ.
  struct Params {
    Eigen::Vector3d a = Eigen::Vector3d::UnitZ();
    Eigen::Vector2d u = Eigen::Vector2d::Zero();
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  };

 private:
  // Fixed-capacity types (k <= 10) keep the inner loops free of heap allocation.
  using MatrixK = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 10, 10>;
  using VectorK = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 10, 1>;
  using RowVectorK = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 10>;
  using Matrix3K = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 10>;
  // Predicted pose and its derivatives: position Jacobian Jp (3 x k), rotation Jacobian JR
  // (right tangent, 3 x k), and the derivatives with respect to q.
  struct Prediction {
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    Matrix3K Jp, JR;
    Eigen::Vector3d jq_p, jq_R;
  };
  Prediction Predict(const Params& params, double q, bool with_jacobians) const;
  Params Retract(const Params& params, const VectorK& delta) const;
  double Cost(const Params& params, const std::vector<double>& q) const;
  // ½|u|²/offset_prior_sigma² while the offset is fitted, else 0: the proper prior's part of
  // Cost, and minus LogOffsetPrior.
  double OffsetPriorCost(const Params& params) const;
  double SolveQ(const Params& params, const Keyframe& kf, double q_start) const;
  // One Gauss-Newton pass at (params, q); fills H (reduced, with priors) and the latest
  // keyframe's hqq, hqθ; returns the tangent step of θ and the steps of q in dq.
  VectorK NormalEquations(const Params& params, const std::vector<double>& q, MatrixK* H,
                          std::vector<double>* dq, double* hqq_last, RowVectorK* hqt_last) const;
  bool MotionIdentifies() const;
  // The information-weighted covariance of the keyframe positions, and their weighted mean.
  Eigen::Matrix3d PositionScatter(Eigen::Vector3d* mean) const;
  double Optimize(Params* params, std::vector<double>* q, int iterations) const;
  bool Initialize(Params* params, std::vector<double>* q) const;
  void AddToWindow(const JointMeasurement& m);
  double q_prior_sigma() const;
  double QProcessSigma() const;

  ArticulationKind kind_;
  ArticulationFitOptions options_;
  bool use_rotation_ = false;
  std::vector<Keyframe> keyframes_;
  Params params_;
  MatrixK P_;  // covariance of θ's tangent from the data and the weak priors
  double hqq_last_ = 0.0;
  RowVectorK hqt_last_;
  double position_sigma_ = 0.0;  // of the first measurement
  Eigen::Vector3d first_p_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d first_R_ = Eigen::Matrix3d::Identity();
  double max_displacement_ = 0.0;  // largest |p - p(first)| seen (m)
  double max_rotation_ = 0.0;      // largest rotation from the first seen (rad)
  bool curvature_seen_ = false;    // revolute: the track has bent or rotated (sticky)
  double rotation_sigma_ = 0.0;
  int updates_ = 0;
};

}  // namespace ipsim::estimator
