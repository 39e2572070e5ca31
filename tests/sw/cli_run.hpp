// SPDX-License-Identifier: MIT
// Runs the stereomachine binary (SM_CLI) in a shell for the CLI tests: exit code and the output
// (stdout and stderr together, in order, or apart), and the check every refusal test makes.
#pragma once

#include <cstdlib>
#include <vector>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

namespace sm::test {

struct CliResult {
  int code = -1;
  std::string output;
};

/// The whole content of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

/// Runs `SM_CLI args` with the shell redirection `redirect`; a non-empty shell_prefix runs first
/// in the same subshell ("ulimit -v N"). Returns the exit code.
inline int run_cli_to(const std::string& args, const std::string& shell_prefix,
                      const std::string& redirect) {
  const std::string cmd = "(" + shell_prefix + (shell_prefix.empty() ? "" : "; ") +
                          std::string(SM_CLI) + " " + args + ")" + redirect;
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string cli_stem() {
  return (std::filesystem::temp_directory_path() / ("sm_cli_test_" + std::to_string(::getpid())))
      .string();
}

/// Runs `SM_CLI args`: stdout and stderr together, in order.
inline CliResult run_cli(const std::string& args, const std::string& shell_prefix = "") {
  const std::string stem = cli_stem();
  const int code = run_cli_to(args, shell_prefix, " > " + stem + ".log 2>&1");
  CliResult r{code, slurp(stem + ".log")};
  std::filesystem::remove(stem + ".log");
  return r;
}

struct CliStreams {
  int code = -1;
  std::string out, err;
};

/// Runs `SM_CLI args`: stdout and stderr apart.
inline CliStreams run_cli_streams(const std::string& args) {
  const std::string stem = cli_stem();
  const int code = run_cli_to(args, "", " > " + stem + ".out 2> " + stem + ".err");
  CliStreams r{code, slurp(stem + ".out"), slurp(stem + ".err")};
  std::filesystem::remove(stem + ".out");
  std::filesystem::remove(stem + ".err");
  return r;
}

/// A command line that must be refused, and the text its error message contains.
struct Refusal {
  std::string name;
  std::string args;
  std::string message;
};

/// Every case, run with `-o out`, exits 2 with its message first ("error: ...", no decoder or
/// OpenCV line before it), no internal error, no raw OpenCV text, and writes nothing to out.
inline void check_refused(const std::vector<Refusal>& cases, const std::string& out) {
  for (const Refusal& c : cases) {
    const CliResult r = run_cli(c.args + " -o " + out);
    INFO(c.name << ": " << c.args << "\n" << r.output);
    CHECK(r.code == 2);
    CHECK_THAT(r.output, Catch::StartsWith("error: ") && Catch::Contains(c.message));
    CHECK_THAT(r.output, !Catch::Contains("internal error") && !Catch::Contains("[ WARN") &&
                             !Catch::Contains("[ERROR]") && !Catch::Contains("OpenCV("));
    CHECK_FALSE(std::filesystem::exists(out));
  }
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
