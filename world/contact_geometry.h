#pragma once

/// @file
/// Exact contact between convex primitives (spheres, capsules, boxes) for the hand-object
/// contact model. Simbody's CompliantContactSubsystem pays 100-180 us per realization for mesh
/// contact and produces no force for some pairs (brick-brick); these analytic primitives cost a
/// few microseconds and every pair they support pushes back.

#include <optional>

#include <Eigen/Core>

#include "world/articulated_object.h"

namespace ipsim::world {

/// A convex contact primitive in its body's frame B.
struct ContactShape {
  enum class Kind { kSphere, kCapsule, kBox };
  Kind kind = Kind::kSphere;
  common::Pose X_BS;     ///< The shape's frame S in its body; a capsule's segment lies along S's z.
  double radius = 0.01;  ///< Sphere and capsule radius, metres.
  double half_length = 0.0;  ///< Half the capsule's segment length, metres.
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  ///< Box half edges, metres.

  /// The radius of a sphere around S's origin that contains the shape.
  double BoundingRadius() const;
};

/// A penetrating contact between shapes A and B.
struct ContactPoint {
  Eigen::Vector3d p_W;  ///< Contact point (midway through the overlap), world frame.
  Eigen::Vector3d n_W;  ///< Unit normal pointing from B towards A.
  double depth = 0.0;   ///< Penetration depth, metres, > 0.
};

/// The contact between shape A at X_WA and shape B at X_WB (shape frames in the world), or none
/// if they do not overlap. Box-box is not supported (returns none); model one of the two as
/// spheres or capsules instead.
std::optional<ContactPoint> FindContact(const ContactShape& a, const common::Pose& X_WA,
                                        const ContactShape& b, const common::Pose& X_WB);

/// The signed distance from p_S (in the box's frame) to a box of half extents h centred on S, and
/// its gradient (the outward normal of the nearest face or edge), in S.
double BoxSignedDistance(const Eigen::Vector3d& half_extents, const Eigen::Vector3d& p_S,
                         Eigen::Vector3d* gradient_S);

/// The parameters s, t in [0, 1] of the closest points p0 + s (p1 - p0) and q0 + t (q1 - q0) of
/// two segments.
void ClosestSegmentParameters(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double* s,
                              double* t);

/// Contact primitives for a link's shapes: boxes stay boxes, cylinders become capsules of the
/// same radius and axis length, meshes their bounding box.
std::vector<ContactShape> ContactShapesOf(const Link& link);

}  // namespace ipsim::world
