#include "world/rigid_tree.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace ipsim::world {
namespace {

/// Motion cross product V x M (the rate of change of M carried along at V).
SpatialVector CrossMotion(const SpatialVector& V, const SpatialVector& M) {
  SpatialVector out;
  out.head<3>() = V.head<3>().cross(M.head<3>());
  out.tail<3>() = V.head<3>().cross(M.tail<3>()) + V.tail<3>().cross(M.head<3>());
  return out;
}

/// Force cross product V x* F.
SpatialVector CrossForce(const SpatialVector& V, const SpatialVector& F) {
  SpatialVector out;
  out.head<3>() = V.head<3>().cross(F.head<3>()) + V.tail<3>().cross(F.tail<3>());
  out.tail<3>() = V.head<3>().cross(F.tail<3>());
  return out;
}

int Dofs(TreeJoint joint) {
  switch (joint) {
    case TreeJoint::kWeld:
      return 0;
    case TreeJoint::kRevolute:
    case TreeJoint::kPrismatic:
      return 1;
    case TreeJoint::kFree:
      return 6;
  }
  return 0;
}

}  // namespace

int RigidTree::AddBody(int parent, TreeJoint joint, const common::Pose& X_PJ,
                       const Eigen::Vector3d& axis_J, const Inertial& inertial) {
  if (parent < -1 || parent >= num_bodies())
    throw std::invalid_argument("RigidTree: unknown parent " + std::to_string(parent));
  if (joint == TreeJoint::kFree && parent != -1)
    throw std::invalid_argument("RigidTree: a free body must hang from the world");
  Body body;
  body.parent = parent;
  body.joint = joint;
  body.X_PJ = X_PJ;
  body.axis_J = axis_J.normalized();
  body.inertial = inertial;
  body.nv = Dofs(joint);
  if (body.nv > 0) {
    body.q_index = nq_;
    body.v_index = nv_;
    nq_ += joint == TreeJoint::kFree ? 7 : 1;
    nv_ += body.nv;
  }
  bodies_.push_back(body);
  return num_bodies() - 1;
}

Eigen::VectorXd RigidTree::ZeroPositions() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq_);
  for (const Body& body : bodies_)
    if (body.joint == TreeJoint::kFree) q[body.q_index + 3] = 1.0;
  return q;
}

void RigidTree::SetFreePose(int body, const common::Pose& X_WB, Eigen::VectorXd* q) const {
  if (bodies_.at(body).joint != TreeJoint::kFree)
    throw std::invalid_argument("RigidTree: body " + std::to_string(body) + " is not free");
  const int i = bodies_[body].q_index;
  q->segment<3>(i) = X_WB.p;
  const Eigen::Quaterniond rotation(X_WB.R);
  (*q)[i + 3] = rotation.w();
  q->segment<3>(i + 4) = rotation.vec();
}

void RigidTree::CalcKinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                               TreeKinematics* k) const {
  const int n = num_bodies();
  k->X_WB.resize(n);
  k->V_WB.resize(n);
  k->I_W.resize(n);
  k->S_W.setZero(6, nv_);
  for (int b = 0; b < n; ++b) {
    const Body& body = bodies_[b];
    const common::Pose X_WP = body.parent < 0 ? common::Pose{} : k->X_WB[body.parent];
    const SpatialVector V_WP =
        body.parent < 0 ? SpatialVector::Zero().eval() : k->V_WB[body.parent];
    common::Pose& X_WB = k->X_WB[b];
    switch (body.joint) {
      case TreeJoint::kWeld:
        X_WB = X_WP * body.X_PJ;
        break;
      case TreeJoint::kRevolute: {
        const common::Pose X_WJ = X_WP * body.X_PJ;
        const Eigen::Vector3d a_W = X_WJ.R * body.axis_J;
        X_WB =
            X_WJ * common::Pose{Eigen::AngleAxisd(q[body.q_index], body.axis_J).toRotationMatrix(),
                                Eigen::Vector3d::Zero()};
        k->S_W.col(body.v_index) << a_W, X_WJ.p.cross(a_W);
        break;
      }
      case TreeJoint::kPrismatic: {
        const common::Pose X_WJ = X_WP * body.X_PJ;
        const Eigen::Vector3d a_W = X_WJ.R * body.axis_J;
        X_WB = common::Pose{X_WJ.R, X_WJ.p + q[body.q_index] * a_W};
        k->S_W.col(body.v_index) << Eigen::Vector3d::Zero(), a_W;
        break;
      }
      case TreeJoint::kFree: {
        const int i = body.q_index;
        X_WB.p = q.segment<3>(i);
        X_WB.R = Eigen::Quaterniond(q[i + 3], q[i + 4], q[i + 5], q[i + 6])
                     .normalized()
                     .toRotationMatrix();
        k->S_W.block<6, 6>(0, body.v_index).setIdentity();
        break;
      }
    }
    SpatialVector V = V_WP;
    if (body.nv > 0)
      V += k->S_W.middleCols(body.v_index, body.nv) * v.segment(body.v_index, body.nv);
    k->V_WB[b] = V;

    // Spatial inertia about W's origin: [I_c + m cx cx^T, m cx; m cx^T, m 1].
    const Eigen::Vector3d c = X_WB * body.inertial.p_LoLcm_L;
    const Eigen::Matrix3d cx = common::Skew(c);
    const double m = body.inertial.mass;
    Eigen::Matrix<double, 6, 6>& I = k->I_W[b];
    I.topLeftCorner<3, 3>() =
        X_WB.R * body.inertial.I_Lcm_L * X_WB.R.transpose() + m * cx * cx.transpose();
    I.topRightCorner<3, 3>() = m * cx;
    I.bottomLeftCorner<3, 3>() = m * cx.transpose();
    I.bottomRightCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
  }
}

void RigidTree::CalcMassMatrix(const TreeKinematics& k, Eigen::MatrixXd* M) const {
  M->setZero(nv_, nv_);
  // Composite inertias: children come after their parents, so one backward sweep sums them.
  std::vector<Eigen::Matrix<double, 6, 6>>& composite = k.composite;
  composite = k.I_W;
  for (int b = num_bodies() - 1; b >= 0; --b)
    if (bodies_[b].parent >= 0) composite[bodies_[b].parent] += composite[b];
  // At most six velocities per joint: fixed-capacity blocks stay on the stack.
  using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  for (int b = 0; b < num_bodies(); ++b) {
    const Body& body = bodies_[b];
    if (body.nv == 0) continue;
    const Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6> F =
        composite[b] * k.S_W.middleCols(body.v_index, body.nv);
    // Every joint on the way to the root sees this composite body's inertia through F.
    for (int a = b; a >= 0; a = bodies_[a].parent) {
      const Body& ancestor = bodies_[a];
      if (ancestor.nv == 0) continue;
      const Block block = k.S_W.middleCols(ancestor.v_index, ancestor.nv).transpose() * F;
      M->block(ancestor.v_index, body.v_index, ancestor.nv, body.nv) = block;
      if (a != b)
        M->block(body.v_index, ancestor.v_index, body.nv, ancestor.nv) = block.transpose();
    }
  }
}

void RigidTree::CalcBiasForces(const TreeKinematics& k, const Eigen::Vector3d& gravity_W,
                               Eigen::VectorXd* bias) const {
  const int n = num_bodies();
  std::vector<SpatialVector>& a = k.accelerations;
  std::vector<SpatialVector>& f = k.forces;
  a.resize(n);
  f.resize(n);
  SpatialVector a_world;
  a_world << Eigen::Vector3d::Zero(), -gravity_W;
  for (int b = 0; b < n; ++b) {
    const Body& body = bodies_[b];
    const SpatialVector& a_parent = body.parent < 0 ? a_world : a[body.parent];
    const SpatialVector V_parent =
        body.parent < 0 ? SpatialVector::Zero().eval() : k.V_WB[body.parent];
    // S-dot v for a joint whose subspace is carried by its body; zero for a free joint.
    a[b] = a_parent + CrossMotion(k.V_WB[b], k.V_WB[b] - V_parent);
    f[b] = k.I_W[b] * a[b] + CrossForce(k.V_WB[b], k.I_W[b] * k.V_WB[b]);
  }
  bias->setZero(nv_);
  for (int b = n - 1; b >= 0; --b) {
    const Body& body = bodies_[b];
    if (body.nv > 0)
      bias->segment(body.v_index, body.nv) =
          k.S_W.middleCols(body.v_index, body.nv).transpose() * f[b];
    if (body.parent >= 0) f[body.parent] += f[b];
  }
}

Eigen::Vector3d RigidTree::PointVelocity(const TreeKinematics& k, int body,
                                         const Eigen::Vector3d& p_W) const {
  const SpatialVector& V = k.V_WB[body];
  return V.tail<3>() + V.head<3>().cross(p_W);
}

void RigidTree::AddPointJacobian(const TreeKinematics& k, int body, const Eigen::Vector3d& p_W,
                                 double scale, Eigen::Matrix3Xd* J) const {
  for (int b = body; b >= 0; b = bodies_[b].parent) {
    const Body& joint = bodies_[b];
    for (int c = joint.v_index; c < joint.v_index + joint.nv; ++c)
      J->col(c) += scale * (k.S_W.col(c).tail<3>() + k.S_W.col(c).head<3>().cross(p_W));
  }
}

void RigidTree::AddSpatialForce(const TreeKinematics& k, int body, const SpatialVector& F_W,
                                Eigen::VectorXd* tau) const {
  for (int b = body; b >= 0; b = bodies_[b].parent) {
    const Body& joint = bodies_[b];
    if (joint.nv > 0)
      tau->segment(joint.v_index, joint.nv) +=
          k.S_W.middleCols(joint.v_index, joint.nv).transpose() * F_W;
  }
}

void RigidTree::Integrate(const Eigen::VectorXd& v, double h, Eigen::VectorXd* q) const {
  for (const Body& body : bodies_) {
    switch (body.joint) {
      case TreeJoint::kWeld:
        break;
      case TreeJoint::kRevolute:
      case TreeJoint::kPrismatic:
        (*q)[body.q_index] += h * v[body.v_index];
        break;
      case TreeJoint::kFree: {
        const int i = body.q_index;
        const Eigen::Vector3d w = v.segment<3>(body.v_index);
        const Eigen::Vector3d v_O = v.segment<3>(body.v_index + 3);
        const Eigen::Vector3d p = q->segment<3>(i);
        // The body origin moves with the velocity of its own point, v_O + w x p.
        q->segment<3>(i) = p + h * (v_O + w.cross(p));
        Eigen::Quaterniond rotation((*q)[i + 3], (*q)[i + 4], (*q)[i + 5], (*q)[i + 6]);
        const double angle = h * w.norm();
        if (angle > 0.0)
          rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized())) * rotation;
        rotation.normalize();
        (*q)[i + 3] = rotation.w();
        q->segment<3>(i + 4) = rotation.vec();
        break;
      }
    }
  }
}

}  // namespace ipsim::world
