// The selector's small-tree dynamics against Simbody's on the same trees: mass matrix, bias
// forces (Coriolis, centrifugal, gravity) and point velocities.

#include "world/rigid_tree.h"

#include <random>

#include <Simbody.h>
#include <gtest/gtest.h>

#include "world/simbody_conversions.h"

namespace ipsim::world {
namespace {

const Eigen::Vector3d kGravity_W(0.0, 0.0, -9.81);

Inertial SomeInertial(double mass, const Eigen::Vector3d& com, double spread) {
  Inertial inertial;
  inertial.mass = mass;
  inertial.p_LoLcm_L = com;
  Eigen::Matrix3d I;
  I << 2.0, 0.3, -0.1, 0.3, 1.5, 0.2, -0.1, 0.2, 1.0;
  inertial.I_Lcm_L = spread * I;
  return inertial;
}

common::Pose SomePose(double roll, double pitch, double yaw, const Eigen::Vector3d& p) {
  return common::Pose::FromXyzRpy(p, Eigen::Vector3d(roll, pitch, yaw));
}

/// The same tree built twice. Simbody's pin turns about z and its slider slides along x, so the
/// RigidTree's axes are those; with the body frame on the joint frame (X_BM identity), q and u
/// mean the same in both, except for the free body (see FreeBodyVelocityMap).
struct TwinTrees {
  RigidTree tree;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  std::vector<SimTK::MobilizedBody> bodies;
  std::vector<Inertial> inertials;

  void Add(int parent, TreeJoint joint, const common::Pose& X_PJ, const Inertial& inertial) {
    const Eigen::Vector3d axis =
        joint == TreeJoint::kPrismatic ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
    tree.AddBody(parent, joint, X_PJ, axis, inertial);
    inertials.push_back(inertial);
    SimTK::MobilizedBody& parent_body =
        parent < 0 ? matter.updGround() : bodies[static_cast<size_t>(parent)];
    const SimTK::Body::Rigid body = ToBody(inertial);
    const SimTK::Transform X_PF = ToTransform(X_PJ);
    switch (joint) {
      case TreeJoint::kWeld:
        bodies.push_back(SimTK::MobilizedBody::Weld(parent_body, X_PF, body, SimTK::Transform()));
        break;
      case TreeJoint::kRevolute:
        bodies.push_back(SimTK::MobilizedBody::Pin(parent_body, X_PF, body, SimTK::Transform()));
        break;
      case TreeJoint::kPrismatic:
        bodies.push_back(SimTK::MobilizedBody::Slider(parent_body, X_PF, body, SimTK::Transform()));
        break;
      case TreeJoint::kFree:
        bodies.push_back(SimTK::MobilizedBody::Free(parent_body, X_PF, body, SimTK::Transform()));
        break;
    }
  }
};

/// Simbody's mass matrix and C(q,u)u - gravity at the state.
void SimbodyDynamics(TwinTrees& twins, SimTK::State& state, Eigen::MatrixXd* M,
                     Eigen::VectorXd* bias) {
  twins.system.realize(state, SimTK::Stage::Velocity);
  SimTK::Matrix M_simbody;
  twins.matter.calcM(state, M_simbody);
  const int n = state.getNU();
  M->resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) (*M)(i, j) = M_simbody(i, j);
  // Gravity as body forces at each body's origin, ground frame.
  SimTK::Vector_<SimTK::SpatialVec> body_forces(twins.matter.getNumBodies(),
                                                SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  for (size_t b = 0; b < twins.bodies.size(); ++b) {
    const common::Pose X_WB = ToPose(twins.bodies[b].getBodyTransform(state));
    const Eigen::Vector3d r_W = X_WB.R * twins.inertials[b].p_LoLcm_L;
    const Eigen::Vector3d f_W = twins.inertials[b].mass * kGravity_W;
    body_forces[twins.bodies[b].getMobilizedBodyIndex()] =
        SimTK::SpatialVec(ToVec3(r_W.cross(f_W)), ToVec3(f_W));
  }
  SimTK::Vector residual;
  twins.matter.calcResidualForceIgnoringConstraints(state, SimTK::Vector(n, 0.0), body_forces,
                                                    SimTK::Vector(n, 0.0), residual);
  bias->resize(n);
  for (int i = 0; i < n; ++i) (*bias)[i] = residual[i];
}

TEST(RigidTree, MassMatrixAndBiasMatchSimbodyOnABranchedTreeOfPinsAndSliders) {
  TwinTrees twins;
  twins.Add(-1, TreeJoint::kWeld, SomePose(0.1, 0.2, 0.3, {0.5, -0.2, 0.8}),
            SomeInertial(2.0, {0.0, 0.0, 0.0}, 0.01));
  twins.Add(0, TreeJoint::kRevolute, SomePose(0.4, -0.3, 0.2, {0.1, 0.0, 0.2}),
            SomeInertial(1.2, {0.2, 0.05, -0.03}, 0.004));
  twins.Add(1, TreeJoint::kPrismatic, SomePose(-0.2, 0.5, 0.1, {0.3, 0.1, 0.0}),
            SomeInertial(0.7, {0.02, -0.1, 0.05}, 0.002));
  twins.Add(2, TreeJoint::kRevolute, SomePose(0.3, 0.1, -0.6, {0.0, 0.2, 0.1}),
            SomeInertial(0.4, {0.1, 0.0, 0.02}, 0.001));
  twins.Add(1, TreeJoint::kRevolute, SomePose(1.0, 0.0, 0.2, {-0.1, 0.3, 0.0}),
            SomeInertial(0.3, {0.0, 0.1, 0.0}, 0.001));
  SimTK::State state = twins.system.realizeTopology();
  ASSERT_EQ(state.getNU(), twins.tree.num_velocities());

  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1.5, 1.5);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(4), v(4);
    for (int i = 0; i < 4; ++i) {
      q[i] = uniform(random);
      v[i] = 2.0 * uniform(random);
      state.updQ()[i] = q[i];
      state.updU()[i] = v[i];
    }
    Eigen::MatrixXd M_expected;
    Eigen::VectorXd bias_expected;
    SimbodyDynamics(twins, state, &M_expected, &bias_expected);

    TreeKinematics kinematics;
    twins.tree.CalcKinematics(q, v, &kinematics);
    Eigen::MatrixXd M;
    Eigen::VectorXd bias;
    twins.tree.CalcMassMatrix(kinematics, &M);
    twins.tree.CalcBiasForces(kinematics, kGravity_W, &bias);
    EXPECT_LT((M - M_expected).norm(), 1e-12 * (1.0 + M_expected.norm())) << M << "\n\n"
                                                                          << M_expected;
    EXPECT_LT((bias - bias_expected).norm(), 1e-11 * (1.0 + bias_expected.norm()))
        << bias.transpose() << "\n"
        << bias_expected.transpose();

    // Body poses and a point's velocity.
    for (size_t b = 0; b < twins.bodies.size(); ++b) {
      const common::Pose X_WB = ToPose(twins.bodies[b].getBodyTransform(state));
      EXPECT_LT((kinematics.X_WB[b].p - X_WB.p).norm(), 1e-12);
      EXPECT_LT((kinematics.X_WB[b].R - X_WB.R).norm(), 1e-12);
      const Eigen::Vector3d p_B(0.05, -0.02, 0.1);
      const Eigen::Vector3d expected =
          ToEigen(twins.bodies[b].findStationVelocityInGround(state, ToVec3(p_B)));
      EXPECT_LT(
          (twins.tree.PointVelocity(kinematics, static_cast<int>(b), X_WB * p_B) - expected).norm(),
          1e-12);
    }
  }
}

TEST(RigidTree, AFreeBodyWithAPinnedChildMatchesSimbodyUnderItsVelocityMap) {
  // Simbody's free mobilizer moves at (w, velocity of the body origin); the tree's at (w,
  // velocity of the body point at W's origin): u = A v with A = [1 0; -[p] 1], p the origin.
  TwinTrees twins;
  twins.Add(-1, TreeJoint::kFree, {}, SomeInertial(0.1, {0.0, 0.0, -0.015}, 1e-4));
  twins.Add(0, TreeJoint::kRevolute, SomePose(0.0, 1.5707963, 0.0, {0.03, 0.05, 0.0}),
            SomeInertial(0.01, {0.0, 0.015, 0.0}, 1e-6));
  SimTK::State state = twins.system.realizeTopology();
  const common::Pose X_WP = SomePose(0.3, -0.2, 0.9, {0.9, -0.1, 0.7});
  twins.bodies[0].setQToFitTransform(state, ToTransform(X_WP));
  twins.bodies[1].setOneQ(state, SimTK::MobilizerQIndex(0), 0.4);
  Eigen::VectorXd u(7);
  u << 0.3, -0.7, 1.1, 0.2, 0.5, -0.4, 2.0;
  for (int i = 0; i < 7; ++i) state.updU()[i] = u[i];
  Eigen::MatrixXd M_s;
  Eigen::VectorXd bias_s;
  SimbodyDynamics(twins, state, &M_s, &bias_s);

  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(7, 7);
  Eigen::Matrix3d skew_p;
  skew_p << 0.0, -X_WP.p.z(), X_WP.p.y(), X_WP.p.z(), 0.0, -X_WP.p.x(), -X_WP.p.y(), X_WP.p.x(),
      0.0;
  A.block<3, 3>(3, 0) = -skew_p;
  const Eigen::VectorXd v = A.inverse() * u;
  // d/dt A = [0 0; -[p-dot] 0] with p-dot the origin's velocity, u's linear part.
  Eigen::MatrixXd A_dot = Eigen::MatrixXd::Zero(7, 7);
  const Eigen::Vector3d p_dot = u.segment<3>(3);
  A_dot.block<3, 3>(3, 0) << 0.0, p_dot.z(), -p_dot.y(), -p_dot.z(), 0.0, p_dot.x(), p_dot.y(),
      -p_dot.x(), 0.0;
  const Eigen::MatrixXd M_expected = A.transpose() * M_s * A;
  const Eigen::VectorXd bias_expected = A.transpose() * (bias_s + M_s * A_dot * v);

  Eigen::VectorXd q = twins.tree.ZeroPositions();
  twins.tree.SetFreePose(0, X_WP, &q);
  q[7] = 0.4;
  TreeKinematics kinematics;
  twins.tree.CalcKinematics(q, v, &kinematics);
  Eigen::MatrixXd M;
  Eigen::VectorXd bias;
  twins.tree.CalcMassMatrix(kinematics, &M);
  twins.tree.CalcBiasForces(kinematics, kGravity_W, &bias);
  EXPECT_LT((M - M_expected).norm(), 1e-12 * (1.0 + M_expected.norm()));
  EXPECT_LT((bias - bias_expected).norm(), 1e-11 * (1.0 + bias_expected.norm()))
      << bias.transpose() << "\n"
      << bias_expected.transpose();
  const common::Pose X_WC = ToPose(twins.bodies[1].getBodyTransform(state));
  EXPECT_LT((kinematics.X_WB[1].p - X_WC.p).norm(), 1e-12);
}

TEST(RigidTree, IntegrateTurnsAFreeBodyOnTheExponentialMapAndMovesItsOrigin) {
  RigidTree tree;
  tree.AddBody(-1, TreeJoint::kFree, {}, Eigen::Vector3d::UnitZ(), Inertial{});
  Eigen::VectorXd q = tree.ZeroPositions();
  const common::Pose X_WB{Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.0, 0.0, 0.0)};
  tree.SetFreePose(0, X_WB, &q);
  // Spinning at 1 rad/s about the world's z through the body origin: the point at W's origin
  // then moves at -w x p.
  Eigen::VectorXd v(6);
  const Eigen::Vector3d w(0.0, 0.0, 1.0);
  v << w, -w.cross(X_WB.p);
  tree.Integrate(v, 0.1, &q);
  EXPECT_NEAR((q.segment<3>(0) - X_WB.p).norm(), 0.0, 1e-15);
  EXPECT_NEAR(2.0 * std::atan2(q[6], q[3]), 0.1, 1e-12);
}

TEST(RigidTree, RejectsAFreeBodyBelowAnotherBodyAndAnUnknownParent) {
  RigidTree tree;
  tree.AddBody(-1, TreeJoint::kWeld, {}, Eigen::Vector3d::UnitX(), Inertial{});
  EXPECT_THROW(tree.AddBody(0, TreeJoint::kFree, {}, Eigen::Vector3d::UnitX(), Inertial{}),
               std::invalid_argument);
  EXPECT_THROW(tree.AddBody(3, TreeJoint::kRevolute, {}, Eigen::Vector3d::UnitX(), Inertial{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace ipsim::world
