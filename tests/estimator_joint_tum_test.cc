// The joint-model level on real data: the TUM articulation tracks (a real robot opening real
// drawers, doors and a dishwasher; positions only, noisy, no timestamps). Every track must be
// classified as its folder's type, with physically plausible door radii. Prints the per-folder
// accuracy and radii.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "estimator/joint_model_estimator.h"
#include "estimator/track_io.h"

namespace ipsim::estimator {
namespace {

namespace fs = std::filesystem;

fs::path TumRoot() {
  return fs::path(IPSIM_SOURCE_ROOT) / ".." / "shared" / "data" / "tum-articulation";
}

struct Folder {
  std::string path;
  common::JointType type;
};

// The estimator as `ipsim estimate-joint` runs it on a position-only track: measurement noise
// estimated from the track itself (EstimateJointNoise).
JointEstimate EstimateTrack(const fs::path& file) {
  std::ifstream in(file);
  std::vector<JointMeasurement> track = ReadTrack(in, file.string());
  const double sigma = EstimateJointNoise(track);
  JointModelEstimator estimator;
  for (JointMeasurement& m : track) {
    m.position_sigma = sigma;
    estimator.Update(m);
  }
  return estimator.Estimate();
}

TEST(TumArticulationTest, EveryTrackIsClassifiedAsItsFolderWithPlausibleRadii) {
  if (!fs::exists(TumRoot()))
    GTEST_SKIP() << "TUM articulation data not found at " << TumRoot()
                 << " (see ../shared/data/tum-articulation/README.md)";
  const std::vector<Folder> folders = {
      {"mechanisms_iros_2010/drawer", common::JointType::kPrismatic},
      {"drawer_one", common::JointType::kPrismatic},
      {"mechanisms_iros_2010/left_door", common::JointType::kRevolute},
      {"mechanisms_iros_2010/right_door", common::JointType::kRevolute},
      {"mechanisms_iros_2010/dishwasher", common::JointType::kRevolute},
  };
  int total = 0, total_correct = 0;
  for (const Folder& folder : folders) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(TumRoot() / folder.path))
      if (entry.path().extension() == ".log") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    ASSERT_FALSE(files.empty()) << folder.path;
    int correct = 0;
    double min_p = 1.0;
    std::string radii;
    for (const fs::path& file : files) {
      const JointEstimate e = EstimateTrack(file);
      const bool ok = e.type == folder.type;
      correct += ok;
      min_p = std::min(min_p, e.probabilities[static_cast<int>(folder.type)]);
      EXPECT_EQ(ToString(e.type), std::string(ToString(folder.type)))
          << file << ": p = [" << e.probabilities[0] << " " << e.probabilities[1] << " "
          << e.probabilities[2] << " " << e.probabilities[3] << "]";
      char buf[64];
      if (folder.type == common::JointType::kRevolute) {
        std::snprintf(buf, sizeof(buf), " %.2f", e.revolute.radius);
        radii += buf;
        EXPECT_GE(e.revolute.radius, 0.2) << file;
        EXPECT_LE(e.revolute.radius, 1.0) << file;
      }
    }
    std::printf("%-32s %2d/%2zu correct, lowest p(%s) %.3f%s%s\n", folder.path.c_str(), correct,
                files.size(), ToString(folder.type), min_p,
                radii.empty() ? "" : ", radii (m):", radii.c_str());
    total += static_cast<int>(files.size());
    total_correct += correct;
  }
  std::printf("all folders: %d/%d correct\n", total_correct, total);
  EXPECT_EQ(total_correct, total);
}

}  // namespace
}  // namespace ipsim::estimator
