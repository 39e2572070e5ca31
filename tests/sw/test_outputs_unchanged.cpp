// SPDX-License-Identifier: MIT
// Outputs that a change must not alter: `simulate` on every shipped board and `run` on the built-in
// scene and on Tsukuba (five views), compared with outputs recorded in tests/data/outputs_baseline.json
// (the pixels of every PNG as a 64-bit FNV-1a hash, and every figure of the JSON report except
// timings and paths). A change that is meant to alter them re-records the file:
//   SM_RECORD_OUTPUTS=1 build/tests/test_sw "[outputs]"
// and the commit says why the outputs changed.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../common/data.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kBaseline = fs::path(SM_TESTS_DIR) / "data" / "outputs_baseline.json";

/// FNV-1a over the decoded pixels, their size and type: independent of the PNG encoder's bytes.
std::string pixel_hash(const fs::path& png) {
  const cv::Mat m = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
  REQUIRE_FALSE(m.empty());
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](const unsigned char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  };
  const int head[3] = {m.cols, m.rows, m.type()};
  mix(reinterpret_cast<const unsigned char*>(head), sizeof head);
  for (int y = 0; y < m.rows; ++y) mix(m.ptr(y), m.cols * m.elemSize());
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

/// The report without what changes from run to run (wall time, speed, paths) and without how the
/// golden model ran (`execution`: table form and threads, which must not change a figure).
json stable_figures(json j) {
  for (const char* k : {"outputs", "simulation", "timings_ms", "golden_mpds_per_s", "source",
                        "ground_truth", "execution"}) {
    j.erase(k);
  }
  if (j.contains("inputs")) {
    for (auto& in : j["inputs"]) in.erase("file");
  }
  return j;
}

/// Runs one command into a fresh directory and returns {report figures, hash of every PNG}.
json outputs_of(const std::string& args, const std::string& report, const std::string& tag) {
  const fs::path dir = sm::test::fresh_dir("sm_outputs_" + tag + "_");
  const sm::test::CliResult r = sm::test::run_cli(args + " -o " + dir.string());
  INFO(args << "\n" << r.output);
  REQUIRE(r.code == 0);
  std::ifstream is(dir / report);
  json out{{"report", stable_figures(json::parse(is))}, {"png", json::object()}};
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".png") {
      out["png"][e.path().filename().string()] = pixel_hash(e.path());
    }
  }
  fs::remove_all(dir);
  return out;
}

/// Whether this build has the simulate command (`simulate --help` exits 0 in any build: CLI11
/// answers --help before it checks the sub-command, so ask the top-level help instead).
bool have_simulate() {
  return sm::test::run_cli("--help").output.find("\n  simulate ") != std::string::npos;
}

/// Compares `now` with the recorded case `name` (or records it with SM_RECORD_OUTPUTS).
void check_case(const std::string& name, const json& now) {
  json base = json::object();
  if (fs::exists(kBaseline)) {
    std::ifstream is(kBaseline);
    base = json::parse(is);
  }
  if (std::getenv("SM_RECORD_OUTPUTS") != nullptr) {
    base[name] = now;
    std::ofstream(kBaseline) << base.dump(1) << "\n";
    WARN("recorded " << name << " in " << kBaseline.string());
    return;
  }
  REQUIRE(base.contains(name));
  INFO("case " << name << " differs from " << kBaseline.string()
               << "\nrecorded: " << base[name].dump() << "\nnow:      " << now.dump());
  CHECK(base[name] == now);
}

}  // namespace

TEST_CASE("simulate on every shipped board: outputs as recorded", "[outputs][cli]") {
  if (!have_simulate()) {
    WARN("SKIPPED: this build has no simulate command (SM_BUILD_SYSTEMC=OFF)");
    return;
  }
  for (const char* board : {"cmu1996", "default", "scaled", "scaled_stripes"}) {
    const std::string args = "simulate --no-progress --engine direct --board " +
                             (fs::path(SM_CONFIGS) / (std::string(board) + ".yaml")).string();
    check_case(std::string("simulate ") + board, outputs_of(args, "sim_report.json", board));
  }
}

TEST_CASE("run on the built-in scene and on Tsukuba: outputs as recorded", "[outputs][cli]") {
  check_case("run built-in", outputs_of("run", "run_report.json", "builtin"));
  const fs::path t = fs::path(sm::test::shared_data()) / "tsukuba";
  if (!fs::exists(t / "scene1.row3.col3.ppm")) {
    WARN("SKIPPED: Tsukuba not found under " << t.string() << " (set SM_SHARED_DATA)");
    return;
  }
  auto view = [&t](int c) {
    return (t / ("scene1.row3.col" + std::to_string(c) + ".ppm")).string();
  };
  const std::string args = "run " + view(3) + " " + view(4) + " " + view(5) + " " + view(2) + " " +
                           view(1) + " -b 1,0 -b 2,0 -b -1,0 -b -2,0 -d 16 --ground-truth " +
                           (t / "truedisp.row3.col3.pgm").string() + " --gt-scale 16";
  check_case("run tsukuba", outputs_of(args, "run_report.json", "tsukuba"));
}
