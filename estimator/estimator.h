#pragma once

/// @file
/// The multi-level recursive estimator (Martín-Martín and Brock's, the paper's reference [19]):
/// each RGB-D frame goes through feature tracking, rigid-body tracking and joint-model
/// estimation, and the joint level's prediction feeds back into the rigid-body level as its
/// motion model. It sees only what a robot backend delivers (frames and the camera's
/// calibration), never the simulator's ground truth.

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "common/camera.h"
#include "common/rgbd_frame.h"
#include "estimator/belief.h"
#include "estimator/feature_tracker.h"
#include "estimator/friction_estimator.h"
#include "estimator/hand_hold.h"
#include "estimator/joint_model_estimator.h"
#include "estimator/rigid_body_tracker.h"
#include "estimator/shape_reconstructor.h"
#include "estimator/surface_alignment.h"

namespace ipsim::estimator {

/// Options of the whole estimator.
struct EstimatorOptions {
  FeatureTrackerOptions features;
  RigidBodyTrackerOptions bodies;
  JointModelOptions joints;
  FrictionEstimatorOptions friction;
  ShapeOptions shapes;
  HandHoldOptions hand_hold;
  SurfaceAlignmentOptions surface_alignment;
  /// Whether the joint level's prediction of a body's pose is fed back as its motion model.
  bool feed_back_joint_prediction = true;
  /// Standard deviations of that fed-back prediction ([ω; v] tangent, rad and m).
  double prediction_rotation_sigma = 0.02;
  double prediction_translation_sigma = 0.01;
  /// Floors of the measurement noise handed to the joint level, whatever the rigid-body
  /// covariance says (it does not model the depth noise's correlation across features).
  double min_position_sigma = 0.003;
  double min_rotation_sigma = 0.03;

  /// A body supported by fewer features than this is tracked but not handed to the joint level;
  /// where the hand holds it (HandHold), the hand's pose is handed instead.
  int min_body_features = 6;
  /// Fewest features, tracked since the same first frame, from whose centroid the motion a body
  /// made before it was segmented is recovered.
  int min_first_pose_features = 4;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("features", &features).Doc("Level 1: feature tracking."));
    a->Visit(Field("bodies", &bodies).Doc("Level 2: rigid-body tracking."));
    a->Visit(Field("joints", &joints).Doc("Level 3: joint models per body pair."));
    a->Visit(Field("friction", &friction).Doc("Stiction and friction from the wrist wrench."));
    a->Visit(
        Field("shapes", &shapes).Doc("Link shapes from the depth points that move with them."));
    a->Visit(Field("hand_hold", &hand_hold)
                 .Doc("The part the robot's hand holds, carried by the hand's measured pose."));
    a->Visit(Field("surface_alignment", &surface_alignment)
                 .Doc("Moving bodies' surfaces aligned with each depth image."));
    a->Visit(Field("feed_back_joint_prediction", &feed_back_joint_prediction)
                 .Doc("Feed the joint level's prediction back as the bodies' motion model."));
    a->Visit(Field("prediction_rotation_sigma", &prediction_rotation_sigma)
                 .Unit("rad")
                 .Positive()
                 .Doc("Rotation standard deviation of that fed-back prediction."));
    a->Visit(Field("prediction_translation_sigma", &prediction_translation_sigma)
                 .Unit("m")
                 .Positive()
                 .Doc("Translation standard deviation of that fed-back prediction."));
    a->Visit(Field("min_position_sigma", &min_position_sigma)
                 .Unit("m")
                 .Positive()
                 .Doc("Floor of the position noise handed to the joint level."));
    a->Visit(Field("min_rotation_sigma", &min_rotation_sigma)
                 .Unit("rad")
                 .Positive()
                 .Doc("Floor of the rotation noise handed to the joint level."));
    a->Visit(Field("min_body_features", &min_body_features)
                 .AtLeast(1)
                 .Doc("Bodies with fewer supporting features are not handed to the joint level."));
    a->Visit(Field("min_first_pose_features", &min_first_pose_features)
                 .AtLeast(1)
                 .Doc("Fewest features from the same first frame that recover a body's motion "
                      "before it was "
                      "segmented."));
  }
};

/// What the estimator knows after one frame.
struct FrameEstimate {
  double time = 0.0;
  int num_features = 0;     ///< Features tracked in the image.
  int num_features_3d = 0;  ///< Of those, with valid depth.
  int num_bodies = 0;       ///< Rigid bodies including the static environment.
  Belief belief;            ///< The belief after this frame (in W).
  double entropy = 0.0;     ///< belief.Entropy(): every joint's.
  /// The entropy of the belief's first joint (the one seen moving most), the ordinate of the
  /// paper's entropy-vs-motion figure; 0 without a joint.
  double joint_entropy = 0.0;
  /// The largest motion of the belief's first joint seen so far (translation m, rotation rad):
  /// the abscissa of the paper's entropy-vs-motion figure.
  double motion_translation = 0.0;
  double motion_rotation = 0.0;
};

/// The estimator, frame by frame. Not copyable (it owns tracking state); one per stream.
class ArticulationEstimator {
 public:
  /// An estimator for frames of `camera`, a static calibrated camera.
  explicit ArticulationEstimator(const common::CameraCalibration& camera,
                                 EstimatorOptions options = {});
  ArticulationEstimator(const ArticulationEstimator&) = delete;
  ArticulationEstimator& operator=(const ArticulationEstimator&) = delete;

  /// Processes one frame (times must increase) and returns the estimate after it. A frame of the
  /// wrong size throws std::invalid_argument; a frame without any valid depth is processed (the
  /// bodies coast on their motion models) and never produces NaN.
  /// `ignore` (optional, width * height) is nonzero on the pixels that show the robot itself.
  FrameEstimate ProcessFrame(const common::RgbdFrame& frame,
                             const std::vector<std::uint8_t>* ignore = nullptr);

  /// The hand between the wrist sensor and the object (the robot's description): from now on the
  /// wrist samples estimate the friction of the joint the hand moves. Without it the belief's
  /// friction stays at the prior.
  void SetHand(const HandInertia& hand);

  /// The box the robot's hand fills (fingers at any curl) in the wrist sensor's frame S: from
  /// now on, the space it passes through (at each frame, where the latest wrist sample put it)
  /// is free space to the unseen-space boundary, as a camera seeing through it would tell. The
  /// robot's pixels never count as seen, so without it the hand's own shadow stays unseen.
  void SetHandVolume(const Eigen::AlignedBox3d& box_S);

  /// The hand is free of the object and at rest now: a new interaction starts (see
  /// FrictionEstimator::BeginInteraction; the hand holds nothing).
  void BeginInteraction();

  /// One wrist reading with the sensor's pose then; it enters the belief of the next frame.
  /// The pose tells which part the hand holds (HandHold) also without SetHand; the wrench is
  /// ignored without it, and unusable samples are dropped (FrictionEstimator::Add).
  void AddWristSample(const WristSample& sample);

  /// The belief after the latest frame. Its shapes are empty: meshing costs far more than a
  /// frame, so it happens only on request (ReconstructShapes).
  Belief CurrentBelief() const;

  /// The meshes of the environment (first) and of every moving body, from the depth points
  /// gathered so far, placed where the bodies are now, with the moving bodies' solids and the
  /// environment's unseen space (ShapeReconstructor::Reconstruct; a body found after it started
  /// moving rests where its joint estimate puts it at configuration 0).
  std::vector<BodyShape> ReconstructShapes() const;

  /// The rigid bodies tracked now (body 0 is the environment), in the camera frame.
  const std::vector<RigidBodyEstimate>& bodies() const { return bodies_.bodies(); }

 private:
  struct PairState {
    JointModelEstimator joint;
    Eigen::Vector3d p_WChild_first = Eigen::Vector3d::Zero();
    /// Centroid, in the parent's frame, of the child's features tracked since their first frame:
    /// then, and when the child was segmented.
    bool has_motion_before_segmentation = false;
    Eigen::Vector3d p_A_first = Eigen::Vector3d::Zero();
    Eigen::Vector3d p_A_segmented = Eigen::Vector3d::Zero();
    /// Every measurement the joint level got, in order, until it has seen the child's motion
    /// from rest: it is fed again behind the hand's poses from rest once the hand is found to
    /// hold the child (RebuildFromHandRest).
    std::vector<JointMeasurement> fed = {};
    /// Whether the joint level saw the child's motion from rest (from its rebuilt poses or from
    /// the hand's).
    bool from_rest = false;
    bool rebuilt_from_hand = false;
  };

  /// Hands `m` to the pair's joint level and keeps it.
  static void Feed(const JointMeasurement& m, PairState* pair);
  /// The child's pose from the hand that holds it, relative to the environment at `time`.
  std::optional<JointMeasurement> HandMeasurement(const RigidBodyEstimate& environment,
                                                  double time) const;
  /// The measurement of the held child at X_CB (where the hand put it at `time`).
  JointMeasurement HandMeasurement(const RigidBodyEstimate& environment, double time,
                                   const Eigen::Isometry3d& X_CB) const;
  /// Restarts the pair's joint level from the hand's rest before its first measurement, with
  /// the held child's poses from the hand up to there, then everything it was fed; false (and
  /// nothing changed) where the hand was not seen at rest or disagrees with that measurement.
  bool RebuildFromHandRest(const RigidBodyEstimate& environment, PairState* pair) const;

  /// Feeds the child's rebuilt poses relative to the parent to the pair's joint level; false if
  /// there were none. `from_rest`: whether they start at rest; `X_AB_first_fed`: the first fed.
  bool FeedPosesSinceRest(const RigidBodyEstimate& parent, const RigidBodyEstimate& child,
                          const JointMeasurement& now, PairState* pair, bool* from_rest,
                          Eigen::Isometry3d* X_AB_first_fed) const;
  void RecordMotionBeforeSegmentation(const RigidBodyEstimate& parent,
                                      const RigidBodyEstimate& child, PairState* pair) const;

  /// Every pair's joint estimate of this frame, by (parent, child) id.
  using PairEstimates = std::map<std::pair<int, int>, JointEstimate>;

  void UpdateJoints(double time);
  PairEstimates EstimatePairs() const;
  void MergeSplitParts(const PairEstimates& estimates);
  /// Whether moving bodies `a` and `b` moved as one over the tracker's recent frames.
  bool MovedTogether(int a, int b) const;
  void FeedBackPredictions(double time);
  Belief MakeBelief(double time, const PairEstimates& estimates) const;
  /// The friction of `joint` (its most probable type) from the wrist samples so far.
  void EstimateFriction(JointBelief* joint) const;
  void KeepFrictionPrior(JointBelief* joint, const std::string& note) const;
  JointBelief ToWorld(int parent, int child, const PairState& pair,
                      const JointEstimate& estimate) const;

  common::CameraIntrinsics camera_;
  Eigen::Isometry3d X_WC_;
  EstimatorOptions options_;
  FeatureTracker features_;
  RigidBodyTracker bodies_;
  SurfaceAlignment surface_;
  /// The first 3-D position of every feature (in C), to recover the motion a body made before
  /// it was segmented from the environment.
  std::map<int, Eigen::Vector3d> first_position_C_;
  std::map<int, double> first_time_;
  /// Joint estimators per (parent body id, child body id).
  std::map<std::pair<int, int>, PairState> pairs_;
  std::optional<FrictionEstimator> friction_;
  std::optional<Eigen::AlignedBox3d> hand_volume_S_;
  std::optional<common::Pose> latest_X_WS_;  ///< Of the latest wrist sample.
  double latest_wrist_time_ = -1e300;
  HandHold hand_hold_;
  ShapeReconstructor shapes_;
  double last_time_ = -1e300;
  Belief belief_;  ///< After the latest frame.
};

}  // namespace ipsim::estimator
