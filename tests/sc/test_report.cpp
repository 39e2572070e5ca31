// SPDX-License-Identifier: MIT
// The board report tells the truth: every bound by its formula, the simulated rate within the
// lowest bound and close to it, no rate from a single frame, the watchdog on its exact cycle, one
// FIFO depth in the table and the messages (the line buffers of a striped merge shown), and the
// memory estimate.
#include <cstdio>
#include <string>

#include <catch2/catch.hpp>

#include "board_text.hpp"
#include "sim_helpers.hpp"

using namespace sm::board;
using sm::board::test::chains_board;
using sm::board::test::make_sim;
using sm::board::test::small_board;

namespace {

const Bound& bound(const Report& r, const std::string& name) {
  for (const Bound& b : r.bounds.limits) {
    if (b.name == name) return b;
  }
  FAIL("no bound '" << name << "'");
  throw std::logic_error("unreachable");
}

bool has_bound(const Report& r, const std::string& name) {
  for (const Bound& b : r.bounds.limits) {
    if (b.name == name) return true;
  }
  return false;
}

std::string with_link(std::string t, const std::string& fields) {
  t.replace(t.find("{name: link, module: dsp_link}"), 30,
            "{name: link, module: dsp_link, " + fields + "}");
  return t;
}

}  // namespace

TEST_CASE("bounds: each limit by its formula on a small board", "[sc][report]") {
  auto s = make_sim(small_board(40, 24, 16, 4));
  const Report r = s.sim->run_direct();
  INFO(r.to_table());
  // camera: 100 MHz pixel clock / ((40 + 4) x (24 + 2))
  CHECK(bound(r, "camera").fps == Approx(100e6 / (44.0 * 26)));
  CHECK(bound(r, "front").fps == Approx(100e6 / (40.0 * 24)));
  // matching: 4 groups x (40 x 24 + 2 x (40 + 24)) SSAD slots
  CHECK(bound(r, "matching").fps == Approx(100e6 / (4.0 * (40 * 24 + 2 * (40 + 24)))));
  CHECK_FALSE(has_bound(r, "link"));   // unlimited host link
  CHECK_FALSE(has_bound(r, "merge"));  // one chain
  CHECK(r.limit == "matching");
  // the simple peak stays, labelled: lanes x clock / (W H D)
  CHECK(r.bounds.peak_fps == Approx(4 * 100e6 / (40.0 * 24 * 16)));
  REQUIRE(r.ratio);
  CHECK(*r.ratio == Approx(1.0).epsilon(1e-9));  // the SSAD never waits on this board
  const auto j = r.to_json();
  CHECK(j["bounds"]["link"].is_null());
  CHECK(j["bounds"]["matching"].get<double>() == Approx(bound(r, "matching").fps));
  CHECK(j["limit"] == "matching");
  CHECK(r.to_table().find("peak (lanes x clock)") != std::string::npos);
  // a module without work of its own per frame (the unlimited DSP link) has no bound: null, "-"
  for (const auto& m : j["modules"]) {
    if (m["kind"] == "dsp_link") CHECK(m["bound_fps"].is_null());
    if (m["kind"] == "ssad") CHECK(m["bound_fps"].get<double>() > 0);
  }
  CHECK(r.to_table().find(" 0.0\n") == std::string::npos);
}

TEST_CASE("bounds: the host link is the limit, bytes per result stated", "[sc][report]") {
  // 11 bytes per result beat at 110 MB/s = 10 M beats/s for 960 beats per frame
  auto s = make_sim(with_link(small_board(), "link_mbytes_s: 110"));
  const Report r = s.sim->run_direct();
  INFO(r.to_table());
  CHECK(bound(r, "link").fps == Approx(10e6 / 960));
  CHECK(bound(r, "link").formula.find("11 bytes per result") != std::string::npos);
  CHECK(r.limit == "link");
  REQUIRE(r.ratio);
  CHECK(*r.ratio <= 1.0 + 1e-9);
  CHECK(*r.ratio >= 0.95);  // measured against the camera/matching "ideal" it read 0.45
}

TEST_CASE("bounds: uneven lanes and stripes count groups and overlap rows", "[sc][report]") {
  // 16 disparities in ceil(16 / 3) = 6 groups; stripes of 12 rows + 2 overlap rows (window 5)
  std::string t = chains_board(2, "stripe", 40, 24, 16, 3);
  auto s = make_sim(t);
  const Report r = s.sim->run_direct();
  INFO(r.to_table());
  REQUIRE(r.bounds.chains.size() == 2);
  const double rows = 12 + 2;
  CHECK(r.bounds.chains[0].fps == Approx(100e6 / (6 * (40 * rows + 2 * (40 + rows)))));
  CHECK(has_bound(r, "merge"));
  CHECK(bound(r, "merge").fps == Approx(100e6 / (40 * 2 * rows)));  // the merge takes overlaps too
  REQUIRE(r.ratio);
  CHECK(*r.ratio <= 1.0 + 1e-9);
  CHECK(*r.ratio >= 0.95);
}

TEST_CASE("bounds: gc table ports that limit the chain are their own bound", "[sc][report]") {
  // 1 + 4 lanes x 2 cameras = 9 table reads per beat through 3 ports: a beat every 3 cycles
  std::string t = small_board(40, 24, 16, 4);
  t.replace(t.find("{name: gc0, module: gc, lanes: 4}"), 33,
            "{name: gc0, module: gc, lanes: 4, table_ports: 3}");
  auto s = make_sim(t);
  const Report r = s.sim->run_direct();
  INFO(r.to_table());
  CHECK(bound(r, "table").fps == Approx(100e6 / (40.0 * 24 * 4 * 3)));
  CHECK(r.limit == "table");
  REQUIRE(r.ratio);
  CHECK(*r.ratio <= 1.0 + 1e-9);
  CHECK(*r.ratio >= 0.95);
}

TEST_CASE("bounds: the simulated rate stays within the lowest bound on the shipped boards",
          "[sc][report]") {
  for (const char* name : {"default", "cmu1996", "scaled", "scaled_stripes"}) {
    Board b = load_board(std::string(SM_CONFIGS) + "/" + name + ".yaml");
    b.frames = 3;
    const BoardInput in = builtin_input(b);
    BoardSim sim(b, make_frame_data(b, in));
    const Report r = sim.run_direct();
    INFO(name << "\n" << r.to_table());
    REQUIRE(r.ratio);
    // over 2 frame periods: a striped board's frame ends move by a few hundred cycles with the
    // merge's line arbitration (docs/board.md "Bounds"), 0.05 % on scaled_stripes
    CHECK(*r.ratio <= 1.0 + 1e-3);
    CHECK(*r.ratio >= 0.95);
  }
}

TEST_CASE("one frame: latency only, no frame rate or ratio", "[sc][report]") {
  std::string t = small_board();
  t.replace(t.find("frames: 2}"), 10, "frames: 1}");
  auto s = make_sim(t);
  const Report r = s.sim->run_direct();
  CHECK_FALSE(r.fps);
  CHECK_FALSE(r.ratio);
  CHECK_FALSE(r.cycles_per_frame);
  CHECK(r.latency_cycles > 0);
  const auto j = r.to_json();
  CHECK(j["fps"].is_null());
  CHECK(j["ratio"].is_null());
  CHECK(j["mpds_per_s"].is_null());
  CHECK(r.to_table().find("a rate needs at least 2 frames") != std::string::npos);
}

TEST_CASE("watchdog: fires on the exact cycle and reports the idle cycles", "[sc][report]") {
  auto s = make_sim(sm::board::test::stuck_board(100, 5000));
  BoardSim& sim = *s.sim;
  // the last cycle a beat moved, counted here from the FIFOs and the camera
  std::uint64_t last_moves = 0, last_move = 0;
  std::string error;
  try {
    for (;;) {
      sim.kernel().step();
      std::uint64_t moves = 0;
      for (const auto& c : sim.buffers()) moves += c->pushes();
      for (const auto& u : sim.units()) {
        if (u->kind() == Kind::Digitizer) moves += u->activity().busy;
      }
      if (moves != last_moves) {
        last_moves = moves;
        last_move = sim.kernel().now();
      }
      if (sim.after_edge()) break;  // finished: no watchdog (fails below)
    }
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  INFO(error);
  CHECK(sim.kernel().now() == last_move + 5000);
  CHECK(error.find("no beat moved for 5000 cycles (at cycle " + std::to_string(last_move + 5000) +
                   ")") != std::string::npos);
  // one depth: the message prints what the FIFO table prints
  const Report r = sim.report("direct", 0);
  for (const auto& f : r.fifos) {
    if (f.name != "mf0.out->link.in") continue;
    CHECK(f.depth == 5);  // fifo_depth 4 + 1 link register
    CHECK(f.depth_from == "fifo_depth 4 + 1 link register");
    CHECK(error.find("'mf0.out->link.in' is full (depth 5 beats)") != std::string::npos);
  }
}

TEST_CASE("FIFO table: a striped merge's inputs are line buffers of W + 2", "[sc][report]") {
  auto s = make_sim(chains_board(2, "stripe", 40, 24, 16, 4));
  const Report r = s.sim->run_direct();
  const std::string table = r.to_table();
  INFO(table);
  int merge_inputs = 0;
  for (const auto& f : r.fifos) {
    if (f.name.find("->merge") == std::string::npos) continue;
    ++merge_inputs;
    CHECK(f.depth == 40 + 2 + 1);
    CHECK(f.depth_from.find("line buffer W + 2 = 42 (not fifo_depth)") != std::string::npos);
  }
  CHECK(merge_inputs == 2);
  CHECK(table.find("line buffer W + 2 = 42") != std::string::npos);
}

TEST_CASE("memory estimate: at least the rectified table and the images", "[sc][report]") {
  Board b = load_board(std::string(SM_CONFIGS) + "/default.yaml");
  const std::uint64_t P = 384 * 288;
  const std::uint64_t table = (1 + 2 * 32) * P * 4;
  CHECK(memory_estimate(b) >= table + 3 * P * 3);
  CHECK(memory_estimate(b) <= 2 * table + 200 * P);
  CHECK(memory_available() > 0);
}

TEST_CASE("overflow: the message prints the depth the FIFO table prints", "[sc][report]") {
  sm::chan::Buffer<int> b("fifo_x", 3);
  for (int i = 0; i < 3; ++i) {
    b.PushNB(i);
    b.commit(std::uint64_t(i));
  }
  REQUIRE(b.Full());
  REQUIRE_THROWS_WITH(b.Push(9, "camera"),
                      Catch::Contains("FIFO 'fifo_x' is full (depth 3 beats)") &&
                          Catch::Contains("'camera' cannot wait"));
}
