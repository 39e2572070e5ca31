// SPDX-License-Identifier: MIT
// The board's golden data: the sub-range results the min-finder models send (from the streaming
// matcher over the rectified source, three runs per sub-range) against the unit functions
// (gc_remap, sad, ssad, min_find over the SSAD volume); the built-in input shared by boards with
// the same input and pipeline.
#include <algorithm>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "board_text.hpp"
#include "sim_helpers.hpp"
#include "sm/sw/lut.hpp"

using namespace sm::board;

namespace {

/// The sub-range values by their definitions over data.ssad() (the unit functions' volume).
MfExt expected(const FrameData& data, int d0, int d1, int x, int y) {
  std::vector<std::uint32_t> v;
  for (int d = d0; d < d1; ++d) v.push_back(data.ssad(d, x, y));
  MfExt e;
  e.mf = sm::min_find(v.data(), static_cast<int>(v.size()));
  e.first = v.front();
  e.last = v.back();
  for (std::size_t k = 1; k < v.size(); ++k) e.excl_first = std::min(e.excl_first, v[k]);
  for (std::size_t k = 0; k + 1 < v.size(); ++k) e.excl_last = std::min(e.excl_last, v[k]);
  return e;
}

}  // namespace

TEST_CASE("sub-range results from the streaming matcher equal the unit functions", "[sc][golden]") {
  std::mt19937 gen(Catch::rngSeed() + 29);
  for (int iter = 0; iter < 24; ++iter) {
    const int W = 5 + static_cast<int>(gen() % 30), H = 3 + static_cast<int>(gen() % 20);
    const int N = 2 + static_cast<int>(gen() % 5), D = 1 + static_cast<int>(gen() % 20);
    sm::PipelineParams p;
    p.num_cameras = N;
    p.width = W;
    p.height = H;
    p.disparities = D;
    p.window = 1 + 2 * static_cast<int>(gen() % 7);
    p.log_size = 3 + 2 * static_cast<int>(gen() % 3);
    // grey images of few levels (flat regions: many equal SSAD values, ties)
    const int levels = 2 + static_cast<int>(gen() % 4);
    std::vector<sm::GreyImage> grey;
    std::vector<sm::lut::Baseline> bl;
    for (int c = 0; c < N; ++c) {
      sm::GreyImage g(W, H);
      for (auto& v : g.pixels()) v = static_cast<std::uint8_t>(255 * (gen() % levels) / levels);
      grey.push_back(g);
      if (c > 0) bl.push_back({0.25 * c * (c % 2 ? 1 : -1), 0});
    }
    const int first = static_cast<int>(gen() % 3);
    FrameData data(
        sm::PipelineConfig::make_front(p),
        std::make_shared<const sm::ShiftSource>(sm::lut::rectified_source(W, H, bl, D, first)),
        grey);
    // random sub-ranges, the whole range and single disparities included
    std::vector<std::pair<int, int>> subs{{0, D}, {D - 1, D}};
    for (int k = 0; k < 4; ++k) {
      const int a = static_cast<int>(gen() % D), b = a + 1 + static_cast<int>(gen() % (D - a));
      subs.push_back({a, b});
    }
    for (const auto& [d0, d1] : subs) data.want_subrange(d0, d1);
    data.prepare();
    INFO("iteration " << iter << ": " << W << "x" << H << ", " << N << " cameras, " << D
                      << " disparities, window " << p.window);
    REQUIRE(data.has_volume());
    for (const auto& [d0, d1] : subs) {
      for (int y = 0; y < H; ++y) {
        for (int x = 0; x < W; ++x) {
          INFO("sub-range [" << d0 << ", " << d1 << ") at (" << x << ", " << y << ")");
          REQUIRE(data.sub(d0, d1, x, y) == expected(data, d0, d1, x, y));
        }
      }
    }
    // the full range is the golden frame
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) REQUIRE(data.sub(0, D, x, y).mf == data.golden().at(x, y));
    }
  }
}

TEST_CASE("boards with the same input and pipeline share the built-in golden data",
          "[sc][golden]") {
  const Board a = parse_board(test::chains_board(2, "disparity", 40, 24, 16, 4));
  const Board b = parse_board(test::chains_board(4, "disparity", 40, 24, 16, 2));
  const Board c = parse_board(test::chains_board(2, "disparity", 48, 24, 16, 4));
  const auto da = builtin_frame_data(a), db = builtin_frame_data(b), dc = builtin_frame_data(c);
  CHECK(da == db);  // chains and lanes do not change the input or the golden data
  CHECK(da != dc);  // the frame size does
  // and a board run on the shared data is bit-exact (its sub-ranges are added to it)
  BoardSim sa(a, da), sb(b, db);
  CHECK(sa.run_direct().bit_exact);
  CHECK(sb.run_direct().bit_exact);
}
