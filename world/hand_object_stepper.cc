#include "world/hand_object_stepper.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <queue>
#include <stdexcept>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "world/contact_geometry.h"
#include "world/rigid_tree.h"
#include "world/soft_hand_physics.h"

namespace ipsim::world {
namespace {

/// Newton stops once no velocity changes by more than this (m/s or rad/s).
constexpr double kVelocityTolerance = 1e-7;
constexpr int kMaxNewtonIterations = 40;
/// Re-solves of one step while the object's joints switch between sticking and sliding.
constexpr int kMaxFrictionSwitches = 6;
/// How far the palm may lag its command on the wrist spring (a 100-N pull stretches it 5 cm),
/// with room to spare, metres.
constexpr double kPalmLag = 0.1;
/// A speed beyond any the hand or a mechanism reaches (m/s, rad/s): the step has diverged.
constexpr double kMaxSpeed = 1e3;

}  // namespace

struct HandObjectStepper::Impl {
  SoftHandDescription hand;
  HandCommand command;
  Eigen::Vector3d gravity_W;
  double time_step = 1e-3;
  ArticulatedObject object;

  RigidTree tree;
  int palm_body = 0;
  std::vector<int> segment_bodies;  // Tree body of each finger segment.
  std::vector<int> link_bodies;     // Tree body of each object link.
  std::vector<bool> body_fixed;     // Per tree body: welded to the world all the way.

  /// A movable joint of the object.
  struct ObjectJoint {
    int joint = -1;  // Index into object.joints.
    int q = -1, v = -1;
    double stiction = 0.0, kinetic = 0.0, damping = 0.0;
    std::optional<common::JointLimits> limits;
    int direction = 0;  // 0 sticking (only with stiction), +1/-1 sliding.
    bool Held() const { return stiction > 0.0 && direction == 0; }
  };
  std::vector<ObjectJoint> joints;
  std::vector<bool> released;   // Per joint: broken away in the current step.
  std::vector<int> joint_slot;  // Per object joint: index into `joints`, or -1.

  struct BodyShape {
    int body = 0;
    ContactShape shape;
    bool only_boxes_and_meshes = false;  // See HandContactShape.
    // Where it comes from: the hand's HandContactShape::body, or the object's link and the
    // shape's index in ContactShapesOf(link).
    int source = 0, source_shape = 0;
  };
  std::vector<BodyShape> hand_shapes, object_shapes;
  struct Pair {
    int hand = 0, object = 0;
    double reach = 0.0;  // Sum of the bounding radii.
  };
  std::vector<Pair> pairs;

  // State.
  double t = 0.0;
  Eigen::VectorXd q, v;
  std::string failure;
  StepperStatistics stats;

  // Per-step quantities and scratch space, kept to avoid allocation in the loop.
  struct ActiveContact {
    Eigen::Vector3d n_W;
    double depth = 0.0;
    // d(v_hand - v_object at the contact point)/dv, on the few velocities it depends on (the
    // joints between the two bodies and the world): columns `columns` of the full Jacobian.
    std::vector<int> columns;
    Eigen::Matrix3Xd J;
  };
  std::vector<ActiveContact> contacts;
  std::vector<common::Pose> hand_poses, object_poses;
  TreeKinematics kinematics;
  Eigen::Matrix3Xd full_jacobian;
  Eigen::MatrixXd M, G;
  Eigen::VectorXd bias, residual, trial_residual, masked, trial_masked, v_trial, v_next, dv, tau;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  // The step's inputs.
  double h = 0.0, pressure = 0.0;
  common::Pose X_WT;
  Eigen::Vector3d w_WT, v_WT;
  WristImpedance wrist;
  // The arm's gravity compensation of the whole hand, on the palm, about W's origin (zero when
  // the hand's own wrist spring holds it).
  SpatialVector weight_support = SpatialVector::Zero();

  Impl(const ArticulatedObject& object_in, const SoftHandDescription& hand_in,
       const HandCommand& command_in, const Eigen::Vector3d& gravity, double step);

  void BuildObject();
  /// Per hand primitive (HandContactShapes() order): the farthest it reaches from the palm
  /// origin, metres.
  static std::vector<double> HandReachFromPalm(const SoftHandDescription& hand);
  std::vector<double> DistanceAlongCommand(double radius);
  /// Kinematics at (q, v), shape poses, and the touching pairs with their Jacobians.
  void FindContacts();
  template <typename Visit>
  void ForEachTouchingPair(Visit visit);
  /// The step's residual at v_new (and its Jacobian if `jacobian` is not null).
  void Residual(const Eigen::VectorXd& v_new, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian);
  /// Zeroes the rows of held joints (and makes their Jacobian rows identity).
  void Mask(Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const;
  /// Newton's method on the step's equations from `velocities`, which it overwrites with the
  /// solution; leaves the unmasked residual there in `residual`.
  void Solve(Eigen::VectorXd* velocities);
  void Step(double step);
};

HandObjectStepper::Impl::Impl(const ArticulatedObject& object_in,
                              const SoftHandDescription& hand_in, const HandCommand& command_in,
                              const Eigen::Vector3d& gravity, double step)
    : hand(hand_in), command(command_in), gravity_W(gravity), time_step(step), object(object_in) {
  if (!(time_step > 0.0) || !std::isfinite(time_step))
    throw std::invalid_argument("hand-object stepper: the time step must be positive");
  if (std::string error = Validate(hand); !error.empty())
    throw std::invalid_argument("hand." + error);
  if (std::string error = ValidateCommand(command); !error.empty())
    throw std::invalid_argument("hand command: " + error);
  if (std::string error = Validate(object); !error.empty())
    throw std::invalid_argument("object '" + object.name + "': " + error);

  palm_body = tree.AddBody(-1, TreeJoint::kFree, {}, Eigen::Vector3d::UnitZ(), PalmInertial(hand));
  for (const FingerChain& chain : FingerChains(hand)) {
    int parent = palm_body;
    for (int s = 0; s < hand.segments; ++s) {
      parent = tree.AddBody(
          parent, TreeJoint::kRevolute,
          common::Pose{Eigen::Matrix3d::Identity(), SegmentJointLocation(hand, chain, s)},
          chain.sign * Eigen::Vector3d::UnitX(), SegmentInertial(hand, chain));
      segment_bodies.push_back(parent);
    }
  }
  BuildObject();

  for (const HandContactShape& shape : HandContactShapes(hand))
    hand_shapes.push_back({shape.body == 0 ? palm_body : segment_bodies[shape.body - 1],
                           shape.shape, shape.only_boxes_and_meshes, shape.body, 0});
  for (size_t l = 0; l < object.links.size(); ++l) {
    const std::vector<ContactShape> link_shapes = ContactShapesOf(object.links[l]);
    for (size_t k = 0; k < link_shapes.size(); ++k)
      object_shapes.push_back(
          {link_bodies[l], link_shapes[k], false, static_cast<int>(l), static_cast<int>(k)});
  }
  q = tree.ZeroPositions();
  v = Eigen::VectorXd::Zero(tree.num_velocities());
  tree.SetFreePose(palm_body, command.X_WH.front(), &q);
  for (const ObjectJoint& joint : joints) q[joint.q] = object.joints[joint.joint].q0;

  // The broad phase: a pair is a candidate unless its object primitive is fixed in the world
  // and the hand primitive, however the fingers bend, never gets near it along the command.
  const std::vector<double> reach = HandReachFromPalm(hand);
  const std::vector<double> fixed_distance =
      DistanceAlongCommand(*std::max_element(reach.begin(), reach.end()));
  for (size_t a = 0; a < hand_shapes.size(); ++a)
    for (size_t b = 0; b < object_shapes.size(); ++b)
      if (HandContactShape{0, hand_shapes[a].shape, hand_shapes[a].only_boxes_and_meshes}.Meets(
              object_shapes[b].shape) &&
          fixed_distance[b] < reach[a] + kPalmLag)
        pairs.push_back(
            {static_cast<int>(a), static_cast<int>(b),
             hand_shapes[a].shape.BoundingRadius() + object_shapes[b].shape.BoundingRadius()});
}

std::vector<double> HandObjectStepper::Impl::HandReachFromPalm(const SoftHandDescription& hand) {
  // A segment lies no farther from the palm origin than its chain's root plus the chain's
  // length up to its tip, whatever the joint angles.
  std::vector<double> reach;
  const std::vector<FingerChain> chains = FingerChains(hand);
  for (const HandContactShape& shape : HandContactShapes(hand)) {
    if (shape.body == 0) {
      reach.push_back(shape.shape.X_BS.p.norm() + shape.shape.BoundingRadius());
      continue;
    }
    const int chain = (shape.body - 1) / hand.segments, segment = (shape.body - 1) % hand.segments;
    reach.push_back(SegmentJointLocation(hand, chains[chain], 0).norm() +
                    (segment + 1) * hand.segment_length + hand.segment_radius);
  }
  return reach;
}

std::vector<double> HandObjectStepper::Impl::DistanceAlongCommand(double radius) {
  // Per object primitive: how near the commanded palm origin comes to it over the command (in
  // 10 ms samples), for primitives fixed in the world; 0 (always a candidate) for moving ones.
  tree.CalcKinematics(q, v, &kinematics);
  ContactShape probe;
  probe.kind = ContactShape::Kind::kSphere;
  probe.radius = radius + kPalmLag;
  std::vector<double> distance(object_shapes.size(), 0.0);
  const std::vector<common::Pose> path = command.PosesFrom(command.times.front(), 0.01);
  for (size_t b = 0; b < object_shapes.size(); ++b) {
    if (!body_fixed[object_shapes[b].body]) continue;
    const common::Pose X_WS = kinematics.X_WB[object_shapes[b].body] * object_shapes[b].shape.X_BS;
    distance[b] = std::numeric_limits<double>::infinity();
    for (const common::Pose& X_WT : path)
      if (const std::optional<ContactPoint> contact =
              FindContact(probe, common::Pose{Eigen::Matrix3d::Identity(), X_WT.p},
                          object_shapes[b].shape, X_WS))
        distance[b] = std::min(distance[b], probe.radius - contact->depth);
  }
  return distance;
}

void HandObjectStepper::Impl::BuildObject() {
  link_bodies.assign(object.links.size(), -1);
  joint_slot.assign(object.joints.size(), -1);
  const int root = object.RootLink();
  body_fixed.assign(tree.num_bodies(), false);  // The hand's bodies.
  link_bodies[root] = tree.AddBody(-1, TreeJoint::kWeld, object.X_WR, Eigen::Vector3d::UnitX(),
                                   object.links[root].inertial);
  body_fixed.push_back(true);
  // Parents before children: breadth-first from the root, as the tree requires.
  std::queue<int> ready;
  ready.push(root);
  while (!ready.empty()) {
    const std::string& parent_name = object.links[ready.front()].name;
    ready.pop();
    for (size_t j = 0; j < object.joints.size(); ++j) {
      const Joint& joint = object.joints[j];
      if (joint.parent != parent_name) continue;
      const int parent = object.FindLink(joint.parent), child = object.FindLink(joint.child);
      TreeJoint kind = TreeJoint::kWeld;
      switch (joint.type) {
        case common::JointType::kDisconnected:
          throw std::invalid_argument("joint '" + joint.name +
                                      "': an object's joint cannot be disconnected");
        case common::JointType::kRigid:
          kind = TreeJoint::kWeld;
          break;
        case common::JointType::kRevolute:
          kind = TreeJoint::kRevolute;
          break;
        case common::JointType::kPrismatic:
          kind = TreeJoint::kPrismatic;
          break;
      }
      link_bodies[child] = tree.AddBody(link_bodies[parent], kind, joint.X_PJ, joint.axis_J,
                                        object.links[child].inertial);
      body_fixed.push_back(body_fixed[link_bodies[parent]] && kind == TreeJoint::kWeld);
      if (kind != TreeJoint::kWeld) {
        ObjectJoint movable;
        movable.joint = static_cast<int>(j);
        movable.q = tree.position_index(link_bodies[child]);
        movable.v = tree.velocity_index(link_bodies[child]);
        movable.stiction = joint.friction.stiction;
        movable.kinetic = joint.friction.kinetic;
        movable.damping = joint.friction.damping;
        movable.limits = joint.limits;
        joint_slot[j] = static_cast<int>(joints.size());
        joints.push_back(movable);
      }
      ready.push(child);
    }
  }
}

template <typename Visit>
void HandObjectStepper::Impl::ForEachTouchingPair(Visit visit) {
  hand_poses.resize(hand_shapes.size());
  object_poses.resize(object_shapes.size());
  for (size_t a = 0; a < hand_shapes.size(); ++a)
    hand_poses[a] = kinematics.X_WB[hand_shapes[a].body] * hand_shapes[a].shape.X_BS;
  for (size_t b = 0; b < object_shapes.size(); ++b)
    object_poses[b] = kinematics.X_WB[object_shapes[b].body] * object_shapes[b].shape.X_BS;
  for (const Pair& pair : pairs) {
    if ((hand_poses[pair.hand].p - object_poses[pair.object].p).squaredNorm() >
        pair.reach * pair.reach)
      continue;
    ++stats.contact_queries;
    const std::optional<ContactPoint> contact =
        FindContact(hand_shapes[pair.hand].shape, hand_poses[pair.hand],
                    object_shapes[pair.object].shape, object_poses[pair.object]);
    if (contact) visit(pair, *contact);
  }
}

void HandObjectStepper::Impl::FindContacts() {
  tree.CalcKinematics(q, v, &kinematics);
  size_t count = 0;
  ForEachTouchingPair([&](const Pair& pair, const ContactPoint& contact) {
    if (contacts.size() <= count) contacts.emplace_back();
    ActiveContact& active = contacts[count++];
    active.n_W = contact.n_W;
    active.depth = contact.depth;
    full_jacobian.setZero(3, tree.num_velocities());
    tree.AddPointJacobian(kinematics, hand_shapes[pair.hand].body, contact.p_W, 1.0,
                          &full_jacobian);
    tree.AddPointJacobian(kinematics, object_shapes[pair.object].body, contact.p_W, -1.0,
                          &full_jacobian);
    active.columns.clear();
    for (int c = 0; c < tree.num_velocities(); ++c)
      if (!full_jacobian.col(c).isZero(0.0)) active.columns.push_back(c);
    active.J.resize(3, static_cast<Eigen::Index>(active.columns.size()));
    for (size_t c = 0; c < active.columns.size(); ++c)
      active.J.col(static_cast<Eigen::Index>(c)) = full_jacobian.col(active.columns[c]);
  });
  contacts.resize(count);
}

void HandObjectStepper::Impl::Residual(const Eigen::VectorXd& v_new, Eigen::VectorXd* r,
                                       Eigen::MatrixXd* jacobian) {
  ++stats.force_evaluations;
  // r = M (v_new - v) + h bias - h tau(q + h v_new, v_new).
  *r = M * (v_new - v) + h * bias;
  if (jacobian) *jacobian = M;
  tau.setZero(tree.num_velocities());

  for (int body : segment_bodies) {
    const int i = tree.velocity_index(body);
    const double q_new = q[tree.position_index(body)] + h * v_new[i];
    tau[i] += FingerJointTorque(hand, pressure, q_new, v_new[i]);
    if (jacobian) {
      double dq = 0.0, du = 0.0;
      FingerJointTorqueDerivatives(hand, q_new, v_new[i], &dq, &du);
      (*jacobian)(i, i) -= h * (du + h * dq);
    }
  }

  for (const ObjectJoint& joint : joints) {
    const int i = joint.v;
    const double u = v_new[i];
    const double q_new = q[joint.q] + h * u;
    double force = -joint.damping * u, dq = 0.0, du = -joint.damping;
    if (joint.limits) {
      // Simbody's MobilityLinearStop: -k x (1 +- d u), never pulling.
      const double k = joint.limits->stop_stiffness, d = joint.limits->stop_dissipation;
      if (q_new > joint.limits->upper) {
        const double x = q_new - joint.limits->upper;
        const double stop = -k * x * (1.0 + d * u);
        if (stop < 0.0) {
          force += stop;
          dq += -k * (1.0 + d * u);
          du += -k * x * d;
        }
      } else if (q_new < joint.limits->lower) {
        const double x = q_new - joint.limits->lower;
        const double stop = -k * x * (1.0 - d * u);
        if (stop > 0.0) {
          force += stop;
          dq += -k * (1.0 - d * u);
          du += k * x * d;
        }
      }
    }
    if (joint.direction != 0) force -= joint.direction * joint.kinetic;
    tau[i] += force;
    if (jacobian) (*jacobian)(i, i) -= h * (du + h * dq);
  }

  {
    // The wrist on the palm, at the palm pose the step reaches.
    const int i = tree.velocity_index(palm_body);
    const Eigen::Vector3d w = v_new.segment<3>(i);
    const Eigen::Vector3d v_O = v_new.segment<3>(i + 3);
    const common::Pose& X_WP0 = kinematics.X_WB[palm_body];
    common::Pose X_WP;
    X_WP.p = X_WP0.p + h * (v_O + w.cross(X_WP0.p));
    const double angle = h * w.norm();
    X_WP.R = angle > 0.0 ? Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix() * X_WP0.R
                         : X_WP0.R;
    Eigen::Vector3d torque, force;
    WristWrench(wrist, X_WT, w_WT, v_WT, X_WP, w, v_O + w.cross(X_WP.p), &torque, &force);
    tau.segment<3>(i) += torque + X_WP.p.cross(force) + weight_support.head<3>();
    tau.segment<3>(i + 3) += force + weight_support.tail<3>();
    if (jacobian) {
      // The palm's own velocity (w, v_P) is T v; the wrench on it falls by (h K + D) per unit.
      Eigen::Matrix<double, 6, 6> T = Eigen::Matrix<double, 6, 6>::Identity();
      T.bottomLeftCorner<3, 3>() = -common::Skew(X_WP.p);
      jacobian->block<6, 6>(i, i) += h * T.transpose() * (h * wrist.stiffness + wrist.damping) * T;
    }
  }

  for (const ActiveContact& contact : contacts) {
    const int k = static_cast<int>(contact.columns.size());
    Eigen::Vector3d v_rel = Eigen::Vector3d::Zero();
    for (int c = 0; c < k; ++c) v_rel += contact.J.col(c) * v_new[contact.columns[c]];
    const double depth = contact.depth - h * v_rel.dot(contact.n_W);
    const Eigen::Vector3d f = ContactForceOnHand(hand, depth, contact.n_W, v_rel);
    if (f.isZero(0.0)) continue;
    for (int c = 0; c < k; ++c) tau[contact.columns[c]] += contact.J.col(c).dot(f);
    if (!jacobian) continue;
    const Eigen::Matrix3d A =
        ContactForceOnHandJacobian(hand, contact.depth, h, contact.n_W, v_rel);
    for (int b = 0; b < k; ++b) {
      const Eigen::Vector3d AJ = A * contact.J.col(b);
      for (int a = 0; a < k; ++a)
        (*jacobian)(contact.columns[a], contact.columns[b]) -= h * contact.J.col(a).dot(AJ);
    }
  }
  r->noalias() -= h * tau;
}

void HandObjectStepper::Impl::Mask(Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
  for (const ObjectJoint& joint : joints) {
    if (!joint.Held()) continue;
    (*r)[joint.v] = 0.0;
    if (!jacobian) continue;
    jacobian->row(joint.v).setZero();
    jacobian->col(joint.v).setZero();
    (*jacobian)(joint.v, joint.v) = 1.0;
  }
}

void HandObjectStepper::Impl::Solve(Eigen::VectorXd* v_new) {
  ++stats.solves;
  for (const ObjectJoint& joint : joints)
    if (joint.Held()) (*v_new)[joint.v] = 0.0;
  Residual(*v_new, &residual, &G);
  masked = residual;
  Mask(&masked, &G);
  double norm = masked.norm();
  // A chord method: the factorization is kept while each iteration at least quarters the
  // residual, and redone at the current iterate when convergence slows.
  bool factorize = true;
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    if (factorize) {
      lu.compute(G);
      ++stats.factorizations;
      factorize = false;
    }
    dv.noalias() = lu.solve(masked);
    dv = -dv;
    // Backtrack while the full step would raise the residual (friction's steep transition).
    double alpha = 1.0;
    double previous_norm = norm;
    for (int halving = 0;; ++halving) {
      v_trial = *v_new + alpha * dv;
      Residual(v_trial, &trial_residual, nullptr);
      trial_masked = trial_residual;
      Mask(&trial_masked, nullptr);
      const double trial_norm = trial_masked.norm();
      if (trial_norm <= norm || halving == 4 || !std::isfinite(trial_norm)) {
        *v_new = v_trial;
        residual.swap(trial_residual);
        masked.swap(trial_masked);
        norm = trial_norm;
        break;
      }
      alpha *= 0.5;
    }
    if (alpha * dv.lpNorm<Eigen::Infinity>() < kVelocityTolerance) break;
    // The next step, estimated from the Jacobian's diagonal (each velocity's own inertia and
    // damping): below the tolerance, it is not worth taking.
    if ((masked.array() / G.diagonal().array()).abs().maxCoeff() < kVelocityTolerance) break;
    if (norm > 0.25 * previous_norm) {
      Residual(*v_new, &residual, &G);
      masked = residual;
      Mask(&masked, &G);
      factorize = true;
    }
  }
}

void HandObjectStepper::Impl::Step(double step) {
  ++stats.steps;
  h = step;
  const double t_new = t + h;
  FindContacts();
  tree.CalcMassMatrix(kinematics, &M);
  tree.CalcBiasForces(kinematics, gravity_W, &bias);
  pressure = command.pressure(t_new);
  command.At(t_new, &X_WT, &w_WT, &v_WT);
  wrist = command.WristAt(t_new, hand);
  weight_support.setZero();
  if (command.ArmHeld()) {
    SpatialVector gravity_acceleration;
    gravity_acceleration << Eigen::Vector3d::Zero(), gravity_W;
    weight_support -= kinematics.I_W[palm_body] * gravity_acceleration;
    for (int body : segment_bodies) weight_support -= kinematics.I_W[body] * gravity_acceleration;
  }

  v_next = v;
  // A joint the stiction could not hold in this step slides on through it.
  released.assign(joints.size(), false);
  for (int attempt = 0; attempt <= kMaxFrictionSwitches; ++attempt) {
    Solve(&v_next);
    if (attempt == kMaxFrictionSwitches) break;
    bool switched = false;
    for (ObjectJoint& joint : joints) {
      if (joint.stiction <= 0.0) continue;
      if (joint.direction == 0) {
        // The force the hold applies is what the joint's equation lacks.
        const double holding = residual[joint.v] / h;
        if (std::abs(holding) > joint.stiction) {
          released[&joint - joints.data()] = true;
          joint.direction = holding > 0.0 ? -1 : 1;  // The load pushes against the hold.
          switched = true;
          ++stats.friction_transitions;
        }
      } else if (joint.direction * v_next[joint.v] < 0.0) {
        joint.direction = 0;  // It would reverse: it comes to rest within the step.
        switched = true;
        ++stats.friction_transitions;
      } else if (!released[&joint - joints.data()] &&
                 joint.direction * v_next[joint.v] < JointFriction::kStickingSpeed &&
                 joint.direction * (v_next[joint.v] - v[joint.v]) < 0.0) {
        joint.direction = 0;  // It slows to a creep: held if the stiction can.
        switched = true;
        ++stats.friction_transitions;
      }
    }
    if (!switched) break;
  }

  if (!v_next.allFinite() || v_next.lpNorm<Eigen::Infinity>() > kMaxSpeed) {
    failure = "the hand-object step diverged at t = " + std::to_string(t_new) + " s";
    return;
  }
  tree.Integrate(v_next, h, &q);
  v = v_next;
  t = t_new;
}

HandObjectStepper::HandObjectStepper(const ArticulatedObject& object,
                                     const SoftHandDescription& hand, const HandCommand& command,
                                     const Eigen::Vector3d& gravity_W, double time_step)
    : impl_(std::make_unique<Impl>(object, hand, command, gravity_W, time_step)) {}

HandObjectStepper::~HandObjectStepper() = default;

double HandObjectStepper::time() const { return impl_->t; }

std::string HandObjectStepper::AdvanceTo(double time) {
  Impl& s = *impl_;
  if (!s.failure.empty()) return s.failure;
  if (time < s.t) throw std::invalid_argument("HandObjectStepper: time runs forwards");
  const double span = time - s.t;
  if (span <= 0.0) return "";
  // Equal steps that end exactly at `time`.
  const long steps = std::max(1L, static_cast<long>(std::ceil(span / s.time_step - 1e-9)));
  const double h = span / static_cast<double>(steps);
  for (long i = 0; i < steps && s.failure.empty(); ++i) s.Step(h);
  if (s.failure.empty()) s.t = time;  // No round-off drift from summing steps.
  return s.failure;
}

double HandObjectStepper::JointQ(int joint) const {
  const int slot = impl_->joint_slot.at(joint);
  return slot < 0 ? 0.0 : impl_->q[impl_->joints[slot].q];
}

double HandObjectStepper::JointU(int joint) const {
  const int slot = impl_->joint_slot.at(joint);
  return slot < 0 ? 0.0 : impl_->v[impl_->joints[slot].v];
}

bool HandObjectStepper::IsSticking(int joint) const {
  const int slot = impl_->joint_slot.at(joint);
  return slot >= 0 && impl_->joints[slot].Held();
}

int HandObjectStepper::CountContacts() const {
  Impl& s = *impl_;
  s.tree.CalcKinematics(s.q, s.v, &s.kinematics);
  int count = 0;
  s.ForEachTouchingPair([&](const Impl::Pair&, const ContactPoint&) { ++count; });
  return count;
}

double HandObjectStepper::DeepestPenetration() const {
  Impl& s = *impl_;
  s.tree.CalcKinematics(s.q, s.v, &s.kinematics);
  double deepest = 0.0;
  s.ForEachTouchingPair([&](const Impl::Pair&, const ContactPoint& contact) {
    deepest = std::max(deepest, contact.depth);
  });
  return deepest;
}

std::vector<HandObjectContact> HandObjectStepper::Contacts() const {
  Impl& s = *impl_;
  s.tree.CalcKinematics(s.q, s.v, &s.kinematics);
  std::vector<HandObjectContact> contacts;
  s.ForEachTouchingPair([&](const Impl::Pair& pair, const ContactPoint& contact) {
    contacts.push_back({s.hand_shapes[pair.hand].source, s.object_shapes[pair.object].source,
                        s.object_shapes[pair.object].source_shape, contact});
  });
  return contacts;
}

common::Pose HandObjectStepper::PalmPose() const {
  Impl& s = *impl_;
  s.tree.CalcKinematics(s.q, s.v, &s.kinematics);
  return s.kinematics.X_WB[s.palm_body];
}

std::vector<common::Pose> HandObjectStepper::HandBodyPoses() const {
  Impl& s = *impl_;
  s.tree.CalcKinematics(s.q, s.v, &s.kinematics);
  std::vector<common::Pose> poses{s.kinematics.X_WB[s.palm_body]};
  for (int body : s.segment_bodies) poses.push_back(s.kinematics.X_WB[body]);
  return poses;
}

Eigen::VectorXd HandObjectStepper::FingerAngles() const {
  const Impl& s = *impl_;
  Eigen::VectorXd angles(s.segment_bodies.size());
  for (size_t i = 0; i < s.segment_bodies.size(); ++i)
    angles[static_cast<Eigen::Index>(i)] = s.q[s.tree.position_index(s.segment_bodies[i])];
  return angles;
}

StepperStatistics HandObjectStepper::statistics() const { return impl_->stats; }

}  // namespace ipsim::world
