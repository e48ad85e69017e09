// The fuzz targets' inputs replayed by the normal suite: every input that once crashed a fuzz
// target (fuzz/regressions/<target>/) and every committed seed (fuzz/corpus/<target>/) goes
// through the same entry point as in the fuzzer (fuzz/fuzz_targets.h), which must end in success
// or the documented error, never in a crash or another exception.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/fuzz_targets.h"

namespace ipsim::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The input files of `folder` of the source tree (README.md excepted; only those ending in
/// `extension` if given), sorted.
std::vector<fs::path> Inputs(const std::string& folder, const std::string& extension = "") {
  std::vector<fs::path> files;
  const fs::path dir = fs::path(IPSIM_SOURCE_ROOT) / folder;
  if (!fs::is_directory(dir)) return files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().filename() != "README.md" &&
        (extension.empty() || entry.path().extension() == extension))
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

void ReplayAll(const std::string& folder,
               const std::function<void(std::span<const std::uint8_t>)>& target,
               const std::string& extension = "") {
  for (const fs::path& file : Inputs(folder, extension)) {
    SCOPED_TRACE(file.string());
    const std::vector<std::uint8_t> bytes = ReadBytes(file);
    EXPECT_NO_THROW(target(bytes));
  }
}

TEST(FuzzRegression, ScenarioInputsEndInSuccessOrScenarioError) {
  ReplayAll("fuzz/regressions/scenario", ScenarioTarget);
}

TEST(FuzzRegression, InteractionLogInputsEndInSuccessOrLogFormatError) {
  ReplayAll("fuzz/regressions/interaction_log", InteractionLogTarget);
}

TEST(FuzzSeeds, CommittedSeedsAreReadCleanly) {
  EXPECT_FALSE(Inputs("fuzz/corpus/interaction_log").empty());
  ReplayAll("fuzz/corpus/interaction_log", InteractionLogTarget);
  ReplayAll("fuzz/corpus/scenario", ScenarioTarget);
  ReplayAll("scenarios", ScenarioTarget, ".yaml");
}

}  // namespace
}  // namespace ipsim::fuzz
