#pragma once

/// @file
/// The estimator's belief over the articulated object x_ao (paper, section III-A): for each joint
/// it found, the probabilities of its types and a Gaussian over each type's parameters, in the
/// world frame W. The selector samples objects from it. This estimator fills in the
/// kinematic part; link shapes and friction arrive with the shape and dynamics estimators.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/joint.h"
#include "common/random.h"
#include "estimator/friction_estimator.h"
#include "estimator/joint_model_estimator.h"
#include "estimator/shape_reconstructor.h"
#include "world/articulated_object.h"

namespace ipsim::estimator {

/// The belief about one joint between two tracked bodies, expressed in the world frame W.
struct JointBelief {
  int parent_body = 0;  ///< Tracked body id of the parent (0: the static environment).
  int child_body = 0;   ///< Tracked body id of the moving part.
  /// Probabilities indexed by common::JointType (rigid, prismatic, revolute, disconnected); sum 1.
  std::array<double, 4> probabilities{1.0, 0.0, 0.0, 0.0};
  common::JointType most_probable = common::JointType::kRigid;

  /// The prismatic hypothesis: axis in W with its tangent covariance on S² (TangentBasisS2).
  bool prismatic_valid = false;
  Eigen::Vector3d prismatic_axis_W = Eigen::Vector3d::UnitX();
  Eigen::Matrix2d prismatic_axis_covariance = Eigen::Matrix2d::Identity();
  double prismatic_q = 0.0, prismatic_q_std = 0.0;  ///< Metres, from the first observation.
  double prismatic_q_min = 0.0, prismatic_q_max = 0.0;

  /// The revolute hypothesis: axis and a point on it in W, with their uncertainties.
  bool revolute_valid = false;
  Eigen::Vector3d revolute_axis_W = Eigen::Vector3d::UnitZ();
  Eigen::Matrix2d revolute_axis_covariance = Eigen::Matrix2d::Identity();
  Eigen::Vector3d revolute_point_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d revolute_point_std = Eigen::Vector3d::Zero();
  double revolute_radius = 0.0, revolute_radius_std = 0.0;
  double revolute_q = 0.0, revolute_q_std = 0.0;  ///< Radians, from the first observation.
  double revolute_q_min = 0.0, revolute_q_max = 0.0;

  /// Where the child body's frame was at its first observation, in W: the grasp point of later
  /// actions is placed relative to it.
  Eigen::Vector3d p_WChild_first = Eigen::Vector3d::Zero();

  double entropy = 0.0;  ///< Nats, as JointEstimate::entropy.
  int num_measurements = 0;
  /// The dynamic part (FrictionEstimator, for the most probable type): the load that breaks the
  /// joint away from rest, the friction while it slides and its viscous damping (N or N m, N s/m
  /// or N m s/rad). Only the joint the hand moved (the belief's first) is measured; the others,
  /// and a joint without wrist samples, keep the wide prior, and friction_note says why.
  FrictionGaussian stiction, kinetic, damping;
  std::string friction_note;
  /// Nats: the differential entropy of the three friction Gaussians (part of Belief::Entropy()).
  double friction_entropy = 0.0;
  /// The largest displacement of the child from its first observation (m, rad).
  double motion_translation = 0.0;
  double motion_rotation = 0.0;
};

/// The belief over x_ao at one time: every joint between a moving body and its parent.
struct Belief {
  double time = 0.0;
  std::vector<JointBelief> joints;
  /// The tracked bodies' meshes (ArticulationEstimator::ReconstructShapes), the environment
  /// first; empty in the per-frame beliefs.
  std::vector<BodyShape> shapes;

  /// The belief's entropy, nats: the sum of its joints' (independent) kinematic and friction
  /// entropies; 0 with no joint.
  double Entropy() const;
};

/// One sample of the kinematic part of x_ao from a belief joint: its type, and for a prismatic or
/// revolute type a joint description of the world's kind (axis in W, X_PJ in W, q).
struct JointSample {
  common::JointType type = common::JointType::kRigid;
  /// Set for prismatic and revolute samples: a joint whose parent is the world-fixed environment
  /// link and whose frame J sits at the sampled axis (for revolute on the sampled point), with
  /// axis_J the sampled axis and q0 the sampled configuration, its observed range as limits, and
  /// friction drawn from the belief's Gaussians (kinetic friction clamped at 0, stiction at the
  /// kinetic friction, damping at 0 and only where it was measured: otherwise the kinetic
  /// friction holds it).
  std::optional<world::Joint> joint;
};

/// The name a sampled object gives the joint of `belief`: "joint_<parent body>_<child body>"
/// (its links are "body_<id>").
std::string SampledJointName(const JointBelief& belief);

/// Draws a joint type from `belief`'s probabilities and its parameters from that type's Gaussian
/// (axis by retraction on S² of a tangent draw, point and configuration additively), with draws
/// from `rng` only, so a fixed seed gives a fixed sample.
JointSample SampleJoint(const JointBelief& belief, common::SplitMix64& rng);

/// The joint a belief joint most probably is, at its parameters' means: the joint a robot's
/// action follows. Unset when the most probable type is rigid or disconnected, or its parameters
/// were never identified.
std::optional<common::JointModel> MostProbableJointModel(const JointBelief& belief);

/// The assumptions that complete a sampled object where the belief says nothing.
struct ObjectSampleOptions {
  /// Mass of every moving link, kg; its inertia is that of a uniform solid box filling the
  /// mesh's bounds (world::InertialFromShapes). The camera does not see mass.
  double link_mass = 2.0;
  /// Whether the environment's unseen space (BodyShape::unseen_W) is solid: a mesh shape named
  /// kUnseenSpaceName on the environment link, solid some centimetres behind its boundary, so
  /// that a hand in the model meets what the camera could not rule out.
  bool unseen_space_solid = true;
  /// Whether a moving part's solid goes on into the space beyond its seen borders that no view
  /// saw (BodyShape::extended_solid_S) or ends at them (BodyShape::solid_S). The selector's
  /// models take it solid: where the hand hid a bar's back, that is what it is.
  bool extended_solid = true;
};

/// The name (world::Mesh::file) of the environment's unseen-space shape in a sampled object.
inline constexpr const char* kUnseenSpaceName = "unseen space";

/// A whole articulated object drawn from `belief`, that the world simulates directly: the
/// environment as the root link "body_0" (welded at the world origin, so its frame is W) with
/// its unseen space (ObjectSampleOptions) and the environment's mesh, which is left out where the
/// unseen space is a solid grid (that solid begins on the environment's seen surface), and per
/// belief joint a
/// SampleJoint draw (from stream DeriveSeed(seed, joint index)) with its child link "body_<id>"
/// carrying the body's mesh in the link frame, placed at the sampled configuration. A rigid draw
/// welds the child where it is now; a disconnected one leaves it out. Links without a mesh have no
/// shapes.
world::ArticulatedObject SampleObject(const Belief& belief, std::uint64_t seed,
                                      const ObjectSampleOptions& options = {});

}  // namespace ipsim::estimator
