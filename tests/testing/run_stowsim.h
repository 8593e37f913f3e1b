#pragma once
/// @file Test support: run the stowsim program of this build as a subprocess
/// (end-to-end tests in tests/apps). Needs STOWSIM_BINARY_DIR, which
/// stowsim_test defines.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace stowsim::testing {

struct StowsimResult {
  int exit_code = -1;
  std::string out;  ///< stdout and stderr together
  std::string err;  ///< stderr alone
};

/// The whole file, or "" when it cannot be read.
inline std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `<build>/apps/stowsim <args>` through the shell (quote `args` for it)
/// and waits for it.
inline StowsimResult RunStowsim(const std::string& args) {
  // One stderr file per test process: CTest runs the tests of a file in parallel.
  const std::string err_path =
      ::testing::TempDir() + "/stowsim_stderr_" + std::to_string(getpid()) + ".txt";
  const std::string cmd =
      std::string(STOWSIM_BINARY_DIR) + "/apps/stowsim " + args + " 2>" + err_path;
  StowsimResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = ReadBytes(err_path);
  r.out += r.err;
  return r;
}

}  // namespace stowsim::testing
