// SPDX-License-Identifier: MIT
// The board on small frames (plain clock loop): bit-exact against the golden model with one
// chain, with the disparity range split (merge) and with stripes; the merge rule itself on random
// data; the cycle count of a matching-limited board; doubling the matching chains; the watchdog.
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "board_text.hpp"
#include "sim_helpers.hpp"

using namespace sm::board;
using sm::board::test::chains_board;
using sm::board::test::make_sim;
using sm::board::test::small_board;

TEST_CASE("merge of sub-ranges equals the full-range min-finder", "[sc][merge]") {
  std::mt19937 gen(Catch::rngSeed() + 17);
  for (int iter = 0; iter < 4000; ++iter) {
    const int D = 1 + static_cast<int>(gen() % 24);
    std::vector<std::uint32_t> v(static_cast<std::size_t>(D));
    const std::uint32_t span = 1 + gen() % 6;  // small span: many ties
    for (auto& x : v) x = gen() % span;
    // random cut into contiguous sub-ranges
    std::vector<int> cuts{0};
    for (int d = 1; d < D; ++d) {
      if (gen() % 3 == 0) cuts.push_back(d);
    }
    cuts.push_back(D);
    std::vector<MfExt> parts;
    std::vector<int> n;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      const int a = cuts[k], b = cuts[k + 1];
      MfExt e;
      e.mf = sm::min_find(v.data() + a, b - a);
      e.first = v[static_cast<std::size_t>(a)];
      e.last = v[static_cast<std::size_t>(b - 1)];
      for (int d = a + 1; d < b; ++d)
        e.excl_first = std::min(e.excl_first, v[static_cast<std::size_t>(d)]);
      for (int d = a; d < b - 1; ++d)
        e.excl_last = std::min(e.excl_last, v[static_cast<std::size_t>(d)]);
      parts.push_back(e);
      n.push_back(b - a);
    }
    std::vector<const MfExt*> ptr;
    for (const auto& p : parts) ptr.push_back(&p);
    const sm::MinFindOut want = sm::min_find(v.data(), D);
    const sm::MinFindOut got = merge_subranges(ptr, n);
    INFO("iteration " << iter << " D " << D << " parts " << parts.size());
    REQUIRE(got.disp == want.disp);
    REQUIRE(got.best == want.best);
    REQUIRE(got.left == want.left);
    REQUIRE(got.right == want.right);
    REQUIRE(got.second == want.second);
  }
}

TEST_CASE("one chain: bit-exact, cycles per frame = the SSAD slot count", "[sc][board]") {
  auto s = make_sim(small_board(40, 24, 16, 4));
  const Report r = s.sim->run_direct();
  INFO(r.to_table());
  CHECK(r.bit_exact);
  CHECK(r.frames == 2);
  // SSAD is the bottleneck: (W H + r (W + H)) G = (960 + 2 * 64) * 4 slots per frame
  CHECK(r.cycles_per_frame == Approx(4352));
  CHECK(r.bottleneck == "ssad0");
  for (const auto& f : r.fifos) CHECK(f.high_water <= f.depth);
}

TEST_CASE("disparity range split across chains: the merge is bit-exact", "[sc][board]") {
  const int chains = GENERATE(2, 3, 4);
  const int D = GENERATE(13, 16);
  INFO("chains " << chains << " disparities " << D);
  auto s = make_sim(chains_board(chains, "disparity", 40, 24, D, 3));
  const Report r = s.sim->run_direct();
  INFO(r.to_table());
  CHECK(r.bit_exact);
  CHECK(r.mismatches == 0);
}

TEST_CASE("image split into stripes: bit-exact with the window overlap", "[sc][board]") {
  const int chains = GENERATE(2, 3, 5);
  INFO("stripes " << chains);
  auto s = make_sim(chains_board(chains, "stripe", 40, 24, 8, 4));
  const Report r = s.sim->run_direct();
  INFO(r.to_table());
  CHECK(r.bit_exact);
}

TEST_CASE("doubling the matching modules on a matching-limited board: >= 1.8x", "[sc][board]") {
  auto one = make_sim(chains_board(1, "disparity", 40, 24, 16, 4));
  auto two = make_sim(chains_board(2, "disparity", 40, 24, 16, 4));
  const Report r1 = one.sim->run_direct();
  const Report r2 = two.sim->run_direct();
  INFO(r1.to_table() << r2.to_table());
  CHECK(r1.bit_exact);
  CHECK(r2.bit_exact);
  CHECK(r1.limit == "matching");
  REQUIRE(r1.fps);
  REQUIRE(r2.fps);
  CHECK(*r2.fps >= 1.8 * *r1.fps);
}

TEST_CASE("watchdog: a host that stops reading is named", "[sc][board]") {
  std::string t = small_board();
  t.replace(t.find("{name: link, module: dsp_link}"), 30,
            "{name: link, module: dsp_link, stall_after: 100}");
  t.replace(t.find("board: {clock_mhz: 100, frames: 2}"), 34,
            "board: {clock_mhz: 100, frames: 2, watchdog_cycles: 20000}");
  auto s = make_sim(t);
  REQUIRE_THROWS_WITH(s.sim->run_direct(), Catch::Contains("watchdog: no beat moved") &&
                                               Catch::Contains("FIFO 'mf0.out->link.in' is full") &&
                                               Catch::Contains("module 'link'") &&
                                               Catch::Contains("the host stopped reading"));
}

TEST_CASE("host link bandwidth limits the frame rate", "[sc][board]") {
  std::string t = small_board();
  // 11 bytes per beat at 110 MB/s = 10 M beats/s = 1 beat per 10 cycles at 100 MHz
  t.replace(t.find("{name: link, module: dsp_link}"), 30,
            "{name: link, module: dsp_link, link_mbytes_s: 110}");
  auto s = make_sim(t);
  const Report r = s.sim->run_direct();
  CHECK(r.bit_exact);
  INFO(r.to_table());
  // 960 beats x 10 cycles, plus the gap of the SSAD's first r rows (no output) that the 4-beat
  // FIFO in front of the link cannot cover
  CHECK(r.cycles_per_frame >= 9600);
  CHECK(r.cycles_per_frame <= 9600 + 2 * 40 * 4);
  CHECK(r.bottleneck == "link");
}
