// SPDX-License-Identifier: MIT
// The SystemC engine gives the same cycles, activity and data as the plain clock loop.
#include <unistd.h>

#include <catch2/catch.hpp>

#include "board_text.hpp"
#include "sim_helpers.hpp"
#include "sm/board/sc_engine.hpp"

using namespace sm::board;

TEST_CASE("SystemC engine = plain loop, cycle for cycle", "[sc][engine]") {
  const std::string text = test::chains_board(2, "disparity", 40, 24, 16, 4);
  auto a = test::make_sim(text);
  auto b = test::make_sim(text);
  const Report ra = a.sim->run_direct();
  const Report rb = run_systemc(*b.sim, {});
  INFO(ra.to_table() << rb.to_table());
  CHECK(rb.bit_exact);
  CHECK(ra.cycles == rb.cycles);
  CHECK(ra.cycles_per_frame == rb.cycles_per_frame);
  REQUIRE(ra.modules.size() == rb.modules.size());
  for (std::size_t i = 0; i < ra.modules.size(); ++i) {
    CHECK(ra.modules[i].act.busy == rb.modules[i].act.busy);
    CHECK(ra.modules[i].act.stall == rb.modules[i].act.stall);
  }
  for (std::size_t i = 0; i < ra.fifos.size(); ++i) CHECK(ra.fifos[i].high_water == rb.fifos[i].high_water);
}

// ---------------------------------------------------------------- the CLI commands
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

/// One log per test process: CTest runs the cases in parallel.
std::string cli_log_path() {
  return std::string(SM_TEST_TMP) + "/cli_" + std::to_string(::getpid()) + ".log";
}

int run_cli(const std::string& args) {
  const std::string cmd = std::string(SM_CLI) + " " + args + " > " + cli_log_path() + " 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string cli_log() {
  std::ifstream f(cli_log_path());
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string write_board(const std::string& name, const std::string& text) {
  fs::create_directories(SM_TEST_TMP);
  const std::string p = std::string(SM_TEST_TMP) + "/" + name;
  std::ofstream(p) << text;
  return p;
}

}  // namespace

TEST_CASE("simulate: table, JSON, PNGs, bit-exact, trace", "[sc][cli]") {
  const std::string board = write_board("cli_small.yaml", test::small_board());
  const std::string out = std::string(SM_TEST_TMP) + "/cli_sim";
  fs::remove_all(out);
  REQUIRE(run_cli("simulate --board " + board + " -o " + out + " --trace " + out + "/w.fst --no-progress") == 0);
  const std::string log = cli_log();
  INFO(log);
  CHECK(log.find("bit-exact: yes") != std::string::npos);
  CHECK(log.find("bottleneck: ssad0") != std::string::npos);
  CHECK(fs::exists(out + "/sim_disparity16.png"));
  CHECK(fs::exists(out + "/sim_disparity_color.png"));
  CHECK((fs::exists(out + "/w.vcd") || fs::exists(out + "/w.fst")));
  std::ifstream f(out + "/sim_report.json");
  const auto j = nlohmann::json::parse(f);
  CHECK(j["bit_exact"].get<bool>());
  CHECK(j["cycles_per_frame"].get<double>() == Approx(4352));
  CHECK(j["modules"].size() == 7);
}

TEST_CASE("simulate: a bad board file exits 2 and writes nothing", "[sc][cli]") {
  std::string t = test::small_board();
  t.replace(t.find("module: sad}"), 12, "module: sadd}");
  const std::string board = write_board("cli_bad.yaml", t);
  const std::string out = std::string(SM_TEST_TMP) + "/cli_bad";
  fs::remove_all(out);
  CHECK(run_cli("simulate --board " + board + " -o " + out) == 2);
  CHECK(cli_log().find("error: slots.sad0.module = 'sadd' is not a known module") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  CHECK(run_cli("simulate --board /nonexistent.yaml -o " + out) == 2);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("simulate: the watchdog ends a stuck run naming FIFO and module", "[sc][cli]") {
  std::string t = test::small_board();
  t.replace(t.find("{name: link, module: dsp_link}"), 30, "{name: link, module: dsp_link, stall_after: 50}");
  t.replace(t.find("frames: 2}"), 10, "frames: 2, watchdog_cycles: 10000}");
  const std::string board = write_board("cli_stuck.yaml", t);
  CHECK(run_cli("simulate --board " + board + " -o " SM_TEST_TMP "/cli_stuck") == 1);
  const std::string log = cli_log();
  INFO(log);
  CHECK(log.find("FIFO 'mf0.out->link.in' is full") != std::string::npos);
  CHECK(log.find("module 'link'") != std::string::npos);
}

TEST_CASE("sweep: a grid over the chain count, table and plot", "[sc][cli]") {
  const std::string board = write_board("cli_chains.yaml", test::chains_board(1, "disparity"));
  const std::string out = std::string(SM_TEST_TMP) + "/cli_sweep";
  fs::remove_all(out);
  REQUIRE(run_cli("sweep --board " + board + " --set matching.chains=1,2 -o " + out) == 0);
  INFO(cli_log());
  CHECK(fs::exists(out + "/sweep.png"));
  std::ifstream f(out + "/sweep.json");
  const auto j = nlohmann::json::parse(f);
  REQUIRE(j["points"].size() == 2);
  const double f1 = j["points"][0]["fps"].get<double>(), f2 = j["points"][1]["fps"].get<double>();
  CHECK(f2 >= 1.8 * f1);
  CHECK(j["points"][1]["bit_exact"].get<bool>());
}
