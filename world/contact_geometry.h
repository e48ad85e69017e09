#pragma once

/// @file
/// Contact for the hand-object contact model: exact between convex primitives (spheres, capsules,
/// boxes), and spheres and capsules against triangle meshes (closest points from an AABB tree).
/// Simbody's CompliantContactSubsystem pays 100-180 us per realization for mesh contact and
/// produces no force for some pairs (brick-brick); the analytic primitives cost a few
/// microseconds and every pair they support pushes back.

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "world/articulated_object.h"
#include "world/distance_grid.h"
#include "world/mesh_io.h"

namespace ipsim::world {

/// A triangle mesh prepared for closest-point queries (an AABB tree over its triangles), in its
/// own frame. The triangles must be wound counter-clockwise seen from outside (outward normals),
/// as in the OBJ, OFF, PLY and STL conventions: a query point is inside where it lies behind the
/// nearest triangle. An open sheet (a reconstructed surface, see Mesh::sheet_thickness) is
/// solid only up to its thickness behind its triangles.
class ContactMesh {
 public:
  /// Builds the tree. Throws std::invalid_argument for a mesh without triangles, with an index
  /// out of range or with a negative sheet thickness (0: a closed solid).
  explicit ContactMesh(TriangleMesh mesh, double sheet_thickness = 0.0);
  ~ContactMesh();
  ContactMesh(const ContactMesh&) = delete;
  ContactMesh& operator=(const ContactMesh&) = delete;

  /// The point of the mesh nearest to p_M and the outward normal of its triangle, in M.
  void ClosestPoint(const Eigen::Vector3d& p_M, Eigen::Vector3d* closest_M,
                    Eigen::Vector3d* normal_M) const;
  /// Whether a point at `offset` (length `distance`) from its nearest mesh point, whose
  /// triangle's outward normal is `normal`, is inside: behind the triangle, and for a sheet no
  /// deeper than its thickness.
  bool IsBehind(const Eigen::Vector3d& offset, const Eigen::Vector3d& normal,
                double distance) const {
    return offset.dot(normal) < 0.0 && (sheet_thickness_ == 0.0 || distance <= sheet_thickness_);
  }
  /// The largest distance of a vertex from M's origin.
  double bounding_radius() const { return bounding_radius_; }
  const TriangleMesh& mesh() const { return mesh_; }

  struct Tree;

 private:
  TriangleMesh mesh_;
  double sheet_thickness_ = 0.0;
  std::vector<Eigen::Vector3d> normals_;  // One per triangle, unit.
  double bounding_radius_ = 0.0;
  std::unique_ptr<Tree> tree_;
};

/// A contact primitive in its body's frame B.
struct ContactShape {
  enum class Kind { kSphere, kCapsule, kBox, kMesh, kDistanceGrid };
  Kind kind = Kind::kSphere;
  common::Pose X_BS;     ///< The shape's frame S in its body; a capsule's segment lies along S's z.
  double radius = 0.01;  ///< Sphere and capsule radius, metres.
  double half_length = 0.0;  ///< Half the capsule's segment length, metres.
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  ///< Box half edges, metres.
  std::shared_ptr<const ContactMesh> mesh;                 ///< A mesh, in S.
  std::shared_ptr<const SignedDistanceGrid> grid;          ///< A distance grid, in S.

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
/// if they do not overlap. Box-box, box-mesh, mesh-mesh and a distance grid against anything but
/// a sphere or capsule are not supported (return none);
/// model one of the two as spheres or capsules instead. Against a mesh, a capsule's contact is at
/// the pair of closest points that alternating projection between its segment and the mesh
/// reaches from the segment's middle (the deepest point for a convex piece of mesh).
std::optional<ContactPoint> FindContact(const ContactShape& a, const common::Pose& X_WA,
                                        const ContactShape& b, const common::Pose& X_WB);

/// Whether FindContact() supports the pair: at least one of the two is a sphere or a capsule.
bool ContactSupported(const ContactShape& a, const ContactShape& b);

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
/// same radius and axis length, meshes stay meshes (read with ReadMesh, scale applied; their
/// Mesh::prepared contact mesh where set) or become their Mesh::solid distance grid where set.
/// Throws what ReadMesh throws.
std::vector<ContactShape> ContactShapesOf(const Link& link);

/// Sets Mesh::prepared of every mesh shape of `object` without a Mesh::solid grid, so that the
/// simulations of one object (a sampled model under a batch of actions) share one set of trees.
/// Throws what ReadMesh throws.
void PrepareContactMeshes(ArticulatedObject* object);

}  // namespace ipsim::world
