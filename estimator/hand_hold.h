#pragma once

/// @file
/// Which moving part the robot's hand holds, judged from the hand's measured pose and the
/// rigid-body level's poses: the robot's own arm then tells where that part is while the camera
/// sees too little of it (a door leaf turning edge-on, a far part with few features) and where it
/// was before the camera found it.

#include <deque>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "common/name_value.h"
#include "estimator/rigid_body_tracker.h"

namespace ipsim::estimator {

/// Parameters of HandHold. Distances in metres, angles in radians.
struct HandHoldOptions {
  /// Whether the hand's pose carries the part it holds at all.
  bool enabled = true;
  /// Consecutive frames over which a body, well seen in each, must keep its pose in the hand's
  /// frame S while the hand moves, to be taken as held.
  int frames = 10;
  /// Supporting features a body needs in each of those frames.
  int min_features = 10;
  /// The body's pose in S may scatter this much about its mean over those frames (position and
  /// angle): what a firm grasp and the tracking noise of a well-seen part allow.
  double max_position_scatter = 0.01;
  double max_angle_scatter = 0.03;
  /// The hand must move at least this far over those frames: a hand at rest beside a resting
  /// part holds nothing that could be told.
  double min_hand_motion = 0.03;
  /// A hold ends after this many consecutive well-seen frames with the body's pose in S farther
  /// than twice the scatter bounds from the hold's: the part slipped or was let go.
  int slip_frames = 5;
  /// The hand is at rest (before it moved the part) over this many consecutive frames within
  /// rest_distance and rest_angle of each other.
  int rest_frames = 4;
  double rest_distance = 0.003;
  double rest_angle = 0.01;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("enabled", &enabled)
                 .Doc("Let the hand's measured pose carry the part it is found to hold."));
    a->Visit(Field("frames", &frames)
                 .AtLeast(2)
                 .Doc("Frames a well-seen body must keep its pose in the hand's frame to be "
                      "taken as held."));
    a->Visit(Field("min_features", &min_features)
                 .AtLeast(3)
                 .Doc("Supporting features a body needs in each of those frames."));
    a->Visit(Field("max_position_scatter", &max_position_scatter)
                 .Unit("m")
                 .Positive()
                 .Doc("Scatter of the body's position in the hand's frame over those frames."));
    a->Visit(Field("max_angle_scatter", &max_angle_scatter)
                 .Unit("rad")
                 .Positive()
                 .Doc("Scatter of the body's orientation in the hand's frame over those frames."));
    a->Visit(Field("min_hand_motion", &min_hand_motion)
                 .Unit("m")
                 .Positive()
                 .Doc("How far the hand must move over those frames."));
    a->Visit(Field("slip_frames", &slip_frames)
                 .AtLeast(1)
                 .Doc("Consecutive well-seen frames off the hold's pose that end it."));
    a->Visit(Field("rest_frames", &rest_frames)
                 .AtLeast(2)
                 .Doc("Frames of the hand within the rest bounds that make it at rest."));
    a->Visit(Field("rest_distance", &rest_distance)
                 .Unit("m")
                 .Positive()
                 .Doc("Position bound of the hand at rest."));
    a->Visit(Field("rest_angle", &rest_angle)
                 .Unit("rad")
                 .Positive()
                 .Doc("Orientation bound of the hand at rest."));
  }
};

/// The part the robot's hand holds, if any, and where the hand puts it.
///
/// Each frame gets the hand's pose X_CS (the wrist sensor's frame S in the camera frame C, from
/// the measured arm state and the arm's kinematics) and, after the rigid-body level's update,
/// every body's pose X_CB. A moving body that is well seen over HandHoldOptions::frames frames
/// while its pose in S, X_SB = X_CS⁻¹ X_CB, stays put and the hand moves is held; X_SB of the
/// hold is the mean over those frames (refreshed while the body stays well seen and put). From
/// then on X_CS X_SB is the body's pose at any frame with a hand pose, also at frames before
/// the hold was found, back to where the hand was at rest.
class HandHold {
 public:
  /// Throws std::invalid_argument for options outside their domain.
  explicit HandHold(HandHoldOptions options = {});

  /// The hand's pose at the frame at `time` (times increasing; an equal time replaces).
  void AddHandPose(double time, const Eigen::Isometry3d& X_CS);

  /// Judges the hold after the rigid-body level's update at `time`, from its bodies now. A held
  /// body that was merged into another is let go (its frame no longer exists).
  void Update(double time, const RigidBodyTracker& bodies);

  /// Forgets the hold and the hand's past: the hand let go (a new interaction begins).
  void Release();

  /// The held body's id, or -1.
  int held_body() const { return held_body_; }

  /// Where the hand puts the held body (X_CB) at the frame at `time`; nullopt without a hold or
  /// a hand pose at that time.
  std::optional<Eigen::Isometry3d> HeldPose(double time) const;

  /// The held body's poses X_CB where the hand put it at the frames before `time`, from the
  /// latest frame at which the hand was at rest on (oldest first); empty without a hold or if
  /// the hand was not seen at rest before `time`.
  std::vector<std::pair<double, Eigen::Isometry3d>> PosesSinceHandRest(double time) const;

  /// The scatter of the hold's pose in S (position m, angle rad) when it was last refreshed.
  double position_scatter() const { return position_scatter_; }
  double angle_scatter() const { return angle_scatter_; }

 private:
  struct Observation {
    double time = 0.0;
    Eigen::Isometry3d X_SB;
    int support = 0;
  };
  /// Whether `history` (the latest frames of one body) shows it held: then its mean X_SB and
  /// scatter.
  bool Holds(const std::deque<Observation>& history, Eigen::Isometry3d* X_SB_mean,
             double* position_scatter, double* angle_scatter) const;

  HandHoldOptions options_;
  std::map<double, Eigen::Isometry3d> X_CS_;  ///< By frame time.
  /// The latest `frames` observations of every moving body with a hand pose at their frame.
  std::map<int, std::deque<Observation>> history_;
  int held_body_ = -1;
  Eigen::Isometry3d X_SB_held_ = Eigen::Isometry3d::Identity();
  double position_scatter_ = 0.0, angle_scatter_ = 0.0;
  int slipping_frames_ = 0;
};

}  // namespace ipsim::estimator
