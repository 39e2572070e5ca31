// SPDX-License-Identifier: MIT
// The analytic cycles per frame (docs/board.md "Analytic mode") against the simulation: equal on
// random boards without stripes, within 1 % with stripes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>

#include <catch2/catch.hpp>

#include "sm/board/analytic.hpp"
#include "sm/board/board.hpp"

using namespace sm::board;

namespace {

/// A random board: the matching shorthand over random geometry, timing, cameras, lanes and
/// window, then per slot a random input FIFO depth (2..8) and per gc a random table mode.
/// Returns false if the draw is not a valid board (the caller draws again).
bool random_board(std::mt19937& rng, const std::string& split, Board& out) {
  auto pick = [&rng](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  // stripes of a few rows are all overlap: stripe boards get taller frames
  const bool stripes = split == "stripe";
  const int W = stripes ? pick(32, 96) : pick(8, 40), H = stripes ? pick(32, 80) : pick(6, 24);
  const int D = pick(1, 24);
  const int chains = pick(1, std::min(4, stripes ? 4 : D));
  const int pix = pick(1, 4) == 1 ? 100 : pick(20, 100);
  std::string t =
      "name: random\nboard: {clock_mhz: 100, frames: " + std::to_string(pick(2, 5)) +
      "}\ncameras: {count: " + std::to_string(pick(2, 6)) + ", width: " + std::to_string(W) +
      ", height: " + std::to_string(H) + ", pixel_clock_mhz: " + std::to_string(pix) +
      ", h_blank: " + std::to_string(pick(0, 8)) + ", v_blank: " + std::to_string(pick(0, 6)) +
      ", mode: " + (pick(0, 1) ? "live" : "trigger") + "}\n";
  t += "pipeline: {disparities: " + std::to_string(D) +
       ", window: " + std::to_string(2 * pick(1, 4) + 1) +
       ", log_size: " + std::to_string(2 * pick(1, 5) + 1) + "}\n";
  t += "fifo_depth: 4\ncrossbar: {link_width: 512, latency: " + std::to_string(pick(0, 2)) +
       "}\nmatching: {chains: " + std::to_string(chains) + ", split: " + split +
       ", lanes: " + std::to_string(pick(1, 16)) + "}\n";
  try {
    out = parse_board(t);
    for (Slot& s : out.slots) {
      s.given.fifo_depth = pick(2, 8);
      if (s.kind == Kind::Gc && pick(0, 1) == 1) s.given.table = "compact";
    }
    validate(out);
  } catch (const std::invalid_argument&) {
    return false;
  }
  return true;
}

/// The run of `b` (plain loop, built-in scene).
Report run(const Board& b) {
  BoardSim sim(b, builtin_frame_data(b));
  const Report r = sim.run_direct();
  REQUIRE(r.bit_exact);
  return r;
}

/// The simulated cycles per frame of `b`.
double simulated(const Board& b) { return *run(b).cycles_per_frame; }

std::string describe(const Board& b) {
  std::string s = std::to_string(b.width) + "x" + std::to_string(b.height) + ", " +
                  std::to_string(b.cameras) + " cameras, " + std::to_string(b.params.disparities) +
                  " disparities, window " + std::to_string(b.params.window) + ", log " +
                  std::to_string(b.params.log_size) + ", " + b.camera_mode + ", pixel clock " +
                  std::to_string(b.pixel_clock_mhz) + ", blank " + std::to_string(b.h_blank) + "/" +
                  std::to_string(b.v_blank) + ", latency " + std::to_string(b.link_latency) +
                  ", frames " + std::to_string(b.frames) + "; slots:";
  for (const Slot& x : b.slots) {
    s += " " + x.name + "(depth " + std::to_string(x.fifo_depth);
    if (x.kind == Kind::Gc) {
      s += ", lanes " + std::to_string(x.lanes) + ", [" + std::to_string(x.d0) + ", " +
           std::to_string(x.d1) + "), rows [" + std::to_string(x.y0) + ", " + std::to_string(x.y1) +
           ")" + (x.compact ? ", compact" : "");
    }
    s += ")";
  }
  return s;
}

}  // namespace

TEST_CASE("analytic: cycles per frame equal the simulated ones without stripes", "[analytic]") {
  std::mt19937 rng(20261222);
  int boards = 0, gated = 0, live_drops = 0;
  while (boards < 60) {
    Board b;
    if (!random_board(rng, "disparity", b)) continue;
    ++boards;
    const Analytic a = analytic_frame(b);
    INFO(describe(b));
    REQUIRE(a.not_modelled.empty());
    const Report r = run(b);
    CHECK(a.cycles_per_frame == *r.cycles_per_frame);
    // the cost without a run: the run's resources, memories and table bandwidth
    const CostReport c = analytic_cost(b, a);
    CHECK(c.total.res.lut == r.cost.total.res.lut);
    CHECK(c.total.res.ff == r.cost.total.res.ff);
    CHECK(c.total.res.bram36 == r.cost.total.res.bram36);
    CHECK(c.total.res.dsp == r.cost.total.res.dsp);
    CHECK(c.total.onchip_bits == r.cost.total.onchip_bits);
    CHECK(c.total.table_bytes == r.cost.total.table_bytes);
    CHECK(c.total.bandwidth_bytes_s == Approx(r.cost.total.bandwidth_bytes_s).epsilon(1e-12));
    CHECK(c.device == r.cost.device);
    gated += a.limit == "frame buffers";
    live_drops += b.camera_mode == "live" && a.largest_term > a.terms.front().cycles;
  }
  // the draw covers the frame-buffer gating and live cameras faster than the board
  CHECK(gated >= 1);
  CHECK(live_drops >= 5);
}

TEST_CASE("analytic: cycles per frame within 1 % of the simulated ones with stripes",
          "[analytic]") {
  std::mt19937 rng(7);
  int boards = 0;
  const int n = std::getenv("SM_ANALYTIC_STATS") ? 200 : 30;
  while (boards < n) {
    Board b;
    if (!random_board(rng, "stripe", b)) continue;
    ++boards;
    const Analytic a = analytic_frame(b);
    INFO(describe(b));
    const double sim = simulated(b);
    CHECK(std::abs(a.cycles_per_frame - sim) <= 0.01 * sim);
    if (std::getenv("SM_ANALYTIC_STATS")) {
      std::printf("stripes: analytic %.2f simulated %.2f (%+.3f %%) limit %s %s\n",
                  a.cycles_per_frame, sim, 100 * (a.cycles_per_frame - sim) / sim, a.limit.c_str(),
                  b.camera_mode.c_str());
    }
  }
}

TEST_CASE("analytic: the largest term alone misses the frame-buffer gating", "[analytic]") {
  // a board whose trigger camera waits for a free frame buffer: its frame period exceeds every
  // term (the old max-of-terms formula), and the recurrence gives the simulated one
  std::mt19937 rng(20261222);
  int found = 0;
  for (int tries = 0; tries < 400 && found < 3; ++tries) {
    Board b;
    if (!random_board(rng, "disparity", b)) continue;
    const Analytic a = analytic_frame(b);
    if (a.limit != "frame buffers") continue;
    ++found;
    const double sim = simulated(b);
    CHECK(sim > double(a.largest_term));
    CHECK(a.cycles_per_frame == sim);
  }
  CHECK(found == 3);
}
