// SPDX-License-Identifier: MIT
// Regression guard for bad option values: every numeric option that a command's --help lists gets
// empty, NaN, infinite, negative, zero, huge and wrong-type values on a valid, fast command line
// of that command; `simulate --set` gets the same for every field of a board file. Each case must
// end with exit 0 or 2, write nothing on 2, and never print an internal error, an OpenCV warning
// or a sanitizer report (fuzz.hpp). A command without a base command line here fails the test, so
// a new command or option is covered as soon as it exists.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include <catch2/catch.hpp>

#include "fuzz.hpp"
#include "yaml_mutants.hpp"

namespace fs = std::filesystem;
using namespace sm::fuzz;

namespace {

/// Values no numeric option accepts: refused with exit 2 and an error naming the option.
const std::vector<std::string> kAlwaysBad{"", "nan", "inf", "-inf", "abc"};
/// Values an option may accept or refuse, depending on its range (refused when its --help gives a
/// range they are outside of).
const std::vector<std::string> kMaybeBad{"0", "-1", "0.5", "4294967297", "1e300", "-1e300"};

/// Values of a board field given with `--set`: the same, in YAML's spelling as well.
const std::vector<std::string> kSetAlwaysBad{"", "''", "~", ".nan", "nan", ".inf", "-.inf", "abc"};
const std::vector<std::string> kSetMaybeBad{"0", "-1", "0.5", "4294967297", "1e300"};

/// The inputs the base command lines read: two 64x48 textured images 2 px apart, two 128x96 ones
/// (detect draws a colour bar of at least 100 px) and the 3-camera line rig shrunk to 80x60
/// (generated here; nothing of the project's data is copied).
struct Inputs {
  fs::path dir, a, b, wide_a, wide_b, rig;
};

Inputs make_inputs() {
  Inputs in;
  in.dir = scratch("inputs");
  in.a = in.dir / "a.png";
  in.b = in.dir / "b.png";
  in.rig = in.dir / "line3.yaml";
  write_texture(in.a, 64, 48, 0, 1);
  write_texture(in.b, 64, 48, 2, 1);
  in.wide_a = in.dir / "wide_a.png";
  in.wide_b = in.dir / "wide_b.png";
  write_texture(in.wide_a, 128, 96, 0, 2);
  write_texture(in.wide_b, 128, 96, 2, 2);
  write_text(in.rig, shrink_rig(read_text(fs::path(SM_CONFIGS) / "rigs" / "line3.yaml"), 8));
  return in;
}

/// A valid command line of every command (by its path, e.g. "calibrate homography") that finishes
/// in well under a second; the option under test is appended after the base options it
/// replaces are removed. "PATH WORD:" is the base of the options whose help starts with
/// "WORD:" (detect's scene options act on the built-in scene only).
std::map<std::string, std::vector<std::string>> bases(const Inputs& in) {
  const std::string a = in.a.string(), b = in.b.string();
  const std::string board = fs::path(SM_CONFIGS) / "default.yaml";
  const std::string chess = fs::path(SM_OPENCV_DATA);
  return {
      {"run",
       {"run", a, b, "--baseline", "1,0", "--disparities", "8", "--window", "5", "-o", "out"}},
      {"render", {"render", "--width", "64", "--height", "48", "-o", "out"}},
      {"lut", {"lut", "--rig", in.rig.string(), "--disparities", "4", "-o", "out"}},
      {"detect",
       {"detect", in.wide_a.string(), in.wide_b.string(), "--baseline", "1,0", "--focal-px", "60",
        "--disparities", "8", "--below", "2", "--window", "5", "-o", "out"}},
      {"detect scene:",
       {"detect", "--scene", "highway", "--supersample", "1", "--disparities", "16", "--below", "4",
        "--window", "5", "-o", "out"}},
      {"calibrate homography",
       {"calibrate", "homography", a, b, "-p", "0,0:2,0", "-p", "60,0:62,0", "-p", "0,40:2,40",
        "-p", "60,40:62,40", "--region", "8,8,56,40", "-o", "out/h.yaml"}},
      {"calibrate chessboard",
       {"calibrate", "chessboard", chess + "/left01.jpg", chess + "/right01.jpg",
        chess + "/left02.jpg", chess + "/right02.jpg", chess + "/left03.jpg",
        chess + "/right03.jpg", "--cameras", "2", "--board", "9x6", "-o", "out/rig.yaml"}},
      {"simulate",
       {"simulate", "--board", board, "--frames", "2", "--set", "cameras.width=64", "--set",
        "cameras.height=48", "--no-progress", "-o", "out"}},
      {"sweep",
       {"sweep", "--board", board, "--frames", "2", "--set", "cameras.width=64", "--set",
        "cameras.height=48", "-o", "out"}},
  };
}

/// Every command path with options of its own (sub-commands of sub-commands included).
std::vector<std::vector<std::string>> command_paths(const std::vector<std::string>& prefix = {}) {
  std::vector<std::vector<std::string>> out;
  for (const std::string& s : subcommands(prefix)) {
    std::vector<std::string> p = prefix;
    p.push_back(s);
    const auto below = command_paths(p);
    if (below.empty()) out.push_back(p);
    out.insert(out.end(), below.begin(), below.end());
  }
  return out;
}

std::string joined(const std::vector<std::string>& path) {
  std::string s;
  for (const std::string& p : path) s += (s.empty() ? "" : " ") + p;
  return s;
}

/// `base` without option `name` and its value (its long form; the base lines use long forms).
std::vector<std::string> without(std::vector<std::string> base, const std::string& name) {
  for (std::size_t i = 0; i < base.size(); ++i) {
    if (base[i] == name && i + 1 < base.size()) {
      base.erase(base.begin() + static_cast<std::ptrdiff_t>(i),
                 base.begin() + static_cast<std::ptrdiff_t>(i + 2));
      --i;
    }
  }
  return base;
}

/// Whether `v` is outside what option `o` documents: its range (`INT:[1, 256]`), or, for an
/// integer option, a fraction, a negative UINT or beyond every integer type.
bool outside(const HelpOption& o, const std::string& v) {
  const double x = std::strtod(v.c_str(), nullptr);
  const bool integer = o.type == "INT" || o.type == "UINT";
  if (o.lo && o.hi && (x < *o.lo || x > *o.hi)) return true;
  if (integer && (x != std::floor(x) || std::fabs(x) >= 9.3e18)) return true;
  return o.type == "UINT" && x < 0;
}

bool exists(const std::string& path) {
  const auto all = command_paths();
  return std::any_of(all.begin(), all.end(), [&](const auto& p) { return joined(p) == path; });
}

/// Every bad value of every numeric option of the command at `path`.
void fuzz_options(const std::string& path) {
  if (!exists(path)) {
    WARN("SKIPPED: stereomachine has no " << path);
    return;
  }
  const Inputs in = make_inputs();
  const auto all = bases(in);
  REQUIRE(all.count(path) == 1);
  Runner r(in.dir / "cases", path);
  for (const auto& [name, args] : all) {
    if (name == path || name.rfind(path + " ", 0) == 0) r.require_ok(args);
  }
  std::istringstream ps(path);
  std::vector<std::string> words;
  for (std::string w; ps >> w;) words.push_back(w);
  int numeric_options = 0;
  std::vector<Case> cases;
  for (const HelpOption& o : options(words)) {
    if (!numeric(o.type)) continue;
    ++numeric_options;
    const std::string field = o.name.substr(o.name.find_first_not_of('-'));
    const std::string scope = o.help.substr(0, o.help.find(':') + 1);  // "scene:" or ""
    const auto scoped = all.find(path + " " + scope);
    const std::vector<std::string>& base =
        scope.empty() || scoped == all.end() ? all.at(path) : scoped->second;
    for (const auto* values : {&kAlwaysBad, &kMaybeBad}) {
      for (const std::string& v : *values) {
        std::vector<std::string> args = without(base, o.name);
        args.insert(args.end(), {o.name, v});
        const bool bad = values == &kAlwaysBad || outside(o, v);
        cases.push_back(Case{args, bad ? Expect::kTwo : Expect::kZeroOrTwo,
                             path + " " + o.name + " '" + v + "'", bad ? field : ""});
      }
    }
  }
  CHECK(numeric_options > 0);
  for (const Case& c : sample(cases, scaled(cases.size()), 1)) r.run(c);
  report(r, in.dir);
}

}  // namespace

TEST_CASE("every command has a base command line for the option guard", "[fuzz][sw]") {
  const Inputs in = make_inputs();
  const auto all = bases(in);
  for (const auto& p : command_paths()) {
    INFO("stereomachine " << joined(p)
                          << " is new: give it a base command line in "
                             "tests/fuzz/test_fuzz_options.cpp");
    CHECK(all.count(joined(p)) == 1);
  }
  fs::remove_all(in.dir);
}

TEST_CASE("bad option values: run", "[fuzz][sw]") { fuzz_options("run"); }
TEST_CASE("bad option values: render", "[fuzz][sw]") { fuzz_options("render"); }
TEST_CASE("bad option values: lut", "[fuzz][sw]") { fuzz_options("lut"); }
TEST_CASE("bad option values: detect", "[fuzz][sw]") { fuzz_options("detect"); }
TEST_CASE("bad option values: calibrate homography", "[fuzz][sw]") {
  fuzz_options("calibrate homography");
}
TEST_CASE("bad option values: calibrate chessboard", "[fuzz][sw]") {
  if (!fs::exists(fs::path(SM_OPENCV_DATA) / "left01.jpg")) {
    WARN("SKIPPED: no opencv-doc chessboard images in " SM_OPENCV_DATA);
    return;
  }
  fuzz_options("calibrate chessboard");
}
TEST_CASE("bad option values: simulate", "[fuzz][sc]") { fuzz_options("simulate"); }
TEST_CASE("bad option values: sweep", "[fuzz][sc]") { fuzz_options("sweep"); }

namespace {

/// `base` without its `--set KEY=...` for keys that `key` overlaps.
std::vector<std::string> without_set(std::vector<std::string> base, const std::string& key) {
  for (std::size_t i = 0; i + 1 < base.size(); ++i) {
    if (base[i] == "--set" && base[i + 1].compare(0, key.size() + 1, key + "=") == 0) {
      base.erase(base.begin() + static_cast<std::ptrdiff_t>(i),
                 base.begin() + static_cast<std::ptrdiff_t>(i + 2));
      --i;
    }
  }
  return base;
}

/// The `--set` keys of every scalar field of a board file: `section.field`, and
/// `slots.<slot name>.field` for a slot's fields.
std::vector<Field> set_keys(const std::string& board_text) {
  const std::vector<Field> all = fields(board_text);
  std::map<std::string, std::string> slot_names;  // "slots[2]" -> "gc0"
  for (const Field& f : all) {
    if (f.path.rfind("slots[", 0) == 0 && f.key == "name") {
      slot_names[f.path.substr(0, f.path.find(']') + 1)] = f.value;
    }
  }
  std::vector<Field> out;
  for (Field f : all) {
    if (f.path.rfind("slots[", 0) == 0) {
      const std::string slot = f.path.substr(0, f.path.find(']') + 1);
      if (f.key == "name" || !slot_names.count(slot)) continue;  // a slot's name is its address
      f.path = "slots." + slot_names[slot] + "." + f.key;
    }
    if (f.path.find('[') == std::string::npos && f.path.find('.') != std::string::npos) {
      out.push_back(f);
    }
  }
  return out;
}

/// Every bad value of every field of the default board given to `command` with --set.
void fuzz_sets(const std::string& command, std::size_t count) {
  if (!exists(command)) {
    WARN("SKIPPED: stereomachine has no " << command);
    return;
  }
  const Inputs in = make_inputs();
  const std::vector<std::string> base = bases(in).at(command);
  Runner r(in.dir / "cases", command + " --set");
  const std::vector<Field> keys = set_keys(read_text(fs::path(SM_CONFIGS) / "default.yaml"));
  CHECK(keys.size() >= 15);
  std::vector<Case> cases;
  for (const Field& f : keys) {
    for (const auto* values : {&kSetAlwaysBad, &kSetMaybeBad}) {
      for (const std::string& v : *values) {
        std::vector<std::string> args = without_set(base, f.path);
        if (f.path == "board.frames") args = without(args, "--frames");
        args.insert(args.end(), {"--set", f.path + "=" + v});
        const bool bad = values == &kSetAlwaysBad && f.key != "name";
        cases.push_back(Case{args, bad ? Expect::kTwo : Expect::kZeroOrTwo,
                             command + " --set " + f.path + "='" + v + "'", bad ? f.key : ""});
      }
    }
  }
  const auto salt = static_cast<std::uint32_t>(command.size());
  for (const Case& c : sample(cases, scaled(count), salt)) r.run(c);
  report(r, in.dir);
}

}  // namespace

// A seeded sample of the about 450 cases each (every field of the default board, 13 values).
TEST_CASE("bad --set values: simulate", "[fuzz][sc]") { fuzz_sets("simulate", 200); }
TEST_CASE("bad --set values: sweep", "[fuzz][sc]") { fuzz_sets("sweep", 80); }
