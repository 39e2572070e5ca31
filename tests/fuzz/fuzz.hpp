// SPDX-License-Identifier: MIT
// The harness of the bad-input regression guard: runs one stereomachine command line in its own
// empty directory, and checks the contract every command keeps on any input (README, docs/): exit
// 0 or 2; on 2 an `error: ` line and nothing written; never `internal error`, an OpenCV
// `[ WARN ]`/`[ERROR]` line, a sanitizer report or a hang.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace sm::fuzz {

namespace fs = std::filesystem;

/// The seed of every generator here (fixed, so that a failure reproduces); SM_FUZZ_SEED overrides
/// it to explore other samples.
std::uint32_t seed();

/// `n` scaled by $SM_FUZZ_SCALE (0 < scale <= 1, default 1; at least 1): the share of the cases
/// that a slower build (the sanitizer build of scripts/test) runs.
std::size_t scaled(std::size_t n);

/// What a case may end with.
enum class Expect {
  kZeroOrTwo,  ///< a value that may be legal (0, -1, a deleted key ...): accepted or refused
  kTwo,        ///< input no command may accept (NaN, inf, '', null, a wrong type, a typo ...)
};

/// One command line (arguments after the program), relative paths resolved in its own directory.
struct Case {
  std::vector<std::string> args;
  Expect expect = Expect::kZeroOrTwo;
  std::string what;   ///< the mutation, for the report (e.g. "cameras.width = .nan")
  std::string field;  ///< when expect is kTwo: a word the error line must contain ("" = any)
};

/// Runs cases one after another, each in a fresh empty directory under `root`, and collects the
/// cases that break the contract; `fail_report()` lists them with their command line and output.
class Runner {
 public:
  Runner(fs::path root, std::string label);
  /// Runs `c`; returns its exit code (-1 for a signal or a timeout).
  int run(const Case& c);
  /// Runs `args` and requires exit 0 (the unmutated base command lines of the harness itself).
  void require_ok(const std::vector<std::string>& args);
  std::size_t cases() const { return cases_; }
  const std::vector<std::string>& failures() const { return failures_; }
  /// The same, one line each: what, exit code and problems, first output line, command line.
  const std::vector<std::string>& findings() const { return findings_; }
  /// A summary line (label, cases, failures, seed, seconds) for the test log.
  std::string summary() const;

 private:
  fs::path root_;
  std::string label_;
  std::size_t cases_ = 0;
  double seconds_ = 0;
  std::vector<std::string> failures_, findings_;
};

/// Checks the runner's failures with Catch2 (one FAIL_CHECK per failing case, each with its
/// reproducible command line) and appends them, one line each, to $SM_FUZZ_FINDINGS when that
/// is set. Removes
/// `inputs` (the files the command lines read) when every case passed, else keeps it to
/// reproduce them.
void report(const Runner& r, const fs::path& inputs);

/// `stereomachine ARGS` as a shell command line with every argument quoted.
std::string command_line(const std::vector<std::string>& args);

/// One option of a command, as its --help lists it.
struct HelpOption {
  std::string name;  ///< the long form (`--window`), or the short one if there is none
  std::string type;  ///< CLI11's type name: INT, UINT, FLOAT, NUMBER, TEXT, ... ("" for a flag)
  std::string help;  ///< the description
  std::optional<double> lo, hi;  ///< the range CLI11 shows (`INT:[1, 256]`), when it shows one
};

/// The sub-commands listed by `stereomachine [PATH...] --help` (empty when it has none).
std::vector<std::string> subcommands(const std::vector<std::string>& path);
/// The options listed by `stereomachine PATH... --help`.
std::vector<HelpOption> options(const std::vector<std::string>& path);
/// Whether a CLI11 type name is a number.
bool numeric(const std::string& type);

/// A fresh, empty scratch directory for one test case (removed first if it exists).
fs::path scratch(const std::string& name);
/// Writes a 8-bit RGB PNG of `w` x `h` with a random texture; `shift` moves the texture `shift`
/// pixels to the left (a stereo partner at disparity `shift`, 0..16 px): the same `salt`, the
/// same scene.
void write_texture(const fs::path& file, int w, int h, int shift, std::uint32_t salt);
/// A rig file with every camera shrunk by `f`: width, height and the first two rows of K divided
/// by `f` (the same cameras on a smaller sensor), everything else as shipped.
std::string shrink_rig(const std::string& text, int f);
/// Reads a whole file.
std::string read_text(const fs::path& file);
void write_text(const fs::path& file, const std::string& text);

/// `count` items of `all` in a random (seeded) order; all of them when there are fewer.
template <typename T>
std::vector<T> sample(std::vector<T> all, std::size_t count, std::uint32_t salt) {
  std::mt19937 g(seed() * 2654435761u + salt);
  std::shuffle(all.begin(), all.end(), g);
  if (all.size() > count) all.resize(count);
  return all;
}

}  // namespace sm::fuzz
