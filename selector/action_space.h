#pragma once

/// @file
/// The selector's action space (paper, section III-B): a grasp point on the surface of the
/// believed moving link, an approach direction and a roll of the hand about it, as a point of
/// the unit box [0, 1]^6 that samplers can mutate and a Gaussian process can model.

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "common/random.h"
#include "robot/action.h"
#include "world/mesh_io.h"

namespace ipsim::selector {

/// The number of action parameters.
inline constexpr int kActionDimension = 6;

/// An action's parameters, each in [0, 1]: (0-2) the grasp point, as a place in the link mesh's
/// bounding box that is moved onto the mesh's surface; (3, 4) the approach's tilt away from the
/// surface's inward normal, as a point of the disc inscribed in [0, 1]^2 (its centre: straight
/// in; its rim: the largest tilt); (5) the hand's roll about the approach, over a full turn.
using ActionVector = Eigen::Matrix<double, kActionDimension, 1>;

/// Where a point of the action space grasps.
struct SurfacePoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< On the mesh.
  /// The surface's unit normal there, towards where the camera saw it from.
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitX();
  int triangle = -1;  ///< Index into the mesh's triangles.
};

/// Parameters of ActionSpace.
struct ActionSpaceOptions {
  /// The largest angle between the approach and the surface's inward normal, radians.
  double max_tilt = 1.0;
  /// Where the grasp point sits in the hand (see robot::HookGrasp): along the fingers from the
  /// palm's centre, and in front of the palm's face, metres.
  double height_in_hand = 0.065;
  double clearance = 0.013;
};

/// The actions on one link's surface mesh, in the world frame, at the link's current
/// configuration.
class ActionSpace {
 public:
  /// Throws std::invalid_argument for a mesh without a triangle of positive area. `admissible`,
  /// if set, says which actions are worth proposing at all (a cheap necessary condition of the
  /// robot's reach): SampleUniform() then draws from the admissible part of the space.
  ActionSpace(world::TriangleMesh mesh_W, ActionSpaceOptions options = {},
              std::function<bool(const robot::Action&)> admissible = nullptr);

  /// A draw uniform over the mesh's area, the approach uniform over its disc and the roll
  /// uniform over the turn; with an admissibility test, the first admissible one of up to
  /// kMaxAdmissibleDraws such draws (the last where none is). Its point parameters are those of
  /// the drawn surface point, so that Project() keeps it where it is.
  ActionVector SampleUniform(common::SplitMix64& rng) const;
  static constexpr int kMaxAdmissibleDraws = 64;

  /// `x` clamped into [0, 1]^6 with its point parameters moved to the nearest surface point's.
  ActionVector Project(const ActionVector& x) const;

  /// The surface point nearest to x's place in the bounding box.
  SurfacePoint Surface(const ActionVector& x) const;

  /// The action that x stands for: robot::HookGrasp() of the surface point as a bar of radius 0
  /// along x_G (the roll's direction), approached along z_G (the tilted inward normal).
  robot::Action ToAction(const ActionVector& x) const;
  /// ToAction() with x's surface point already found (Surface(x)).
  robot::Action ToAction(const ActionVector& x, const SurfacePoint& surface) const;

  /// The box's corner and size: a point p of it has parameters (p - lower) / size.
  const Eigen::Vector3d& lower() const { return lower_; }
  const Eigen::Vector3d& size() const { return size_; }
  const world::TriangleMesh& mesh_W() const { return mesh_W_; }

 private:
  Eigen::Vector3d PlaceOf(const ActionVector& x) const;
  /// A draw uniform over the area and the approach's disc and roll, with the surface point it
  /// drew.
  ActionVector DrawUniform(common::SplitMix64& rng, SurfacePoint* surface) const;
  ActionVector WithPlace(ActionVector x, const Eigen::Vector3d& p_W) const;

  world::TriangleMesh mesh_W_;
  ActionSpaceOptions options_;
  std::function<bool(const robot::Action&)> admissible_;
  std::vector<double> cumulative_area_;  // Per triangle, for the uniform draw.
  std::vector<Eigen::Vector3d> normals_W_;
  /// Surface()'s culling: the triangles binned by centroid on a coarse grid over the box, each
  /// bin with a sphere that holds its triangles.
  struct Bin {
    Eigen::Vector3d centre;
    double radius = 0.0;
    std::vector<int> triangles;
  };
  std::vector<Bin> bins_;
  Eigen::Vector3d lower_, size_;
};

}  // namespace ipsim::selector
