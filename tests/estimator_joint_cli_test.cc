// `ipsim estimate-joint`: the JSON it prints on a synthetic door, and its exit status and
// messages on a malformed, empty, missing or NaN track.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/estimate_joint.h"
#include "tests/estimator_joint_tracks.h"
#include "tests/test_support.h"

namespace ipsim::app {
namespace {

std::string WriteTrack(const std::string& name, const std::string& text) {
  const auto dir = testing::ScratchDir("estimate_joint_" + name);
  const std::string path = (dir / "track.txt").string();
  testing::WriteFile(path, text);
  return path;
}

std::string TrackText(const testing::SyntheticJoint& joint) {
  std::ostringstream text;
  text.precision(10);
  for (const estimator::JointMeasurement& m : joint.Track()) {
    text << m.p_AB.x() << " " << m.p_AB.y() << " " << m.p_AB.z();
    if (m.R_AB)
      text << " " << m.R_AB->x() << " " << m.R_AB->y() << " " << m.R_AB->z() << " " << m.R_AB->w();
    text << "\n";
  }
  return text.str();
}

TEST(EstimateJointCliTest, DoorTrackPrintsRevoluteWithParameters) {
  for (bool with_rotation : {true, false}) {
    const testing::SyntheticJoint door = testing::Door(with_rotation, 3);
    const std::string path = WriteTrack("door", TrackText(door));
    std::ostringstream out, err;
    EstimateJointOptions options;
    options.position_sigma = 0.005;
    ASSERT_EQ(RunEstimateJoint(path, options, out, err), 0) << err.str();
    EXPECT_EQ(err.str(), "");
    const nlohmann::json j = nlohmann::json::parse(out.str());
    EXPECT_EQ(j["type"], "revolute");
    EXPECT_GT(j["probabilities"]["revolute"].get<double>(), 0.95);
    double sum = 0;
    for (const char* key : {"prismatic", "revolute", "rigid", "disconnected"})
      sum += j["probabilities"][key].get<double>();
    EXPECT_NEAR(sum, 1.0, 1e-12);
    const Eigen::Vector3d axis(j["axis"][0], j["axis"][1], j["axis"][2]);
    EXPECT_LT(estimator::AngleBetween(axis, door.axis, true), 2.0 * M_PI / 180);
    EXPECT_NEAR(j["radius"].get<double>(), 0.49, 0.01);
    EXPECT_GT(j["radius_std"].get<double>(), 0.0);
    EXPECT_EQ(j["point"].size(), 3u);
    EXPECT_EQ(j["point_std"].size(), 3u);
    EXPECT_GT(j["axis_std_deg"].get<double>(), 0.0);
    const double range = j["range"][1].get<double>() - j["range"][0].get<double>();
    EXPECT_NEAR(range, door.travel, 0.05 * door.travel);
    EXPECT_EQ(j["num_measurements"], static_cast<int>(door.Track().size()));
    EXPECT_TRUE(j["entropy"].is_number());
    EXPECT_DOUBLE_EQ(j["position_sigma"].get<double>(), 0.005);
  }
}

TEST(EstimateJointCliTest, DefaultSigmaIsEstimatedFromTheTrack) {
  const std::string path = WriteTrack("drawer", TrackText(testing::Drawer(false, 4)));
  std::ostringstream out, err;
  ASSERT_EQ(RunEstimateJoint(path, {}, out, err), 0) << err.str();
  const nlohmann::json j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["type"], "prismatic");
  // The synthetic noise is 5 mm per coordinate.
  EXPECT_NEAR(j["position_sigma"].get<double>(), 0.005, 0.0015);
}

void ExpectBadInput(const std::string& path, const std::string& message) {
  std::ostringstream out, err;
  EXPECT_EQ(RunEstimateJoint(path, {}, out, err), 2);
  EXPECT_EQ(out.str(), "");
  EXPECT_NE(err.str().find(message), std::string::npos) << err.str();
}

TEST(EstimateJointCliTest, BadTracksExitWithStatusTwoAndNameTheLine) {
  const std::string malformed = WriteTrack("malformed", "0 0 0\n0.1 0 0\n0.2 0 oops\n");
  ExpectBadInput(malformed, malformed + ":3: 'oops' is not a number");
  const std::string nan = WriteTrack("nan", "0 0 0\n0.1 nan 0\n");
  ExpectBadInput(nan, nan + ":2: 'nan' is not a finite number");
  const std::string empty = WriteTrack("empty", "");
  ExpectBadInput(empty, empty + ":1: no samples in the track");
  ExpectBadInput("/nonexistent/track.txt", "/nonexistent/track.txt: cannot open");
}

TEST(EstimateJointCliTest, SingleSampleAndStillTracksAreRigidAndFinite) {
  for (const std::string& text : {std::string("0.5 0.1 0.2\n"), std::string(200, ' ') + "\n" + [] {
                                    std::string s;
                                    for (int i = 0; i < 100; ++i) s += "0.5 0.1 0.2\n";
                                    return s;
                                  }()}) {
    const std::string path = WriteTrack("still", text);
    std::ostringstream out, err;
    ASSERT_EQ(RunEstimateJoint(path, {}, out, err), 0) << err.str();
    const nlohmann::json j = nlohmann::json::parse(out.str());
    EXPECT_EQ(j["type"], "rigid");
    EXPECT_TRUE(std::isfinite(j["entropy"].get<double>()));
    EXPECT_TRUE(std::isfinite(j["revolute"]["radius"].get<double>()));
    EXPECT_FALSE(j["revolute"]["valid"].get<bool>());
  }
}

}  // namespace
}  // namespace ipsim::app
