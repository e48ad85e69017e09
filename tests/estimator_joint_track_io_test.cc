// Track files for the joint level: both forms, comments, and every malformed input naming its
// line; the noise estimate of a track.

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "common/random.h"
#include "estimator/track_io.h"

namespace ipsim::estimator {
namespace {

std::vector<JointMeasurement> Parse(const std::string& text, double period = 0.5) {
  std::istringstream in(text);
  return ReadTrack(in, "track.txt", period);
}

// The message of the TrackFormatError that parsing `text` throws ("" if none).
std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const TrackFormatError& e) {
    return e.what();
  }
  return "";
}

TEST(TrackIoTest, ReadsPositionsWithCommentsAndBlankLines) {
  const std::vector<JointMeasurement> track =
      Parse("# a drawer\n0.1 0.2 0.3\n\n  0.4\t0.5 0.6  # trailing comment\n1e-3 -2 +3\n");
  ASSERT_EQ(track.size(), 3u);
  EXPECT_EQ(track[1].p_AB, Eigen::Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(track[2].p_AB, Eigen::Vector3d(1e-3, -2, 3));
  EXPECT_DOUBLE_EQ(track[2].time, 1.0);  // the third sample at 2 * 0.5 s
  EXPECT_FALSE(track[0].R_AB.has_value());
}

TEST(TrackIoTest, ReadsPosesAsQuaternionsXyzw) {
  const std::vector<JointMeasurement> track =
      Parse("0 0 0 0 0 0 1\n1 2 3 0 0 0.7071067811865476 0.7071067811865476\n");
  ASSERT_EQ(track.size(), 2u);
  ASSERT_TRUE(track[1].R_AB.has_value());
  EXPECT_NEAR(track[1].R_AB->w(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(track[1].R_AB->z(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(
      (track[1].R_AB->toRotationMatrix() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY())
          .norm(),
      0.0, 1e-12);
}

TEST(TrackIoTest, MalformedLinesAreErrorsNamingTheLine) {
  EXPECT_EQ(ErrorOf("0 0 0\n0 0\n"),
            "track.txt:2: expected 3 fields (x y z) or 7 (x y z qx qy qz qw), found 2");
  EXPECT_EQ(ErrorOf("0 0 0\n0 zero 0\n"), "track.txt:2: 'zero' is not a number");
  EXPECT_EQ(ErrorOf("0 0 0\n0 0.5x 0\n"), "track.txt:2: '0.5x' is not a number");
  EXPECT_EQ(ErrorOf("# c\n0 0 0\n0 0 nan\n"), "track.txt:3: 'nan' is not a finite number");
  EXPECT_EQ(ErrorOf("0 inf 0\n"), "track.txt:1: 'inf' is not a finite number");
  EXPECT_EQ(ErrorOf("0 0 0\n0 0 0 0 0 0 1\n"),
            "track.txt:2: expected 3 fields like the first sample, found 7");
  EXPECT_NE(ErrorOf("0 0 0 0 0 0 2\n").find("track.txt:1: quaternion"), std::string::npos);
}

TEST(TrackIoTest, EmptyAndCommentOnlyTracksAreErrors) {
  EXPECT_EQ(ErrorOf(""), "track.txt:1: no samples in the track");
  EXPECT_EQ(ErrorOf("# nothing\n\n"), "track.txt:2: no samples in the track");
}

TEST(TrackIoTest, SingleLineIsATrackOfOneSample) {
  const std::vector<JointMeasurement> track = Parse("1 2 3");
  ASSERT_EQ(track.size(), 1u);
  EXPECT_EQ(track[0].p_AB, Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(EstimatePositionNoise(track), 0.0);
}

TEST(TrackIoTest, NoiseEstimateRecoversWhiteNoiseOnSmoothMotion) {
  common::SplitMix64 rng(3);
  std::vector<JointMeasurement> track;
  for (int i = 0; i < 2000; ++i) {
    JointMeasurement m;
    const double s = 0.001 * i;
    m.p_AB = Eigen::Vector3d(std::cos(s), std::sin(s), 0.1 * s);
    for (int k = 0; k < 3; ++k) m.p_AB(k) += 0.004 * common::StandardNormal(rng);
    track.push_back(m);
  }
  EXPECT_NEAR(EstimatePositionNoise(track), 0.004, 0.0004);
}

}  // namespace
}  // namespace ipsim::estimator
