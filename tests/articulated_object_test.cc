// The articulated-object description: poses, validation and inertia defaults.

#include <gtest/gtest.h>

#include "test_support.h"
#include "world/articulated_object.h"
#include "world/mesh_io.h"

namespace ipsim::world {
namespace {

using common::JointLimits;
using common::Pose;

ArticulatedObject TwoLinkDrawer() {
  ArticulatedObject object;
  object.name = "drawer";
  object.links = {Link{"cabinet", {}, {}}, Link{"drawer", {}, {}}};
  Joint joint;
  joint.name = "slide";
  joint.type = common::JointType::kPrismatic;
  joint.parent = "cabinet";
  joint.child = "drawer";
  joint.limits = JointLimits{0.0, 0.4};
  joint.friction = {2.0, 1.0, 0.0};
  object.joints = {joint};
  return object;
}

TEST(Pose, RollPitchYawRoundTrip) {
  const Eigen::Vector3d rpy(0.3, -0.7, 2.1);
  const Pose X = Pose::FromXyzRpy(Eigen::Vector3d(1, 2, 3), rpy);
  EXPECT_TRUE(X.rpy().isApprox(rpy, 1e-12));
  // URDF's convention: R = Rz(yaw) Ry(pitch) Rx(roll); roll alone turns y into z.
  const Pose roll = Pose::FromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(M_PI / 2, 0, 0));
  EXPECT_TRUE((roll.R * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
}

TEST(Pose, ComposeAndInvert) {
  const Pose X_AB = Pose::FromXyzRpy(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, M_PI / 2));
  const Pose X_BC = Pose::FromXyzRpy(Eigen::Vector3d(0, 2, 0), Eigen::Vector3d::Zero());
  const Eigen::Vector3d p_AC = (X_AB * X_BC).p;
  EXPECT_TRUE(p_AC.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  const Pose identity = X_AB * X_AB.inverse();
  EXPECT_TRUE(identity.R.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_LT(identity.p.norm(), 1e-12);
}

TEST(Validate, AcceptsAValidObject) { EXPECT_EQ(Validate(TwoLinkDrawer()), ""); }

TEST(Validate, RejectsNegativeMass) {
  ArticulatedObject object = TwoLinkDrawer();
  object.links[1].inertial.mass = -1.0;
  EXPECT_EQ(Validate(object), "links[1].inertial.mass: must be positive (-1)");
}

TEST(Validate, RejectsInvertedLimits) {
  ArticulatedObject object = TwoLinkDrawer();
  object.joints[0].limits = JointLimits{0.4, 0.1};
  EXPECT_EQ(Validate(object), "joints[0].limits: lower (0.4) above upper (0.1)");
}

TEST(Validate, RejectsStictionBelowKinetic) {
  ArticulatedObject object = TwoLinkDrawer();
  object.joints[0].friction = {0.5, 1.0, 0.0};
  EXPECT_EQ(Validate(object), "joints[0].friction: stiction (0.5) below kinetic (1)");
}

TEST(Validate, RejectsStructuralErrors) {
  ArticulatedObject unknown_parent = TwoLinkDrawer();
  unknown_parent.joints[0].parent = "wall";
  EXPECT_EQ(Validate(unknown_parent), "joints[0].parent: unknown link 'wall'");

  ArticulatedObject two_roots = TwoLinkDrawer();
  two_roots.links.push_back(Link{"loose", {}, {}});
  EXPECT_EQ(Validate(two_roots), "joints: the links must form one tree (found 2 roots)");

  ArticulatedObject zero_axis = TwoLinkDrawer();
  zero_axis.joints[0].axis_J = Eigen::Vector3d::Zero();
  EXPECT_EQ(Validate(zero_axis), "joints[0].axis: must be a non-zero vector");

  ArticulatedObject q0_outside = TwoLinkDrawer();
  q0_outside.joints[0].q0 = 0.5;
  EXPECT_EQ(Validate(q0_outside), "joints[0].q0: 0.5 outside the limits [0, 0.4]");

  ArticulatedObject impossible_inertia = TwoLinkDrawer();
  impossible_inertia.links[1].inertial.I_Lcm_L = Eigen::Vector3d(1.0, 0.1, 0.1).asDiagonal();
  EXPECT_EQ(Validate(impossible_inertia),
            "links[1].inertial.inertia: principal moments violate the triangle inequality");
}

TEST(InertialFromShapes, SolidBoxAndCylinderMatchTextbook) {
  Shape box{Box{Eigen::Vector3d(0.2, 0.4, 0.6)},
            Pose::FromXyzRpy(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::Zero())};
  const Inertial I_box = InertialFromShapes(3.0, {box});
  EXPECT_TRUE(I_box.p_LoLcm_L.isApprox(Eigen::Vector3d(0.1, 0, 0), 1e-12));
  EXPECT_NEAR(I_box.I_Lcm_L(0, 0), 3.0 / 12.0 * (0.16 + 0.36), 1e-12);
  EXPECT_NEAR(I_box.I_Lcm_L(1, 1), 3.0 / 12.0 * (0.04 + 0.36), 1e-12);
  EXPECT_NEAR(I_box.I_Lcm_L(2, 2), 3.0 / 12.0 * (0.04 + 0.16), 1e-12);

  const Inertial I_cyl = InertialFromShapes(2.0, {Shape{Cylinder{0.1, 0.5}, Pose{}}});
  EXPECT_NEAR(I_cyl.I_Lcm_L(2, 2), 0.5 * 2.0 * 0.01, 1e-12);
  EXPECT_NEAR(I_cyl.I_Lcm_L(0, 0), 2.0 * (3 * 0.01 + 0.25) / 12.0, 1e-12);
}

TEST(InertialFromShapes, TwoBoxesUseTheParallelAxisTheorem) {
  // Two unit-mass cubes 1 m apart along x: about the joint centre, I_yy gains 2 * 0.5^2.
  const Box cube{Eigen::Vector3d::Constant(0.1)};
  const Inertial I = InertialFromShapes(
      2.0, {Shape{cube, Pose::FromXyzRpy(Eigen::Vector3d(-0.5, 0, 0), Eigen::Vector3d::Zero())},
            Shape{cube, Pose::FromXyzRpy(Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d::Zero())}});
  EXPECT_LT(I.p_LoLcm_L.norm(), 1e-12);
  const double cube_moment = 1.0 / 12.0 * 0.02;
  EXPECT_NEAR(I.I_Lcm_L(0, 0), 2 * cube_moment, 1e-12);
  EXPECT_NEAR(I.I_Lcm_L(1, 1), 2 * cube_moment + 2 * 0.25, 1e-12);
}

TEST(MeshIo, ReadsTheShippedHandle) {
  const std::string file = std::string(IPSIM_SOURCE_ROOT) + "/scenarios/meshes/bar_handle.obj";
  const TriangleMesh mesh = ReadMesh(file, Eigen::Vector3d::Ones());
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.triangles.size(), 12u);
  const MeshBounds bounds = ReadMeshBounds(file, Eigen::Vector3d(2, 1, 1));
  EXPECT_TRUE(bounds.min.isApprox(Eigen::Vector3d(-0.02, -0.01, -0.06), 1e-12));
  EXPECT_TRUE(bounds.max.isApprox(Eigen::Vector3d(0.02, 0.01, 0.06), 1e-12));
}

// A unit square split into two triangles, as OFF, ASCII STL and PLY: each reader gives the same
// two triangles (STL repeats vertices per facet, so only the bounds and count are compared).
TEST(MeshIo, ReadsOffStlAndPlyAlike) {
  const auto dir = ipsim::testing::ScratchDir("mesh_io_formats");
  ipsim::testing::WriteFile(dir / "square.off",
                            "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  ipsim::testing::WriteFile(dir / "square.stl",
                            "solid square\n"
                            "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                            "vertex 1 1 0\nendloop\nendfacet\n"
                            "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\n"
                            "vertex 0 1 0\nendloop\nendfacet\nendsolid square\n");
  ipsim::testing::WriteFile(dir / "square.ply",
                            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                            "property float y\nproperty float z\nelement face 1\n"
                            "property list uchar int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  for (const char* name : {"square.off", "square.stl", "square.ply"}) {
    SCOPED_TRACE(name);
    const TriangleMesh mesh = ReadMesh((dir / name).string(), Eigen::Vector3d(2, 3, 1));
    EXPECT_EQ(mesh.triangles.size(), 2u);
    const MeshBounds bounds = ReadMeshBounds((dir / name).string(), Eigen::Vector3d(2, 3, 1));
    EXPECT_TRUE(bounds.min.isApprox(Eigen::Vector3d::Zero()));
    EXPECT_TRUE(bounds.max.isApprox(Eigen::Vector3d(2, 3, 0)));
  }
}

TEST(MeshIo, UnreadableMeshIsAnErrorNamingTheFile) {
  const auto dir = ipsim::testing::ScratchDir("mesh_io_unreadable");
  ipsim::testing::WriteFile(dir / "broken.off", "OFF\n4 1 0\n0 0 0\n1 0\n");
  ipsim::testing::WriteFile(dir / "shape.xyz", "0 0 0\n");
  for (const char* name : {"broken.off", "shape.xyz"}) {
    SCOPED_TRACE(name);
    const std::string file = (dir / name).string();
    try {
      ReadMesh(file, Eigen::Vector3d::Ones());
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
  }
}

TEST(MeshIo, MissingMeshNamesTheFile) {
  try {
    ReadMesh("/nonexistent/handle.obj", Eigen::Vector3d::Ones());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/handle.obj"), std::string::npos);
  }
}

}  // namespace
}  // namespace ipsim::world
