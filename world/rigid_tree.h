#pragma once

/// @file
/// The dynamics of a small tree of rigid bodies in spatial-vector algebra, written for the
/// selector's stepper: a few dozen degrees of freedom, evaluated thousands of times per action,
/// where a general engine's bookkeeping costs more than the arithmetic. Every spatial quantity is
/// expressed in the world frame W and taken about W's origin ("absolute coordinates"), so that
/// velocities add along a branch and no frame changes are needed between bodies.

#include <vector>

#include <Eigen/Core>

#include "common/pose.h"
#include "world/articulated_object.h"

namespace ipsim::world {

/// A spatial motion (angular velocity, velocity of the body point at W's origin) or force
/// (torque about W's origin, force) vector, world frame.
using SpatialVector = Eigen::Matrix<double, 6, 1>;

/// How a body of a RigidTree is attached to its parent.
enum class TreeJoint {
  kWeld,       ///< Rigidly: no degree of freedom.
  kRevolute,   ///< About the joint frame's axis: one angle, rad.
  kPrismatic,  ///< Along the joint frame's axis: one displacement, m.
  /// Free in space (the parent must be the world): positions p_WB (3) then the unit quaternion
  /// of R_WB (w, x, y, z); velocities the body's spatial velocity (w_WB, v of its point at W's
  /// origin), world frame.
  kFree,
};

/// The state-dependent quantities of a RigidTree at one (q, v).
struct TreeKinematics {
  std::vector<common::Pose> X_WB;                ///< Every body's pose.
  std::vector<SpatialVector> V_WB;               ///< Every body's spatial velocity.
  Eigen::Matrix<double, 6, Eigen::Dynamic> S_W;  ///< One motion-subspace column per velocity.
  std::vector<Eigen::Matrix<double, 6, 6>> I_W;  ///< Every body's spatial inertia about W's origin.

  // Scratch space of the mass matrix and bias computations, reused between calls.
  mutable std::vector<Eigen::Matrix<double, 6, 6>> composite;
  mutable std::vector<SpatialVector> accelerations, forces;
};

/// A tree of rigid bodies hanging from the world. Bodies are added parent first; each body's
/// frame B coincides with its joint frame J (X_PJ in the parent's frame P) at zero displacement.
class RigidTree {
 public:
  /// Adds a body on `joint` below `parent` (a body index, or -1 for the world) and returns its
  /// index. `axis_J` (unit) is the revolute or prismatic axis; X_PJ is ignored for kFree.
  /// Throws std::invalid_argument for an unknown parent or a kFree body below another body.
  int AddBody(int parent, TreeJoint joint, const common::Pose& X_PJ, const Eigen::Vector3d& axis_J,
              const Inertial& inertial);

  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  int num_positions() const { return nq_; }
  int num_velocities() const { return nv_; }
  /// Index of `body`'s first position and velocity in q and v (its joint's), -1 for a weld.
  int position_index(int body) const { return bodies_[body].q_index; }
  int velocity_index(int body) const { return bodies_[body].v_index; }

  /// q at every joint's zero (a kFree body at W's origin, unrotated).
  Eigen::VectorXd ZeroPositions() const;
  /// Writes a kFree body's pose X_WB into q.
  void SetFreePose(int body, const common::Pose& X_WB, Eigen::VectorXd* q) const;

  /// Poses, velocities, motion subspaces and inertias at (q, v).
  void CalcKinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                      TreeKinematics* kinematics) const;

  /// The mass matrix M(q) (composite rigid bodies).
  void CalcMassMatrix(const TreeKinematics& kinematics, Eigen::MatrixXd* M) const;

  /// The generalized forces C(q, v) v - tau_gravity(q), so that M vdot + bias = tau (recursive
  /// Newton-Euler with zero acceleration, gravity as an upwards acceleration of the world).
  void CalcBiasForces(const TreeKinematics& kinematics, const Eigen::Vector3d& gravity_W,
                      Eigen::VectorXd* bias) const;

  /// The velocity of the point of `body` at p_W.
  Eigen::Vector3d PointVelocity(const TreeKinematics& kinematics, int body,
                                const Eigen::Vector3d& p_W) const;

  /// Adds `scale` times d(PointVelocity)/dv to J (3 x num_velocities()).
  void AddPointJacobian(const TreeKinematics& kinematics, int body, const Eigen::Vector3d& p_W,
                        double scale, Eigen::Matrix3Xd* J) const;

  /// Adds the generalized forces of the spatial force F_W (about W's origin) on `body`.
  void AddSpatialForce(const TreeKinematics& kinematics, int body, const SpatialVector& F_W,
                       Eigen::VectorXd* tau) const;

  /// q after moving at v for h seconds (rotations on the exponential map).
  void Integrate(const Eigen::VectorXd& v, double h, Eigen::VectorXd* q) const;

 private:
  struct Body {
    int parent = -1;
    TreeJoint joint = TreeJoint::kWeld;
    common::Pose X_PJ;
    Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();
    Inertial inertial;
    int q_index = -1, v_index = -1, nv = 0;
  };
  std::vector<Body> bodies_;
  int nq_ = 0, nv_ = 0;
};

}  // namespace ipsim::world
