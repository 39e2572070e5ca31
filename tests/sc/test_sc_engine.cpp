// SPDX-License-Identifier: MIT
// The SystemC engine gives the same cycles, activity and data as the plain clock loop.
#include <unistd.h>

#include <functional>

#include <catch2/catch.hpp>

#include "board_text.hpp"
#include "sim_helpers.hpp"
#include "sm/board/sc_engine.hpp"

using namespace sm::board;

namespace {

/// Runs the same board on the plain loop and on `so` (one SystemC run per process: each
/// TEST_CASE is its own process under CTest) and checks cycles, activity and high-water marks.
void check_same_as_direct(const ScOptions& so, const std::string& split) {
  std::string four = test::small_board(40, 24, 16, 4);  // frames: 4, the schedule's 3 and one
  four.replace(four.find("frames: 2"), 9, "frames: 4");
  const std::string text =
      split == "schedule"
          ? four +
                "schedule:\n  - {region: [3, 2, 30, 17], planes: [2, 11], row_offset16: 24}\n"
                "  - {}\n  - {region: [0, 5, 1, 1], planes: [15, 1]}\n"
          : test::chains_board(2, split, 40, 24, 16, 4);
  auto a = test::make_sim(text);
  auto b = test::make_sim(text);
  const Report ra = a.sim->run_direct();
  const Report rb = run_systemc(*b.sim, so);
  INFO(ra.to_table() << rb.to_table());
  CHECK(rb.bit_exact);
  CHECK(ra.cycles == rb.cycles);
  CHECK(ra.cycles_per_frame == rb.cycles_per_frame);
  CHECK(ra.latency_cycles == rb.latency_cycles);
  REQUIRE(ra.modules.size() == rb.modules.size());
  for (std::size_t i = 0; i < ra.modules.size(); ++i) {
    CHECK(ra.modules[i].act.busy == rb.modules[i].act.busy);
    CHECK(ra.modules[i].act.stall == rb.modules[i].act.stall);
    CHECK(ra.modules[i].act.idle == rb.modules[i].act.idle);
  }
  REQUIRE(ra.fifos.size() == rb.fifos.size());
  for (std::size_t i = 0; i < ra.fifos.size(); ++i) {
    CHECK(ra.fifos[i].high_water == rb.fifos[i].high_water);
    CHECK(ra.fifos[i].full_cycles == rb.fifos[i].full_cycles);
  }
}

}  // namespace

TEST_CASE("SystemC engine, an SC_METHOD per module = plain loop, cycle for cycle", "[sc][engine]") {
  check_same_as_direct({}, "disparity");
}

TEST_CASE("SystemC fused engine, quantum 1 = plain loop", "[sc][engine]") {
  ScOptions so;
  so.fused = true;
  check_same_as_direct(so, "stripe");
}

TEST_CASE("SystemC fused engine, quantum 97 = plain loop (stops on the exact cycle)",
          "[sc][engine]") {
  ScOptions so;
  so.fused = true;
  so.quantum = 97;  // no divisor of any frame or run length here
  check_same_as_direct(so, "disparity");
}

TEST_CASE("SystemC fused engine with a per-frame schedule = plain loop", "[sc][engine]") {
  ScOptions so;
  so.fused = true;
  so.quantum = 97;
  check_same_as_direct(so, "schedule");
}

TEST_CASE("SystemC engine: a bad quantum is rejected", "[sc][engine]") {
  auto a = test::make_sim(test::small_board());
  ScOptions so;
  so.quantum = 4;  // per-module engine
  CHECK_THROWS_WITH(run_systemc(*a.sim, so),
                    Catch::Contains("--quantum = 4 needs the fused engine"));
  so.fused = true;
  so.quantum = 0;
  CHECK_THROWS_WITH(run_systemc(*a.sim, so), Catch::Contains("--quantum = 0 is not in 1.."));
}

namespace {

/// The watchdog's message on a board whose host stops reading, watchdog_cycles 5000.
std::string watchdog_message(const std::function<void(BoardSim&)>& run) {
  auto a = test::make_sim(test::stuck_board(100, 5000));
  try {
    run(*a.sim);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no watchdog";
}

/// The engine fires on the same cycle as the plain loop, after exactly 5000 idle cycles.
void check_watchdog(const ScOptions& so) {
  const std::string direct = watchdog_message([](BoardSim& s) { s.run_direct(); });
  const std::string sc = watchdog_message([&](BoardSim& s) { run_systemc(s, so); });
  INFO(direct << "\n" << sc);
  CHECK(direct.find("no beat moved for 5000 cycles (at cycle ") != std::string::npos);
  CHECK(sc == direct);
}

}  // namespace

TEST_CASE("SystemC engine: the watchdog fires on the plain loop's cycle", "[sc][engine]") {
  check_watchdog(ScOptions{});
}

TEST_CASE("SystemC fused engine, quantum 256: the watchdog fires on the exact cycle",
          "[sc][engine]") {
  ScOptions so;
  so.fused = true;
  so.quantum = 256;
  check_watchdog(so);
}

// ---------------------------------------------------------------- waveforms (FST)
#include "fstapi.h"

namespace {

/// Every value change of an FST file: per signal (handle - 1), (time, value string) in order.
struct FstDump {
  std::vector<std::string> names;
  std::vector<std::vector<std::pair<std::uint64_t, std::string>>> changes;
  std::uint64_t end_time = 0;
  int timescale = 0;
};

FstDump read_fst(const std::string& path) {
  FstDump d;
  void* ctx = fstReaderOpen(path.c_str());
  REQUIRE(ctx != nullptr);
  d.end_time = fstReaderGetEndTime(ctx);
  d.timescale = fstReaderGetTimescale(ctx);
  while (const fstHier* h = fstReaderIterateHier(ctx)) {
    if (h->htyp == FST_HT_VAR) d.names.push_back(h->u.var.name);
  }
  d.changes.resize(d.names.size());
  fstReaderSetFacProcessMaskAll(ctx);
  fstReaderIterBlocks(
      ctx,
      [](void* user, std::uint64_t t, fstHandle h, const unsigned char* v) {
        auto* dd = static_cast<FstDump*>(user);
        dd->changes.at(h - 1).push_back({t, reinterpret_cast<const char*>(v)});
      },
      &d, nullptr);
  fstReaderClose(ctx);
  return d;
}

/// Cycles (of period_ps) during which the signal held `value`, up to the end time.
std::uint64_t cycles_at(const FstDump& d, std::size_t sig, const std::string& value,
                        std::uint64_t period_ps) {
  const auto& c = d.changes.at(sig);
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::uint64_t t1 = i + 1 < c.size() ? c[i + 1].first : d.end_time + period_ps;
    if (c[i].second == value) n += (t1 - c[i].first) / period_ps;
  }
  return n;
}

std::size_t index_of(const FstDump& d, const std::string& name) {
  for (std::size_t i = 0; i < d.names.size(); ++i) {
    if (d.names[i] == name) return i;
  }
  FAIL("no signal " << name);
  return 0;
}

/// The value of signal `sig` at time t (the last change at or before t).
std::string value_at(const FstDump& d, std::size_t sig, std::uint64_t t) {
  std::string v;
  for (const auto& c : d.changes.at(sig)) {
    if (c.first > t) break;
    v = c.second;
  }
  return v;
}

}  // namespace

TEST_CASE("FST waveforms: cycle c shows that cycle's level, strobes and state", "[sc][trace]") {
  const std::string path =
      std::string(SM_TEST_TMP) + "/wave_exact_" + std::to_string(::getpid()) + ".fst";
  std::filesystem::create_directories(SM_TEST_TMP);
  auto a = test::make_sim(test::small_board());
  BoardSim& sim = *a.sim;
  const BeatBuffer& fifo = *sim.buffers().at(2);  // gc0.out -> sad0.in: fills and stalls
  const Unit& unit = *sim.units().at(2);          // gc0
  std::vector<unsigned> level;                    // during cycle c
  std::vector<int> push, state;
  {
    sim.start_trace(path);
    std::uint64_t pushes = 0;
    for (;;) {
      level.push_back(fifo.level());
      sim.kernel().step();
      push.push_back(fifo.pushes() != pushes);
      pushes = fifo.pushes();
      state.push_back(unit.state_ref());
      if (sim.after_edge()) break;
    }
    sim.stop_trace();
  }
  const FstDump d = read_fst(path);
  const std::uint64_t period = 10000;
  const std::string n = WaveTrace::signal_name(fifo.name());
  const std::size_t sl = index_of(d, n + "_level"), sp = index_of(d, n + "_push"),
                    ss = index_of(d, unit.name() + "_state");
  REQUIRE(level.size() == sim.kernel().now());
  bool full_seen = false;
  for (std::size_t c = 0; c < level.size(); ++c) {
    INFO("cycle " << c);
    REQUIRE(std::stoul(value_at(d, sl, c * period), nullptr, 2) == level[c]);
    REQUIRE(std::stoi(value_at(d, sp, c * period), nullptr, 2) == push[c]);
    REQUIRE(std::stoi(value_at(d, ss, c * period), nullptr, 2) == state[c]);
    full_seen = full_seen || level[c] == fifo.capacity();
  }
  CHECK(full_seen);  // the trace covers a stall, not only a flowing FIFO
  std::filesystem::remove(path);
}

TEST_CASE("FST waveforms hold every cycle: strobes and states add up to the counters",
          "[sc][trace]") {
  const std::string path =
      std::string(SM_TEST_TMP) + "/wave_" + std::to_string(::getpid()) + ".fst";
  std::filesystem::create_directories(SM_TEST_TMP);
  auto a = test::make_sim(test::small_board());
  ScOptions so;
  so.fused = true;
  so.quantum = 64;  // the trace is sampled by the board, not by SystemC time
  so.trace = path;
  const Report r = run_systemc(*a.sim, so);
  REQUIRE(r.bit_exact);
  const FstDump d = read_fst(path);
  const std::uint64_t period = 10000;  // 100 MHz in ps
  CHECK(d.timescale == -12);
  CHECK(d.end_time == (r.cycles - 1) * period);
  CHECK(d.names.size() == 3 * a.sim->buffers().size() + a.sim->units().size() + 1);
  for (const auto& b : a.sim->buffers()) {
    const std::string n = WaveTrace::signal_name(b->name());
    INFO(n);
    CHECK(cycles_at(d, index_of(d, n + "_push"), "1", period) == b->pushes());
    CHECK(cycles_at(d, index_of(d, n + "_pop"), "1", period) == b->pops());
    // the level never exceeds the high-water mark and reaches it
    unsigned hi = 0;
    for (const auto& c : d.changes[index_of(d, n + "_level")])
      hi = std::max(hi, unsigned(std::stoul(c.second, nullptr, 2)));
    CHECK(hi == b->high_water());
  }
  for (const auto& u : a.sim->units()) {
    INFO(u->name());
    const std::size_t s = index_of(d, u->name() + "_state");
    CHECK(cycles_at(d, s, "01", period) == u->activity().busy);
    CHECK(cycles_at(d, s, "10", period) == u->activity().stall);
    CHECK(cycles_at(d, s, "00", period) == u->activity().idle);
  }
  const auto& fd = d.changes[index_of(d, "frames_done")];
  CHECK(std::stoul(fd.back().second, nullptr, 2) == 2u);
  std::filesystem::remove(path);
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

/// An output directory for one test, removed first.
std::string fresh_dir(const std::string& name) {
  const std::string out = std::string(SM_TEST_TMP) + "/" + name;
  fs::remove_all(out);
  return out;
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
  REQUIRE(run_cli("simulate --board " + board + " -o " + out + " --trace " + out +
                  "/w.fst --no-progress") == 0);
  const std::string log = cli_log();
  INFO(log);
  CHECK(log.find("bit-exact: yes") != std::string::npos);
  CHECK(log.find("bottleneck: ssad0") != std::string::npos);
  CHECK(fs::exists(out + "/sim_disparity16.png"));
  CHECK(fs::exists(out + "/sim_disparity_color.png"));
  CHECK(fs::exists(out + "/w.fst"));
  std::ifstream f(out + "/sim_report.json");
  const auto j = nlohmann::json::parse(f);
  CHECK(j["bit_exact"].get<bool>());
  // SSAD slots per frame: (W H + r (W + H)) G for 40 x 24, window 5, 16 disparities, 4 lanes
  CHECK(j["cycles_per_frame"].get<double>() == Approx((40 * 24 + 2 * (40 + 24)) * 4));
  CHECK(j["modules"].size() == 7);
  CHECK(j["outputs"]["trace"].get<std::string>() == out + "/w.fst");
  CHECK_FALSE(fs::exists(out + "/w.fst.part"));
  CHECK_FALSE(fs::exists(out + "/.w.fst.part"));  // the temporary, renamed
  CHECK(j["engine"].get<std::string>() == "systemc-fused (quantum 256)");
}

TEST_CASE("simulate: a bad board file exits 2 and writes nothing", "[sc][cli]") {
  std::string t = test::small_board();
  t.replace(t.find("module: sad}"), 12, "module: sadd}");
  const std::string board = write_board("cli_bad.yaml", t);
  const std::string out = std::string(SM_TEST_TMP) + "/cli_bad";
  fs::remove_all(out);
  CHECK(run_cli("simulate --board " + board + " -o " + out) == 2);
  CHECK(cli_log().find("error: slots.sad0.module = 'sadd' is not a known module") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(out));
  CHECK(run_cli("simulate --board /nonexistent.yaml -o " + out) == 2);
  CHECK_FALSE(fs::exists(out));
  const std::string good = write_board("cli_good.yaml", test::small_board());
  CHECK(run_cli("simulate --board " + good + " -o " + out + " --trace " + out + "/w.vcd") == 2);
  CHECK(cli_log().find("--trace = '" + out + "/w.vcd' must end in .fst") != std::string::npos);
  CHECK(run_cli("simulate --board " + good + " -o " + out + " --engine systemc --quantum 8") == 2);
  CHECK(cli_log().find("--quantum = 8 applies to --engine systemc-fused only") !=
        std::string::npos);
  CHECK(run_cli("simulate --board " + good + " -o " + out + " --quantum 0") == 2);
  CHECK(cli_log().find("error: --quantum = 0 is out of range [1, 1048576]") != std::string::npos);
  // an empty value is refused, never read as "not given"
  for (const char* bad :
       {"--frames ''", "--frames 0", "--frames 1001", "--quantum ''", "--prefix ''", "-o ''"}) {
    INFO(bad);
    const std::string where = std::string(bad).rfind("-o ", 0) == 0 ? "" : " -o " + out;
    CHECK(run_cli("simulate --board " + good + where + " " + bad) == 2);
    CHECK(cli_log().find("error: ") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("simulate: the watchdog ends a stuck run naming FIFO and module", "[sc][cli]") {
  std::string t = test::small_board();
  t.replace(t.find("{name: link, module: dsp_link}"), 30,
            "{name: link, module: dsp_link, stall_after: 50}");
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
  CHECK(j["points"][1]["status"] == "ok");
  CHECK(j["points"][1]["ratio"].get<double>() <= 1.0 + 1e-9);
}

TEST_CASE("simulate --trace: refused before the run when it cannot be created", "[sc][cli]") {
  const std::string good = write_board("cli_trace.yaml", test::small_board());
  const std::string out = fresh_dir("cli_trace");
  fs::create_directories(out + "/w.fst");  // a directory under the trace's name
  CHECK(run_cli("simulate --board " + good + " -o " + out + "/res --trace " + out + "/w.fst") == 2);
  CHECK(cli_log().find("error: --trace = '" + out + "/w.fst' is a directory") != std::string::npos);
  std::ofstream(out + "/file") << "x";  // a file where the trace's directory would be
  CHECK(run_cli("simulate --board " + good + " -o " + out + "/res --trace " + out +
                "/file/w.fst") == 2);
  CHECK(cli_log().find("cannot be created") != std::string::npos);
  CHECK_FALSE(fs::exists(out + "/res"));
}

TEST_CASE("simulate --trace: a failed run leaves nothing under the final names", "[sc][cli]") {
  const std::string board = write_board("cli_trace_fail.yaml", test::stuck_board(50, 5000));
  const std::string out = fresh_dir("cli_trace_fail");
  CHECK(run_cli("simulate --board " + board + " -o " + out + " --trace " + out + "/w.fst") == 1);
  INFO(cli_log());
  CHECK_FALSE(fs::exists(out + "/w.fst"));
  CHECK(fs::exists(out + "/w.fst.part"));  // the waveforms up to the failure, not as a result
  CHECK_FALSE(fs::exists(out + "/sim_report.json"));
}

TEST_CASE("simulate --frames 1: latency only, the table says why", "[sc][cli]") {
  const std::string good = write_board("cli_one.yaml", test::small_board());
  const std::string out = fresh_dir("cli_one");
  REQUIRE(run_cli("simulate --board " + good + " -o " + out + " --frames 1") == 0);
  CHECK(cli_log().find("frame rate: not measured") != std::string::npos);
  std::ifstream f(out + "/sim_report.json");
  const auto j = nlohmann::json::parse(f);
  CHECK(j["fps"].is_null());
  CHECK(j["ratio"].is_null());
  CHECK(j["latency_cycles"].get<double>() > 0);
}

TEST_CASE("simulate: a board larger than the memory is refused with its size", "[sc][cli]") {
#if defined(__SANITIZE_ADDRESS__)
  SUCCEED("SKIPPED: AddressSanitizer does not run under an address-space limit");
#else
  const std::string out = fresh_dir("cli_mem");
  // 2048 x 2048, 3 cameras, 128 disparities: 860 MiB (images, golden frame, sub-range results,
  // the frames of the host link; the table is computed, not stored) against a 600 MB limit
  const std::string board =
      write_board("cli_mem.yaml", test::chains_board(1, "disparity", 2048, 2048, 128, 8));
  const std::string cmd = "sh -c 'ulimit -v 600000; exec " + std::string(SM_CLI) +
                          " simulate --board " + board + " -o " + out + "' > " + cli_log_path() +
                          " 2>&1";
  const int st = std::system(cmd.c_str());
  INFO(cli_log());
  CHECK((WIFEXITED(st) ? WEXITSTATUS(st) : -1) == 2);
  CHECK(cli_log().find("error: board memory = ") != std::string::npos);
  CHECK(cli_log().find("MiB needed (2048x2048, 3 cameras, 128 disparities") != std::string::npos);
  CHECK(cli_log().find("internal error") == std::string::npos);
  CHECK_FALSE(fs::exists(out));
#endif
}

TEST_CASE("sweep: bad arguments are refused before the first point", "[sc][cli]") {
  const std::string board = write_board("cli_sweep_bad.yaml", test::small_board());
  const std::string out = fresh_dir("cli_sweep_bad");
  CHECK(run_cli("sweep --board " + board + " --frames -1 -o " + out) == 2);
  CHECK(cli_log().find("error: --frames = -1") != std::string::npos);
  CHECK(cli_log().find("sweep point") == std::string::npos);
  CHECK(run_cli("sweep --board " + board + " --frames 1 -o " + out) == 2);
  CHECK(run_cli("sweep --board " + board + " --set cameras.width=40,0 -o " + out) == 2);
  CHECK(cli_log().find("sweep point") == std::string::npos);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("sweep: failed points are marked in every file and the exit code", "[sc][cli]") {
  std::string t = test::small_board();
  t.replace(t.find("frames: 2}"), 10, "frames: 2, watchdog_cycles: 5000}");
  const std::string board = write_board("cli_sweep_fail.yaml", t);
  const std::string out = fresh_dir("cli_sweep_fail");
  CHECK(run_cli("sweep --board " + board +
                " --set slots.link.stall_after=100000,50 --engine "
                "direct -o " +
                out) == 1);
  INFO(cli_log());
  std::ifstream f(out + "/sweep.json");
  const auto j = nlohmann::json::parse(f);
  REQUIRE(j["points"].size() == 2);
  CHECK(j["points"][0]["status"] == "ok");
  CHECK(j["points"][1]["status"] == "failed");
  CHECK(j["points"][1]["error"].get<std::string>().find("watchdog") != std::string::npos);
  CHECK(j["failed"] == 1);
  std::ifstream c(out + "/sweep.csv");
  std::stringstream csv;
  csv << c.rdbuf();
  CHECK(csv.str().find("\n50,failed,") != std::string::npos);
  std::ifstream tx(out + "/sweep.txt");
  std::stringstream txt;
  txt << tx.rdbuf();
  CHECK(txt.str().find("1 of 2 point(s) failed") != std::string::npos);
  CHECK(fs::exists(out + "/sweep.png"));
}
