#include "world/articulated_object.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "world/mesh_io.h"

namespace ipsim::world {

int ArticulatedObject::FindLink(const std::string& link_name) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == link_name) return static_cast<int>(i);
  return -1;
}

int ArticulatedObject::FindJoint(const std::string& joint_name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint_name) return static_cast<int>(i);
  return -1;
}

std::vector<int> ArticulatedObject::MovableJoints() const {
  std::vector<int> movable;
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].type != common::JointType::kRigid) movable.push_back(static_cast<int>(i));
  return movable;
}

int ArticulatedObject::RootLink() const {
  std::vector<bool> is_child(links.size(), false);
  for (const Joint& joint : joints) {
    const int child = FindLink(joint.child);
    if (child >= 0) is_child[child] = true;
  }
  for (size_t i = 0; i < links.size(); ++i)
    if (!is_child[i]) return static_cast<int>(i);
  return -1;
}

namespace {

std::string Num(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

bool IsFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }

bool IsRotation(const Eigen::Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         R.determinant() > 0.0;
}

std::string ValidateShape(const Shape& shape, const std::string& path) {
  if (!IsFinite(shape.X_LG.p) || !IsRotation(shape.X_LG.R)) return path + ".origin: not a pose";
  if (const auto* box = std::get_if<Box>(&shape.geometry)) {
    if (!IsFinite(box->size) || box->size.minCoeff() <= 0.0)
      return path + ".box.size: every edge must be positive";
  } else if (const auto* cylinder = std::get_if<Cylinder>(&shape.geometry)) {
    if (!(cylinder->radius > 0.0)) return path + ".cylinder.radius: must be positive";
    if (!(cylinder->length > 0.0)) return path + ".cylinder.length: must be positive";
  } else if (const auto* mesh = std::get_if<Mesh>(&shape.geometry)) {
    if (!IsFinite(mesh->scale) || mesh->scale.minCoeff() <= 0.0)
      return path + ".mesh.scale: every factor must be positive";
  }
  if (shape.appearance)
    if (std::string error = common::ValidateFields(*shape.appearance); !error.empty())
      return path + ".appearance." + error;
  return "";
}

std::string ValidateInertial(const Inertial& inertial, const std::string& path) {
  if (!(inertial.mass > 0.0) || !std::isfinite(inertial.mass))
    return path + ".mass: must be positive (" + Num(inertial.mass) + ")";
  if (!IsFinite(inertial.p_LoLcm_L)) return path + ".com: not finite";
  const Eigen::Matrix3d& I = inertial.I_Lcm_L;
  if (!IsFinite(I) || (I - I.transpose()).norm() > 1e-12 * (1.0 + I.norm()))
    return path + ".inertia: must be a finite symmetric matrix";
  const Eigen::Vector3d moments = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  if (!(moments.minCoeff() > 0.0)) return path + ".inertia: must be positive definite";
  // Principal moments of a physical body satisfy the triangle inequality.
  constexpr double kSlack = 1e-9;
  if (moments(0) + moments(1) < moments(2) * (1.0 - kSlack))
    return path + ".inertia: principal moments violate the triangle inequality";
  return "";
}

std::string ValidateJoint(const Joint& joint, const std::string& path) {
  if (joint.name.empty()) return path + ".name: must not be empty";
  if (!IsFinite(joint.X_PJ.p) || !IsRotation(joint.X_PJ.R)) return path + ".origin: not a pose";
  if (joint.type == common::JointType::kDisconnected)
    return path + ".type: an object's joint is rigid, prismatic or revolute";
  if (joint.type == common::JointType::kRigid) return "";
  if (!IsFinite(joint.axis_J) || joint.axis_J.norm() < 1e-9)
    return path + ".axis: must be a non-zero vector";
  if (std::abs(joint.axis_J.norm() - 1.0) > 1e-9) return path + ".axis: must be a unit vector";
  if (!std::isfinite(joint.q0)) return path + ".q0: not finite";
  if (joint.limits) {
    const common::JointLimits& limits = *joint.limits;
    if (!std::isfinite(limits.lower) || !std::isfinite(limits.upper))
      return path + ".limits: not finite";
    if (limits.lower > limits.upper)
      return path + ".limits: lower (" + Num(limits.lower) + ") above upper (" + Num(limits.upper) +
             ")";
    if (!(limits.stop_stiffness > 0.0)) return path + ".limits.stop_stiffness: must be positive";
    if (!(limits.stop_dissipation >= 0.0))
      return path + ".limits.stop_dissipation: must not be negative";
    if (joint.q0 < limits.lower || joint.q0 > limits.upper)
      return path + ".q0: " + Num(joint.q0) + " outside the limits [" + Num(limits.lower) + ", " +
             Num(limits.upper) + "]";
  }
  const JointFriction& friction = joint.friction;
  if (!(friction.kinetic >= 0.0)) return path + ".friction.kinetic: must not be negative";
  if (!(friction.stiction >= 0.0)) return path + ".friction.stiction: must not be negative";
  if (!(friction.damping >= 0.0)) return path + ".friction.damping: must not be negative";
  if (friction.stiction < friction.kinetic)
    return path + ".friction: stiction (" + Num(friction.stiction) + ") below kinetic (" +
           Num(friction.kinetic) + ")";
  return "";
}

}  // namespace

std::vector<std::pair<std::string, TextureKind>> TextureKindNames() {
  return {{"none", TextureKind::kNone},
          {"wood_grain", TextureKind::kWoodGrain},
          {"label", TextureKind::kLabel},
          {"checker", TextureKind::kChecker}};
}

std::string Validate(const ArticulatedObject& object) {
  if (object.links.empty()) return "links: an object needs at least one link";
  if (!IsFinite(object.X_WR.p) || !IsRotation(object.X_WR.R)) return "pose: not a pose";
  std::map<std::string, int> link_index;
  for (size_t i = 0; i < object.links.size(); ++i) {
    const Link& link = object.links[i];
    const std::string path = "links[" + std::to_string(i) + "]";
    if (link.name.empty()) return path + ".name: must not be empty";
    if (!link_index.emplace(link.name, static_cast<int>(i)).second)
      return path + ".name: duplicate link name '" + link.name + "'";
    if (std::string error = ValidateInertial(link.inertial, path + ".inertial"); !error.empty())
      return error;
    for (size_t s = 0; s < link.shapes.size(); ++s)
      if (std::string error =
              ValidateShape(link.shapes[s], path + ".shapes[" + std::to_string(s) + "]");
          !error.empty())
        return error;
  }
  std::map<std::string, int> joint_names;
  std::vector<int> parent_of(object.links.size(), -1);
  for (size_t j = 0; j < object.joints.size(); ++j) {
    const Joint& joint = object.joints[j];
    const std::string path = "joints[" + std::to_string(j) + "]";
    if (std::string error = ValidateJoint(joint, path); !error.empty()) return error;
    if (!joint_names.emplace(joint.name, static_cast<int>(j)).second)
      return path + ".name: duplicate joint name '" + joint.name + "'";
    const auto parent = link_index.find(joint.parent);
    if (parent == link_index.end()) return path + ".parent: unknown link '" + joint.parent + "'";
    const auto child = link_index.find(joint.child);
    if (child == link_index.end()) return path + ".child: unknown link '" + joint.child + "'";
    if (parent->second == child->second) return path + ": a link cannot be its own parent";
    if (parent_of[child->second] >= 0)
      return path + ".child: link '" + joint.child + "' already has a parent joint";
    parent_of[child->second] = parent->second;
  }
  int roots = 0;
  for (int parent : parent_of) roots += parent < 0 ? 1 : 0;
  if (roots != 1)
    return "joints: the links must form one tree (found " + std::to_string(roots) + " roots)";
  // With n links, n-1 joints and one root, a cycle would leave some link unreachable from it.
  for (size_t i = 0; i < parent_of.size(); ++i) {
    int steps = 0;
    for (int at = static_cast<int>(i); parent_of[at] >= 0; at = parent_of[at])
      if (++steps > static_cast<int>(parent_of.size()))
        return "joints: the joints form a cycle through link '" + object.links[i].name + "'";
  }
  return "";
}

namespace {

/// Volume, centre and inertia (per unit density, about the centre, in the shape frame G).
struct SolidProperties {
  double volume = 0.0;
  Eigen::Matrix3d unit_inertia_G = Eigen::Matrix3d::Zero();
};

SolidProperties BoxProperties(const Eigen::Vector3d& size) {
  const double volume = size.prod();
  const Eigen::Vector3d s2 = size.cwiseProduct(size);
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  I.diagonal() << (s2.y() + s2.z()) / 12.0, (s2.x() + s2.z()) / 12.0, (s2.x() + s2.y()) / 12.0;
  return {volume, volume * I};
}

SolidProperties CylinderProperties(double radius, double length) {
  const double volume = M_PI * radius * radius * length;
  const double transverse = (3.0 * radius * radius + length * length) / 12.0;
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  I.diagonal() << transverse, transverse, radius * radius / 2.0;
  return {volume, volume * I};
}

}  // namespace

Inertial InertialFromShapes(double mass, const std::vector<Shape>& shapes) {
  std::vector<SolidProperties> solids;
  std::vector<Eigen::Vector3d> centres_L;
  std::vector<Eigen::Matrix3d> rotations_LG;
  for (const Shape& shape : shapes) {
    SolidProperties solid;
    Eigen::Vector3d centre_G = Eigen::Vector3d::Zero();
    if (const auto* box = std::get_if<Box>(&shape.geometry)) {
      solid = BoxProperties(box->size);
    } else if (const auto* cylinder = std::get_if<Cylinder>(&shape.geometry)) {
      solid = CylinderProperties(cylinder->radius, cylinder->length);
    } else {
      const auto& mesh = std::get<Mesh>(shape.geometry);
      const MeshBounds bounds = BoundsOf(LoadMesh(mesh));
      solid = BoxProperties(bounds.max - bounds.min);
      centre_G = (bounds.max + bounds.min) / 2.0;
    }
    solids.push_back(solid);
    centres_L.push_back(shape.X_LG * centre_G);
    rotations_LG.push_back(shape.X_LG.R);
  }
  double volume = 0.0;
  for (const SolidProperties& solid : solids) volume += solid.volume;
  Inertial inertial;
  inertial.mass = mass;
  if (volume <= 0.0) {
    // No shape to go by: a 10 cm solid sphere's inertia keeps the link simulable.
    inertial.I_Lcm_L = Eigen::Matrix3d::Identity() * 0.4 * mass * 0.05 * 0.05;
    return inertial;
  }
  const double density = mass / volume;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < solids.size(); ++i) com += solids[i].volume * centres_L[i];
  com /= volume;
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < solids.size(); ++i) {
    const double m = density * solids[i].volume;
    const Eigen::Vector3d d = centres_L[i] - com;
    I += density * rotations_LG[i] * solids[i].unit_inertia_G * rotations_LG[i].transpose() +
         m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  inertial.p_LoLcm_L = com;
  inertial.I_Lcm_L = (I + I.transpose()) / 2.0;
  return inertial;
}

common::Pose JointMotion(const Joint& joint, double q) {
  common::Pose X_JL;
  if (joint.type == common::JointType::kPrismatic) X_JL.p = q * joint.axis_J;
  if (joint.type == common::JointType::kRevolute)
    X_JL.R = Eigen::AngleAxisd(q, joint.axis_J.normalized()).toRotationMatrix();
  return X_JL;
}

std::vector<common::Pose> LinkPoses(const ArticulatedObject& object, const std::vector<double>& q) {
  if (q.size() != object.joints.size())
    throw std::invalid_argument("object '" + object.name + "' has " +
                                std::to_string(object.joints.size()) + " joints, got " +
                                std::to_string(q.size()) + " configurations");
  const size_t n = object.links.size();
  std::vector<common::Pose> X_WL(n);
  std::vector<bool> placed(n, false);
  const int root = object.RootLink();
  if (root < 0) throw std::invalid_argument("object '" + object.name + "' has no root link");
  X_WL[root] = object.X_WR;
  placed[root] = true;
  // Joints may be declared in any order: sweep until no joint places a new link (a tree of n
  // links needs at most n - 1 sweeps).
  for (bool progress = true; progress;) {
    progress = false;
    for (size_t j = 0; j < object.joints.size(); ++j) {
      const Joint& joint = object.joints[j];
      const int parent = object.FindLink(joint.parent), child = object.FindLink(joint.child);
      if (parent < 0 || child < 0)
        throw std::invalid_argument("joint '" + joint.name + "' names a missing link");
      if (placed[parent] && !placed[child]) {
        X_WL[child] = X_WL[parent] * joint.X_PJ * JointMotion(joint, q[j]);
        placed[child] = true;
        progress = true;
      }
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (!placed[i])
      throw std::invalid_argument("link '" + object.links[i].name +
                                  "' is not connected to the root");
  return X_WL;
}

std::vector<common::Pose> LinkPosesAtRest(const ArticulatedObject& object) {
  std::vector<double> q0;
  for (const Joint& joint : object.joints) q0.push_back(joint.q0);
  return LinkPoses(object, q0);
}

common::Pose JointFrameInWorld(const ArticulatedObject& object,
                               const std::vector<common::Pose>& X_WL, int joint_index) {
  const Joint& joint = object.joints.at(joint_index);
  return X_WL.at(object.FindLink(joint.parent)) * joint.X_PJ;
}

}  // namespace ipsim::world
