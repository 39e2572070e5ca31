// SPDX-License-Identifier: MIT
// Regression guard for bad input files: seeded mutants of every shipped board file (run with
// `simulate`) and rig file (run with `lut`) must end with exit 0 or 2, write nothing on 2, and
// never print an internal error, an OpenCV warning or a sanitizer report (fuzz.hpp).
#include <algorithm>
#include <functional>
#include <sstream>

#include <catch2/catch.hpp>

#include "fuzz.hpp"
#include "yaml_mutants.hpp"

namespace fs = std::filesystem;
using namespace sm::fuzz;

namespace {

/// Mutants run per shipped file (a seeded sample of all of them; about 90 for a board file and
/// 400-700 for a rig file exist).
constexpr std::size_t kPerBoardFile = 80;
constexpr std::size_t kPerRigFile = 60;

/// The tiny image a board is shrunk to with --set, so that two frames take milliseconds.
constexpr int kBoardWidth = 64, kBoardHeight = 48;
/// Rig cameras are shrunk by this factor (sizes and the first two rows of K).
constexpr int kRigShrink = 8;

std::vector<fs::path> yaml_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".yaml") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::uint32_t salt_of(const std::string& s) {
  return static_cast<std::uint32_t>(std::hash<std::string>{}(s)&0xffffffffu);
}

/// Whether overriding `key` on the command line would hide a mutation of `path` (one contains the
/// other; "" is the whole file and hides nothing).
bool overlaps(const std::string& path, const std::string& key) {
  if (path.empty()) return false;
  auto within = [](const std::string& a, const std::string& b) {
    return a.compare(0, b.size(), b) == 0 && (a.size() == b.size() || a[b.size()] == '.');
  };
  return within(path, key) || within(key, path);
}

/// `simulate` on `board`, shrunk to the tiny image and two frames except where that would
/// override the mutated `path`.
std::vector<std::string> simulate_args(const fs::path& board, const std::string& path) {
  std::vector<std::string> a{"simulate", "--board", board.string(), "--no-progress", "-o", "out"};
  if (!overlaps(path, "board.frames")) a.insert(a.end(), {"--frames", "2"});
  if (!overlaps(path, "cameras.width")) {
    a.insert(a.end(), {"--set", "cameras.width=" + std::to_string(kBoardWidth)});
  }
  if (!overlaps(path, "cameras.height")) {
    a.insert(a.end(), {"--set", "cameras.height=" + std::to_string(kBoardHeight)});
  }
  return a;
}

/// Runs a sample of the mutants of `text` through `args_of(mutant file, mutated path)`.
void run_mutants(
    Runner& r, const fs::path& dir, const std::string& stem, const std::string& text,
    std::size_t count,
    const std::function<std::vector<std::string>(const fs::path&, const std::string&)>& args_of) {
  const std::vector<Mutant> picked = sample(mutants(text), scaled(count), salt_of(stem));
  for (std::size_t i = 0; i < picked.size(); ++i) {
    const Mutant& m = picked[i];
    const fs::path file = dir / (stem + "_mutant" + std::to_string(i) + ".yaml");
    write_text(file, m.text);
    r.run(Case{args_of(file, m.path), m.expect, stem + ".yaml: " + m.what, m.field});
  }
}

bool has_command(const std::string& name) {
  const std::vector<std::string> c = subcommands({});
  return std::find(c.begin(), c.end(), name) != c.end();
}

}  // namespace

TEST_CASE("mutated board files: simulate exits 0 or 2 and writes nothing on 2", "[fuzz][sc]") {
  if (!has_command("simulate")) {
    WARN("SKIPPED: stereomachine has no simulate (built without SystemC)");
    return;
  }
  const fs::path dir = scratch("boards");
  Runner r(dir / "cases", "board files");
  for (const fs::path& board : yaml_files(SM_CONFIGS)) {
    const std::string stem = board.stem().string();
    r.require_ok(simulate_args(board, ""));
    run_mutants(r, dir, stem, read_text(board), kPerBoardFile, simulate_args);
  }
  CHECK(r.cases() >= scaled(300));
  report(r, dir);
}

TEST_CASE("mutated rig files: lut exits 0 or 2 and writes nothing on 2", "[fuzz][sw]") {
  const fs::path dir = scratch("rigs");
  Runner r(dir / "cases", "rig files");
  auto lut_args = [](const fs::path& rig, const std::string&) {
    return std::vector<std::string>{"lut", "--rig", rig.string(), "-d", "4", "-o", "out"};
  };
  for (const fs::path& rig : yaml_files(fs::path(SM_CONFIGS) / "rigs")) {
    const std::string stem = rig.stem().string();
    const std::string small = shrink_rig(read_text(rig), kRigShrink);
    write_text(dir / (stem + ".yaml"), small);
    r.require_ok(lut_args(dir / (stem + ".yaml"), ""));
    run_mutants(r, dir, stem, small, kPerRigFile, lut_args);
  }
  CHECK(r.cases() >= scaled(150));
  report(r, dir);
}

TEST_CASE("the mutants of a board file cover every kind of mutation", "[fuzz][sw]") {
  const std::vector<Mutant> all = mutants(read_text(fs::path(SM_CONFIGS) / "default.yaml"));
  auto has = [&](const std::string& what) {
    return std::any_of(all.begin(), all.end(), [&](const Mutant& m) { return m.what == what; });
  };
  CHECK(has("cameras.width = .nan"));
  CHECK(has("cameras.width = ~"));
  CHECK(has("pipeline.window = ''"));
  CHECK(has("delete board.clock_mhz"));
  CHECK(has("duplicate cameras.width"));
  CHECK(has("mistype fifo_depth as fifod_epth"));
  CHECK(has("slots[2].lanes = 0"));
  CHECK(has("slots[2].disparities[0] = -1"));
  CHECK(has("crossbar.routes[0].to = front.nosuchport"));
  CHECK(has("delete slots[3]"));
  CHECK(has("duplicate slots[2].lanes"));
  const auto dup = std::find_if(
      all.begin(), all.end(), [](const Mutant& m) { return m.what == "duplicate cameras.width"; });
  REQUIRE(dup != all.end());
  CHECK(dup->expect == Expect::kTwo);
  CHECK(dup->text.find("  width: 384\n  width: 384\n") != std::string::npos);
}
