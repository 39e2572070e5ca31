// SPDX-License-Identifier: MIT
// The per-frame schedule (docs/board.md "Per-frame schedule"): a new region, plane range and row
// offset every frame on random one-chain boards, every frame bit-exact with the golden model given
// that frame's configuration, every frame's time equal to the analytic recurrence's, the whole
// configuration equal to the board without a schedule, the report's per-frame figures, and every
// refused schedule naming its field.
#include <random>
#include <string>

#include <catch2/catch.hpp>

#include "board_text.hpp"
#include "sm/board/analytic.hpp"
#include "sm/board/board.hpp"

using namespace sm::board;

namespace {

/// A random one-chain board (random size, timing, cameras, lanes, window, table mode, FIFO
/// depths) with a schedule of 1..5 random frame configurations; frames 3..8.
std::string random_text(std::mt19937& rng) {
  auto pick = [&rng](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const int W = pick(8, 40), H = pick(6, 24), D = pick(1, 24);
  std::string t = "name: random\nboard: {clock_mhz: 100, frames: " + std::to_string(pick(3, 8)) +
                  "}\ncameras: {count: " + std::to_string(pick(2, 6)) +
                  ", width: " + std::to_string(W) + ", height: " + std::to_string(H) +
                  ", pixel_clock_mhz: " + std::to_string(pick(1, 3) == 1 ? 100 : pick(20, 100)) +
                  ", h_blank: " + std::to_string(pick(0, 8)) +
                  ", v_blank: " + std::to_string(pick(0, 6)) +
                  ", mode: " + (pick(0, 1) ? "live" : "trigger") + "}\n";
  t += "pipeline: {disparities: " + std::to_string(D) +
       ", window: " + std::to_string(2 * pick(0, 4) + 1) + "}\n";
  t += "fifo_depth: " + std::to_string(pick(2, 8)) +
       "\ncrossbar: {link_width: 512, latency: " + std::to_string(pick(0, 2)) +
       "}\nmatching: {chains: 1, lanes: " + std::to_string(pick(1, 16)) +
       (pick(0, 1) ? ", table: compact" : "") + "}\nschedule:\n";
  const int n = pick(1, 5);
  for (int i = 0; i < n; ++i) {
    const int x0 = pick(0, W - 1), y0 = pick(0, H - 1), first = pick(0, D - 1);
    t += "  - {region: [" + std::to_string(x0) + ", " + std::to_string(y0) + ", " +
         std::to_string(pick(1, W - x0)) + ", " + std::to_string(pick(1, H - y0)) + "], planes: [" +
         std::to_string(first) + ", " + std::to_string(pick(1, D - first)) +
         "], row_offset16: " + std::to_string(pick(0, 200)) + "}\n";
  }
  return t;
}

}  // namespace

TEST_CASE("schedule: every frame bit-exact and its time equal to the analytic recurrence's",
          "[board][schedule]") {
  std::mt19937 rng(151222);
  int boards = 0, sizes = 0;
  while (boards < 40) {
    const std::string text = random_text(rng);
    Board b;
    try {
      b = parse_board(text);
    } catch (const std::invalid_argument&) {
      continue;  // e.g. a window the drawn frame cannot hold
    }
    ++boards;
    INFO(text);
    BoardSim sim(b, builtin_frame_data(b));
    const Report r = sim.run_direct();
    REQUIRE(r.bit_exact);
    REQUIRE(r.scheduled);
    REQUIRE(static_cast<int>(r.per_frame.size()) == b.frames);
    const std::vector<std::uint64_t> ends = analytic_frame_ends(b, b.frames);
    for (int f = 0; f < b.frames; ++f) {
      const FrameTime& t = r.per_frame[static_cast<std::size_t>(f)];
      const sm::FrameConfig& fc = b.schedule[static_cast<std::size_t>(f) % b.schedule.size()];
      CHECK(t.entry == f % static_cast<int>(b.schedule.size()));
      CHECK(t.width == fc.width);
      CHECK(t.planes == fc.planes);
      // every frame's time (its end from the first frame's) as the recurrence has it
      CHECK(t.done_cycle - r.per_frame[0].done_cycle == ends[std::size_t(f)] - ends[0]);
    }
    // the last frame as received is its region
    const sm::FrameConfig& last = b.schedule[std::size_t(b.frames - 1) % b.schedule.size()];
    CHECK(sim.sink().last_frame().same_size(last.width, last.height));
    sizes += b.schedule.size() > 1;
  }
  CHECK(sizes >= 20);
}

TEST_CASE("schedule: whole frames run as the board without a schedule", "[board][schedule]") {
  for (int lanes : {1, 3, 8}) {
    std::string plain = test::small_board(40, 24, 16, lanes);
    plain.replace(plain.find("frames: 2"), 9, "frames: 5");  // two whole periods of the schedule
    const std::string whole = plain + "schedule:\n  - {}\n  - {region: [0, 0, 40, 24]}\n";
    const Board a = parse_board(plain), b = parse_board(whole);
    const Report ra = BoardSim(a, builtin_frame_data(a)).run_direct();
    const Report rb = BoardSim(b, builtin_frame_data(b)).run_direct();
    REQUIRE(rb.bit_exact);
    CHECK(ra.cycles == rb.cycles);
    REQUIRE(ra.per_frame.size() == rb.per_frame.size());
    for (std::size_t f = 0; f < ra.per_frame.size(); ++f) {
      CHECK(ra.per_frame[f].done_cycle == rb.per_frame[f].done_cycle);
    }
    REQUIRE(rb.cycles_per_frame);
    CHECK(*ra.cycles_per_frame == *rb.cycles_per_frame);
  }
}

TEST_CASE("schedule: the steady state is whole periods of the schedule", "[board][schedule]") {
  // Frames of very different work: the first intervals after a long frame are short (its
  // successors were buffered meanwhile), so only whole periods measure a rate; fewer frames
  // than a period and the first frame give none.
  std::string t = test::small_board(40, 24, 16, 4);
  t += "schedule:\n  - {}\n  - {region: [0, 0, 4, 3], planes: [0, 1]}\n  - {region: [5, 5, 9, "
       "9]}\n";
  for (int frames : {2, 3, 4, 5, 7, 8}) {
    std::string tf = t;
    tf.replace(tf.find("frames: 2"), 9, "frames: " + std::to_string(frames));
    const Board b = parse_board(tf);
    const Report r = BoardSim(b, builtin_frame_data(b)).run_direct();
    INFO("frames " << frames);
    REQUIRE(r.bit_exact);
    const int k = (frames - 1) / 3;
    REQUIRE(r.cycles_per_frame.has_value() == (k > 0));
    if (k == 0) {
      CHECK(r.steady_note.find("needs at least 4 frames") != std::string::npos);
      CHECK(r.to_json()["steady_state"] == r.steady_note);
      continue;
    }
    const int f0 = frames - 1 - 3 * k;
    CHECK(r.steady_from == f0);
    const double span = double(r.per_frame.back().done_cycle - r.per_frame[f0].done_cycle);
    CHECK(*r.cycles_per_frame == span / (3 * k));
    CHECK(analytic_frame(b).cycles_per_frame == *r.cycles_per_frame);
  }
}

TEST_CASE("schedule: a smaller region and fewer planes take fewer cycles", "[board][schedule]") {
  // One chain of 4 lanes, fast cameras: the matching sets the pace, so a quarter of the pixels
  // and half of the planes take about an eighth of the matching time.
  std::string t = test::small_board(40, 24, 16, 4);
  t.replace(t.find("frames: 2"), 9, "frames: 6");
  t += "schedule:\n  - {region: [10, 6, 20, 12], planes: [4, 8]}\n";
  const Board b = parse_board(t);
  BoardSim sim(b, builtin_frame_data(b));
  const Report r = sim.run_direct();
  REQUIRE(r.bit_exact);
  const std::string plain = test::small_board(40, 24, 16, 4);
  const Board p = parse_board(plain);
  const Report rp = BoardSim(p, builtin_frame_data(p)).run_direct();
  CHECK(*r.fps > 1.5 * *rp.fps);
  const nlohmann::json j = r.to_json();
  REQUIRE(j["per_frame"].size() == 6);
  CHECK(j["per_frame"][0]["cycles"].is_null());
  CHECK(j["per_frame"][3]["width"] == 20);
  CHECK(j["per_frame"][3]["planes"] == 8);
  CHECK(j["per_frame"][3]["fps"].get<double>() > 0);
  CHECK(r.to_table().find("per-frame schedule") != std::string::npos);
}

TEST_CASE("schedule: refused schedules name their field", "[board][schedule]") {
  const std::string base = test::small_board(40, 24, 16, 4);
  auto refused = [&](const std::string& sched, const std::string& what) {
    INFO(sched);
    REQUIRE_THROWS_WITH(parse_board(base + sched), Catch::Contains(what));
  };
  refused("schedule: []\n", "schedule = [] is not a non-empty list");
  refused("schedule:\n  - {region: [30, 0, 20, 24]}\n", "schedule[0]: frame width = 20");
  refused("schedule:\n  - {}\n  - {planes: [16, 1]}\n", "schedule[1]: frame first plane = 16");
  refused("schedule:\n  - {planes: [2, 15]}\n", "schedule[0]: frame planes = 15");
  refused("schedule:\n  - {region: [0, 0, 4]}\n",
          "schedule[0].region = [0, 0, 4] is not a list of 4");
  refused("schedule:\n  - {row_offset16: -1}\n", "schedule[0].row_offset16 = -1");
  refused("schedule:\n  - {row_offset16: [1, 2]}\n", "is not one number or a list of one per row");
  refused("schedule:\n  - {rows: 3}\n", "rows");
  refused("schedule:\n  - {region: null}\n", "schedule[0].region = null has no value");
  const std::string two = test::chains_board(2, "disparity");
  REQUIRE_THROWS_WITH(parse_board(two + "schedule:\n  - {}\n"),
                      Catch::Contains("a per-frame schedule needs one matching chain"));
}
