// What the tests of run directories share (engine_test.cpp, run_stream_test.cpp): a file's
// text and a fresh temporary directory path.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace auvsim::run_dir_test {

inline std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// <temp>/<prefix>_<pid>_<name>, removed if it exists (not created).
inline std::string TempDir(const std::string& prefix, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   (prefix + "_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

}  // namespace auvsim::run_dir_test
