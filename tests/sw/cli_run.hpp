// SPDX-License-Identifier: MIT
// Runs the stereomachine binary (SM_CLI) in a shell for the CLI tests: exit code and the output
// (stdout and stderr together, in order).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace sm::test {

struct CliResult {
  int code = -1;
  std::string output;
};

/// Runs `SM_CLI args`; a non-empty shell_prefix runs first in the same subshell ("ulimit -v N").
inline CliResult run_cli(const std::string& args, const std::string& shell_prefix = "") {
  namespace fs = std::filesystem;
  const fs::path log =
      fs::temp_directory_path() / ("sm_cli_test_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = "(" + shell_prefix + (shell_prefix.empty() ? "" : "; ") +
                          std::string(SM_CLI) + " " + args + ") > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream is(log);
  std::stringstream ss;
  ss << is.rdbuf();
  fs::remove(log);
  return CliResult{WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

/// A fresh, empty scratch directory under the system's temporary directory.
inline std::filesystem::path fresh_dir(const std::string& tag) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / (tag + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace sm::test
