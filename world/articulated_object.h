#pragma once

/// @file
/// The articulated-object description x_ao of the paper (section III-A): links with shapes and
/// inertia, joints with kinematic and frictional parameters. It is a plain value type so that the
/// world can simulate it, the estimator can fill it in and the selector can sample it.

#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "common/joint.h"
#include "common/name_value.h"
#include "common/pose.h"

namespace ipsim::world {

/// A box centred on its frame's origin.
struct Box {
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  ///< Full edge lengths along x, y, z, metres.
};

/// A cylinder centred on its frame's origin with its axis along the frame's z.
struct Cylinder {
  double radius = 0.01;  ///< Metres.
  double length = 0.1;   ///< Metres, along z.
};

struct TriangleMesh;
class ContactMesh;
class SignedDistanceGrid;

/// A triangle mesh read from a file (Wavefront OBJ, OFF, PLY or STL), or held in memory (a mesh
/// the estimator reconstructed; LoadMesh of mesh_io.h reads either).
struct Mesh {
  std::string file;                                 ///< Absolute path once resolved.
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< Applied to the file's vertices.
  /// The mesh itself, in the shape's frame, when it comes from no file (`file` then only names
  /// it); scale applies to it too. Shared: sampled objects reuse one reconstruction.
  std::shared_ptr<const TriangleMesh> data;
  /// 0: the mesh bounds a solid (points behind its triangles are inside, however deep). Positive:
  /// an open surface, such as a reconstruction from one view, that is solid only this deep
  /// behind its triangles (metres); a hand beyond that is past it, not inside it.
  double sheet_thickness = 0.0;
  /// The mesh prepared for contact queries (its trees), shared by every copy of the object so
  /// that each simulation of it does not build them again; set by PrepareContactMeshes() and
  /// stale once `data`, `scale` or `sheet_thickness` change. Unset, ContactShapesOf() builds it.
  std::shared_ptr<const ContactMesh> prepared;
  /// Where set, the solid that the mesh's surface belongs to as far as it is known (a
  /// reconstruction: behind the seen surface and not where the camera saw through), a signed
  /// distance grid in its frame F at X_MF in the mesh's frame. Contact then uses it instead of
  /// the triangles; the mesh still is what is drawn and what actions grasp. Shared, as `data`.
  std::shared_ptr<const SignedDistanceGrid> solid;
  common::Pose X_MF;
};

/// One of the geometric primitives a link's shape is made of.
using Geometry = std::variant<Box, Cylinder, Mesh>;

/// The procedural textures a rendered surface may carry. The world only names them: sensors/
/// generates them (sensors::RenderMesh::Texture, sensors/procedural_texture.h).
enum class TextureKind {
  kNone,       ///< Plain colour, texture-free (no corner features at all).
  kWoodGrain,  ///< Growth rings with knots.
  kLabel,      ///< A printed label: header band, text-like blocks, a barcode.
  kChecker,    ///< An 8 x 8 black-and-white checkerboard.
};

/// The names used in scenario files: "none", "wood_grain", "label", "checker".
std::vector<std::pair<std::string, TextureKind>> TextureKindNames();

/// How a shape looks to the RGB-D camera; the physics ignores it.
struct ShapeAppearance {
  TextureKind texture = TextureKind::kWoodGrain;  ///< The procedural texture.
  /// Base colour, linear RGB in [0, 1]; the texture's texels multiply it.
  Eigen::Vector3d color = Eigen::Vector3d::Ones();
  double texture_tile = 0.25;  ///< Metres per texture repeat.

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(
        Field("texture", &texture)
            .Choices(TextureKindNames(), "texture")
            .Doc("The procedural texture: none (texture-free), wood_grain, label or checker."));
    a->Visit(Field("color", &color)
                 .InRange(0.0, 1.0)
                 .Doc("Base colour, linear RGB; the texture's texels multiply it."));
    a->Visit(Field("texture_tile", &texture_tile)
                 .Unit("m")
                 .Positive()
                 .Doc("Length of one texture repeat on the surface."));
  }
};

/// A piece of a link's shape: geometry placed at X_LG in the link frame L.
struct Shape {
  Geometry geometry;
  common::Pose X_LG;
  /// How the shape looks; absent, it looks as whoever renders the link chooses (objects: white
  /// wood grain with 0.25 m tiles; the robot's arm: its own metal).
  std::optional<ShapeAppearance> appearance = std::nullopt;
};

/// Mass properties of a link, about its centre of mass, in the link frame.
struct Inertial {
  double mass = 1.0;                                             ///< kg, > 0.
  Eigen::Vector3d p_LoLcm_L = Eigen::Vector3d::Zero();           ///< Centre of mass, metres.
  Eigen::Matrix3d I_Lcm_L = Eigen::Matrix3d::Identity() * 1e-3;  ///< kg m^2, symmetric, > 0.
};

/// A rigid link of the object.
struct Link {
  std::string name;
  Inertial inertial;
  std::vector<Shape> shapes;  ///< Used for contact, rendering and inertia defaults.
};

/// Coulomb friction with stiction of a joint, in N (prismatic) or N m (revolute).
struct JointFriction {
  /// The generalized force that a joint at rest resists without moving ("force to overcome
  /// stiction" of the paper). Must be at least `kinetic`.
  double stiction = 0.0;
  /// The generalized force that resists a moving joint, opposite its velocity.
  double kinetic = 0.0;
  /// Viscous damping, N s/m or N m s/rad.
  double damping = 0.0;

  /// A sliding joint with stiction that slows below this speed (m/s, or rad/s) under a load the
  /// stiction can hold comes to rest. Without it, a joint that creeps to a stop (a drawer pulled
  /// through compliant fingers that relax) approaches zero speed without reaching it and never
  /// sticks again.
  static constexpr double kStickingSpeed = 1e-4;
};

/// A joint between a parent and a child link. The joint frame J is fixed in the parent at X_PJ;
/// at q = 0 the child's link frame coincides with J (URDF convention).
struct Joint {
  std::string name;
  common::JointType type = common::JointType::kRigid;
  std::string parent;  ///< Parent link name.
  std::string child;   ///< Child link name.
  common::Pose X_PJ;
  /// Unit axis in J: translation direction (prismatic) or rotation axis (revolute).
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();
  std::optional<common::JointLimits> limits;  ///< Absent: unlimited.
  double q0 = 0.0;                            ///< Initial configuration.
  JointFriction friction;
};

/// An articulated object x_ao = (L, J): a tree of links whose root link is welded to the world at
/// X_WR.
struct ArticulatedObject {
  std::string name;
  std::vector<Link> links;
  std::vector<Joint> joints;
  common::Pose X_WR;  ///< common::Pose of the root link in the world.

  /// The index of the link named `name`, or -1.
  int FindLink(const std::string& name) const;
  /// The index of the joint named `name`, or -1.
  int FindJoint(const std::string& name) const;
  /// Indices of the joints that move (prismatic or revolute), in declaration order.
  std::vector<int> MovableJoints() const;
  /// The index of the root link (the one that is no joint's child); requires a valid tree.
  int RootLink() const;
};

/// Checks that `object` is physically possible and a tree; returns an empty string if it is, or a
/// message naming the first problem and its key path relative to the object (e.g.
/// "joints[0].limits: lower (0.4) above upper (0.1)").
std::string Validate(const ArticulatedObject& object);

/// Inertial properties of a uniform solid of total mass `mass` filling `shapes` (boxes and
/// cylinders exactly, meshes by their bounding box), for links whose inertia is not given.
Inertial InertialFromShapes(double mass, const std::vector<Shape>& shapes);

/// X_JL(q), the joint's motion: its child's link frame in the joint frame at configuration q
/// (metres or radians; the identity for a rigid joint).
common::Pose JointMotion(const Joint& joint, double q);

/// The world pose X_WL of every link of `object` (in link order) at the joint configurations
/// q[j] (metres or radians; rigid joints ignore theirs): the root at X_WR and each child link
/// frame at X_WP X_PJ X_JL(q). The one walk of the link tree, for rendering, planning and
/// evaluation. Throws std::invalid_argument if q has not one entry per joint, a joint names a
/// missing link or a link is not reachable from the root.
std::vector<common::Pose> LinkPoses(const ArticulatedObject& object, const std::vector<double>& q);

/// LinkPoses() with every joint at its initial configuration q0.
std::vector<common::Pose> LinkPosesAtRest(const ArticulatedObject& object);

/// X_WJ, the frame of joint `joint_index` in the world, given the link poses X_WL of LinkPoses():
/// the joint's axis in W is X_WJ.R axis_J, and a revolute joint's axis passes through X_WJ.p.
common::Pose JointFrameInWorld(const ArticulatedObject& object,
                               const std::vector<common::Pose>& X_WL, int joint_index);

}  // namespace ipsim::world
