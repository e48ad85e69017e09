// The declarative scenario schema: every configuration struct round-trips through the YAML
// writer and reader at full precision, the reader is strict (unknown keys, wrong types, values
// outside a field's bounds, failed Checks), the docs' tables are the generated ones, and every
// key the schema adds reaches the objects the simulation, the renderer and the estimator use.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "app/scenario.h"
#include "app/schema_docs.h"
#include "app/yaml_archive.h"
#include "common/random_streams.h"
#include "sensors/force_torque_sensor.h"
#include "sensors/scene_meshes.h"
#include "test_support.h"

namespace ipsim::app {
namespace {

using ipsim::testing::ReadFile;
using ipsim::testing::ScenarioDir;

/// An archive that moves every field off its default while keeping it within its bounds:
/// numbers one ulp towards zero (so that a writer without full precision loses them), integers
/// up by one, booleans flipped, enumerations to their last choice, absent optionals present.
class PerturbArchive {
 public:
  template <typename T>
  void Visit(const common::Field<T>& field) {
    Perturb(field, field.value());
  }
  template <typename Predicate>
  void Check(const char*, Predicate, const char*) {}

 private:
  static double Nudge(double value) { return value == 0.0 ? value : std::nextafter(value, 0.0); }

  template <typename T>
  void Perturb(const common::Field<T>& field, T* value) {
    if constexpr (common::IsSerializable<T>::value) {
      value->Serialize(this);
    } else if constexpr (common::IsOptional<T>::value) {
      if (!value->has_value()) value->emplace();
      (*value)->Serialize(this);
    } else if constexpr (std::is_same_v<T, bool>) {
      *value = !*value;
    } else if constexpr (std::is_same_v<T, std::string>) {
      *value = "/tmp/ipsim_schema_" + field.name();  // Absolute: a Path() reads back the same.
    } else if constexpr (std::is_enum_v<T>) {
      *value = field.choices().back().second;
    } else if constexpr (std::is_integral_v<T>) {
      *value += 1;
    } else if constexpr (std::is_floating_point_v<T>) {
      *value = Nudge(*value);
    } else if constexpr (std::is_same_v<T, common::Pose>) {
      *value = common::Pose::FromXyzRpy(Eigen::Vector3d(0.1, -0.2, 0.3),
                                        Eigen::Vector3d(0.3, 0.2, -0.1));
    } else {
      for (auto& element : *value) element = Nudge(element);
    }
  }
};

template <typename T>
std::string ToYaml(const T& config) {
  YAML::Emitter out;
  EmitConfig(out, config);
  return out.c_str();
}

template <typename T>
T FromYaml(const std::string& text) {
  static const std::string kFile = "schema_test.yaml";
  T config;
  ReadConfig(Cursor(YAML::Load(text), "", &kFile), "/tmp", &config);
  return config;
}

/// Round trips of `base` (a default unless a required field needs a value) and of `base` with
/// every field perturbed.
template <typename T>
void ExpectRoundTrip(const char* name, const T& base = T{}) {
  SCOPED_TRACE(name);
  T perturbed = base;
  PerturbArchive perturb;
  perturbed.Serialize(&perturb);
  EXPECT_EQ(common::ValidateFields(perturbed), "");
  const std::string text = ToYaml(perturbed);
  EXPECT_NE(text, ToYaml(base)) << "the perturbation changed nothing";
  EXPECT_EQ(ToYaml(FromYaml<T>(text)), text);
  EXPECT_EQ(ToYaml(FromYaml<T>(ToYaml(base))), ToYaml(base));
}

TEST(Schema, EveryStructRoundTripsThroughTheWriterAndReader) {
  ExpectRoundTrip<world::SoftHandDescription>("SoftHandDescription");
  ExpectRoundTrip<world::ShapeAppearance>("ShapeAppearance");
  ExpectRoundTrip<world::IntegratorSettings>("IntegratorSettings");
  ExpectRoundTrip<world::SimulationSettings>("SimulationSettings");
  ExpectRoundTrip<sensors::ForceTorqueSensorOptions>("ForceTorqueSensorOptions");
  ExpectRoundTrip<sensors::DepthNoiseOptions>("DepthNoiseOptions");
  ExpectRoundTrip<sensors::JointEncoderOptions>("JointEncoderOptions");
  ExpectRoundTrip<common::CameraIntrinsics>("common::CameraIntrinsics");
  ExpectRoundTrip<sensors::RoomDescription>("RoomDescription");
  ExpectRoundTrip<robot::SimCamera>("SimCamera");
  robot::SimRobotDescription robot;
  robot.arm_urdf = "/tmp/arm.urdf";  // Required, and a file name.
  robot.q0 = Eigen::VectorXd::LinSpaced(7, -0.3, 0.3);
  ExpectRoundTrip("SimRobotDescription", robot);
  ExpectRoundTrip<robot::ActionTiming>("ActionTiming");
  ExpectRoundTrip<robot::InverseKinematicsOptions>("InverseKinematicsOptions");
  ExpectRoundTrip<robot::ExecutionOptions>("ExecutionOptions");
  ExpectRoundTrip<RobotAction>("RobotAction");
  ExpectRoundTrip<estimator::FeatureTrackerOptions>("FeatureTrackerOptions");
  ExpectRoundTrip<estimator::RigidBodyTrackerOptions>("RigidBodyTrackerOptions");
  ExpectRoundTrip<estimator::ArticulationFitOptions>("ArticulationFitOptions");
  ExpectRoundTrip<estimator::JointModelOptions>("JointModelOptions");
  ExpectRoundTrip<estimator::EstimatorOptions>("EstimatorOptions");
  ExpectRoundTrip<OutputSettings>("OutputSettings");
  ExpectRoundTrip<Tolerance>("Tolerance");
  GoldenSettings golden;
  golden.dir = "/tmp/golden";
  ExpectRoundTrip("GoldenSettings", golden);
}

TEST(Schema, AbsentOptionalIsWrittenAsNullAndReadBackAbsent) {
  robot::SimCamera camera;
  camera.room.reset();
  const robot::SimCamera back = FromYaml<robot::SimCamera>(ToYaml(camera));
  EXPECT_FALSE(back.room.has_value());
  robot::SimRobotDescription robot;
  robot.arm_urdf = "/tmp/arm.urdf";
  robot.ft_sensor = sensors::ForceTorqueSensorOptions{};
  robot.ft_sensor->sample_rate_hz = 1000.0;
  const robot::SimRobotDescription robot_back = FromYaml<robot::SimRobotDescription>(ToYaml(robot));
  ASSERT_TRUE(robot_back.ft_sensor.has_value());
  EXPECT_EQ(robot_back.ft_sensor->sample_rate_hz, 1000.0);
  EXPECT_FALSE(robot_back.encoders.has_value());
}

TEST(Schema, ProgrammaticValidationUsesTheSameDeclarations) {
  world::SoftHandDescription hand;
  hand.segment_mass = -1.0;
  EXPECT_EQ(world::Validate(hand), "segment_mass: must be positive (-1)");
  hand = {};
  hand.joint_lower = 2.0;
  EXPECT_EQ(world::Validate(hand), "joint_lower: must lie below joint_upper");
  sensors::ForceTorqueSensorOptions ft;
  ft.sample_rate_hz = 0.0;
  try {
    sensors::ForceTorqueSensor sensor(ft);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "ForceTorqueSensorOptions: sample_rate: must be positive (0)");
  }
  world::SimulationSettings settings;
  settings.integrator.accuracy = 1.0;
  EXPECT_EQ(common::ValidateFields(settings), "integrator.accuracy: must be > 0, < 1 (1)");
}

// ---- Strict reading ----------------------------------------------------------------------

/// The text of the shipped drawer_grasp scenario with the first `from` replaced by `to`.
std::string GraspText(const std::string& from, const std::string& to) {
  std::string text = ReadFile(ScenarioDir() + "/drawer_grasp.yaml");
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// GraspText() parsed as if it were the shipped file (so that its relative paths resolve).
Scenario GraspWith(const std::string& from, const std::string& to) {
  return ParseScenario(GraspText(from, to), ScenarioDir() + "/drawer_grasp.yaml");
}

/// The error of GraspWith(from, to); fails the test if it loads.
ScenarioError GraspError(const std::string& from, const std::string& to) {
  try {
    GraspWith(from, to);
  } catch (const ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << to;
  return ScenarioError("", 0, 0, "", "");
}

constexpr const char* kMount = "    hand_mount:";
constexpr const char* kIntrinsics =
    "intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}";

/// `insert` put before `before`, for GraspWith().
std::string Before(const std::string& before, const std::string& insert) { return insert + before; }

/// The 1-based line of the first line of `text` that contains `part`.
int LineOf(const std::string& text, const std::string& part) {
  const size_t at = text.find(part);
  EXPECT_NE(at, std::string::npos) << part;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

TEST(Schema, UnknownKeyNamesLineColumnAndKeyPath) {
  const std::string insert = Before(kMount, "    hand: {fingers: 3, finger_count: 4}\n");
  const ScenarioError e = GraspError(kMount, insert);
  EXPECT_EQ(e.line(), LineOf(GraspText(kMount, insert), "finger_count")) << e.what();
  EXPECT_EQ(e.column(), 24) << e.what();  // The key's column, 1-based.
  EXPECT_EQ(e.key_path(), "world.robot.hand.finger_count");
  EXPECT_NE(e.message().find("unknown key"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("segment_length"), std::string::npos) << "lists the known keys";
  const std::string prefix = ScenarioDir() + "/drawer_grasp.yaml:" + std::to_string(e.line()) +
                             ":24: world.robot.hand.finger_count: unknown key";
  EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
}

TEST(Schema, TheOldSensorBooleansAreUnknownKeys) {
  EXPECT_EQ(GraspError(kMount, Before(kMount, "    ft_sensor_model: true\n")).key_path(),
            "world.robot.ft_sensor_model");
  EXPECT_EQ(GraspError(kMount, Before(kMount, "    encoder_model: true\n")).key_path(),
            "world.robot.encoder_model");
}

TEST(Schema, EachKindOfBadValueIsAnErrorAtItsKey) {
  const std::string noise = "    noise:";
  const std::string estimator_before = "outputs:";
  const struct {
    std::string from;
    std::string to;
    const char* key_path;
    const char* message;
  } cases[] = {
      // Positive.
      {kMount, Before(kMount, "    hand: {segment_length: 0}\n"), "world.robot.hand.segment_length",
       "must be positive (0)"},
      // Non-negative.
      {kMount, Before(kMount, "    ft_sensor: {force_noise_std: -1}\n"),
       "world.robot.ft_sensor.force_noise_std", "must not be negative (-1)"},
      // Ranges.
      {"pressure: 1.0}", "pressure: 1.5}", "action.timing.pressure", "must be in [0, 1] (1.5)"},
      {kIntrinsics, "intrinsics: {width: 0}", "world.camera.intrinsics.width",
       "must be in [1, 8192] (0)"},
      // A lower bound other than zero.
      {kMount, Before(kMount, "    hand: {fingers: 0}\n"), "world.robot.hand.fingers",
       "must be >= 1 (0)"},
      // Element by element.
      {kMount, Before(kMount, "    hand: {palm_size: [0.09, -0.1, 0.03]}\n"),
       "world.robot.hand.palm_size", "[1] must be positive (-0.1)"},
      // Checks across fields.
      {kMount, Before(kMount, "    hand: {joint_lower: 2.0}\n"), "world.robot.hand.joint_lower",
       "must lie below joint_upper"},
      {kIntrinsics, "intrinsics: {near: 5, far: 2}", "world.camera.intrinsics.near",
       "must lie below far"},
      // Wrong types.
      {kMount, Before(kMount, "    ft_sensor: true\n"), "world.robot.ft_sensor",
       "expected a mapping, or null for none"},
      {kMount, Before(kMount, "    hand: {fingers: many}\n"), "world.robot.hand.fingers",
       "expected an integer, got 'many'"},
      {kMount, Before(kMount, "    ft_sensor: {force_range: [1, 2]}\n"),
       "world.robot.ft_sensor.force_range", "expected 3 numbers, got 2"},
      {estimator_before,
       Before(estimator_before, "estimator: {features: {detect_only_with_depth: maybe}}\n"),
       "estimator.features.detect_only_with_depth", "expected true or false"},
      // An unknown key in a nested optional.
      {noise, Before(noise, "    room: {wall_height: 2.0, floor: 1}\n"), "world.camera.room.floor",
       "unknown key"},
      // Sizes that depend on the arm.
      {kMount, Before(kMount, "    encoders: {counts_per_revolution: [4096, 4096]}\n"),
       "world.robot.encoders.counts_per_revolution", "needs 7 resolutions"},
  };
  for (const auto& bad : cases) {
    SCOPED_TRACE(bad.to);
    const ScenarioError e = GraspError(bad.from, bad.to);
    EXPECT_EQ(e.key_path(), bad.key_path) << e.what();
    EXPECT_NE(e.message().find(bad.message), std::string::npos) << e.what();
    EXPECT_GT(e.line(), 0);
    EXPECT_GT(e.column(), 0);
  }
}

TEST(Schema, AnUnknownTextureIsAnErrorListingTheKinds) {
  const std::string file = ScenarioDir() + "/drawer.yaml";
  std::string text = ReadFile(file);
  const std::string shape = "origin: {xyz: [-0.01, 0.0, 0.0]}}";
  ASSERT_NE(text.find(shape), std::string::npos);
  text.replace(text.find(shape), shape.size(),
               "origin: {xyz: [-0.01, 0.0, 0.0]}, appearance: {texture: marble}}");
  try {
    ParseScenario(text, file);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key_path(), "world.object.links[1].shapes[0].appearance.texture");
    EXPECT_NE(e.message().find("unknown texture 'marble' (none, wood_grain, label, checker)"),
              std::string::npos)
        << e.what();
  }
}

// ---- The generated docs ------------------------------------------------------------------

TEST(Schema, DocsTablesAreTheGeneratedOnes) {
  const std::string docs = ReadFile(std::string(IPSIM_SOURCE_ROOT) + "/docs/scenario-format.md");
  ASSERT_NE(docs.find(kSchemaDocsBegin), std::string::npos) << "docs/scenario-format.md lost its "
                                                               "generated-tables markers";
  EXPECT_TRUE(GeneratedPart(docs) == SchemaDocsMarkdown() + "\n")
      << "docs/scenario-format.md's key tables disagree with the Serialize declarations; "
         "regenerate them with `build/app/ipsim schema-docs --write docs/scenario-format.md`";
  EXPECT_EQ(WithSchemaDocs(docs), docs);
}

TEST(Schema, DocsTablesListEveryFieldWithUnitAndDefault) {
  const std::string tables = SchemaDocsMarkdown();
  EXPECT_NE(tables.find("#### `world.robot.hand`"), std::string::npos);
  EXPECT_NE(tables.find("| `segment_length` | number, > 0 | m | 0.03 |"), std::string::npos)
      << tables;
  EXPECT_NE(tables.find("| `ft_sensor` | mapping or null |  | null |"), std::string::npos);
  EXPECT_NE(tables.find("#### `estimator.joints.fit`"), std::string::npos);
  EXPECT_NE(tables.find("Constraint: `joint_lower` must lie below joint_upper."),
            std::string::npos);
}

// ---- New keys reach what the simulation uses ---------------------------------------------

TEST(Schema, HandSensorCameraAndActionKeysArrive) {
  const Scenario scenario = GraspWith(
      kMount,
      "    hand: {palm_mass: 0.2, joint_lower: -0.2, drive_stiffness: 1500, segment_radius: "
      "0.008,\n"
      "           friction_transition_velocity: 0.01}\n"
      "    ft_sensor: {bias_force_std: 0.5, sample_rate: 1000, force_range: [100, 100, 300]}\n"
      "    encoders: {sample_rate: 250}\n" +
          std::string(kMount));
  const robot::SimRobotDescription& robot = scenario.robot_action->robot;
  EXPECT_EQ(robot.hand.palm_mass, 0.2);
  EXPECT_EQ(robot.hand.joint_lower, -0.2);
  EXPECT_EQ(robot.hand.drive_stiffness, 1500.0);
  EXPECT_EQ(robot.hand.segment_radius, 0.008);
  EXPECT_EQ(robot.hand.friction_transition_velocity, 0.01);
  EXPECT_EQ(robot.hand.fingers, 3);  // Untouched keys keep their defaults.
  ASSERT_TRUE(robot.ft_sensor.has_value());
  EXPECT_EQ(robot.ft_sensor->bias_force_std_N, 0.5);
  EXPECT_EQ(robot.ft_sensor->sample_rate_hz, 1000.0);
  EXPECT_EQ(robot.ft_sensor->force_range_N, Eigen::Vector3d(100, 100, 300));
  // The sensor's own stream of the scenario's seed.
  EXPECT_EQ(robot.ft_sensor->seed,
            common::StreamSeed(scenario.seed, common::RandomStream::kForceTorque));
  ASSERT_TRUE(robot.encoders.has_value());
  EXPECT_EQ(robot.encoders->sample_rate_hz, 250.0);
  EXPECT_EQ(robot.encoders->counts_per_revolution, sensors::WamJointCountsPerRevolution());

  const std::string action = "action:\n  joint:";
  const Scenario camera = GraspWith(action, R"(    room: null
estimator:
  features: {max_features: 200, detect_only_with_depth: false}
  bodies: {ransac_iterations: 100}
  joints: {prior: [0.1, 0.3, 0.3, 0.3], fit: {max_keyframes: 30}}
  min_body_features: 5
)" + action);
  const robot::SimCamera& cam = *camera.camera;
  EXPECT_FALSE(cam.room.has_value());
  EXPECT_TRUE(cam.noise.enabled);
  EXPECT_EQ(cam.noise.seed, common::StreamSeed(camera.seed, common::RandomStream::kDepthNoise));
  EXPECT_EQ(camera.estimator.features.max_features, 200);
  EXPECT_FALSE(camera.estimator.features.detect_only_with_depth);
  EXPECT_EQ(camera.estimator.bodies.ransac_iterations, 100);
  EXPECT_EQ(camera.estimator.joints.prior[0], 0.1);
  EXPECT_EQ(camera.estimator.joints.fit.max_keyframes, 30);
  EXPECT_EQ(camera.estimator.min_body_features, 5);

  const std::string file = ScenarioDir() + "/drawer_grasp.yaml";
  std::string text = ReadFile(file);
  const std::string intrinsics = kIntrinsics;
  const std::string noise = "noise: {enabled: true}";
  ASSERT_NE(text.find(intrinsics), std::string::npos);
  ASSERT_NE(text.find(noise), std::string::npos);
  text.replace(text.find(intrinsics), intrinsics.size(),
               "intrinsics: {width: 320, height: 240, fx: 262.5, fy: 262.5, cx: 159.5, cy: 119.5, "
               "near: 0.2, far: 6.0}");
  text.replace(text.find(noise), noise.size(), "noise: {sigma_a: 0.002, max_range: 3.0}");
  const std::string timing = "  transfer_time:";
  text.insert(text.find(timing),
              "  max_joint_jump: 0.2\n  ik: {max_restarts: 10}\n  command_period: 0.01\n");
  const Scenario changed = ParseScenario(text, file);
  const robot::SimCamera& c = *changed.camera;
  EXPECT_EQ(c.intrinsics.width, 320);
  EXPECT_EQ(c.intrinsics.near, 0.2);
  EXPECT_EQ(c.intrinsics.far, 6.0);
  EXPECT_EQ(c.noise.sigma_a_m, 0.002);
  EXPECT_EQ(c.noise.max_range_m, 3.0);
  EXPECT_TRUE(c.noise.enabled);
  EXPECT_EQ(changed.robot_action->execution.max_joint_jump, 0.2);
  EXPECT_EQ(changed.robot_action->execution.ik.max_restarts, 10);
  EXPECT_EQ(changed.robot_action->execution.command_period, 0.01);

  // Everything set above is written into the resolved scenario and read back.
  for (const Scenario* s : {&scenario, &camera, &changed}) {
    const std::string resolved = ToResolvedYaml(*s);
    EXPECT_EQ(ToResolvedYaml(ParseScenario(resolved, file)), resolved);
  }
}

TEST(Schema, ShapeAppearanceReachesTheRenderMeshesAndItsAbsenceKeepsTodaysLook) {
  const std::string file = ScenarioDir() + "/drawer.yaml";
  std::string text = ReadFile(file);
  const std::string front = "origin: {xyz: [-0.01, 0.0, 0.0]}}";
  ASSERT_NE(text.find(front), std::string::npos);
  text.replace(text.find(front), front.size(),
               "origin: {xyz: [-0.01, 0.0, 0.0]}, appearance: {texture: checker, color: [1, 0, "
               "0.5], texture_tile: 0.1}}");
  const Scenario scenario = ParseScenario(text, file);
  const world::ArticulatedObject& object = scenario.object;
  const world::Link& drawer = object.links.at(object.FindLink("drawer"));
  ASSERT_TRUE(drawer.shapes.at(0).appearance.has_value());
  EXPECT_EQ(drawer.shapes[0].appearance->texture, world::TextureKind::kChecker);
  EXPECT_FALSE(drawer.shapes.at(1).appearance.has_value());

  const sensors::ObjectRenderScene scene = sensors::MakeObjectRenderScene(object);
  const size_t cabinet_meshes = object.links.at(object.FindLink("cabinet")).shapes.size();
  const sensors::RenderMesh& painted = scene.meshes.at(cabinet_meshes);
  EXPECT_EQ(painted.texture, sensors::RenderMesh::kChecker);
  EXPECT_EQ(painted.color, Eigen::Vector3f(1.0f, 0.0f, 0.5f));
  EXPECT_EQ(painted.texture_tile_m, 0.1f);
  // Shapes without an appearance look as every object did before: white wood grain, 0.25 m.
  const sensors::RenderMesh& plain = scene.meshes.at(cabinet_meshes + 1);
  const sensors::Appearance today;
  EXPECT_EQ(plain.texture, today.texture);
  EXPECT_EQ(plain.color, today.color);
  EXPECT_EQ(plain.texture_tile_m, today.texture_tile_m);
  // A texture-free shape.
  const std::string plain_text = "origin: {xyz: [0.20, 0.0, -0.085]}}";
  ASSERT_NE(text.find(plain_text), std::string::npos);
  text.replace(text.find(plain_text), plain_text.size(),
               "origin: {xyz: [0.20, 0.0, -0.085]}, appearance: {texture: none}}");
  const Scenario untextured = ParseScenario(text, file);
  EXPECT_EQ(sensors::MakeObjectRenderScene(untextured.object).meshes.at(cabinet_meshes + 1).texture,
            sensors::RenderMesh::kNone);
  // The resolved scenario keeps the appearance.
  const std::string resolved = ToResolvedYaml(untextured);
  EXPECT_NE(resolved.find("texture: checker"), std::string::npos);
  EXPECT_EQ(ToResolvedYaml(ParseScenario(resolved, file)), resolved);
}

TEST(Schema, GravityAndReportIntervalHaveOnePlace) {
  const std::string file = ScenarioDir() + "/drawer.yaml";
  const Scenario scenario = LoadScenario(file);
  EXPECT_EQ(scenario.simulation.report_interval, 0.01);
  const std::string text = ReadFile(file);
  const std::string world = "world:\n";
  ASSERT_NE(text.find(world), std::string::npos);
  std::string with_gravity = text;
  with_gravity.insert(with_gravity.find(world) + world.size(), "  gravity: [0, 0, -1.62]\n");
  try {
    ParseScenario(with_gravity, file);
    FAIL() << "world.gravity read";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key_path(), "world.gravity") << e.what();
  }
  const std::string outputs = "outputs:\n";
  ASSERT_NE(text.find(outputs), std::string::npos);
  std::string with_interval = text;
  with_interval.insert(with_interval.find(outputs) + outputs.size(), "  interval: 0.1\n");
  try {
    ParseScenario(with_interval, file);
    FAIL() << "outputs.interval read";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key_path(), "outputs.interval") << e.what();
  }
}

}  // namespace
}  // namespace ipsim::app
