// Import of articulated objects from URDF through urdfdom.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.h"
#include "world/urdf_import.h"

namespace ipsim::world {
namespace {

const std::string kScenarios = std::string(IPSIM_SOURCE_ROOT) + "/scenarios";

/// Writes `text` to a fresh file in the test's temporary folder and returns its path.
std::string WriteTemporary(const std::string& name, const std::string& text) {
  const auto dir = ipsim::testing::TempRoot() / "ipsim_urdf_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadUrdf(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

constexpr const char* kLink = R"(<link name="%s"><inertial><mass value="1"/>
  <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>)";

std::string LinkXml(const std::string& name) {
  std::string xml = kLink;
  xml.replace(xml.find("%s"), 2, name);
  return xml;
}

TEST(UrdfImport, ReadsTheShippedCabinet) {
  const ArticulatedObject object = ReadUrdf(kScenarios + "/cabinet.urdf");
  EXPECT_EQ(object.name, "cabinet");
  ASSERT_EQ(object.links.size(), 3u);
  ASSERT_EQ(object.joints.size(), 2u);
  EXPECT_EQ(object.links[object.RootLink()].name, "cabinet");

  const Joint& slide = object.joints[object.FindJoint("drawer_slide")];
  EXPECT_EQ(slide.type, common::JointType::kPrismatic);
  EXPECT_TRUE(slide.axis_J.isApprox(Eigen::Vector3d(-1, 0, 0)));
  ASSERT_TRUE(slide.limits.has_value());
  EXPECT_DOUBLE_EQ(slide.limits->upper, 0.35);
  EXPECT_TRUE(slide.X_PJ.p.isApprox(Eigen::Vector3d(0, 0, 0.675)));

  const Joint& hinge = object.joints[object.FindJoint("door_hinge")];
  EXPECT_EQ(hinge.type, common::JointType::kRevolute);
  EXPECT_TRUE(hinge.axis_J.isApprox(Eigen::Vector3d(0, 0, -1)));

  const Link& drawer = object.links[object.FindLink("drawer")];
  EXPECT_DOUBLE_EQ(drawer.inertial.mass, 2.0);
  EXPECT_TRUE(drawer.inertial.p_LoLcm_L.isApprox(Eigen::Vector3d(0.18, 0, -0.03)));
  EXPECT_EQ(drawer.shapes.size(), 6u);

  const Link& door = object.links[object.FindLink("door")];
  ASSERT_EQ(door.shapes.size(), 2u);
  const auto* mesh = std::get_if<Mesh>(&door.shapes[1].geometry);
  ASSERT_NE(mesh, nullptr);
  EXPECT_TRUE(std::filesystem::is_regular_file(mesh->file)) << mesh->file;
}

TEST(UrdfImport, ContinuousJointIsUnlimitedRevoluteWithDynamics) {
  const std::string path =
      WriteTemporary("wheel.urdf", "<robot name='w'>" + LinkXml("base") + LinkXml("wheel") +
                                       R"(<joint name="spin" type="continuous"><parent link="base"/>
                           <child link="wheel"/><axis xyz="0 0 2"/>
                           <dynamics damping="0.1" friction="0.3"/></joint></robot>)");
  const ArticulatedObject object = ReadUrdf(path);
  const Joint& spin = object.joints.at(0);
  EXPECT_EQ(spin.type, common::JointType::kRevolute);
  EXPECT_FALSE(spin.limits.has_value());
  EXPECT_TRUE(spin.axis_J.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_DOUBLE_EQ(spin.friction.kinetic, 0.3);
  EXPECT_DOUBLE_EQ(spin.friction.stiction, 0.3);
  EXPECT_DOUBLE_EQ(spin.friction.damping, 0.1);
}

TEST(UrdfImport, MissingFileIsAnError) {
  EXPECT_NE(ErrorOf("/nonexistent/object.urdf").find("does not exist"), std::string::npos);
}

TEST(UrdfImport, MalformedXmlIsAnError) {
  const std::string path = WriteTemporary("broken.urdf", "<robot name='x'><link name=");
  EXPECT_NE(ErrorOf(path).find("not a valid URDF"), std::string::npos);
}

TEST(UrdfImport, MissingMeshNamesTheMesh) {
  const std::string path =
      WriteTemporary("mesh.urdf", R"(<robot name="m"><link name="base"><visual><geometry>
                      <mesh filename="meshes/absent.obj"/></geometry></visual></link></robot>)");
  const std::string error = ErrorOf(path);
  EXPECT_NE(error.find("absent.obj"), std::string::npos) << error;
  EXPECT_NE(error.find("does not exist"), std::string::npos) << error;
}

TEST(UrdfImport, UnsupportedJointTypeIsAnError) {
  const std::string path = WriteTemporary(
      "floating.urdf", "<robot name='f'>" + LinkXml("base") + LinkXml("box") +
                           R"(<joint name="free" type="floating"><parent link="base"/>
                              <child link="box"/></joint></robot>)");
  const std::string error = ErrorOf(path);
  EXPECT_NE(error.find("joint 'free'"), std::string::npos) << error;
  EXPECT_NE(error.find("not supported"), std::string::npos) << error;
}

TEST(UrdfImport, MovingLinkWithoutInertialIsAnError) {
  const std::string path =
      WriteTemporary("massless.urdf", "<robot name='m'>" + LinkXml("base") +
                                          R"(<link name="lid"/><joint name="hinge" type="revolute">
                              <parent link="base"/><child link="lid"/><axis xyz="1 0 0"/>
                              <limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>)");
  EXPECT_NE(ErrorOf(path).find("link 'lid' has no <inertial>"), std::string::npos);
}

TEST(UrdfImport, NegativeMassIsAnError) {
  std::string link = LinkXml("lid");
  link.replace(link.find("value=\"1\""), 9, "value=\"-2\"");
  const std::string path = WriteTemporary(
      "negative.urdf", "<robot name='n'>" + LinkXml("base") + link +
                           R"(<joint name="hinge" type="revolute"><parent link="base"/>
                              <child link="lid"/><axis xyz="1 0 0"/>
                              <limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>)");
  EXPECT_NE(ErrorOf(path).find("mass: must be positive"), std::string::npos) << ErrorOf(path);
}

}  // namespace
}  // namespace ipsim::world
