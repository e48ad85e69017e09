#pragma once

/// @file
/// The dynamic part of the estimator (paper, section III-A): a joint's stiction and kinetic
/// friction from the wrist force-torque sensor, the hand's pose from the measured arm state, and
/// the joint the kinematic levels believe in.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/joint.h"
#include "common/name_value.h"
#include "common/pose.h"
#include "common/robot_signals.h"

namespace ipsim::estimator {

/// The part of the robot between the wrist sensor and the object: what the sensor carries besides
/// the load, from the robot's own description.
struct HandInertia {
  double mass_kg = 0.0;
  /// The hand's centre of mass in the sensor frame S.
  Eigen::Vector3d p_SC = Eigen::Vector3d::Zero();
  /// The gravity its weight follows, in W, m/s^2.
  Eigen::Vector3d g_W = Eigen::Vector3d(0.0, 0.0, -9.81);
};

/// One reading of the wrist sensor with the sensor frame's pose when it was taken.
struct WristSample {
  double time = 0.0;  ///< Seconds.
  /// The sensor frame S in the world, from the measured arm state and the arm's kinematics.
  common::Pose X_WS;
  common::Wrench wrench;  ///< The sensor's reading in S (its time is not used).
};

/// Parameters of FrictionEstimator. Forces in N, torques in N m, times in seconds.
struct FrictionEstimatorOptions {
  /// Samples at the start of an interaction, with the hand free, whose mean less the hand's
  /// weight and inertia is the sensor's provisional zero offset (whether or not the robot tared
  /// it); once the touch is found, every free sample before it (up to contact_samples before the
  /// touch) gives the offset.
  int offset_samples = 25;
  /// The hand's speed and acceleration come from a quadratic fit over this many samples on each
  /// side (the finite-difference acceleration of a 500 Hz pose stream is mostly noise).
  int motion_fit_half_window = 10;
  /// The working force is averaged over this many consecutive samples (odd). A linear mean: a
  /// grasp that rings over a few samples keeps its mean load.
  int force_smoothing_samples = 3;
  /// The joint slides (for the kinetic fit) where the hand moves along it faster than this: m/s
  /// for a prismatic joint, and this over the hand's lever for a revolute one.
  double sliding_speed = 0.05;
  /// Sliding samples whose hand acceleration along the joint exceeds this (m/s^2, over the lever
  /// for a revolute joint) are left out of the kinetic fit: impacts and the grasp's slack.
  double max_sliding_acceleration = 1.0;
  /// The kinetic fit's residuals beyond this many robust standard deviations get no weight.
  double outlier_sigma = 3.0;
  /// Consecutive samples are correlated by the smoothing and the sensor's dynamics: the fits count
  /// one independent sample per this many.
  int correlated_samples = 10;
  /// The hand touches the object from the first of contact_samples samples in a row whose
  /// compensated force exceeds contact_force (N): samples before (the free hand on its way, whose
  /// compensation is never exact) do not enter the fits.
  double contact_force = 0.5;
  int contact_samples = 25;
  /// The hand rests while it moves along the joint slower than creep_speed (m/s, over the lever
  /// for a revolute joint) for rest_samples samples in a row; a load that rises after a rest under
  /// the hand's pull is a break-away.
  double creep_speed = 0.001;
  int rest_samples = 50;
  /// The sensor's white noise per channel, and the ranges whose end marks a saturated channel (the
  /// ATI Gamma's; see sensors/force_torque_sensor.h).
  double force_noise_std = 0.05;
  double torque_noise_std = 0.0025;
  Eigen::Vector3d force_range{130.0, 130.0, 400.0};
  Eigen::Vector3d torque_range{10.0, 10.0, 10.0};
  /// Standard deviation of the friction Gaussians when nothing was measured (a prior as wide as
  /// the household mechanisms of the paper): N, or N m for a revolute joint.
  double prior_std = 5.0;
  double prior_std_revolute = 1.0;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(
        Field("offset_samples", &offset_samples)
            .AtLeast(1)
            .Doc("Samples with the hand free at an interaction's start that give the sensor's "
                 "provisional offset (the free samples before the touch give the final one)."));
    a->Visit(Field("motion_fit_half_window", &motion_fit_half_window)
                 .AtLeast(1)
                 .Doc("Samples on each side of the quadratic fit of the hand's motion."));
    a->Visit(Field("force_smoothing_samples", &force_smoothing_samples)
                 .AtLeast(1)
                 .Doc("Consecutive samples the working force is averaged over (odd)."));
    a->Visit(Field("sliding_speed", &sliding_speed)
                 .Unit("m/s")
                 .Positive()
                 .Doc("Hand speed along the joint above which it slides (over the lever for a "
                      "revolute joint)."));
    a->Visit(Field("max_sliding_acceleration", &max_sliding_acceleration)
                 .Unit("m/s^2")
                 .Positive()
                 .Doc("Hand acceleration along the joint beyond which a sample is not fitted."));
    a->Visit(Field("contact_force", &contact_force)
                 .Unit("N")
                 .Positive()
                 .Doc("Compensated force from which the hand touches the object."));
    a->Visit(Field("contact_samples", &contact_samples)
                 .AtLeast(1)
                 .Doc("Samples in a row above contact_force that mark the touch."));
    a->Visit(Field("creep_speed", &creep_speed)
                 .Unit("m/s")
                 .Positive()
                 .Doc("Hand speed along the joint below which it rests."));
    a->Visit(Field("rest_samples", &rest_samples)
                 .AtLeast(1)
                 .Doc("Samples in a row below creep_speed that make a rest."));

    a->Visit(Field("outlier_sigma", &outlier_sigma)
                 .Positive()
                 .Doc("Robust standard deviations beyond which a residual gets no weight."));
    a->Visit(Field("correlated_samples", &correlated_samples)
                 .AtLeast(1)
                 .Doc("Consecutive samples counted as one independent one."));
    a->Visit(Field("force_noise_std", &force_noise_std)
                 .Unit("N")
                 .Positive()
                 .Doc("White noise of a force channel."));
    a->Visit(Field("torque_noise_std", &torque_noise_std)
                 .Unit("N m")
                 .Positive()
                 .Doc("White noise of a torque channel."));
    a->Visit(Field("force_range", &force_range)
                 .Unit("N")
                 .Positive()
                 .Doc("Force channels at +-range are saturated."));
    a->Visit(Field("torque_range", &torque_range)
                 .Unit("N m")
                 .Positive()
                 .Doc("Torque channels at +-range are saturated."));
    a->Visit(Field("prior_std", &prior_std)
                 .Unit("N")
                 .Positive()
                 .Doc("Spread of a prismatic joint's friction before any measurement."));
    a->Visit(Field("prior_std_revolute", &prior_std_revolute)
                 .Unit("N m")
                 .Positive()
                 .Doc("Spread of a revolute joint's friction before any measurement."));
  }
};

/// One Gaussian over a friction parameter (N, or N m for a revolute joint).
struct FrictionGaussian {
  double mean = 0.0;
  double std = 0.0;
  bool measured = false;  ///< False: the prior (mean 0, FrictionEstimatorOptions::prior_std).
};

/// What the wrist sensor says about one joint.
struct FrictionEstimate {
  /// The working force at which the joint at rest broke away.
  FrictionGaussian stiction;
  /// The working force that resists it sliding, with the viscous part taken out.
  FrictionGaussian kinetic;
  /// Viscous damping (N s/m or N m s/rad), where the joint slid at speeds different enough to
  /// tell it from the kinetic friction; otherwise measured = false and the kinetic part holds it.
  FrictionGaussian damping;
  /// The inertia the hand moved along the joint (kg or kg m^2), a by-product of the kinetic fit.
  double inertia = 0.0;
  int interactions = 0;  ///< Interactions that measured something.
  int samples = 0;       ///< Usable samples in all.
  /// Why a part was not measured (no samples, no sliding, no break-away seen); empty if all was.
  std::string note;
};

/// Estimates the friction of the joint an interaction moves from the wrench the hand applies to
/// it.
///
/// Per sample, the wrench on the object is what the sensor reads (less its offset) with the hand's
/// weight and inertia taken out, the hand's acceleration from a local quadratic fit of the sensor
/// frame's positions. Projected on the joint (the force along a prismatic axis, the torque about
/// a revolute axis through its point), it is the working force τ. While the joint slides (the
/// hand moving along it) τ = F_k sign(q̇) + c q̇ + m q̈, fitted by robust least squares: F_k is the
/// kinetic friction, c the damping and m the inertia moved. A joint at rest that the hand loads
/// breaks away when τ reaches its stiction: the first peak of τ, in the direction of the motion,
/// above the kinetic level and before the hand moves at its full speed. Each interaction gives
/// Gaussians whose spread comes from the sensor's noise, the residuals and the joint's axis and
/// point uncertainty; several interactions fuse by their inverse variances.
///
/// Bad samples never crash it: a non-finite reading or pose and a saturated channel drop the
/// sample; an interaction with too few samples, without sliding or without a break-away leaves
/// that part at the prior, and the note says why.
class FrictionEstimator {
 public:
  /// Throws std::invalid_argument for a non-finite or negative mass or options outside their
  /// domain.
  explicit FrictionEstimator(HandInertia hand, FrictionEstimatorOptions options = {});

  /// The hand is free of the object and at rest now: the next offset_samples samples give the
  /// sensor's offset, and the samples after them belong to a new interaction.
  void BeginInteraction();

  /// Adds one sample (times must not decrease; a sample before the first BeginInteraction starts
  /// one). Unusable samples are counted and dropped.
  void Add(const WristSample& sample);

  /// The friction of `joint` (prismatic or revolute, in W) from every interaction so far, its axis
  /// uncertain by `axis_std` (rad, about any direction normal to it) and, for a revolute joint, its
  /// point by `point_std` (m, per axis).
  FrictionEstimate Estimate(const common::JointModel& joint, double axis_std = 0.0,
                            const Eigen::Vector3d& point_std = Eigen::Vector3d::Zero()) const;

  /// Samples added and dropped so far.
  int num_samples() const { return num_samples_; }
  int num_dropped() const { return num_dropped_; }

 private:
  /// A usable sample, with what does not depend on the joint worked out.
  struct Point {
    double time = 0.0;
    common::Pose X_WS;
    common::Wrench reading;  // Raw, in S.
    // From the quadratic fit; valid once `fitted`.
    Eigen::Vector3d v_WS = Eigen::Vector3d::Zero(), a_WS = Eigen::Vector3d::Zero();
    bool fitted = false;
    // The wrench the hand applies to the object, the offset, the hand's weight and its inertia
    // taken out (force, and torque about S's origin, in W); valid once `compensated`.
    Eigen::Vector3d force_W = Eigen::Vector3d::Zero(), torque_W = Eigen::Vector3d::Zero();
    bool compensated = false;
  };
  struct Interaction {
    std::vector<Point> points;
    size_t fitted_count = 0;  // Points [0, fitted_count) had their chance of a fit.
    bool offset_known = false;
    Eigen::Vector3d force_offset_S = Eigen::Vector3d::Zero();
    Eigen::Vector3d torque_offset_S = Eigen::Vector3d::Zero();
    // The touch: compensated points in a row above contact_force so far, and the first point of
    // the first such run of contact_samples (the largest size_t until there is one).
    int above_contact_force = 0;
    size_t first_contact = static_cast<size_t>(-1);
  };
  struct Part {
    FrictionGaussian stiction, kinetic, damping;
    double inertia = 0.0;
    int samples = 0;
    std::string note;
  };

  void FitMotion(Interaction* interaction, size_t index) const;
  /// The hand's weight and inertia at a fitted point, as the sensor reads them in S.
  common::Wrench FreeHandReading(const Point& point) const;
  /// The sensor's offset: the mean over the fitted points of [begin, end) of what they read
  /// beyond the free hand's weight and inertia. False if none was fitted.
  bool EstimateOffset(Interaction* interaction, size_t begin, size_t end) const;
  /// Works out the point's wrench on the object from the offset, and looks for the touch.
  void Compensate(Interaction* interaction, size_t index) const;
  Part EstimateInteraction(const Interaction& interaction, const common::JointModel& joint) const;

  HandInertia hand_;
  FrictionEstimatorOptions options_;
  std::vector<Interaction> interactions_;
  int num_samples_ = 0;
  int num_dropped_ = 0;
  double last_time_ = -1e300;
};

}  // namespace ipsim::estimator
