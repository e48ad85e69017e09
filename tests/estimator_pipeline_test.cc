// The whole estimator (features -> rigid bodies -> joints) on rendered RGB-D streams of the
// shipped cabinet, and on the live simulated robot scenarios drawer_estimate and door_estimate.

#include <cmath>
#include <filesystem>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "app/estimate.h"
#include "app/scenario.h"
#include "common/camera.h"
#include "estimator/belief.h"
#include "estimator/estimator.h"
#include "estimator/joint_model_estimator.h"
#include "estimator/lie.h"
#include "robot/self_filter.h"
#include "sensors/depth_noise.h"
#include "sensors/interaction_log.h"
#include "sensors/rgbd_renderer.h"
#include "sensors/room.h"
#include "sensors/scene_meshes.h"
#include "tests/test_support.h"
#include "world/contact_geometry.h"
#include "world/mesh_io.h"
#include "world/simulation.h"
#include "world/urdf_import.h"

namespace ipsim {
namespace {

using common::JointType;
using estimator::ArticulationEstimator;
using estimator::Belief;
using estimator::FrameEstimate;
using estimator::JointBelief;

/// Renders the shipped cabinet (a drawer and a door) in its room, with its joints at q(t), at
/// 30 Hz, and runs the estimator over the frames.
class RenderedCabinet {
 public:
  explicit RenderedCabinet(const common::Pose& X_WC, bool noise = true) : X_WC_(X_WC) {
    const app::Scenario scenario = app::LoadScenario(testing::ScenarioDir() + "/cabinet.yaml");
    object_ = scenario.object;
    scene_ = sensors::MakeObjectRenderScene(object_);
    room_ = sensors::MakeRoomScene();
    std::vector<sensors::RenderMesh> meshes = scene_.meshes;
    meshes.insert(meshes.end(), room_.meshes.begin(), room_.meshes.end());
    renderer_.SetScene(meshes);
    noise_options_.enabled = noise;
  }

  int JointIndex(const std::string& name) const { return object_.FindJoint(name); }

  /// A joint opening at `rate` (m/s or rad/s) from `start` (s) until it reaches `upper`.
  struct Ramp {
    std::string joint;
    double rate, start, upper;
  };
  /// The configurations over time with the ramped joints moving and the others at 0.
  std::function<std::vector<double>(double)> Opening(const std::vector<Ramp>& ramps) const {
    const size_t n = object_.joints.size();
    std::vector<std::pair<int, Ramp>> indexed;
    for (const Ramp& ramp : ramps) indexed.emplace_back(JointIndex(ramp.joint), ramp);
    return [n, indexed](double t) {
      std::vector<double> q(n, 0.0);
      for (const auto& [j, ramp] : indexed)
        q[j] = std::clamp(ramp.rate * (t - ramp.start), 0.0, ramp.upper);
      return q;
    };
  }
  const world::ArticulatedObject& object() const { return object_; }

  /// Estimates over `frames` frames at 30 Hz with configuration q(t) per joint; `transform`
  /// may spoil a frame's pixels first.
  std::vector<FrameEstimate> Run(
      int frames, const std::function<std::vector<double>(double)>& q,
      const std::function<void(common::RgbdFrame*)>& transform = nullptr) {
    estimator_ = std::make_unique<ArticulationEstimator>(
        common::CameraCalibration{common::CameraIntrinsics{}, X_WC_});
    std::vector<FrameEstimate> estimates;
    for (int k = 0; k < frames; ++k) {
      const double t = k / 30.0;
      common::RgbdFrame image = RenderFrame(k, q);
      if (transform) transform(&image);
      image.time = t;
      estimates.push_back(estimator_->ProcessFrame(image));
    }
    return estimates;
  }

  /// Frame k (at k / 30 s) with configuration q(t) per joint, depth noise as constructed.
  common::RgbdFrame RenderFrame(int k, const std::function<std::vector<double>(double)>& q) {
    const sensors::StructuredLightDepthNoise noise(noise_options_);
    std::vector<common::Pose> X_WM = scene_.MeshPoses(world::LinkPoses(object_, q(k / 30.0)));
    X_WM.insert(X_WM.end(), room_.X_WM.begin(), room_.X_WM.end());
    common::RgbdFrame image = renderer_.Render(X_WC_, X_WM);
    image.depth_m = noise.Apply(std::move(image.depth_m), renderer_.intrinsics(), k);
    return image;
  }

  const common::Pose& X_WC() const { return X_WC_; }

  ArticulationEstimator& estimator() { return *estimator_; }

  /// The true axis of joint `j` in W (the shipped cabinet's joints hang from its root).
  Eigen::Vector3d AxisW(int j) const {
    const world::Joint& joint = object_.joints[j];
    return object_.X_WR.R * joint.X_PJ.R * joint.axis_J;
  }
  Eigen::Vector3d PointW(int j) const { return object_.X_WR * object_.joints[j].X_PJ.p; }

 private:
  common::Pose X_WC_;
  world::ArticulatedObject object_;
  sensors::ObjectRenderScene scene_;
  sensors::RoomScene room_;
  sensors::RgbdRenderer renderer_{common::CameraIntrinsics{}};
  sensors::DepthNoiseOptions noise_options_;
  std::unique_ptr<ArticulationEstimator> estimator_;
};

// In front of the cabinet (front face at x = 1), a little to its left and above.
common::Pose FrontCamera() { return common::LookAt({0.1, 0.45, 1.25}, {1.0, 0.0, 0.55}); }

double Probability(const JointBelief& joint, common::JointType type) {
  return joint.probabilities[static_cast<int>(type)];
}

void ExpectFinite(const std::vector<FrameEstimate>& estimates) {
  for (const FrameEstimate& e : estimates) {
    ASSERT_TRUE(std::isfinite(e.entropy)) << "t = " << e.time;
    for (const JointBelief& joint : e.belief.joints)
      for (const double p : joint.probabilities) ASSERT_TRUE(std::isfinite(p)) << "t = " << e.time;
  }
}

TEST(EstimatorPipeline, FindsTheDrawerAsPrismaticWithItsAxisAndOpening) {
  RenderedCabinet cabinet(FrontCamera());
  const int drawer = cabinet.JointIndex("drawer_slide");
  // Pulled out 0.3 m at 0.25 m/s after a still start.
  const auto q = cabinet.Opening({{"drawer_slide", 0.25, 0.3, 0.3}});
  const std::vector<FrameEstimate> estimates = cabinet.Run(54, q);
  ExpectFinite(estimates);
  const Belief& belief = estimates.back().belief;
  ASSERT_FALSE(belief.joints.empty());
  const JointBelief& joint = belief.joints.front();
  EXPECT_EQ(joint.most_probable, common::JointType::kPrismatic);
  EXPECT_GE(Probability(joint, common::JointType::kPrismatic), 0.95);
  ASSERT_TRUE(joint.prismatic_valid);
  const double axis_error =
      estimator::AngleBetween(joint.prismatic_axis_W, cabinet.AxisW(drawer), true);
  EXPECT_LE(axis_error * 180.0 / M_PI, 2.0);
  EXPECT_NEAR(std::abs(joint.prismatic_q), 0.3, 0.05 * 0.3);
}

TEST(EstimatorPipeline, FindsTheDoorAsRevoluteWithItsHinge) {
  RenderedCabinet cabinet(common::LookAt({0.1, 0.8, 0.9}, {1.0, 0.0, 0.3}));
  const int door = cabinet.JointIndex("door_hinge");
  const auto q = cabinet.Opening({{"door_hinge", 0.6, 0.3, 0.9}});
  const std::vector<FrameEstimate> estimates = cabinet.Run(60, q);
  ExpectFinite(estimates);
  const Belief& belief = estimates.back().belief;
  ASSERT_FALSE(belief.joints.empty());
  const JointBelief& joint = belief.joints.front();
  EXPECT_EQ(joint.most_probable, common::JointType::kRevolute);
  EXPECT_GE(Probability(joint, common::JointType::kRevolute), 0.95);
  ASSERT_TRUE(joint.revolute_valid);
  const Eigen::Vector3d axis_true = cabinet.AxisW(door);
  EXPECT_LE(estimator::AngleBetween(joint.revolute_axis_W, axis_true, true) * 180.0 / M_PI, 2.0);
  const Eigen::Vector3d n_axis = joint.revolute_axis_W.normalized();
  const Eigen::Vector3d d = cabinet.PointW(door) - joint.revolute_point_W;
  EXPECT_LE((d - d.dot(n_axis) * n_axis).norm(), 0.01);
  EXPECT_NEAR(std::abs(joint.revolute_q), 0.9, 0.05 * 0.9);
}

/// Entropy against observed motion (the paper's Fig. 3) from zero motion on: the prior's entropy
/// (the first point of entropy_motion.csv), then every frame's with a joint, each at most the one
/// before, give or take `tolerance` nats for the noise of one frame. Returns the total fall.
double ExpectEntropyFallsFromZeroMotion(const std::vector<FrameEstimate>& estimates,
                                        double tolerance) {
  const double prior = estimator::JointModelEstimator().Estimate().entropy;
  double previous = prior;
  int frames = 0;
  for (const FrameEstimate& e : estimates) {
    if (e.belief.joints.empty()) continue;
    ++frames;
    EXPECT_LE(e.joint_entropy, previous + tolerance)
        << "t = " << e.time << ", motion " << e.motion_translation << " m, " << e.motion_rotation
        << " rad";
    previous = e.joint_entropy;
  }
  EXPECT_GT(frames, 0) << "no frame with a joint";
  return prior - previous;
}

TEST(EstimatorPipeline, EntropyFallsAsTheDrawerOpens) {
  RenderedCabinet cabinet(FrontCamera());
  const auto q = cabinet.Opening({{"drawer_slide", 0.25, 0.3, 0.3}});
  EXPECT_GT(ExpectEntropyFallsFromZeroMotion(cabinet.Run(54, q), 0.05), 1.0);
}

TEST(EstimatorPipeline, IsDeterministic) {
  RenderedCabinet cabinet(FrontCamera());
  const auto q = cabinet.Opening({{"drawer_slide", 0.25, 0.1, 0.3}});
  const std::vector<FrameEstimate> first = cabinet.Run(25, q);
  const std::vector<FrameEstimate> second = cabinet.Run(25, q);
  ASSERT_EQ(first.size(), second.size());
  for (size_t k = 0; k < first.size(); ++k) {
    EXPECT_EQ(first[k].num_features, second[k].num_features);
    EXPECT_EQ(first[k].num_bodies, second[k].num_bodies);
    EXPECT_EQ(first[k].entropy, second[k].entropy) << "frame " << k;
    ASSERT_EQ(first[k].belief.joints.size(), second[k].belief.joints.size());
    for (size_t j = 0; j < first[k].belief.joints.size(); ++j)
      EXPECT_EQ(first[k].belief.joints[j].probabilities, second[k].belief.joints[j].probabilities);
  }
}

TEST(EstimatorPipeline, AStillSceneHasNoMovingJoint) {
  RenderedCabinet cabinet(FrontCamera());
  const int n = static_cast<int>(cabinet.object().joints.size());
  const std::vector<FrameEstimate> estimates =
      cabinet.Run(20, [&](double) { return std::vector<double>(n, 0.0); });
  ExpectFinite(estimates);
  EXPECT_GT(estimates.back().num_features, 100);
  for (const JointBelief& joint : estimates.back().belief.joints)
    EXPECT_EQ(joint.most_probable, common::JointType::kRigid);
  EXPECT_EQ(estimates.back().num_bodies, 1);
}

TEST(EstimatorPipeline, FramesWithoutDepthProduceNoMotionAndNoNaN) {
  RenderedCabinet cabinet(FrontCamera());
  const auto q = cabinet.Opening({{"drawer_slide", 0.25, 0.0, 0.3}});
  const std::vector<FrameEstimate> estimates = cabinet.Run(20, q, [](common::RgbdFrame* image) {
    std::fill(image->depth_m.begin(), image->depth_m.end(), NAN);
  });
  ExpectFinite(estimates);
  EXPECT_EQ(estimates.back().num_features_3d, 0);
  EXPECT_TRUE(estimates.back().belief.joints.empty());
}

TEST(EstimatorPipeline, ACameraThatSeesNothingFindsNothing) {
  // Looking up at the open side of the room: no surface in view.
  RenderedCabinet cabinet(common::LookAt({1.0, 0.0, 1.0}, {-3.0, 0.0, 1.5}));
  const int n = static_cast<int>(cabinet.object().joints.size());
  const std::vector<FrameEstimate> estimates =
      cabinet.Run(10, [&](double t) { return std::vector<double>(n, 0.2 * t); });
  ExpectFinite(estimates);
  EXPECT_EQ(estimates.back().num_features, 0);
  EXPECT_TRUE(estimates.back().belief.joints.empty());
}

TEST(EstimatorPipeline, TwoMovingPartsGiveTwoJoints) {
  RenderedCabinet cabinet(common::LookAt({0.0, 0.5, 1.3}, {1.0, 0.0, 0.5}));
  const auto q = cabinet.Opening({{"drawer_slide", 0.2, 0.2, 0.3}, {"door_hinge", 0.5, 0.2, 0.8}});
  const std::vector<FrameEstimate> estimates = cabinet.Run(60, q);
  ExpectFinite(estimates);
  const Belief& belief = estimates.back().belief;
  int prismatic = 0, revolute = 0;
  for (const JointBelief& joint : belief.joints) {
    if (joint.parent_body != 0) continue;
    prismatic += joint.most_probable == common::JointType::kPrismatic;
    revolute += joint.most_probable == common::JointType::kRevolute;
  }
  EXPECT_GE(prismatic, 1);
  EXPECT_GE(revolute, 1);
}

TEST(EstimatorPipeline, RejectsAFrameOfTheWrongSize) {
  ArticulationEstimator estimator(common::CameraCalibration{});
  std::vector<std::uint8_t> rgb(320 * 240 * 3, 0);
  std::vector<float> depth(320 * 240, 1.0f);
  EXPECT_THROW(estimator.ProcessFrame(common::RgbdFrame{0.0, 320, 240, rgb, depth}),
               std::invalid_argument);
}

// The friction of a sampled joint follows the belief's Gaussians, clamped to what a joint can
// have: stiction at least 0, kinetic friction between 0 and the stiction, and no damping where
// none was measured.
TEST(BeliefSampling, DrawsFrictionFromItsGaussians) {
  JointBelief joint;
  joint.probabilities = {0.0, 1.0, 0.0, 0.0};
  joint.prismatic_valid = true;
  joint.stiction = {2.9, 0.2, true};
  joint.kinetic = {1.0, 0.1, true};
  joint.damping = {0.0, 0.05, false};
  common::SplitMix64 rng(3);
  double stiction = 0.0, kinetic = 0.0, stiction2 = 0.0;
  constexpr int kSamples = 2000;
  for (int k = 0; k < kSamples; ++k) {
    const estimator::JointSample sample = estimator::SampleJoint(joint, rng);
    ASSERT_TRUE(sample.joint.has_value());
    const world::JointFriction& f = sample.joint->friction;
    EXPECT_GE(f.kinetic, 0.0);
    EXPECT_LE(f.kinetic, f.stiction);
    EXPECT_EQ(f.damping, 0.0);  // Not measured: the kinetic friction holds it.
    stiction += f.stiction / kSamples;
    stiction2 += f.stiction * f.stiction / kSamples;
    kinetic += f.kinetic / kSamples;
  }
  EXPECT_NEAR(stiction, 2.9, 0.02);
  EXPECT_NEAR(std::sqrt(stiction2 - stiction * stiction), 0.2, 0.02);
  EXPECT_NEAR(kinetic, 1.0, 0.01);
}

// Objects sampled from a belief, as the selector will: types in proportion to their
// probabilities, axes spread as their covariance says, the same samples for the same seed.
TEST(BeliefSampling, DrawsTypesAndAxesAsTheBeliefSays) {
  JointBelief joint;
  joint.probabilities = {0.1, 0.6, 0.3, 0.0};
  joint.prismatic_valid = joint.revolute_valid = true;
  joint.prismatic_axis_W = Eigen::Vector3d(-1, 0, 0);
  joint.prismatic_axis_covariance = Eigen::Matrix2d::Identity() * std::pow(0.02, 2);
  joint.prismatic_q = 0.3;
  joint.prismatic_q_std = 0.01;
  joint.revolute_axis_W = Eigen::Vector3d(0, 0, 1);
  joint.revolute_axis_covariance = Eigen::Matrix2d::Identity() * std::pow(0.05, 2);
  joint.revolute_point_W = Eigen::Vector3d(1.0, 0.25, 0.4);
  joint.revolute_point_std = Eigen::Vector3d::Constant(0.01);
  common::SplitMix64 rng(7), same(7);
  std::array<int, 4> counts{};
  double prismatic_angle2 = 0.0;
  int prismatic = 0;
  constexpr int kSamples = 4000;
  for (int k = 0; k < kSamples; ++k) {
    const estimator::JointSample sample = estimator::SampleJoint(joint, rng);
    const estimator::JointSample again = estimator::SampleJoint(joint, same);
    ASSERT_EQ(sample.type, again.type);
    ++counts[static_cast<int>(sample.type)];
    if (sample.type == common::JointType::kRigid) {
      EXPECT_FALSE(sample.joint.has_value());
    }
    if (sample.type == common::JointType::kPrismatic) {
      ASSERT_TRUE(sample.joint.has_value());
      EXPECT_EQ(sample.joint->axis_J, again.joint->axis_J);
      EXPECT_EQ(sample.joint->type, common::JointType::kPrismatic);
      const double angle =
          estimator::AngleBetween(sample.joint->axis_J, joint.prismatic_axis_W, false);
      prismatic_angle2 += angle * angle;
      ++prismatic;
    }
    if (sample.type == common::JointType::kRevolute) {
      ASSERT_TRUE(sample.joint.has_value());
      EXPECT_NEAR(sample.joint->X_PJ.p.x(), 1.0, 0.06);
    }
  }
  EXPECT_NEAR(counts[0] / double(kSamples), 0.1, 0.02);
  EXPECT_NEAR(counts[1] / double(kSamples), 0.6, 0.03);
  EXPECT_NEAR(counts[2] / double(kSamples), 0.3, 0.03);
  EXPECT_EQ(counts[3], 0);
  // The angle of a 2-D isotropic tangent draw of σ = 0.02 has E[angle²] = 2σ².
  EXPECT_NEAR(std::sqrt(prismatic_angle2 / prismatic), 0.02 * std::sqrt(2.0), 0.003);
}

// A recorded log (as a lab recording converted to the log format would be) through
// robot::ReplayBackend; a damaged one is estimated up to the damage.
/// How often `needle` occurs in `text`.
size_t CountOf(const std::string& text, const std::string& needle) {
  size_t count = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
    ++count;
  return count;
}

TEST(EstimatorLog, EstimatesARecordedDrawerAndStopsAtDamage) {
  RenderedCabinet cabinet(FrontCamera());
  const auto q = cabinet.Opening({{"drawer_slide", 0.25, 0.2, 0.3}});
  const std::filesystem::path dir = testing::ScratchDir("estimator_log");
  const std::filesystem::path log = dir / "drawer.log";
  sensors::LogHeader header;
  header.camera.X_WC = cabinet.X_WC();
  header.depth_encoding = sensors::DepthEncoding::kUint16Millimetres;
  header.metadata = "rendered cabinet drawer, estimator test";
  constexpr int kFrames = 45;
  // The arm's recorded state: drawer_estimate's robot reaching towards the cabinet.
  const app::Scenario with_robot =
      app::LoadScenario(testing::ScenarioDir() + "/drawer_estimate.yaml");
  const robot::SimRobotDescription& recorder = with_robot.robot_action->robot;
  Eigen::VectorXd reaching(7);
  reaching << 0.0, 1.0, 0.0, 0.5, 0.0, 0.0, 0.0;
  {
    sensors::LogWriter writer(log, header);
    for (int k = 0; k < kFrames; ++k) {
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
      writer.Append(common::ArmState{k / 30.0, reaching, zero, zero});
      common::RgbdFrame image = cabinet.RenderFrame(k, q);
      writer.Append(common::RgbdFrame{k / 30.0, image.width, image.height, std::move(image.rgb),
                                      std::move(image.depth_m)});
    }
    writer.Close();
  }
  app::EstimateOptions options;
  options.frame_rate = 0.0;
  const app::EstimateResult whole = app::EstimateFromLog(log.string(), options);
  EXPECT_EQ(static_cast<int>(whole.frames.size()), kFrames);
  EXPECT_FALSE(whole.evaluation.contains("log_error"));
  ASSERT_FALSE(whole.belief.joints.empty());
  EXPECT_EQ(whole.belief.joints.front().most_probable, common::JointType::kPrismatic);
  EXPECT_NEAR(std::abs(whole.belief.joints.front().prismatic_q), 0.25 * (44 / 30.0 - 0.2), 0.02);

  // Told which robot recorded the log, the estimator masks where its arm stands (drawn nowhere
  // here: about a tenth of the view is given up) and still finds the drawer.
  app::EstimateOptions masked = options;
  masked.recorded_robot = recorder;
  const app::EstimateResult filtered = app::EstimateFromLog(log.string(), masked);
  {
    world::ArticulatedObject arm = world::ReadUrdf(recorder.arm_urdf);
    arm.X_WR = recorder.X_WA;
    common::CameraCalibration calibration;
    calibration.X_WC = cabinet.X_WC();
    robot::RobotSelfFilter filter(arm, recorder.flange_link, recorder.X_FH, calibration);
    common::RgbdFrame image = cabinet.RenderFrame(0, q);
    const std::vector<std::uint8_t> mask = filter.Mask(reaching, image);
    EXPECT_GT(std::count(mask.begin(), mask.end(), 1), static_cast<long>(mask.size() / 20));
  }
  ASSERT_EQ(filtered.frames.size(), whole.frames.size());
  int differ = 0;
  for (size_t k = 0; k < whole.frames.size(); ++k)
    differ += filtered.frames[k].num_features_3d != whole.frames[k].num_features_3d;
  EXPECT_GT(differ, 0);
  ASSERT_FALSE(filtered.belief.joints.empty());
  EXPECT_EQ(filtered.belief.joints.front().most_probable, common::JointType::kPrismatic);
  // A log without wrist records leaves the friction at its wide prior, and says why: without
  // the robot, that there is no hand; with it, that there were no samples.
  for (const app::EstimateResult* result : {&whole, &filtered}) {
    const estimator::JointBelief& joint = result->belief.joints.front();
    EXPECT_FALSE(joint.kinetic.measured);
    EXPECT_FALSE(joint.stiction.measured);
    EXPECT_EQ(joint.kinetic.std, estimator::FrictionEstimatorOptions().prior_std);
    EXPECT_FALSE(joint.friction_note.empty());
  }
  EXPECT_NE(whole.belief.joints.front().friction_note.find("no hand"), std::string::npos);
  EXPECT_NE(filtered.belief.joints.front().friction_note.find("samples"), std::string::npos)
      << filtered.belief.joints.front().friction_note;

  // A log whose header names its robot is masked without being told; one whose header names a
  // robot whose files are not here is estimated unmasked, and says why.
  auto copy_with_robot = [&](const std::string& robot, const std::filesystem::path& to) {
    const sensors::LogReadResult read = sensors::ReadInteractionLog(log);
    ASSERT_FALSE(read.error.has_value());
    sensors::LogHeader named = read.log.header;
    named.robot = robot;
    sensors::LogWriter writer(to, named);
    for (size_t k = 0; k < read.log.rgbd_frames.size(); ++k) {
      writer.Append(read.log.arm_states[k]);
      writer.Append(read.log.rgbd_frames[k]);
    }
    writer.Close();
  };
  copy_with_robot(app::RobotDescriptionYaml(recorder), dir / "named.log");
  const app::EstimateResult named = app::EstimateFromLog((dir / "named.log").string(), options);
  ASSERT_EQ(named.frames.size(), filtered.frames.size());
  for (size_t k = 0; k < named.frames.size(); ++k)
    EXPECT_EQ(named.frames[k].num_features_3d, filtered.frames[k].num_features_3d) << k;
  ASSERT_FALSE(named.belief.joints.empty());
  EXPECT_EQ(named.belief.joints.front().friction_note,
            filtered.belief.joints.front().friction_note);
  EXPECT_FALSE(named.evaluation.contains("robot_note"));
  std::string elsewhere = app::RobotDescriptionYaml(recorder);
  elsewhere.replace(elsewhere.find(recorder.arm_urdf), recorder.arm_urdf.size(),
                    "/nowhere/wam7.urdf");
  copy_with_robot(elsewhere, dir / "elsewhere.log");
  const app::EstimateResult unmasked =
      app::EstimateFromLog((dir / "elsewhere.log").string(), options);
  ASSERT_TRUE(unmasked.evaluation.contains("robot_note"));
  EXPECT_NE(unmasked.evaluation["robot_note"].get<std::string>().find("/nowhere/wam7.urdf"),
            std::string::npos)
      << unmasked.evaluation["robot_note"];
  ASSERT_EQ(unmasked.frames.size(), whole.frames.size());
  for (size_t k = 0; k < unmasked.frames.size(); ++k)
    EXPECT_EQ(unmasked.frames[k].num_features_3d, whole.frames[k].num_features_3d) << k;

  // The output directory: per-frame CSV, the belief, the entropy against motion from the prior.
  app::WriteEstimate(whole, (dir / "estimate").string());
  for (const char* file : {"estimate.csv", "belief.json", "entropy_motion.csv", "report.html"})
    EXPECT_TRUE(std::filesystem::exists(dir / "estimate" / file)) << file;
  const nlohmann::json belief =
      nlohmann::json::parse(testing::ReadFile(dir / "estimate" / "belief.json"));
  EXPECT_EQ(belief["joints"][0]["type"], "prismatic");
  // The drawer's mesh is written where belief.json says, reads back as it was, and the report
  // shows it beside the last camera frame.
  const int drawer_body = belief["joints"][0]["child_body"].get<int>();
  const nlohmann::json* drawer_shape = nullptr;
  for (const nlohmann::json& shape : belief["shapes"])
    if (shape["body"] == drawer_body) drawer_shape = &shape;
  ASSERT_NE(drawer_shape, nullptr) << belief["shapes"].dump();
  ASSERT_TRUE(drawer_shape->contains("mesh")) << drawer_shape->dump();
  const world::TriangleMesh written =
      world::ReadMesh((dir / "estimate" / drawer_shape->at("mesh").get<std::string>()).string(),
                      Eigen::Vector3d::Ones());
  EXPECT_EQ(written.triangles.size(), drawer_shape->at("triangles").get<size_t>());
  EXPECT_TRUE(std::filesystem::exists(dir / "estimate" / "last_frame.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "estimate" / "shapes" / "shapes.png"));
  EXPECT_EQ(CountOf(testing::ReadFile(dir / "estimate" / "report.html"), "data:image/png;base64,"),
            2u);
  const std::string entropy_motion = testing::ReadFile(dir / "estimate" / "entropy_motion.csv");
  EXPECT_EQ(entropy_motion.rfind("motion,entropy\n0,", 0), 0u) << entropy_motion.substr(0, 80);

  // Cut in the middle of a frame: the frames before it are estimated, the damage recorded.
  std::filesystem::resize_file(log, std::filesystem::file_size(log) * 2 / 3);
  const app::EstimateResult cut = app::EstimateFromLog(log.string(), options);
  EXPECT_GT(cut.frames.size(), 20u);
  EXPECT_LT(cut.frames.size(), whole.frames.size());
  ASSERT_TRUE(cut.evaluation.contains("log_error"));
  EXPECT_NE(cut.evaluation["log_error"].get<std::string>().find("offset"), std::string::npos)
      << cut.evaluation["log_error"];

  // Not a log at all: a clear error, no estimate.
  testing::WriteFile(dir / "garbage.log", "this is not an interaction log\n");
  EXPECT_THROW(app::EstimateFromLog((dir / "garbage.log").string(), options),
               sensors::LogFormatError);
}

// The live robot scenarios: the robot opens the mechanism, the estimator watches its camera.
void ExpectAccurate(const nlohmann::json& evaluations, double max_point_error) {
  SCOPED_TRACE(evaluations.dump(2));
  // The shipped estimate scenarios have one movable joint: their evaluation has one entry.
  ASSERT_EQ(evaluations.size(), 1u);
  const nlohmann::json& evaluation = evaluations.begin().value();
  EXPECT_TRUE(evaluation.at("type_correct").get<bool>());
  EXPECT_GE(evaluation.at("type_probability").get<double>(), 0.95);
  EXPECT_LE(evaluation.at("axis_error_deg").get<double>(), 2.0);
  EXPECT_LE(evaluation.at("q_error_fraction_of_travel").get<double>(), 0.05);
  if (max_point_error > 0) {
    EXPECT_LE(evaluation.at("point_error_m").get<double>(), max_point_error);
  }
}

/// The moving link's mesh lies on the true link and covers what the camera saw of it.
void ExpectShape(const app::EstimateResult& result, const std::string& link, double min_coverage) {
  SCOPED_TRACE(result.link_evaluation.dump(2));
  ASSERT_TRUE(result.link_evaluation.contains(link));
  const nlohmann::json& shape = result.link_evaluation.at(link);
  ASSERT_TRUE(shape.contains("shape_mean_distance_m"));
  EXPECT_LE(shape.at("shape_mean_distance_m").get<double>(), 0.005);
  EXPECT_GE(shape.at("shape_coverage").get<double>(), min_coverage);
}

/// Where the believed joint carries the point p_W when it moves by s (m or rad, in the
/// direction of its configuration's sign).
Eigen::Vector3d Carry(const estimator::JointBelief& joint, const Eigen::Vector3d& p_W, double s) {
  if (joint.most_probable == common::JointType::kPrismatic)
    return p_W + s * (joint.prismatic_q >= 0 ? 1 : -1) * joint.prismatic_axis_W;
  const double angle = s * (joint.revolute_q >= 0 ? 1 : -1);
  return joint.revolute_point_W +
         Eigen::AngleAxisd(angle, joint.revolute_axis_W) * (p_W - joint.revolute_point_W);
}

/// How far the first movable joint of `object` moves when a spring (500 N/m, at most 40 N)
/// hooked at p_W, where `link` is at its initial configuration, is drawn `pull` along the
/// believed joint in 1 s (through 10 waypoints) and held for 0.5 s.
double PulledDisplacement(const world::ArticulatedObject& object, const std::string& link,
                          const Eigen::Vector3d& p_W, const estimator::JointBelief& joint,
                          double pull) {
  const std::vector<common::Pose> X_WL = world::LinkPosesAtRest(object);
  world::PulledSpring spring;
  spring.link = link;
  spring.p_LoP_L = X_WL[object.FindLink(link)].inverse() * p_W;
  spring.stiffness = 500.0;
  spring.max_force = 40.0;
  for (int k = 0; k <= 10; ++k) {
    spring.times.push_back(0.1 * k);
    spring.p_WA.push_back(Carry(joint, p_W, pull * k / 10.0));
  }
  spring.times.push_back(1.5);
  spring.p_WA.push_back(spring.p_WA.back());
  world::SimulationSettings settings;
  settings.duration = 1.5;
  const world::SimulationResult result = world::Simulate(object, {spring}, settings);
  EXPECT_EQ(result.status, world::SimulationStatus::kOk) << result.message;
  const int movable = object.MovableJoints().front();
  return result.joints.front().final_q - object.joints[movable].q0;
}

/// Objects sampled from the final belief, closed to where their observed range began and pulled
/// at the handle along the believed joint, move as the true object does under the same pull.
void ExpectSampledObjectsMoveAsTheTrueOne(const app::Scenario& scenario,
                                          const app::EstimateResult& result,
                                          const Eigen::Vector3d& p_W_handle_at_rest, double pull) {
  ASSERT_FALSE(result.belief.joints.empty());
  const estimator::JointBelief& joint = result.belief.joints.front();
  const bool prismatic = joint.most_probable == common::JointType::kPrismatic;
  ASSERT_TRUE(prismatic ? joint.prismatic_valid : joint.revolute_valid);
  const double q_now = std::abs(prismatic ? joint.prismatic_q : joint.revolute_q);
  const world::ArticulatedObject& truth = scenario.object;
  const double true_dq =
      PulledDisplacement(truth, truth.joints.front().child, p_W_handle_at_rest, joint, pull);
  EXPECT_GT(std::abs(true_dq), 0.5 * pull);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    world::ArticulatedObject sample = estimator::SampleObject(result.belief, seed);
    EXPECT_EQ(world::Validate(sample), "");
    ASSERT_EQ(sample.MovableJoints().size(), 1u);
    world::Joint& sampled = sample.joints[sample.MovableJoints().front()];
    ASSERT_EQ(sampled.type, joint.most_probable);
    ASSERT_TRUE(sampled.limits.has_value());
    // Back to the start of the observed range, the handle with it.
    const std::vector<common::Pose> X_WL_now = world::LinkPosesAtRest(sample);
    const common::Pose X_LW_now = X_WL_now[sample.FindLink(sampled.child)].inverse();
    const Eigen::Vector3d p_L_handle = X_LW_now * Carry(joint, p_W_handle_at_rest, q_now);
    const double q_signed = prismatic ? joint.prismatic_q : joint.revolute_q;
    sampled.q0 = q_signed >= 0 ? sampled.limits->lower : sampled.limits->upper;
    const Eigen::Vector3d p_W_handle =
        world::LinkPosesAtRest(sample)[sample.FindLink(sampled.child)] * p_L_handle;
    const double sampled_dq = PulledDisplacement(sample, sampled.child, p_W_handle, joint, pull);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_NEAR(std::abs(sampled_dq), std::abs(true_dq), 0.1 * std::abs(true_dq))
        << "sampled " << sampled_dq << " true " << true_dq;
  }
}

TEST(EstimatorScenario, DrawerOpenedByTheRobotIsEstimated) {
  const app::Scenario scenario =
      app::LoadScenario(testing::ScenarioDir() + "/drawer_estimate.yaml");
  const app::EstimateResult result = app::EstimateFromScenario(scenario, {});
  ExpectFinite(result.frames);
  ExpectAccurate(result.evaluation, 0.0);
  EXPECT_GT(ExpectEntropyFallsFromZeroMotion(result.frames, 0.05), 1.0);
  // The wrist (the F/T model on: offset, noise, counts) measures the drawer's kinetic friction.
  const nlohmann::json& drawer = result.evaluation.at("drawer_slide");
  SCOPED_TRACE(drawer.dump(2));
  EXPECT_TRUE(drawer.at("kinetic_measured").get<bool>());
  EXPECT_LE(std::abs(drawer.at("kinetic_error_fraction").get<double>()), 0.1);
  ExpectShape(result, "drawer", 0.8);
  // The bar handle (the drawer link's sixth shape), hidden by the fingers during the pull, is
  // part of the mesh from where the camera saw it at rest and around the fingers.
  const nlohmann::json& by_shape =
      result.link_evaluation.at("drawer").at("shape_coverage_by_shape");
  ASSERT_EQ(by_shape.size(), 8u);
  ASSERT_FALSE(by_shape[5].is_null());
  EXPECT_GE(by_shape[5].get<double>(), 0.4);
  ExpectSampledObjectsMoveAsTheTrueOne(scenario, result, Eigen::Vector3d(0.94, 0.0, 0.675), 0.2);
}

/// The robot's demonstration on the drawer, estimated once for the tests of its shapes.
class DrawerShapes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const app::Scenario scenario =
        app::LoadScenario(testing::ScenarioDir() + "/drawer_estimate.yaml");
    result_ = new app::EstimateResult(app::EstimateFromScenario(scenario, {}));
  }
  static void TearDownTestSuite() {
    delete result_;
    result_ = nullptr;
  }
  /// Whether p_W lies in the environment's unseen space (its solid, which contact meets).
  static bool Unseen(const Eigen::Vector3d& p_W) {
    const estimator::BodyShape& environment = result_->belief.shapes.front();
    return environment.unseen_solid_C->IsSolid(environment.X_WC.inverse() * p_W);
  }
  static app::EstimateResult* result_;
};
app::EstimateResult* DrawerShapes::result_ = nullptr;

TEST_F(DrawerShapes, TheUnseenSpaceHidesTheCabinetWallBehindTheFront) {
  ASSERT_FALSE(result_->belief.shapes.empty());
  ASSERT_FALSE(result_->belief.shapes.front().unseen_W.triangles.empty());
  ASSERT_TRUE(result_->belief.shapes.front().unseen_solid_C);
  // The cabinet's right side wall (y from -0.25 to -0.23 m, from x = 1.0 m back) stands behind
  // the right edge of the closed drawer's front, which hid it from the camera: a finger that
  // hooks around that edge meets it. In front of the drawer, and between its bar and its front
  // (seen through once the drawer was out), there is free space.
  // (Lower down the arm hid the wall at rest as well: the unseen space there reaches 6 cm along
  // the ray behind the farthest depth seen, some 2 cm behind the front.)
  EXPECT_TRUE(Unseen(Eigen::Vector3d(1.01, -0.235, 0.70)));
  EXPECT_TRUE(Unseen(Eigen::Vector3d(1.01, -0.24, 0.65)));
  EXPECT_FALSE(Unseen(Eigen::Vector3d(0.95, 0.0, 0.72)));
  EXPECT_FALSE(Unseen(Eigen::Vector3d(0.965, 0.0, 0.675)));
  EXPECT_FALSE(Unseen(Eigen::Vector3d(0.85, -0.1, 0.70)));
  // Sampled objects carry it as a shape of the environment, unless asked not to.
  auto unseen_shapes = [](const world::ArticulatedObject& object) {
    int count = 0;
    for (const world::Shape& shape : object.links.front().shapes)
      if (const auto* mesh = std::get_if<world::Mesh>(&shape.geometry))
        count += mesh->file == estimator::kUnseenSpaceName && mesh->sheet_thickness > 0.0;
    return count;
  };
  EXPECT_EQ(unseen_shapes(estimator::SampleObject(result_->belief, 1)), 1);
  estimator::ObjectSampleOptions without;
  without.unseen_space_solid = false;
  EXPECT_EQ(unseen_shapes(estimator::SampleObject(result_->belief, 1, without)), 0);
}

TEST_F(DrawerShapes, TheUnseenSpaceLeavesWhereTheHandPassedFree) {
  // The hand pulled the bar (y = 0, z = 0.675 m) from x = 0.94 to 0.59 m, its fingers curled
  // under it; the arm behind it hid the space there from the camera throughout.
  for (double x = 0.60; x <= 0.90; x += 0.02)
    for (double z : {0.63, 0.66, 0.70}) {
      SCOPED_TRACE(Eigen::Vector3d(x, 0.0, z).transpose());
      EXPECT_FALSE(Unseen(Eigen::Vector3d(x, 0.0, z)));
    }
}

TEST_F(DrawerShapes, TheDrawersSolidHoldsItsBarAndFrontButNotTheGapBetween) {
  const estimator::BodyShape* drawer = nullptr;
  for (const estimator::BodyShape& shape : result_->belief.shapes)
    if (shape.body != 0 && !shape.mesh_W.triangles.empty()) drawer = &shape;
  ASSERT_NE(drawer, nullptr);
  ASSERT_TRUE(drawer->solid_S);
  const Eigen::Isometry3d X_SW = drawer->X_WS.inverse();
  auto solid = [&](const Eigen::Vector3d& p_W) { return drawer->solid_S->IsSolid(X_SW * p_W); };
  // Where the demonstration left it (0.35 m out): the bar's axis at x = 0.59 m (beside the
  // fingers, which hid its middle), the front's outer face at 0.63 m; the camera saw between
  // them from above.
  EXPECT_TRUE(solid(Eigen::Vector3d(0.59, 0.03, 0.675)));
  EXPECT_TRUE(solid(Eigen::Vector3d(0.64, 0.03, 0.66)));
  EXPECT_FALSE(solid(Eigen::Vector3d(0.615, 0.03, 0.68)));
  EXPECT_FALSE(solid(Eigen::Vector3d(0.55, 0.03, 0.675)));
  // A sampled object meets the hand through it, and through the unseen space's solid.
  const world::ArticulatedObject object = estimator::SampleObject(result_->belief, 1);
  auto grids = [](const world::Link& link) {
    int count = 0;
    for (const world::Shape& shape : link.shapes)
      if (const auto* mesh = std::get_if<world::Mesh>(&shape.geometry))
        count += mesh->solid != nullptr;
    return count;
  };
  ASSERT_EQ(object.links.size(), 2u);
  EXPECT_EQ(grids(object.links[0]), 1);
  EXPECT_EQ(grids(object.links[1]), 1);
}

TEST(EstimatorScenario, DoorOpenedByTheRobotIsEstimated) {
  const app::Scenario scenario = app::LoadScenario(testing::ScenarioDir() + "/door_estimate.yaml");
  const app::EstimateResult result = app::EstimateFromScenario(scenario, {});
  ExpectFinite(result.frames);
  ExpectAccurate(result.evaluation, 0.01);
  EXPECT_GT(ExpectEntropyFallsFromZeroMotion(result.frames, 0.05), 1.0);
  ExpectShape(result, "door", 0.8);
  // The door's bar handle at rest (the door link's second shape, on its hinge frame).
  ExpectSampledObjectsMoveAsTheTrueOne(scenario, result, Eigen::Vector3d(0.95, -0.17, 0.40), 0.6);
}

}  // namespace
// A person's demonstration of the two-joint cabinet, watched by the camera with no robot in the
// scene: both joints are found with their types, and the evaluation scores each under its name.
TEST(EstimatorScenario, BothJointsOfTheCabinetDemonstrationAreEstimated) {
  const app::Scenario scenario = app::LoadScenario(testing::ScenarioDir() + "/cabinet_demo.yaml");
  ASSERT_FALSE(scenario.robot_action.has_value());
  const app::EstimateResult result = app::EstimateFromScenario(scenario, {});
  EXPECT_EQ(result.episode_status, "ok");
  SCOPED_TRACE(result.evaluation.dump(2));
  ASSERT_TRUE(result.evaluation.contains("drawer_slide"));
  ASSERT_TRUE(result.evaluation.contains("door_hinge"));
  const nlohmann::json& drawer = result.evaluation["drawer_slide"];
  const nlohmann::json& door = result.evaluation["door_hinge"];
  EXPECT_TRUE(drawer.at("type_correct").get<bool>());
  EXPECT_TRUE(door.at("type_correct").get<bool>());
  EXPECT_LE(drawer.at("axis_error_deg").get<double>(), 4.0);
  EXPECT_LE(door.at("axis_error_deg").get<double>(), 2.0);
  EXPECT_LE(door.at("point_error_m").get<double>(), 0.01);
  EXPECT_LE(drawer.at("q_error_fraction_of_travel").get<double>(), 0.05);
  EXPECT_LE(door.at("q_error_fraction_of_travel").get<double>(), 0.05);
}

}  // namespace ipsim
