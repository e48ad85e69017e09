#include "app/scenario.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "app/yaml_archive.h"
#include "common/random_streams.h"
#include "world/urdf_import.h"

namespace ipsim::app {

ScenarioError::ScenarioError(std::string file, int line, int column, std::string key_path,
                             std::string message)
    : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                         (key_path.empty() ? "" : key_path + ": ") + message),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_path_(std::move(key_path)),
      message_(std::move(message)) {}

namespace {

namespace fs = std::filesystem;
using common::Pose;

std::string Num(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

double DoubleOr(const Cursor& map, const std::string& key, double fallback) {
  return map.Has(key) ? map.Child(key).Double() : fallback;
}

Eigen::Vector3d ReadUnitVector(const Cursor& cursor) {
  const Eigen::Vector3d v = cursor.Vec3();
  if (v.norm() < 1e-9) cursor.Fail("must be a non-zero vector");
  return v.normalized();
}

class ScenarioReader {
 public:
  ScenarioReader(std::string file, fs::path base_dir)
      : file_(std::move(file)), base_dir_(std::move(base_dir)) {}

  Scenario Read(const YAML::Node& root_node) {
    const Cursor root(root_node, "", &file_);
    if (!root_node.IsMap()) root.Fail("a scenario must be a mapping");
    root.ExpectMap({"name", "description", "seed", "world", "interaction", "action", "simulation",
                    "estimator", "select", "outputs", "golden"});
    Scenario scenario;
    scenario.name = root.Child("name").String();
    if (scenario.name.empty() || scenario.name.find_first_of("/\\ \t") != std::string::npos)
      root.Child("name").Fail("must be a non-empty name without spaces or slashes");
    if (root.Has("description")) scenario.description = root.Child("description").String();
    if (root.Has("seed")) scenario.seed = root.Child("seed").Unsigned();
    const Cursor world_cursor = root.Child("world");
    world_cursor.ExpectMap({"object", "robot", "camera"});
    scenario.object = ReadObject(world_cursor.Child("object"));
    if (root.Has("interaction"))
      for (const Cursor& item : root.Child("interaction").Items())
        scenario.interactions.push_back(ReadInteraction(item, scenario.object));
    if (world_cursor.Has("camera")) {
      robot::SimCamera camera;
      ReadConfig(world_cursor.Child("camera"), base_dir_, &camera);
      camera.noise.seed = common::StreamSeed(scenario.seed, common::RandomStream::kDepthNoise);
      scenario.camera = camera;
    }
    if (world_cursor.Has("robot") != root.Has("action"))
      (root.Has("action") ? root.Child("action") : world_cursor.Child("robot"))
          .Fail("a robot action needs both world.robot and action");
    if (root.Has("action")) {
      if (!scenario.interactions.empty())
        root.Child("interaction").Fail("give either scripted interactions or a robot action");
      RobotAction robot_action;
      robot_action.robot = ReadRobot(world_cursor.Child("robot"));
      if (robot_action.robot.ft_sensor)
        robot_action.robot.ft_sensor->seed =
            common::StreamSeed(scenario.seed, common::RandomStream::kForceTorque);
      ReadAction(root.Child("action"), scenario.object, &robot_action);
      robot_action.execution.ik.seed =
          common::StreamSeed(scenario.seed, common::RandomStream::kInverseKinematics);
      scenario.robot_action = robot_action;
      // The whole robot restarts the integrator at every 2 ms control tick (the held torques
      // jump): an explicit method restarts for free, while CPodes ramps its order and step up
      // again every time (measured on the door: 8 s against 2 min).
      scenario.simulation.integrator.type = world::IntegratorType::kRungeKuttaMerson;
      scenario.simulation.integrator.accuracy = 1e-3;
      scenario.simulation.integrator.max_step = 0.002;
    }
    if (root.Has("simulation"))
      ReadConfig(root.Child("simulation"), base_dir_, &scenario.simulation);
    if (root.Has("outputs")) ReadConfig(root.Child("outputs"), base_dir_, &scenario.outputs);
    if (scenario.outputs.frame_rate > 0.0 && !scenario.camera)
      root.Child("outputs").Child("frame_rate").Fail("needs world.camera");
    if (root.Has("estimator")) ReadConfig(root.Child("estimator"), base_dir_, &scenario.estimator);
    if (root.Has("select")) {
      if (!scenario.robot_action)
        root.Child("select").Fail("selecting needs a robot demonstration (world.robot and action)");
      SelectSettings select;
      ReadConfig(root.Child("select"), base_dir_, &select);
      if (select.execute && !select.from_first_observation)
        root.Child("select").Child("execute").Fail(
            "executing a* needs from_first_observation: the robot starts where the part was first "
            "seen");
      scenario.select = select;
    }
    scenario.golden.dir = (base_dir_ / ".." / "golden" / scenario.name).lexically_normal();
    if (root.Has("golden")) ReadConfig(root.Child("golden"), base_dir_, &scenario.golden);
    return scenario;
  }

  /// world.robot: the robot description, its URDF read to check the flange and the joints.
  robot::SimRobotDescription ReadRobot(const Cursor& cursor) const {
    robot::SimRobotDescription robot;
    ReadConfig(cursor, base_dir_, &robot);
    const Cursor arm_urdf = cursor.Child("arm_urdf");
    if (!fs::is_regular_file(robot.arm_urdf))
      arm_urdf.Fail("file '" + robot.arm_urdf + "' does not exist");
    try {
      const world::ArticulatedObject arm = world::ReadUrdf(robot.arm_urdf);
      if (arm.FindLink(robot.flange_link) < 0)
        cursor.Child("flange_link").Fail("no link '" + robot.flange_link + "' in the arm");
      const size_t joints = arm.MovableJoints().size();
      if (static_cast<size_t>(robot.q0.size()) != joints)
        cursor.Child("q0").Fail("needs " + std::to_string(joints) + " joint angles");
      if (robot.encoders && robot.encoders->counts_per_revolution.size() != joints) {
        const Cursor encoders = cursor.Child("encoders");
        (encoders.Has("counts_per_revolution") ? encoders.Child("counts_per_revolution") : encoders)
            .Fail("needs " + std::to_string(joints) + " resolutions, one per arm joint");
      }
    } catch (const ScenarioError&) {
      throw;
    } catch (const std::exception& e) {
      arm_urdf.Fail(e.what());
    }
    return robot;
  }

 private:
  std::string Resolve(const Cursor& cursor) const {
    fs::path path(cursor.String());
    if (path.empty()) cursor.Fail("must name a file");
    if (path.is_relative()) path = base_dir_ / path;
    return path.lexically_normal().string();
  }

  std::string ExistingFile(const Cursor& cursor) const {
    const std::string path = Resolve(cursor);
    if (!fs::is_regular_file(path)) cursor.Fail("file '" + path + "' does not exist");
    return path;
  }

  world::ArticulatedObject ReadObject(const Cursor& cursor) {
    cursor.ExpectMap({"urdf", "name", "pose", "links", "joints", "friction", "q0"});
    world::ArticulatedObject object;
    if (cursor.Has("urdf")) {
      if (cursor.Has("links") || cursor.Has("joints"))
        cursor.Fail("give either urdf or links and joints, not both");
      const Cursor urdf = cursor.Child("urdf");
      const std::string path = ExistingFile(urdf);
      try {
        object = world::ReadUrdf(path);
      } catch (const std::exception& e) {
        urdf.Fail(e.what());
      }
    } else {
      for (const Cursor& link : cursor.Child("links").Items())
        object.links.push_back(ReadLink(link));
      if (cursor.Has("joints"))
        for (const Cursor& joint : cursor.Child("joints").Items())
          object.joints.push_back(ReadJoint(joint, object));
    }
    if (cursor.Has("name")) object.name = cursor.Child("name").String();
    if (object.name.empty()) object.name = "object";
    if (cursor.Has("pose")) object.X_WR = ReadPose(cursor.Child("pose"));
    if (cursor.Has("friction")) {
      for (const auto& [joint_name, entry] : cursor.Child("friction").Entries()) {
        const int j = object.FindJoint(joint_name);
        if (j < 0) entry.Fail("unknown joint '" + joint_name + "'");
        object.joints[j].friction = ReadFriction(entry, object.joints[j].friction);
      }
    }
    if (cursor.Has("q0")) {
      for (const auto& [joint_name, entry] : cursor.Child("q0").Entries()) {
        const int j = object.FindJoint(joint_name);
        if (j < 0) entry.Fail("unknown joint '" + joint_name + "'");
        object.joints[j].q0 = entry.Double();
        CheckQ0(entry, object.joints[j]);
      }
    }
    if (std::string error = world::Validate(object); !error.empty()) cursor.Fail(error);
    return object;
  }

  world::Link ReadLink(const Cursor& cursor) const {
    cursor.ExpectMap({"name", "mass", "com", "inertia", "shapes"});
    world::Link link;
    link.name = cursor.Child("name").String();
    if (cursor.Has("shapes"))
      for (const Cursor& shape : cursor.Child("shapes").Items())
        link.shapes.push_back(ReadShape(shape));
    const double mass = cursor.Child("mass").Positive();
    if (cursor.Has("inertia")) {
      link.inertial.mass = mass;
      if (cursor.Has("com")) link.inertial.p_LoLcm_L = cursor.Child("com").Vec3();
      const Cursor inertia = cursor.Child("inertia");
      inertia.ExpectMap({"ixx", "iyy", "izz", "ixy", "ixz", "iyz"});
      Eigen::Matrix3d& I = link.inertial.I_Lcm_L;
      I(0, 0) = inertia.Child("ixx").Positive();
      I(1, 1) = inertia.Child("iyy").Positive();
      I(2, 2) = inertia.Child("izz").Positive();
      I(0, 1) = I(1, 0) = DoubleOr(inertia, "ixy", 0.0);
      I(0, 2) = I(2, 0) = DoubleOr(inertia, "ixz", 0.0);
      I(1, 2) = I(2, 1) = DoubleOr(inertia, "iyz", 0.0);
      const std::string error = world::Validate(world::ArticulatedObject{"", {link}, {}, {}});
      if (!error.empty()) inertia.Fail(error.substr(error.find(": ") + 2));
    } else {
      try {
        link.inertial = world::InertialFromShapes(mass, link.shapes);
      } catch (const std::exception& e) {
        cursor.Fail(std::string("cannot compute the inertia from the shapes: ") + e.what());
      }
      if (cursor.Has("com")) link.inertial.p_LoLcm_L = cursor.Child("com").Vec3();
    }
    return link;
  }

  world::Shape ReadShape(const Cursor& cursor) const {
    cursor.ExpectMap({"box", "cylinder", "mesh", "origin", "appearance"});
    world::Shape shape;
    if (cursor.Has("origin")) shape.X_LG = ReadPose(cursor.Child("origin"));
    if (cursor.Has("appearance")) {
      world::ShapeAppearance appearance;
      ReadConfig(cursor.Child("appearance"), base_dir_, &appearance);
      shape.appearance = appearance;
    }
    const int kinds = cursor.Has("box") + cursor.Has("cylinder") + cursor.Has("mesh");
    if (kinds != 1) cursor.Fail("a shape is exactly one of box, cylinder or mesh");
    if (cursor.Has("box")) {
      const Cursor box = cursor.Child("box");
      box.ExpectMap({"size"});
      const Cursor size = box.Child("size");
      const Eigen::Vector3d edges = size.Vec3();
      if (edges.minCoeff() <= 0.0) size.Fail("every edge must be positive");
      shape.geometry = world::Box{edges};
    } else if (cursor.Has("cylinder")) {
      const Cursor cylinder = cursor.Child("cylinder");
      cylinder.ExpectMap({"radius", "length"});
      shape.geometry =
          world::Cylinder{cylinder.Child("radius").Positive(), cylinder.Child("length").Positive()};
    } else {
      const Cursor mesh = cursor.Child("mesh");
      mesh.ExpectMap({"file", "scale"});
      world::Mesh geometry;
      geometry.file = ExistingFile(mesh.Child("file"));
      if (mesh.Has("scale")) {
        const Cursor scale = mesh.Child("scale");
        geometry.scale = scale.Vec3();
        if (geometry.scale.minCoeff() <= 0.0) scale.Fail("every factor must be positive");
      }
      shape.geometry = geometry;
    }
    return shape;
  }

  world::Joint ReadJoint(const Cursor& cursor, const world::ArticulatedObject& object) const {
    cursor.ExpectMap(
        {"name", "type", "parent", "child", "origin", "axis", "limits", "q0", "friction"});
    world::Joint joint;
    joint.name = cursor.Child("name").String();
    const Cursor type = cursor.Child("type");
    const std::string type_name = type.String();
    if (type_name == "prismatic")
      joint.type = common::JointType::kPrismatic;
    else if (type_name == "revolute")
      joint.type = common::JointType::kRevolute;
    else if (type_name == "rigid")
      joint.type = common::JointType::kRigid;
    else
      type.Fail("unknown joint type '" + type_name + "' (prismatic, revolute, rigid)");
    for (const char* end : {"parent", "child"}) {
      const Cursor link = cursor.Child(end);
      if (object.FindLink(link.String()) < 0) link.Fail("unknown link '" + link.String() + "'");
    }
    joint.parent = cursor.Child("parent").String();
    joint.child = cursor.Child("child").String();
    if (cursor.Has("origin")) joint.X_PJ = ReadPose(cursor.Child("origin"));
    if (joint.type != common::JointType::kRigid)
      joint.axis_J = ReadUnitVector(cursor.Child("axis"));
    if (cursor.Has("limits")) {
      const Cursor limits = cursor.Child("limits");
      limits.ExpectMap({"lower", "upper", "stop_stiffness", "stop_dissipation"});
      common::JointLimits values;
      values.lower = limits.Child("lower").Double();
      values.upper = limits.Child("upper").Double();
      if (values.lower > values.upper)
        limits.Fail("lower (" + Num(values.lower) + ") above upper (" + Num(values.upper) + ")");
      if (limits.Has("stop_stiffness"))
        values.stop_stiffness = limits.Child("stop_stiffness").Positive();
      if (limits.Has("stop_dissipation"))
        values.stop_dissipation = limits.Child("stop_dissipation").NonNegative();
      joint.limits = values;
    }
    if (cursor.Has("friction")) joint.friction = ReadFriction(cursor.Child("friction"), {});
    if (cursor.Has("q0")) {
      joint.q0 = cursor.Child("q0").Double();
      CheckQ0(cursor.Child("q0"), joint);
    }
    return joint;
  }

  static void CheckQ0(const Cursor& cursor, const world::Joint& joint) {
    if (joint.limits && (joint.q0 < joint.limits->lower || joint.q0 > joint.limits->upper))
      cursor.Fail(Num(joint.q0) + " outside the limits [" + Num(joint.limits->lower) + ", " +
                  Num(joint.limits->upper) + "]");
  }

  static world::JointFriction ReadFriction(const Cursor& cursor, world::JointFriction friction) {
    cursor.ExpectMap({"stiction", "kinetic", "damping"});
    if (cursor.Has("kinetic")) friction.kinetic = cursor.Child("kinetic").NonNegative();
    if (cursor.Has("stiction")) {
      friction.stiction = cursor.Child("stiction").NonNegative();
    } else if (cursor.Has("kinetic")) {
      friction.stiction = std::max(friction.stiction, friction.kinetic);
    }
    if (cursor.Has("damping")) friction.damping = cursor.Child("damping").NonNegative();
    if (friction.stiction < friction.kinetic)
      cursor.Fail("stiction (" + Num(friction.stiction) + ") below kinetic (" +
                  Num(friction.kinetic) + ")");
    return friction;
  }

  static std::vector<double> IncreasingTimes(const Cursor& cursor) {
    const std::vector<double> times = cursor.Doubles();
    if (times.empty()) cursor.Fail("needs at least one time");
    for (size_t i = 1; i < times.size(); ++i)
      if (!(times[i] > times[i - 1])) cursor.Items()[i].Fail("times must strictly increase");
    return times;
  }

  world::Interaction ReadInteraction(const Cursor& cursor,
                                     const world::ArticulatedObject& object) const {
    if (!cursor.node().IsMap()) cursor.Fail("expected a mapping");
    const Cursor type = cursor.Child("type");
    const Cursor link = cursor.Child("link");
    if (object.FindLink(link.String()) < 0) link.Fail("unknown link '" + link.String() + "'");
    const Eigen::Vector3d point =
        cursor.Has("point") ? cursor.Child("point").Vec3() : Eigen::Vector3d::Zero();
    if (type.String() == "force") {
      cursor.ExpectMap({"type", "link", "point", "direction", "profile"});
      world::PointForce force;
      force.link = link.String();
      force.p_LoP_L = point;
      force.direction_W = ReadUnitVector(cursor.Child("direction"));
      const Cursor profile = cursor.Child("profile");
      profile.ExpectMap({"times", "values"});
      force.magnitude.times = IncreasingTimes(profile.Child("times"));
      force.magnitude.values = profile.Child("values").Doubles();
      if (force.magnitude.values.size() != force.magnitude.times.size())
        profile.Child("values").Fail("needs one value per time");
      return force;
    }
    if (type.String() == "spring") {
      cursor.ExpectMap({"type", "link", "point", "stiffness", "damping", "max_force", "path"});
      world::PulledSpring spring;
      spring.link = link.String();
      spring.p_LoP_L = point;
      if (cursor.Has("stiffness")) spring.stiffness = cursor.Child("stiffness").Positive();
      if (cursor.Has("damping")) spring.damping = cursor.Child("damping").NonNegative();
      if (cursor.Has("max_force")) spring.max_force = cursor.Child("max_force").Positive();
      const Cursor path = cursor.Child("path");
      path.ExpectMap({"times", "points"});
      spring.times = IncreasingTimes(path.Child("times"));
      for (const Cursor& point_cursor : path.Child("points").Items())
        spring.p_WA.push_back(point_cursor.Vec3());
      if (spring.p_WA.size() != spring.times.size())
        path.Child("points").Fail("needs one point per time");
      return spring;
    }
    type.Fail("unknown interaction type '" + type.String() + "' (force, spring)");
  }

  void ReadAction(const Cursor& cursor, const world::ArticulatedObject& object,
                  RobotAction* out) const {
    YamlReadArchive archive(cursor, base_dir_);
    archive.Allow({"joint", "observed_range", "grasp"});
    out->Serialize(&archive);
    archive.Finish();
    const Cursor joint = cursor.Child("joint");
    out->joint_index = object.FindJoint(joint.String());
    if (out->joint_index < 0 || object.joints[out->joint_index].type == common::JointType::kRigid)
      joint.Fail("no movable joint '" + joint.String() + "' in the object");
    if (cursor.Has("observed_range")) {
      const Cursor range = cursor.Child("observed_range");
      const std::vector<double> values = range.Doubles();
      if (values.size() != 2 || values[0] > values[1])
        range.Fail("expected [lower, upper] with lower <= upper");
      out->observed_range = std::make_pair(values[0], values[1]);
    }
    const Cursor grasp = cursor.Child("grasp");
    const std::string type = grasp.Child("type").String();
    if (type == "hook") {
      grasp.ExpectMap({"type", "bar_center", "bar_axis", "approach", "bar_radius", "height_in_hand",
                       "clearance"});
      // The hook's frame has x along the bar across the approach: a bar along it has no frame.
      if (ReadUnitVector(grasp.Child("bar_axis"))
              .cross(ReadUnitVector(grasp.Child("approach")))
              .norm() < 1e-6)
        grasp.Child("bar_axis").Fail("must not be parallel to approach");
      out->action = robot::HookGrasp(
          grasp.Child("bar_center").Vec3(), ReadUnitVector(grasp.Child("bar_axis")),
          ReadUnitVector(grasp.Child("approach")), grasp.Child("bar_radius").Positive(),
          grasp.Has("height_in_hand") ? grasp.Child("height_in_hand").Double() : 0.065,
          grasp.Has("clearance") ? grasp.Child("clearance").Double() : 0.013);
    } else if (type == "frame") {
      grasp.ExpectMap({"type", "pose", "approach"});
      out->action.X_WG = ReadPose(grasp.Child("pose"));
      out->action.approach_W = grasp.Has("approach") ? ReadUnitVector(grasp.Child("approach"))
                                                     : Eigen::Vector3d(out->action.X_WG.R.col(2));
    } else {
      grasp.Child("type").Fail("unknown grasp type '" + type + "' (hook, frame)");
    }
  }

  std::string file_;
  fs::path base_dir_;
};

// ---- Writing the resolved scenario --------------------------------------------------------

void EmitVec3(YAML::Emitter& out, const Eigen::Vector3d& v) { EmitNumbers(out, v.data(), 3); }

void EmitDoubles(YAML::Emitter& out, const std::vector<double>& values) {
  EmitNumbers(out, values.data(), values.size());
}

void EmitObject(YAML::Emitter& out, const world::ArticulatedObject& object) {
  out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << object.name;
  out << YAML::Key << "pose" << YAML::Value;
  EmitPose(out, object.X_WR);
  out << YAML::Key << "links" << YAML::Value << YAML::BeginSeq;
  for (const world::Link& link : object.links) {
    const Eigen::Matrix3d& I = link.inertial.I_Lcm_L;
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << link.name;
    out << YAML::Key << "mass" << YAML::Value << ShortestNumber(link.inertial.mass);
    out << YAML::Key << "com" << YAML::Value;
    EmitVec3(out, link.inertial.p_LoLcm_L);
    out << YAML::Key << "inertia" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "ixx" << YAML::Value << ShortestNumber(I(0, 0)) << YAML::Key << "iyy"
        << YAML::Value << ShortestNumber(I(1, 1)) << YAML::Key << "izz" << YAML::Value
        << ShortestNumber(I(2, 2)) << YAML::Key << "ixy" << YAML::Value << ShortestNumber(I(0, 1))
        << YAML::Key << "ixz" << YAML::Value << ShortestNumber(I(0, 2)) << YAML::Key << "iyz"
        << YAML::Value << ShortestNumber(I(1, 2)) << YAML::EndMap;
    out << YAML::Key << "shapes" << YAML::Value << YAML::BeginSeq;
    for (const world::Shape& shape : link.shapes) {
      out << YAML::BeginMap;
      if (const auto* box = std::get_if<world::Box>(&shape.geometry)) {
        out << YAML::Key << "box" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
            << "size" << YAML::Value;
        EmitVec3(out, box->size);
        out << YAML::EndMap;
      } else if (const auto* cylinder = std::get_if<world::Cylinder>(&shape.geometry)) {
        out << YAML::Key << "cylinder" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
            << "radius" << YAML::Value << ShortestNumber(cylinder->radius) << YAML::Key << "length"
            << YAML::Value << ShortestNumber(cylinder->length) << YAML::EndMap;
      } else {
        const auto& mesh = std::get<world::Mesh>(shape.geometry);
        out << YAML::Key << "mesh" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
            << "file" << YAML::Value << mesh.file << YAML::Key << "scale" << YAML::Value;
        EmitVec3(out, mesh.scale);
        out << YAML::EndMap;
      }
      out << YAML::Key << "origin" << YAML::Value;
      EmitPose(out, shape.X_LG);
      if (shape.appearance) {
        out << YAML::Key << "appearance" << YAML::Value << YAML::Flow;
        EmitConfig(out, *shape.appearance);
      }
      out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "joints" << YAML::Value << YAML::BeginSeq;
  for (const world::Joint& joint : object.joints) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << joint.name;
    out << YAML::Key << "type" << YAML::Value << common::ToString(joint.type);
    out << YAML::Key << "parent" << YAML::Value << joint.parent;
    out << YAML::Key << "child" << YAML::Value << joint.child;
    out << YAML::Key << "origin" << YAML::Value;
    EmitPose(out, joint.X_PJ);
    if (joint.type != common::JointType::kRigid) {
      out << YAML::Key << "axis" << YAML::Value;
      EmitVec3(out, joint.axis_J);
      if (joint.limits) {
        out << YAML::Key << "limits" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
            << "lower" << YAML::Value << ShortestNumber(joint.limits->lower) << YAML::Key << "upper"
            << YAML::Value << ShortestNumber(joint.limits->upper) << YAML::Key << "stop_stiffness"
            << YAML::Value << ShortestNumber(joint.limits->stop_stiffness) << YAML::Key
            << "stop_dissipation" << YAML::Value << ShortestNumber(joint.limits->stop_dissipation)
            << YAML::EndMap;
      }
      out << YAML::Key << "q0" << YAML::Value << ShortestNumber(joint.q0);
      out << YAML::Key << "friction" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
          << "stiction" << YAML::Value << ShortestNumber(joint.friction.stiction) << YAML::Key
          << "kinetic" << YAML::Value << ShortestNumber(joint.friction.kinetic) << YAML::Key
          << "damping" << YAML::Value << ShortestNumber(joint.friction.damping) << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
}

void EmitInteraction(YAML::Emitter& out, const world::Interaction& interaction) {
  out << YAML::BeginMap;
  if (const auto* force = std::get_if<world::PointForce>(&interaction)) {
    out << YAML::Key << "type" << YAML::Value << "force";
    out << YAML::Key << "link" << YAML::Value << force->link;
    out << YAML::Key << "point" << YAML::Value;
    EmitVec3(out, force->p_LoP_L);
    out << YAML::Key << "direction" << YAML::Value;
    EmitVec3(out, force->direction_W);
    out << YAML::Key << "profile" << YAML::Value << YAML::BeginMap << YAML::Key << "times"
        << YAML::Value;
    EmitDoubles(out, force->magnitude.times);
    out << YAML::Key << "values" << YAML::Value;
    EmitDoubles(out, force->magnitude.values);
    out << YAML::EndMap;
  } else {
    const auto& spring = std::get<world::PulledSpring>(interaction);
    out << YAML::Key << "type" << YAML::Value << "spring";
    out << YAML::Key << "link" << YAML::Value << spring.link;
    out << YAML::Key << "point" << YAML::Value;
    EmitVec3(out, spring.p_LoP_L);
    out << YAML::Key << "stiffness" << YAML::Value << ShortestNumber(spring.stiffness);
    out << YAML::Key << "damping" << YAML::Value << ShortestNumber(spring.damping);
    out << YAML::Key << "max_force" << YAML::Value << ShortestNumber(spring.max_force);
    out << YAML::Key << "path" << YAML::Value << YAML::BeginMap << YAML::Key << "times"
        << YAML::Value;
    EmitDoubles(out, spring.times);
    out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
    for (const Eigen::Vector3d& p : spring.p_WA) EmitVec3(out, p);
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndMap;
}

void EmitAction(YAML::Emitter& out, const RobotAction& action,
                const world::ArticulatedObject& object) {
  out << YAML::Key << "action" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "joint" << YAML::Value << object.joints.at(action.joint_index).name;
  if (action.observed_range) {
    out << YAML::Key << "observed_range" << YAML::Value;
    EmitDoubles(out, {action.observed_range->first, action.observed_range->second});
  }
  out << YAML::Key << "grasp" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << "frame";
  out << YAML::Key << "pose" << YAML::Value;
  EmitPose(out, action.action.X_WG);
  out << YAML::Key << "approach" << YAML::Value;
  EmitVec3(out, action.action.approach_W);
  out << YAML::EndMap;
  RobotAction copy = action;  // Serialize is non-const; the writer only reads.
  YamlWriteArchive archive(&out);
  copy.Serialize(&archive);
  out << YAML::EndMap;
}

/// `read` applied to the YAML document `text`, with yaml-cpp's errors (malformed YAML, and
/// conversions that our checks did not anticipate) turned into ScenarioErrors at their place in
/// `file`, under `key_path`.
template <typename Read>
auto ReadYamlText(const std::string& text, const std::string& file, const std::string& key_path,
                  Read read) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file, e.mark.line + 1, e.mark.column + 1, key_path,
                        "malformed YAML: " + e.msg);
  }
  try {
    return read(root);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file, e.mark.line + 1, e.mark.column + 1, key_path, e.msg);
  }
}

}  // namespace

Scenario ParseScenario(const std::string& yaml_text, const std::string& file_name) {
  const fs::path base_dir = fs::absolute(fs::path(file_name)).parent_path();
  Scenario scenario = ReadYamlText(yaml_text, file_name, "", [&](const YAML::Node& root) {
    return ScenarioReader(file_name, base_dir).Read(root);
  });
  scenario.source_file = fs::absolute(fs::path(file_name)).lexically_normal().string();
  return scenario;
}

std::string RobotDescriptionYaml(const robot::SimRobotDescription& robot) {
  YAML::Emitter out;
  EmitConfig(out, robot);
  return out.c_str();
}

robot::SimRobotDescription ReadRobotDescription(const std::string& yaml_text,
                                                const std::string& source) {
  return ReadYamlText(yaml_text, source, "world.robot", [&](const YAML::Node& root) {
    // Paths in a robot description are absolute: the base folder does not matter.
    return ScenarioReader(source, fs::path("/")).ReadRobot(Cursor(root, "world.robot", &source));
  });
}

Scenario LoadScenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path, 0, 0, "", "scenario file does not exist or cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return ParseScenario(text.str(), path);
}

std::string ToResolvedYaml(const Scenario& scenario) {
  YAML::Emitter out;
  out << YAML::Comment("Resolved scenario: every default written out. Source: " +
                       scenario.source_file);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << scenario.name;
  if (!scenario.description.empty())
    out << YAML::Key << "description" << YAML::Value << scenario.description;
  out << YAML::Key << "seed" << YAML::Value << scenario.seed;
  out << YAML::Key << "world" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "object" << YAML::Value;
  EmitObject(out, scenario.object);
  if (scenario.robot_action) {
    out << YAML::Key << "robot" << YAML::Value;
    EmitConfig(out, scenario.robot_action->robot);
  }
  if (scenario.camera) {
    out << YAML::Key << "camera" << YAML::Value;
    EmitConfig(out, *scenario.camera);
  }
  out << YAML::EndMap;
  if (scenario.robot_action) EmitAction(out, *scenario.robot_action, scenario.object);
  out << YAML::Key << "interaction" << YAML::Value << YAML::BeginSeq;
  for (const world::Interaction& interaction : scenario.interactions)
    EmitInteraction(out, interaction);
  out << YAML::EndSeq;
  out << YAML::Key << "simulation" << YAML::Value;
  EmitConfig(out, scenario.simulation);
  out << YAML::Key << "estimator" << YAML::Value;
  EmitConfig(out, scenario.estimator);
  if (scenario.select) {
    out << YAML::Key << "select" << YAML::Value;
    EmitConfig(out, *scenario.select);
  }
  out << YAML::Key << "outputs" << YAML::Value;
  EmitConfig(out, scenario.outputs);
  out << YAML::Key << "golden" << YAML::Value;
  EmitConfig(out, scenario.golden);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Scenario WithSettings(const Scenario& scenario, const std::vector<std::string>& assignments) {
  if (assignments.empty()) return scenario;
  const std::string setting_source = "--set";
  YAML::Node root = YAML::Load(ToResolvedYaml(scenario));
  for (const std::string& assignment : assignments) {
    const size_t equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0)
      throw ScenarioError(setting_source, 1, 1, assignment, "a setting reads key.path=value");
    const std::string path = assignment.substr(0, equals);
    YAML::Node value;
    try {
      value = YAML::Load(assignment.substr(equals + 1));
    } catch (const YAML::Exception& e) {
      throw ScenarioError(setting_source, 1, 1, path, "malformed value: " + e.msg);
    }
    // Walk down the maps of the path (yaml-cpp nodes are handles: reset() moves the handle
    // without assigning through it).
    YAML::Node node = root;
    size_t begin = 0;
    while (true) {
      const size_t dot = path.find('.', begin);
      const std::string key = path.substr(begin, dot == std::string::npos ? dot : dot - begin);
      if (key.empty() || !node.IsMap())
        throw ScenarioError(setting_source, 1, 1, path, "no such key");
      if (dot == std::string::npos) {
        node[key] = value;
        break;
      }
      YAML::Node child = node[key];
      node.reset(child);
      begin = dot + 1;
    }
  }
  try {
    return ParseScenario(YAML::Dump(root), scenario.source_file);
  } catch (const ScenarioError& e) {
    // The line and column are the generated text's: name the settings instead.
    std::string settings = setting_source;
    for (const std::string& assignment : assignments) settings += " " + assignment;
    throw ScenarioError(settings, 1, 1, e.key_path(), e.message());
  }
}

}  // namespace ipsim::app
