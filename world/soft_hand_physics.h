#pragma once

/// @file
/// The soft hand's bodies and force laws, independent of any multibody engine: its inertias and
/// joint frames, the pseudo-joint torque, the hand-object contact force, the wrist spring and the
/// contact primitives. Simbody's hand (world/simbody_hand.h) and the selector's discrete stepper
/// (world/hand_object_stepper.h) both build on these, so that they simulate the same physics.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/pose.h"
#include "world/articulated_object.h"
#include "world/contact_geometry.h"
#include "world/soft_hand.h"

namespace ipsim::world {

/// The palm's inertia in the hand frame H: a box behind the contact face.
Inertial PalmInertial(const SoftHandDescription& hand);

/// The whole hand's mass and centre of mass in H with its fingers straight (joint angles 0): what
/// a wrist sensor carries besides the load. (Curled fingers move the centre by a few millimetres.)
Inertial HandInertialStraight(const SoftHandDescription& hand);

/// One finger (or the thumb) as a chain of segments on pin joints.
struct FingerChain {
  /// Position of the chain's root along x_H, metres.
  double x = 0.0;
  /// +1 for a finger on the palm's +y edge, -1 for the thumb on its -y edge.
  double sign = 1.0;
};

/// Every chain: the fingers in order along x, then the thumb.
std::vector<FingerChain> FingerChains(const SoftHandDescription& hand);

/// Where every finger segment's frame lies in the hand frame H with the fingers straight (joint
/// angles 0, where a segment's frame is its parent's only moved to the joint's location): chains
/// in FingerChains() order, root to tip, as HandContactShape::body numbers them from 1.
std::vector<Eigen::Vector3d> StraightSegmentOrigins(const SoftHandDescription& hand);

/// The inertia of one segment of `chain` in its own frame (the segment frame coincides with its
/// parent's at joint angle 0; the segment extends along sign * y).
Inertial SegmentInertial(const SoftHandDescription& hand, const FingerChain& chain);

/// The pin joint of segment `index` (0 at the palm) of `chain` in its parent's frame (the palm's
/// for index 0, else the previous segment's): it turns about sign * x through this point. A
/// positive angle curls the segment towards +z_H, in front of the palm.
Eigen::Vector3d SegmentJointLocation(const SoftHandDescription& hand, const FingerChain& chain,
                                     int index);

/// The torque on a pseudo-joint at angle q (rad) and rate u (rad/s) under actuation `pressure`
/// (clamped to [0, 1]): actuation, bending spring and damper, and a stiff Hunt-Crossley range
/// stop (an order of magnitude above the bending spring, dissipation 1 s/rad) that never pulls.
double FingerJointTorque(const SoftHandDescription& hand, double pressure, double q, double u);

/// d(FingerJointTorque)/dq and d/du at (q, u), for implicit integration.
void FingerJointTorqueDerivatives(const SoftHandDescription& hand, double q, double u,
                                  double* dtau_dq, double* dtau_du);

/// The force on hand shape A at a contact of penetration `depth` along normal `n_W` (from B to
/// A), with A's velocity relative to B at the contact `v_rel_W`: Hertz normal force with
/// Hunt-Crossley dissipation and Coulomb friction regularized below the transition velocity.
/// Zero when the normal force would pull.
Eigen::Vector3d ContactForceOnHand(const SoftHandDescription& hand, double depth,
                                   const Eigen::Vector3d& n_W, const Eigen::Vector3d& v_rel_W);

/// d(ContactForceOnHand)/d(v_rel) for the force at depth depth0 - h * (v_rel . n_W): the depth
/// an implicit step of h seconds predicts from the separation rate.
Eigen::Matrix3d ContactForceOnHandJacobian(const SoftHandDescription& hand, double depth0, double h,
                                           const Eigen::Vector3d& n_W,
                                           const Eigen::Vector3d& v_rel_W);

/// The wrist's wrench on the palm about the palm origin, world frame: `wrist` pulling the palm's
/// pose X_WP (angular velocity w_WP, origin velocity v_WP) towards the commanded pose X_WT moving
/// at (w_WT, v_WT).
void WristWrench(const WristImpedance& wrist, const common::Pose& X_WT, const Eigen::Vector3d& w_WT,
                 const Eigen::Vector3d& v_WT, const common::Pose& X_WP, const Eigen::Vector3d& w_WP,
                 const Eigen::Vector3d& v_WP, Eigen::Vector3d* torque_W, Eigen::Vector3d* force_W);

/// A hand contact primitive on one of the hand's bodies.
struct HandContactShape {
  /// 0 for the palm, 1 + i for segment i (chains in FingerChains() order, root to tip).
  int body = 0;
  ContactShape shape;  ///< In that body's frame.
  /// Whether it meets only the object's boxes, meshes and distance grids (the palm's rounded
  /// body, which stands in for its box where box-box and box-mesh contact are not computed).
  bool only_boxes_and_meshes = false;

  /// Whether this primitive and the object primitive `object` are a contact pair.
  bool Meets(const ContactShape& object) const;
};

/// The hand's contact primitives: the palm as a box against the object's round shapes, and as a
/// rounded box (five parallel capsules whose union fills the palm, its faces rippled by under
/// 2 mm) against boxes and meshes; a capsule per finger segment against everything.
std::vector<HandContactShape> HandContactShapes(const SoftHandDescription& hand);

/// The contact of hand primitive `hand` at X_WS with object primitive `object` at X_WO, where the
/// two are a contact pair (HandContactShape::Meets) and their bounding spheres overlap; none
/// otherwise.
std::optional<ContactPoint> FindHandContact(const HandContactShape& hand, const common::Pose& X_WS,
                                            const ContactShape& object, const common::Pose& X_WO);

}  // namespace ipsim::world
