#pragma once

// Helpers shared by the app-level tests: paths of the source tree, the built ipsim binary, and
// scratch folders.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ipsim::testing {

/// scenarios/ of the source tree.
inline std::string ScenarioDir() { return std::string(IPSIM_SOURCE_ROOT) + "/scenarios"; }

/// The ipsim executable of this build.
inline std::string IpsimBinary() { return std::string(IPSIM_BINARY_DIR) + "/app/ipsim"; }

/// A fresh, empty folder for one test.
inline std::filesystem::path ScratchDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("ipsim_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The whole content of a file ("" if it cannot be read).
inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Writes `text` to `path`.
inline void WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

/// Runs a shell command; returns its exit status (or -1 if it did not exit normally).
inline int RunCommand(const std::string& command) {
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

}  // namespace ipsim::testing
