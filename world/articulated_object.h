#pragma once

/// @file
/// The articulated-object description x_ao of the paper (section III-A): links with shapes and
/// inertia, joints with kinematic and frictional parameters. It is a plain value type so that the
/// world can simulate it, the estimator can fill it in and the selector can sample it.

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "common/name_value.h"

namespace ipsim::world {

/// A rigid transform X_AB (pose of frame B in frame A), stored as rotation and translation.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< R_AB.
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      ///< p_AoBo_A, metres.

  /// X_AC = X_AB * X_BC.
  Pose operator*(const Pose& X_BC) const { return {R * X_BC.R, R * X_BC.p + p}; }
  /// Maps a point p_BQ given in B to p_AQ in A.
  Eigen::Vector3d operator*(const Eigen::Vector3d& p_BQ) const { return R * p_BQ + p; }
  /// X_BA.
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }

  /// A pose from a translation and roll-pitch-yaw angles in radians (extrinsic X-Y-Z, as URDF).
  static Pose FromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);
  /// The roll-pitch-yaw angles of R (URDF convention), in radians.
  Eigen::Vector3d rpy() const;
};

/// A box centred on its frame's origin.
struct Box {
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  ///< Full edge lengths along x, y, z, metres.
};

/// A cylinder centred on its frame's origin with its axis along the frame's z.
struct Cylinder {
  double radius = 0.01;  ///< Metres.
  double length = 0.1;   ///< Metres, along z.
};

/// A triangle mesh read from a file (Wavefront OBJ, STL or VTK polydata).
struct Mesh {
  std::string file;                                 ///< Absolute path once resolved.
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< Applied to the file's vertices.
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
  Pose X_LG;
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

/// The single-DoF joint types of the paper (its "disconnected" type exists only in a belief).
enum class JointType { kPrismatic, kRevolute, kRigid };

/// The name used in scenario files and outputs: "prismatic", "revolute" or "rigid".
const char* ToString(JointType type);

/// Joint-range limits, in metres (prismatic) or radians (revolute).
struct JointLimits {
  double lower = 0.0;
  double upper = 0.0;
  /// Stiffness of the compliant stop beyond a limit, N/m or N m/rad.
  double stop_stiffness = 1e4;
  /// Hunt-Crossley dissipation of the stop, s/m (or s/rad): 0 is elastic.
  double stop_dissipation = 10.0;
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
};

/// A joint between a parent and a child link. The joint frame J is fixed in the parent at X_PJ;
/// at q = 0 the child's link frame coincides with J (URDF convention).
struct Joint {
  std::string name;
  JointType type = JointType::kRigid;
  std::string parent;  ///< Parent link name.
  std::string child;   ///< Child link name.
  Pose X_PJ;
  /// Unit axis in J: translation direction (prismatic) or rotation axis (revolute).
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();
  std::optional<JointLimits> limits;  ///< Absent: unlimited.
  double q0 = 0.0;                    ///< Initial configuration.
  JointFriction friction;
};

/// An articulated object x_ao = (L, J): a tree of links whose root link is welded to the world at
/// X_WR.
struct ArticulatedObject {
  std::string name;
  std::vector<Link> links;
  std::vector<Joint> joints;
  Pose X_WR;  ///< Pose of the root link in the world.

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

}  // namespace ipsim::world
