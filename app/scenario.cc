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
using world::Pose;

std::string Num(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

/// A node of the scenario document with the key path that leads to it, so that every error can
/// name file:line:column and the key.
class Cursor {
 public:
  Cursor(YAML::Node node, std::string path, const std::string* file)
      : node_(std::move(node)), path_(std::move(path)), file_(file) {}

  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }

  [[noreturn]] void Fail(const std::string& message) const {
    const YAML::Mark mark = node_.Mark();
    throw ScenarioError(*file_, mark.line + 1, mark.column + 1, path_, message);
  }

  /// Requires a mapping whose keys are all in `allowed`; an unknown key is an error at the key.
  void ExpectMap(const std::set<std::string>& allowed) const {
    if (!node_.IsMap()) Fail("expected a mapping");
    for (const auto& entry : node_) {
      const std::string key = entry.first.as<std::string>();
      if (allowed.count(key) == 0) {
        std::string known;
        for (const std::string& name : allowed) known += (known.empty() ? "" : ", ") + name;
        const YAML::Mark mark = entry.first.Mark();
        throw ScenarioError(*file_, mark.line + 1, mark.column + 1, Join(key),
                            "unknown key (known: " + known + ")");
      }
    }
  }

  bool Has(const std::string& key) const { return node_.IsMap() && node_[key]; }

  Cursor Child(const std::string& key) const {
    if (!Has(key)) Fail("missing required key '" + key + "'");
    return Cursor(node_[key], Join(key), file_);
  }

  std::vector<Cursor> Items() const {
    if (!node_.IsSequence()) Fail("expected a sequence");
    std::vector<Cursor> items;
    for (size_t i = 0; i < node_.size(); ++i)
      items.emplace_back(node_[i], path_ + "[" + std::to_string(i) + "]", file_);
    return items;
  }

  std::vector<std::pair<std::string, Cursor>> Entries() const {
    if (!node_.IsMap()) Fail("expected a mapping");
    std::vector<std::pair<std::string, Cursor>> entries;
    for (const auto& entry : node_) {
      const std::string key = entry.first.as<std::string>();
      entries.emplace_back(key, Cursor(entry.second, Join(key), file_));
    }
    return entries;
  }

  double Double() const {
    if (!node_.IsScalar()) Fail("expected a number");
    double value = 0.0;
    if (!YAML::convert<double>::decode(node_, value) || !std::isfinite(value))
      Fail("expected a finite number, got '" + node_.Scalar() + "'");
    return value;
  }

  std::int64_t Integer() const {
    if (!node_.IsScalar()) Fail("expected an integer");
    std::int64_t value = 0;
    if (!YAML::convert<std::int64_t>::decode(node_, value))
      Fail("expected an integer, got '" + node_.Scalar() + "'");
    return value;
  }

  std::string String() const {
    if (!node_.IsScalar()) Fail("expected a string");
    return node_.Scalar();
  }

  bool Bool() const {
    bool value = false;
    if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, value))
      Fail("expected true or false");
    return value;
  }

  std::vector<double> Doubles() const {
    std::vector<double> values;
    for (const Cursor& item : Items()) values.push_back(item.Double());
    return values;
  }

  Eigen::Vector3d Vec3() const {
    const std::vector<double> values = Doubles();
    if (values.size() != 3) Fail("expected 3 numbers, got " + std::to_string(values.size()));
    return {values[0], values[1], values[2]};
  }

  double Positive() const {
    const double value = Double();
    if (!(value > 0.0)) Fail("must be positive (" + Num(value) + ")");
    return value;
  }

  double NonNegative() const {
    const double value = Double();
    if (value < 0.0) Fail("must not be negative (" + Num(value) + ")");
    return value;
  }

 private:
  std::string Join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  YAML::Node node_;
  std::string path_;
  const std::string* file_;
};

double DoubleOr(const Cursor& map, const std::string& key, double fallback) {
  return map.Has(key) ? map.Child(key).Double() : fallback;
}

/// `{xyz: [m], rpy: [rad]}` or `{xyz, rpy_deg: [deg]}`.
/// `{xyz: [m], rpy: [rad]}`, `{xyz, rpy_deg: [deg]}` or `{xyz, rotation: [[3], [3], [3]]}` (a
/// rotation matrix, rows; resolved scenarios use it where roll-pitch-yaw would not give back the
/// same bits).
Pose ReadPose(const Cursor& cursor) {
  cursor.ExpectMap({"xyz", "rpy", "rpy_deg", "rotation"});
  if (cursor.Has("rpy") + cursor.Has("rpy_deg") + cursor.Has("rotation") > 1)
    cursor.Fail("give one of rpy, rpy_deg or rotation");
  const Eigen::Vector3d xyz =
      cursor.Has("xyz") ? cursor.Child("xyz").Vec3() : Eigen::Vector3d::Zero();
  if (cursor.Has("rotation")) {
    const Cursor rotation = cursor.Child("rotation");
    const std::vector<Cursor> rows = rotation.Items();
    if (rows.size() != 3) rotation.Fail("expected 3 rows of 3 numbers");
    Pose X;
    X.p = xyz;
    for (int r = 0; r < 3; ++r) X.R.row(r) = rows[r].Vec3().transpose();
    if ((X.R.transpose() * X.R - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
        X.R.determinant() < 0.0)
      rotation.Fail("not a rotation matrix (orthonormal, determinant +1)");
    return X;
  }
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (cursor.Has("rpy")) rpy = cursor.Child("rpy").Vec3();
  if (cursor.Has("rpy_deg")) rpy = cursor.Child("rpy_deg").Vec3() * (M_PI / 180.0);
  return Pose::FromXyzRpy(xyz, rpy);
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
                    "outputs", "golden"});
    Scenario scenario;
    scenario.name = root.Child("name").String();
    if (scenario.name.empty() || scenario.name.find_first_of("/\\ \t") != std::string::npos)
      root.Child("name").Fail("must be a non-empty name without spaces or slashes");
    if (root.Has("description")) scenario.description = root.Child("description").String();
    if (root.Has("seed")) {
      const std::int64_t seed = root.Child("seed").Integer();
      if (seed < 0) root.Child("seed").Fail("must not be negative");
      scenario.seed = static_cast<std::uint64_t>(seed);
    }
    const Cursor world_cursor = root.Child("world");
    world_cursor.ExpectMap({"gravity", "object", "robot", "camera"});
    if (world_cursor.Has("gravity"))
      scenario.simulation.gravity_W = world_cursor.Child("gravity").Vec3();
    scenario.object = ReadObject(world_cursor.Child("object"));
    if (root.Has("interaction"))
      for (const Cursor& item : root.Child("interaction").Items())
        scenario.interactions.push_back(ReadInteraction(item, scenario.object));
    if (world_cursor.Has("robot") != root.Has("action"))
      (root.Has("action") ? root.Child("action") : world_cursor.Child("robot"))
          .Fail("a robot action needs both world.robot and action");
    if (root.Has("action")) {
      if (!scenario.interactions.empty())
        root.Child("interaction").Fail("give either scripted interactions or a robot action");
      RobotAction robot_action;
      robot_action.robot = ReadRobot(world_cursor.Child("robot"));
      if (robot_action.robot.ft_sensor) robot_action.robot.ft_sensor->seed = scenario.seed;
      if (world_cursor.Has("camera"))
        robot_action.robot.camera = ReadCamera(world_cursor.Child("camera"), scenario.seed);
      ReadAction(root.Child("action"), scenario.object, &robot_action);
      scenario.robot_action = robot_action;
      // The whole robot restarts the integrator at every 2 ms control tick (the held torques
      // jump): an explicit method restarts for free, while CPodes ramps its order and step up
      // again every time (measured on the door: 8 s against 2 min).
      scenario.simulation.integrator.type = world::IntegratorType::kRungeKuttaMerson;
      scenario.simulation.integrator.accuracy = 1e-3;
      scenario.simulation.integrator.max_step = 0.002;
    }
    if (world_cursor.Has("camera") && !root.Has("action"))
      world_cursor.Child("camera").Fail("a camera is simulated only with a robot action for now");
    if (root.Has("simulation")) ReadSimulation(root.Child("simulation"), &scenario.simulation);
    if (root.Has("outputs")) ReadOutputs(root.Child("outputs"), &scenario);
    if (scenario.outputs.frame_rate > 0.0 &&
        !(scenario.robot_action && scenario.robot_action->robot.camera))
      root.Child("outputs").Child("frame_rate").Fail("needs world.camera");
    scenario.golden.dir = (base_dir_ / ".." / "golden" / scenario.name).lexically_normal();
    if (root.Has("golden")) ReadGolden(root.Child("golden"), &scenario.golden);
    return scenario;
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
    cursor.ExpectMap({"box", "cylinder", "mesh", "origin"});
    world::Shape shape;
    if (cursor.Has("origin")) shape.X_LG = ReadPose(cursor.Child("origin"));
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
      joint.type = world::JointType::kPrismatic;
    else if (type_name == "revolute")
      joint.type = world::JointType::kRevolute;
    else if (type_name == "rigid")
      joint.type = world::JointType::kRigid;
    else
      type.Fail("unknown joint type '" + type_name + "' (prismatic, revolute, rigid)");
    for (const char* end : {"parent", "child"}) {
      const Cursor link = cursor.Child(end);
      if (object.FindLink(link.String()) < 0) link.Fail("unknown link '" + link.String() + "'");
    }
    joint.parent = cursor.Child("parent").String();
    joint.child = cursor.Child("child").String();
    if (cursor.Has("origin")) joint.X_PJ = ReadPose(cursor.Child("origin"));
    if (joint.type != world::JointType::kRigid) joint.axis_J = ReadUnitVector(cursor.Child("axis"));
    if (cursor.Has("limits")) {
      const Cursor limits = cursor.Child("limits");
      limits.ExpectMap({"lower", "upper", "stop_stiffness", "stop_dissipation"});
      world::JointLimits values;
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

  static void ReadSimulation(const Cursor& cursor, world::SimulationSettings* settings) {
    cursor.ExpectMap({"duration", "integrator"});
    if (cursor.Has("duration")) settings->duration = cursor.Child("duration").Positive();
    if (!cursor.Has("integrator")) return;
    const Cursor integrator = cursor.Child("integrator");
    integrator.ExpectMap({"type", "accuracy", "max_step", "max_steps"});
    world::IntegratorSettings& out = settings->integrator;
    if (integrator.Has("type")) {
      const Cursor type = integrator.Child("type");
      if (!world::ParseIntegratorType(type.String(), &out.type))
        type.Fail("unknown integrator '" + type.String() +
                  "' (cpodes, rk-merson, rk3, rk-feldberg, semi-explicit-euler2, verlet)");
    }
    if (integrator.Has("accuracy")) {
      out.accuracy = integrator.Child("accuracy").Positive();
      if (out.accuracy >= 1.0) integrator.Child("accuracy").Fail("must be below 1");
    }
    if (integrator.Has("max_step")) out.max_step = integrator.Child("max_step").Positive();
    if (integrator.Has("max_steps")) {
      out.max_steps = integrator.Child("max_steps").Integer();
      if (out.max_steps <= 0) integrator.Child("max_steps").Fail("must be positive");
    }
  }

  robot::SimRobotDescription ReadRobot(const Cursor& cursor) const {
    cursor.ExpectMap({"arm_urdf", "flange_link", "base_pose", "q0", "hand_mount", "hand",
                      "pressure_time_constant", "ft_sensor_model", "encoder_model"});
    robot::SimRobotDescription robot;
    robot.arm_urdf = ExistingFile(cursor.Child("arm_urdf"));
    if (cursor.Has("flange_link")) robot.flange_link = cursor.Child("flange_link").String();
    if (cursor.Has("base_pose")) robot.X_WA = ReadPose(cursor.Child("base_pose"));
    const std::vector<double> q0 = cursor.Child("q0").Doubles();
    robot.q0 = Eigen::Map<const Eigen::VectorXd>(q0.data(), static_cast<Eigen::Index>(q0.size()));
    try {
      const world::ArticulatedObject arm = world::ReadUrdf(robot.arm_urdf);
      if (arm.FindLink(robot.flange_link) < 0)
        cursor.Child("flange_link").Fail("no link '" + robot.flange_link + "' in the arm");
      if (arm.MovableJoints().size() != q0.size())
        cursor.Child("q0").Fail("needs " + std::to_string(arm.MovableJoints().size()) +
                                " joint angles");
    } catch (const ScenarioError&) {
      throw;
    } catch (const std::exception& e) {
      cursor.Child("arm_urdf").Fail(e.what());
    }
    if (cursor.Has("hand_mount")) robot.X_FH = ReadPose(cursor.Child("hand_mount"));
    if (cursor.Has("hand")) {
      const Cursor hand = cursor.Child("hand");
      hand.ExpectMap({"fingers", "segments", "segment_length", "full_pressure_torque",
                      "joint_stiffness", "contact_friction"});
      world::SoftHandDescription& out = robot.hand;
      if (hand.Has("fingers")) out.fingers = static_cast<int>(hand.Child("fingers").Integer());
      if (hand.Has("segments")) out.segments = static_cast<int>(hand.Child("segments").Integer());
      if (hand.Has("segment_length")) out.segment_length = hand.Child("segment_length").Positive();
      if (hand.Has("full_pressure_torque"))
        out.full_pressure_torque = hand.Child("full_pressure_torque").NonNegative();
      if (hand.Has("joint_stiffness"))
        out.joint_stiffness = hand.Child("joint_stiffness").Positive();
      if (hand.Has("contact_friction"))
        out.contact_friction = hand.Child("contact_friction").NonNegative();
      if (std::string error = world::Validate(out); !error.empty()) hand.Fail(error);
    }
    if (cursor.Has("pressure_time_constant"))
      robot.pressure_time_constant = cursor.Child("pressure_time_constant").NonNegative();
    if (cursor.Has("ft_sensor_model") && cursor.Child("ft_sensor_model").Bool())
      robot.ft_sensor = sensors::ForceTorqueSensorOptions{};
    if (cursor.Has("encoder_model") && cursor.Child("encoder_model").Bool()) {
      // The WAM's resolutions are per joint: another arm needs its own, which the scenario
      // format does not take yet.
      if (robot.q0.size() !=
          static_cast<Eigen::Index>(sensors::WamJointCountsPerRevolution().size()))
        cursor.Child("encoder_model").Fail("the encoder model knows the 7-joint WAM only");
      robot.encoders = sensors::JointEncoderOptions{};
    }
    return robot;
  }

  static void ReadAction(const Cursor& cursor, const world::ArticulatedObject& object,
                         RobotAction* out) {
    cursor.ExpectMap(
        {"joint", "observed_range", "grasp", "timing", "transfer_time", "command_period"});
    const Cursor joint = cursor.Child("joint");
    out->joint_index = object.FindJoint(joint.String());
    if (out->joint_index < 0 || object.joints[out->joint_index].type == world::JointType::kRigid)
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
    if (cursor.Has("timing")) {
      const Cursor timing = cursor.Child("timing");
      timing.ExpectMap({"pre_grasp_distance", "reach", "close", "move", "hold", "pressure"});
      robot::ActionTiming& t = out->timing;
      if (timing.Has("pre_grasp_distance"))
        t.pre_grasp_distance = timing.Child("pre_grasp_distance").NonNegative();
      if (timing.Has("reach")) t.reach = timing.Child("reach").NonNegative();
      if (timing.Has("close")) t.close = timing.Child("close").Positive();
      if (timing.Has("move")) t.move = timing.Child("move").Positive();
      if (timing.Has("hold")) t.hold = timing.Child("hold").NonNegative();
      if (timing.Has("pressure")) {
        t.pressure = timing.Child("pressure").NonNegative();
        if (t.pressure > 1.0) timing.Child("pressure").Fail("must lie in [0, 1]");
      }
    }
    if (cursor.Has("transfer_time"))
      out->execution.transfer_time = cursor.Child("transfer_time").Positive();
    if (cursor.Has("command_period"))
      out->execution.command_period = cursor.Child("command_period").Positive();
  }

  static robot::SimCamera ReadCamera(const Cursor& cursor, std::uint64_t seed) {
    cursor.ExpectMap({"pose", "intrinsics", "noise", "room"});
    robot::SimCamera camera;
    camera.X_WC = ReadPose(cursor.Child("pose"));
    if (cursor.Has("intrinsics")) {
      const Cursor intrinsics = cursor.Child("intrinsics");
      intrinsics.ExpectMap({"width", "height", "fx", "fy", "cx", "cy"});
      sensors::CameraIntrinsics& k = camera.intrinsics;
      if (intrinsics.Has("width")) k.width = static_cast<int>(intrinsics.Child("width").Integer());
      if (intrinsics.Has("height"))
        k.height = static_cast<int>(intrinsics.Child("height").Integer());
      if (k.width <= 0 || k.height <= 0 || k.width > 8192 || k.height > 8192)
        intrinsics.Fail("width and height must lie in [1, 8192]");
      if (intrinsics.Has("fx")) k.fx = intrinsics.Child("fx").Positive();
      if (intrinsics.Has("fy")) k.fy = intrinsics.Child("fy").Positive();
      if (intrinsics.Has("cx")) k.cx = intrinsics.Child("cx").Double();
      if (intrinsics.Has("cy")) k.cy = intrinsics.Child("cy").Double();
    }
    camera.noise.enabled = cursor.Has("noise") ? cursor.Child("noise").Bool() : true;
    camera.noise.seed = seed;
    if (cursor.Has("room") && !cursor.Child("room").Bool()) camera.room.reset();
    return camera;
  }

  static void ReadOutputs(const Cursor& cursor, Scenario* scenario) {
    cursor.ExpectMap({"interval", "timeseries", "report", "frame_rate"});
    if (cursor.Has("frame_rate"))
      scenario->outputs.frame_rate = cursor.Child("frame_rate").NonNegative();
    if (cursor.Has("interval"))
      scenario->simulation.report_interval = cursor.Child("interval").Positive();
    if (cursor.Has("timeseries")) scenario->outputs.timeseries = cursor.Child("timeseries").Bool();
    if (cursor.Has("report")) scenario->outputs.report = cursor.Child("report").Bool();
  }

  void ReadGolden(const Cursor& cursor, GoldenSettings* golden) const {
    cursor.ExpectMap({"dir", "atol", "rtol"});
    if (cursor.Has("dir")) golden->dir = Resolve(cursor.Child("dir"));
    if (cursor.Has("atol")) golden->tolerance.atol = cursor.Child("atol").NonNegative();
    if (cursor.Has("rtol")) golden->tolerance.rtol = cursor.Child("rtol").NonNegative();
  }

  std::string file_;
  fs::path base_dir_;
};

// ---- Writing the resolved scenario --------------------------------------------------------

void EmitVec3(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const Pose& X) {
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "xyz" << YAML::Value;
  EmitVec3(out, X.p);
  const Eigen::Vector3d rpy = X.rpy();
  if (Pose::FromXyzRpy(X.p, rpy).R == X.R) {
    out << YAML::Key << "rpy" << YAML::Value;
    EmitVec3(out, rpy);
  } else {
    // Roll-pitch-yaw would not give back the same bits: loading must repeat the run exactly.
    out << YAML::Key << "rotation" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int r = 0; r < 3; ++r) EmitVec3(out, X.R.row(r).transpose());
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

void EmitDoubles(YAML::Emitter& out, const std::vector<double>& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double value : values) out << value;
  out << YAML::EndSeq;
}

void EmitObject(YAML::Emitter& out, const world::ArticulatedObject& object) {
  out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << object.name;
  out << YAML::Key << "pose" << YAML::Value;
  EmitPose(out, object.X_WR);
  out << YAML::Key << "links" << YAML::Value << YAML::BeginSeq;
  for (const world::Link& link : object.links) {
    const Eigen::Matrix3d& I = link.inertial.I_Lcm_L;
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << link.name;
    out << YAML::Key << "mass" << YAML::Value << link.inertial.mass;
    out << YAML::Key << "com" << YAML::Value;
    EmitVec3(out, link.inertial.p_LoLcm_L);
    out << YAML::Key << "inertia" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "ixx" << YAML::Value << I(0, 0) << YAML::Key << "iyy" << YAML::Value
        << I(1, 1) << YAML::Key << "izz" << YAML::Value << I(2, 2) << YAML::Key << "ixy"
        << YAML::Value << I(0, 1) << YAML::Key << "ixz" << YAML::Value << I(0, 2) << YAML::Key
        << "iyz" << YAML::Value << I(1, 2) << YAML::EndMap;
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
            << "radius" << YAML::Value << cylinder->radius << YAML::Key << "length" << YAML::Value
            << cylinder->length << YAML::EndMap;
      } else {
        const auto& mesh = std::get<world::Mesh>(shape.geometry);
        out << YAML::Key << "mesh" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
            << "file" << YAML::Value << mesh.file << YAML::Key << "scale" << YAML::Value;
        EmitVec3(out, mesh.scale);
        out << YAML::EndMap;
      }
      out << YAML::Key << "origin" << YAML::Value;
      EmitPose(out, shape.X_LG);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "joints" << YAML::Value << YAML::BeginSeq;
  for (const world::Joint& joint : object.joints) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << joint.name;
    out << YAML::Key << "type" << YAML::Value << world::ToString(joint.type);
    out << YAML::Key << "parent" << YAML::Value << joint.parent;
    out << YAML::Key << "child" << YAML::Value << joint.child;
    out << YAML::Key << "origin" << YAML::Value;
    EmitPose(out, joint.X_PJ);
    if (joint.type != world::JointType::kRigid) {
      out << YAML::Key << "axis" << YAML::Value;
      EmitVec3(out, joint.axis_J);
      if (joint.limits) {
        out << YAML::Key << "limits" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
            << "lower" << YAML::Value << joint.limits->lower << YAML::Key << "upper" << YAML::Value
            << joint.limits->upper << YAML::Key << "stop_stiffness" << YAML::Value
            << joint.limits->stop_stiffness << YAML::Key << "stop_dissipation" << YAML::Value
            << joint.limits->stop_dissipation << YAML::EndMap;
      }
      out << YAML::Key << "q0" << YAML::Value << joint.q0;
      out << YAML::Key << "friction" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
          << "stiction" << YAML::Value << joint.friction.stiction << YAML::Key << "kinetic"
          << YAML::Value << joint.friction.kinetic << YAML::Key << "damping" << YAML::Value
          << joint.friction.damping << YAML::EndMap;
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
    out << YAML::Key << "stiffness" << YAML::Value << spring.stiffness;
    out << YAML::Key << "damping" << YAML::Value << spring.damping;
    out << YAML::Key << "max_force" << YAML::Value << spring.max_force;
    out << YAML::Key << "path" << YAML::Value << YAML::BeginMap << YAML::Key << "times"
        << YAML::Value;
    EmitDoubles(out, spring.times);
    out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
    for (const Eigen::Vector3d& p : spring.p_WA) EmitVec3(out, p);
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndMap;
}

void EmitRobot(YAML::Emitter& out, const robot::SimRobotDescription& robot) {
  out << YAML::Key << "robot" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "arm_urdf" << YAML::Value << robot.arm_urdf;
  out << YAML::Key << "flange_link" << YAML::Value << robot.flange_link;
  out << YAML::Key << "base_pose" << YAML::Value;
  EmitPose(out, robot.X_WA);
  out << YAML::Key << "q0" << YAML::Value;
  EmitDoubles(out, std::vector<double>(robot.q0.data(), robot.q0.data() + robot.q0.size()));
  out << YAML::Key << "hand_mount" << YAML::Value;
  EmitPose(out, robot.X_FH);
  const world::SoftHandDescription& hand = robot.hand;
  out << YAML::Key << "hand" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "fingers" << YAML::Value << hand.fingers;
  out << YAML::Key << "segments" << YAML::Value << hand.segments;
  out << YAML::Key << "segment_length" << YAML::Value << hand.segment_length;
  out << YAML::Key << "full_pressure_torque" << YAML::Value << hand.full_pressure_torque;
  out << YAML::Key << "joint_stiffness" << YAML::Value << hand.joint_stiffness;
  out << YAML::Key << "contact_friction" << YAML::Value << hand.contact_friction;
  out << YAML::EndMap;
  out << YAML::Key << "pressure_time_constant" << YAML::Value << robot.pressure_time_constant;
  out << YAML::Key << "ft_sensor_model" << YAML::Value << robot.ft_sensor.has_value();
  out << YAML::Key << "encoder_model" << YAML::Value << robot.encoders.has_value();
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
  const robot::ActionTiming& t = action.timing;
  out << YAML::Key << "timing" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "pre_grasp_distance" << YAML::Value << t.pre_grasp_distance;
  out << YAML::Key << "reach" << YAML::Value << t.reach;
  out << YAML::Key << "close" << YAML::Value << t.close;
  out << YAML::Key << "move" << YAML::Value << t.move;
  out << YAML::Key << "hold" << YAML::Value << t.hold;
  out << YAML::Key << "pressure" << YAML::Value << t.pressure;
  out << YAML::EndMap;
  out << YAML::Key << "transfer_time" << YAML::Value << action.execution.transfer_time;
  out << YAML::Key << "command_period" << YAML::Value << action.execution.command_period;
  out << YAML::EndMap;
}

}  // namespace

Scenario ParseScenario(const std::string& yaml_text, const std::string& file_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file_name, e.mark.line + 1, e.mark.column + 1, "",
                        "malformed YAML: " + e.msg);
  }
  const fs::path base_dir = fs::absolute(fs::path(file_name)).parent_path();
  Scenario scenario;
  try {
    scenario = ScenarioReader(file_name, base_dir).Read(root);
  } catch (const YAML::Exception& e) {
    // yaml-cpp conversions that our checks did not anticipate still get a location.
    throw ScenarioError(file_name, e.mark.line + 1, e.mark.column + 1, "", e.msg);
  }
  scenario.source_file = fs::absolute(fs::path(file_name)).lexically_normal().string();
  return scenario;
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
  out.SetDoublePrecision(17);
  out << YAML::Comment("Resolved scenario: every default written out. Source: " +
                       scenario.source_file);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << scenario.name;
  if (!scenario.description.empty())
    out << YAML::Key << "description" << YAML::Value << scenario.description;
  out << YAML::Key << "seed" << YAML::Value << scenario.seed;
  out << YAML::Key << "world" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "gravity" << YAML::Value;
  EmitVec3(out, scenario.simulation.gravity_W);
  out << YAML::Key << "object" << YAML::Value;
  EmitObject(out, scenario.object);
  if (scenario.robot_action) EmitRobot(out, scenario.robot_action->robot);
  if (scenario.robot_action && scenario.robot_action->robot.camera) {
    const robot::SimCamera& camera = *scenario.robot_action->robot.camera;
    out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "pose" << YAML::Value;
    EmitPose(out, camera.X_WC);
    const sensors::CameraIntrinsics& k = camera.intrinsics;
    out << YAML::Key << "intrinsics" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "width" << YAML::Value << k.width << YAML::Key << "height" << YAML::Value
        << k.height << YAML::Key << "fx" << YAML::Value << k.fx << YAML::Key << "fy" << YAML::Value
        << k.fy << YAML::Key << "cx" << YAML::Value << k.cx << YAML::Key << "cy" << YAML::Value
        << k.cy << YAML::EndMap;
    out << YAML::Key << "noise" << YAML::Value << camera.noise.enabled;
    out << YAML::Key << "room" << YAML::Value << camera.room.has_value();
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (scenario.robot_action) EmitAction(out, *scenario.robot_action, scenario.object);
  out << YAML::Key << "interaction" << YAML::Value << YAML::BeginSeq;
  for (const world::Interaction& interaction : scenario.interactions)
    EmitInteraction(out, interaction);
  out << YAML::EndSeq;
  const world::SimulationSettings& simulation = scenario.simulation;
  out << YAML::Key << "simulation" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "duration" << YAML::Value << simulation.duration;
  out << YAML::Key << "integrator" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << world::ToString(simulation.integrator.type);
  out << YAML::Key << "accuracy" << YAML::Value << simulation.integrator.accuracy;
  out << YAML::Key << "max_step" << YAML::Value << simulation.integrator.max_step;
  out << YAML::Key << "max_steps" << YAML::Value << simulation.integrator.max_steps;
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "outputs" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "interval" << YAML::Value << simulation.report_interval;
  out << YAML::Key << "timeseries" << YAML::Value << scenario.outputs.timeseries;
  out << YAML::Key << "report" << YAML::Value << scenario.outputs.report;
  out << YAML::Key << "frame_rate" << YAML::Value << scenario.outputs.frame_rate;
  out << YAML::EndMap;
  out << YAML::Key << "golden" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "dir" << YAML::Value << scenario.golden.dir;
  out << YAML::Key << "atol" << YAML::Value << scenario.golden.tolerance.atol;
  out << YAML::Key << "rtol" << YAML::Value << scenario.golden.tolerance.rtol;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace ipsim::app
