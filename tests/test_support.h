#pragma once

// Helpers shared by the app-level tests: paths of the source tree, the built ipsim binary, and
// scratch folders.

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace ipsim::testing {

/// scenarios/ of the source tree.
inline std::string ScenarioDir() { return std::string(IPSIM_SOURCE_ROOT) + "/scenarios"; }

/// The ipsim executable of this build.
inline std::string IpsimBinary() { return std::string(IPSIM_BINARY_DIR) + "/app/ipsim"; }

/// The folder for this build's temporary test files, <build>/test_tmp. Each build tree has its
/// own: fixed names under /tmp were shared by every checkout on the machine, so that one
/// checkout's tests removed or overwrote the files of another's running at the same time.
inline std::filesystem::path TempRoot() {
  const auto root = std::filesystem::path(IPSIM_BINARY_DIR) / "test_tmp";
  std::filesystem::create_directories(root);
  return root;
}

/// A fresh, empty folder for one test, under TempRoot().
inline std::filesystem::path ScratchDir(const std::string& name) {
  const auto dir = TempRoot() / ("ipsim_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The whole content of a file that must exist. A missing or unreadable file (or a path that is
/// not a regular file) fails the running test, naming the path, and reads as "": a comparison of
/// two outputs that were never written must not pass.
inline std::string ReadFile(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    ADD_FAILURE() << path.string() << ": no such file (expected the test's input or output)";
    return "";
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ADD_FAILURE() << path.string() << ": cannot be opened";
    return "";
  }
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Every regular file under `root`, as paths relative to it ("frames/rgb_0000.png"), sorted. A
/// missing `root` fails the running test and lists nothing.
inline std::vector<std::string> ListFilesRecursively(const std::filesystem::path& root) {
  std::vector<std::string> files;
  std::error_code error;
  if (!std::filesystem::is_directory(root, error)) {
    ADD_FAILURE() << root.string() << ": no such directory";
    return files;
  }
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) {
      files.push_back(std::filesystem::relative(entry.path(), root).generic_string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// Compares two directory trees byte for byte: the same set of files (relative paths) and, file
/// by file in sorted order, the same content. Returns nothing if identical, else a readable line
/// naming the first difference (a file only one side has, or the first differing file and byte).
inline std::optional<std::string> FirstTreeDifference(const std::filesystem::path& a,
                                                      const std::filesystem::path& b) {
  const std::vector<std::string> files_a = ListFilesRecursively(a);
  const std::vector<std::string> files_b = ListFilesRecursively(b);
  std::vector<std::string> only_a, only_b;
  std::set_difference(files_a.begin(), files_a.end(), files_b.begin(), files_b.end(),
                      std::back_inserter(only_a));
  std::set_difference(files_b.begin(), files_b.end(), files_a.begin(), files_a.end(),
                      std::back_inserter(only_b));
  if (!only_a.empty()) return only_a.front() + " is in " + a.string() + " only";
  if (!only_b.empty()) return only_b.front() + " is in " + b.string() + " only";
  for (const std::string& file : files_a) {
    const std::string text_a = ReadFile(a / file);
    const std::string text_b = ReadFile(b / file);
    if (text_a == text_b) continue;
    const auto mismatch = std::mismatch(text_a.begin(), text_a.end(), text_b.begin(), text_b.end());
    return file + " differs first at byte " + std::to_string(mismatch.first - text_a.begin()) +
           " (" + std::to_string(text_a.size()) + " vs " + std::to_string(text_b.size()) +
           " bytes)";
  }
  return std::nullopt;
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
