#pragma once

/// @file
/// Level 2 of the estimator: rigid bodies tracked from the 3-D features of level 1, each by a
/// recursive filter over its SE(3) pose, with the static environment as body 0 and new moving
/// bodies segmented by RANSAC.

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/name_value.h"
#include "estimator/feature_tracker.h"
#include "estimator/lie.h"

namespace ipsim::estimator {

/// The estimate of one rigid body after the last Update.
struct RigidBodyEstimate {
  int id = 0;  ///< 0 = the static environment; moving bodies count up from 1 in order found.
  /// Body B's pose in the camera frame C. B's origin is the centroid of its supporting features
  /// when the body was created, with B's axes parallel to C's then; body 0 starts at identity.
  Eigen::Isometry3d X_CB = Eigen::Isometry3d::Identity();
  /// Covariance of the perturbation δ = [ω; v] in X_CB = X_CB_mean * Exp(δ): right-multiplied,
  /// so expressed in B (rad², m²; ExpSE3 of lie.h).
  Matrix6d covariance = Matrix6d::Identity();
  /// The body twist V = [ω; v] (in B, rad/s and m/s) of the constant-velocity model:
  /// X_CB(t + dt) = X_CB(t) Exp(V dt).
  Vector6d velocity = Vector6d::Zero();
  /// Ids of the features that support the body now (inliers of this frame), ascending.
  std::vector<int> feature_ids;
  double created_time = 0.0;  ///< Time of the Update that created the body, seconds.
};

/// Parameters of RigidBodyTracker. Distances in metres, angles in radians, times in seconds.
struct RigidBodyTrackerOptions {
  /// RANSAC for new bodies: hypotheses per search, and the distance within which a feature's
  /// displacement agrees with a hypothesis.
  int ransac_iterations = 200;
  double ransac_inlier_threshold_m = 0.008;
  /// The three points of a hypothesis must span at least this (the second singular value of
  /// their cross-covariance, m²); thinner triangles leave a rotation unobservable.
  double ransac_min_spread_m2 = 1e-4;
  /// Root seed of RANSAC (a scenario's RandomStream::kRansac); frame k samples from
  /// DeriveSeed(seed, k).
  std::uint64_t seed = 0;
  /// A feature supports its body while its measured position is within this of where the body
  /// puts it.
  double inlier_threshold_m = 0.01;
  /// Frames in a row outside the inlier threshold before a feature leaves its body.
  int outlier_frames_to_leave = 2;
  /// Fewest features that move coherently for a new body.
  int min_features_new_body = 10;
  /// A smaller group, down to this many features, founds a body once the same features (most
  /// of them) have agreed on one motion in confirm_frames_small_body searches in a row: a small
  /// or far part seldom keeps ten features at once. (Before the surfaces were aligned with the
  /// depth, 6 let a door's silhouette drag 8 features across the cabinet's inside into a body
  /// on door_estimate; it no longer does.)
  int min_features_small_body = 6;
  /// Searches in a row that must find the same small group (see min_features_small_body).
  int confirm_frames_small_body = 5;
  /// A new body's features are linked by neighbours nearer than this (in 3-D), and only the
  /// leaving features this near them count in judging whether they are most of what left.
  double segment_link_distance_m = 1.0;
  /// Features must have moved at least this far relative to their body, over a window of the
  /// history common to them, before they can found a new body.
  double min_motion_to_segment_m = 0.015;
  /// Frames of feature positions and body poses kept to judge which body explains a feature's
  /// recent motion (reassignment and the assignment of new features).
  int history_frames = 20;
  /// Frames a new body's poses are rebuilt over, back from where it was found to where its
  /// features were not yet on it (the part at rest, however late it was found), and that
  /// RecentPoses reaches back. At least history_frames are kept.
  int rebuild_frames = 75;
  /// New features join a body after this many frames with depth (their motion tells which).
  int frames_to_assign = 3;
  /// A body is updated only with at least this many measurements; otherwise it only predicts.
  int min_features_update = 3;
  /// Whether the environment (body 0) stays where it was at the first frame: the camera is
  /// static and calibrated, so any motion the environment's features would give it is the pull
  /// of moving features not yet segmented (or depth noise), and it would enter every joint's
  /// measurement. Off for a camera that may move.
  bool static_environment = true;
  /// Gauss–Newton iterations of each of the two stages of the iterated EKF update (robust,
  /// then gated).
  int update_iterations = 4;
  /// The gated stage of the update keeps measurements within this many standard deviations
  /// (Mahalanobis distance under the measurement noise below).
  double measurement_gate_sigma = 3.0;
  /// Process noise of the constant-velocity model: standard deviations of the twist's random
  /// change over one second (rad/√s, m/√s); the prediction covariance grows by diag(σ²) dt.
  double process_sigma_rotation = 0.5;
  double process_sigma_translation = 0.1;
  /// Measurement noise of a feature position: lateral σ = measurement_sigma_px z / f and axial
  /// σ = measurement_sigma_depth_m + measurement_sigma_depth_per_m2 z², plus
  /// measurement_sigma_floor_m on every axis for the unmodelled (a corner's 3-D point is not
  /// exactly the tracked pixel's).
  double measurement_sigma_px = 0.5;
  double measurement_sigma_depth_m = 0.0015;
  double measurement_sigma_depth_per_m2 = 0.002;
  double measurement_sigma_floor_m = 0.001;
  /// Focal length used for the lateral measurement noise, pixels.
  double focal_length_px = 525.0;
  /// The distance thresholds above (inlier, RANSAC, motion to segment) hold near the camera; for
  /// a feature whose axial noise σ(z) makes them tight they grow to this many σ(z). Far away the
  /// depth comes in disparity steps (some 2 cm at 2.5 m) and a static feature that jumps one
  /// leaves its body, while a moving part's features disagree with any one motion by as much.
  double threshold_axial_sigmas = 1.5;
  /// Weight of the newest finite-difference twist in the velocity estimate (exponential
  /// smoothing), in (0, 1].
  double velocity_smoothing = 0.5;
  /// A feature's position in its body is the running mean of its first this-many inlier
  /// observations, then fixed (so that it cannot drift with the body's estimate). One (no
  /// refinement) by default: a part that starts moving biases its body for a few frames before
  /// its features leave, and positions refined then would keep that bias for good, which costs
  /// more than the depth noise that averaging removes (the update already weighs the noise of a
  /// feature's first observation).
  int feature_refinement_frames = 1;
  /// Noise of a feature's measured surface normal (TrackedFeature::n_CF) about where its body
  /// turns the normal it had on joining, added to both's own (TrackedFeature::normal_sigma), per
  /// axis, rad: what the fits do not know (a patch not quite the same as the feature moves). And
  /// the residual, rad, at which the robust stage of the update halves its weight (a normal
  /// across an edge, or on a curved patch).
  double normal_sigma_rad = 0.02;
  double normal_inlier_threshold_rad = 0.2;
  /// Only observations within this of where the body puts the feature refine its place.
  double refinement_threshold_m = 0.004;
  /// Standard deviations of a new body's prior, added to what its features say (rad, m).
  double initial_sigma_rotation = 0.05;
  double initial_sigma_translation = 0.01;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("ransac_iterations", &ransac_iterations)
                 .AtLeast(1)
                 .Doc("RANSAC hypotheses per search for a new body."));
    a->Visit(Field("ransac_inlier_threshold_m", &ransac_inlier_threshold_m)
                 .Unit("m")
                 .Positive()
                 .Doc("A displacement within this agrees with a hypothesis."));
    a->Visit(Field("ransac_min_spread_m2", &ransac_min_spread_m2)
                 .Unit("m^2")
                 .NonNegative()
                 .Doc("Smallest spread of a hypothesis' three points."));
    // No `seed` key: a scenario roots it at its RandomStream::kRansac.
    a->Visit(Field("inlier_threshold_m", &inlier_threshold_m)
                 .Unit("m")
                 .Positive()
                 .Doc("A feature supports its body while within this of where the body puts it."));
    a->Visit(Field("outlier_frames_to_leave", &outlier_frames_to_leave)
                 .AtLeast(1)
                 .Doc("Frames in a row outside the threshold before a feature leaves its body."));
    a->Visit(Field("min_features_new_body", &min_features_new_body)
                 .AtLeast(3)
                 .Doc("Fewest coherently moving features for a new body."));
    a->Visit(Field("min_features_small_body", &min_features_small_body)
                 .AtLeast(3)
                 .Doc("Fewest features of a body confirmed over several searches."));
    a->Visit(Field("confirm_frames_small_body", &confirm_frames_small_body)
                 .AtLeast(1)
                 .Doc("Searches in a row that must find the same small group."));
    a->Visit(Field("segment_link_distance_m", &segment_link_distance_m)
                 .Unit("m")
                 .Positive()
                 .Doc("Neighbour distance that links a new body's features into one piece."));
    a->Visit(Field("min_motion_to_segment_m", &min_motion_to_segment_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("Motion relative to their body before features can found a new one."));
    a->Visit(Field("history_frames", &history_frames)
                 .AtLeast(2)
                 .Doc("Frames of history that judge which body explains a feature."));
    a->Visit(Field("rebuild_frames", &rebuild_frames)
                 .AtLeast(2)
                 .Doc("Frames a new body's poses are rebuilt back over (to its rest)."));
    a->Visit(Field("frames_to_assign", &frames_to_assign)
                 .AtLeast(1)
                 .Doc("Frames with depth before a new feature joins a body."));
    a->Visit(Field("min_features_update", &min_features_update)
                 .AtLeast(1)
                 .Doc("Fewest measurements for an update (otherwise the body only predicts)."));
    a->Visit(Field("static_environment", &static_environment)
                 .Doc("The environment keeps its first pose (a static camera)."));
    a->Visit(Field("update_iterations", &update_iterations)
                 .AtLeast(1)
                 .Doc("Gauss-Newton iterations of each stage of the iterated EKF update."));
    a->Visit(Field("measurement_gate_sigma", &measurement_gate_sigma)
                 .Positive()
                 .Doc("The gated stage keeps measurements within this many standard deviations."));
    a->Visit(Field("process_sigma_rotation", &process_sigma_rotation)
                 .Unit("rad/s^0.5")
                 .NonNegative()
                 .Doc("Random change of the body's angular velocity over one second."));
    a->Visit(Field("process_sigma_translation", &process_sigma_translation)
                 .Unit("m/s^0.5")
                 .NonNegative()
                 .Doc("Random change of the body's linear velocity over one second."));
    a->Visit(Field("measurement_sigma_px", &measurement_sigma_px)
                 .Unit("px")
                 .Positive()
                 .Doc("Lateral measurement noise of a feature, in pixels."));
    a->Visit(Field("measurement_sigma_depth_m", &measurement_sigma_depth_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("Constant part of the axial measurement noise."));
    a->Visit(Field("measurement_sigma_depth_per_m2", &measurement_sigma_depth_per_m2)
                 .Unit("1/m")
                 .NonNegative()
                 .Doc("Quadratic part of the axial measurement noise."));
    a->Visit(Field("measurement_sigma_floor_m", &measurement_sigma_floor_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("Noise added on every axis for the unmodelled."));
    a->Visit(Field("focal_length_px", &focal_length_px)
                 .Unit("px")
                 .Positive()
                 .Doc("Focal length used for the lateral measurement noise."));
    a->Visit(Field("threshold_axial_sigmas", &threshold_axial_sigmas)
                 .NonNegative()
                 .Doc("Distance thresholds grow to this many axial noise sigmas of a feature's "
                      "depth where that is larger (0: fixed thresholds)."));
    a->Visit(Field("velocity_smoothing", &velocity_smoothing)
                 .InRange(0.0, 1.0)
                 .Doc("Weight of the newest finite-difference twist, in (0, 1]."));
    a->Check(
        "velocity_smoothing", [this] { return velocity_smoothing > 0.0; }, "must be above 0");
    a->Visit(Field("feature_refinement_frames", &feature_refinement_frames)
                 .AtLeast(1)
                 .Doc("Inlier observations averaged into a feature's position in its body."));
    a->Visit(Field("normal_sigma_rad", &normal_sigma_rad)
                 .Unit("rad")
                 .Positive()
                 .Doc("Noise of a feature's surface normal about where its body turns it."));
    a->Visit(Field("normal_inlier_threshold_rad", &normal_inlier_threshold_rad)
                 .Unit("rad")
                 .Positive()
                 .Doc("Normal residual at which the robust update halves its weight."));
    a->Visit(Field("refinement_threshold_m", &refinement_threshold_m)
                 .Unit("m")
                 .Positive()
                 .Doc("Only observations within this refine a feature's place."));
    a->Visit(Field("initial_sigma_rotation", &initial_sigma_rotation)
                 .Unit("rad")
                 .NonNegative()
                 .Doc("Rotation standard deviation of a new body's prior."));
    a->Visit(Field("initial_sigma_translation", &initial_sigma_translation)
                 .Unit("m")
                 .NonNegative()
                 .Doc("Translation standard deviation of a new body's prior."));
  }
};

/// The axial (depth) standard deviation of a depth point at depth z (metres) under `options`'
/// measurement noise: measurement_sigma_depth_m + measurement_sigma_depth_per_m2 z² +
/// measurement_sigma_floor_m.
double AxialDepthSigma(const RigidBodyTrackerOptions& options, double z);

/// Evidence on a moving body's pose beyond its features (its surface against a depth image),
/// added to the features' in the Gauss–Newton steps of the body's update.
class PoseEvidence {
 public:
  /// How the evidence weighs its residuals: first robustly (Cauchy weights, as the features'),
  /// then, `gated`, at full weight within `gate_sigma` standard deviations and none beyond.
  struct Stage {
    bool gated = false;
    double gate_sigma = 3.0;
  };
  virtual ~PoseEvidence() = default;
  /// Adds body `body_id`'s evidence at the pose X_CB to the normal equations: J^T W J to *A and
  /// J^T W r to *g, with r = measured - predicted and J the derivative of the prediction by the
  /// right perturbation [ω; v] in B. Adds nothing where it has no evidence on the body.
  virtual void Accumulate(int body_id, const Eigen::Isometry3d& X_CB, const Stage& stage,
                          Matrix6d* A, Vector6d* g) const = 0;
};

/// Tracks rigid bodies from the 3-D point features of a FeatureTracker.
///
/// Each body has an iterated extended Kalman filter over its pose on SE(3) with a right
/// (body-frame) perturbation. Prediction: constant body twist, or the joint level's prediction
/// fused in (SetMotionPrediction). Update: its supporting features are point measurements
/// p_CF = X_CB p_BF, where p_BF was fixed (refined over the first few frames) when the feature
/// joined B, and, where the feature has one, its surface normal n_CF = R_CB n_BF (which sees a
/// turn about a line of features); Cauchy weights on the residuals reject outliers. After the
/// update, features that no longer fit their body move to the body that explains their recent
/// motion; those that no body explains and that moved coherently by min_motion_to_segment_m
/// relative to their body found a new body, found by RANSAC over 3-point Kabsch hypotheses.
/// Features without depth never enter any estimate. Deterministic: the only randomness is RANSAC's
/// SplitMix64 stream of the seed.
class RigidBodyTracker {
 public:
  /// Throws std::invalid_argument for options outside their domain.
  explicit RigidBodyTracker(RigidBodyTrackerOptions options = {});

  /// One frame at `time` (seconds, non-decreasing): predicts every body, updates each with its
  /// features, reassigns features and finds new moving bodies. Features absent from `features`
  /// are forgotten. `evidence` (optional) adds to the features' in each moving body's update.
  /// Throws std::invalid_argument if time decreases or two features share an id.
  void Update(double time, const std::vector<TrackedFeature>& features,
              const PoseEvidence* evidence = nullptr);

  /// The joint level's feedback: for the next Update only, body `body_id` is predicted by fusing
  /// the constant-velocity prediction with X_CB_predicted of `covariance` (right perturbation in
  /// B, as RigidBodyEstimate::covariance). Throws std::invalid_argument for an unknown body or a
  /// covariance that is not symmetric positive definite.
  void SetMotionPrediction(int body_id, const Eigen::Isometry3d& X_CB_predicted,
                           const Matrix6d& covariance);

  /// All bodies, index = id; body 0 exists from the first Update on.
  const std::vector<RigidBodyEstimate>& bodies() const;

  /// The poses X_CB body `body_id` had over the last max_frames frames (0: all kept, the larger
  /// of history_frames and rebuild_frames), oldest first, with their times. A new body's poses
  /// before its creation are rebuilt from its features' positions then, so they reach back to
  /// before it started moving. Throws std::invalid_argument for an unknown body.
  std::vector<std::pair<double, Eigen::Isometry3d>> RecentPoses(int body_id,
                                                                int max_frames = 0) const;

  /// Moves every feature of body `absorbed` to body `kept`, at the place in `kept` where the two
  /// bodies' poses now put it: the joint level found them one part. `absorbed` stays, without
  /// features, and takes none from then on (ids do not change). Throws std::invalid_argument for
  /// unknown or equal bodies or the environment as `absorbed`.
  void Merge(int absorbed, int kept);

  /// Whether body `body_id` was merged into another (Merge). Throws std::invalid_argument for an
  /// unknown body.
  bool Merged(int body_id) const;

  /// Whether moving bodies `a` and `b` are one part found twice: their supporting features,
  /// together, moved by one rigid motion over the history window and over its second half (most
  /// of each body's within the RANSAC inlier threshold of it), and most of them moved by more
  /// than min_motion_to_segment_m. Judged on the features rather than on the bodies' poses, whose
  /// orientation is poorly known while a body has few or clustered features. False for the
  /// environment or a merged body. Throws std::invalid_argument for an unknown body.
  bool MoveAsOne(int a, int b) const;

  /// The body that feature `feature_id` belongs to, or -1 (unknown, not yet assigned, or left
  /// its body and not yet placed).
  int BodyOfFeature(int feature_id) const;

 private:
  struct FeatureState {
    int body = -1;
    Eigen::Vector3d p_BF = Eigen::Vector3d::Zero();  // In its body.
    std::optional<Eigen::Vector3d> n_BF;             // Its surface normal in its body...
    double n_BF_sigma = 0.0;                         // ...and that normal's noise, rad.
    int refinements = 0;                             // Observations averaged into p_BF.
    int outlier_frames = 0;  // Consecutive frames outside the inlier threshold.
    int depth_frames = 0;    // Frames seen with depth.
    bool seen = false;       // In the current frame (bookkeeping).
    // Ring buffer over the frame counter: position in C, or nullopt without depth.
    std::vector<std::optional<Eigen::Vector3d>> history;
  };
  struct Prediction {
    Eigen::Isometry3d X_CB;
    Matrix6d covariance;
  };
  struct BodyState {
    // Ring buffer over the frame counter: pose in C, or nullopt before the body existed.
    std::vector<std::optional<Eigen::Isometry3d>> history;
    std::optional<Prediction> prediction;
    bool retired = false;  // Merged into another body: it takes no features any more.
  };

  int KeptFrames() const;  // Length of the ring buffers.
  Matrix6d MeasurementFreeCovariance() const;
  Eigen::Matrix3d MeasurementCovariance(const Eigen::Vector3d& p_CF) const;
  /// The axial (depth) standard deviation of MeasurementCovariance, metres.
  double AxialSigma(const Eigen::Vector3d& p_CF) const;
  /// Records that a search among the leaving features found `group` (indices into
  /// `candidates`), too small for a body at once; true once the same group was found in
  /// confirm_frames_small_body searches in a row.
  bool ConfirmSmallGroup(const std::vector<int>& group,
                         const std::vector<const TrackedFeature*>& candidates);
  /// `threshold`, or threshold_axial_sigmas axial noise σ of a feature at p_CF if larger.
  double AtDepth(double threshold, const Eigen::Vector3d& p_CF) const;
  void Predict(int body, double dt);
  void Correct(int body, const std::vector<TrackedFeature>& features, double dt,
               const Eigen::Isometry3d& X_CB_before, const PoseEvidence* evidence);
  /// The most frames back, under history_frames, at which both the feature and `body` are
  /// known (and both are known now); none without such a frame.
  std::optional<int> OldestCommonLag(const FeatureState& f, int body) const;
  /// Where the feature would be now had it moved with `body` since `lag` frames ago; none where
  /// either is unknown then or now.
  std::optional<Eigen::Vector3d> PredictionSince(const FeatureState& f, int body, int lag) const;
  /// How far the feature now lies from where moving with `body` would have taken it: the larger
  /// of that since OldestCommonLag and since half as long.
  std::optional<double> HistoryResidual(const FeatureState& f, int body) const;
  /// How far apart the recent motions of bodies `a` and `b` would have taken the feature (over
  /// the longer window both know): below the fit threshold, neither explains a motion of the
  /// feature better than the other.
  std::optional<double> RecentMotionDifference(const FeatureState& f, int a, int b) const;
  void AssignAndReassign(const std::vector<TrackedFeature>& features);
  void Segment(const std::vector<TrackedFeature>& features, double time, double dt);
  void Join(FeatureState& f, int body, const TrackedFeature& feature);

  RigidBodyTrackerOptions options_;
  std::vector<RigidBodyEstimate> bodies_;
  std::vector<BodyState> body_states_;
  std::map<int, FeatureState> feature_states_;
  /// The small group the last searches found (feature ids, ascending) and in how many searches
  /// in a row.
  struct SmallGroup {
    std::vector<int> feature_ids;
    int searches = 0;
    std::int64_t last_frame = -1;
  };
  SmallGroup small_group_;
  std::vector<double> frame_times_;  // Ring buffer over the frame counter, like the histories.
  std::int64_t frame_ = -1;
  double last_time_ = 0.0;
};

}  // namespace ipsim::estimator
