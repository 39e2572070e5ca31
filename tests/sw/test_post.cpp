// SPDX-License-Identifier: MIT
// Host post-processing: parabola sub-pixel offsets by hand, uniqueness, disparity encoding.
#include <cmath>

#include <catch2/catch.hpp>

#include "../common/min_find_out.hpp"
#include "sm/sw/post.hpp"

using sm::limits::kSsadNone;

namespace {
using sm::test::min_find_out;
}  // namespace

TEST_CASE("parabola sub-pixel offsets worked out by hand", "[subpixel][sw]") {
  CHECK(sm::post::subpixel_offset16(min_find_out(5, 20, 10, 20)) == 0);  // symmetric
  // left 10, best 0, right 30: vertex at (10 - 30) / (2 * 40) = -0.25 px = -4/16
  CHECK(sm::post::subpixel_offset16(min_find_out(5, 10, 0, 30)) == -4);
  CHECK(sm::post::subpixel_offset16(min_find_out(5, 30, 0, 10)) == 4);
  // left == best: vertex half-way towards the left neighbour
  CHECK(sm::post::subpixel_offset16(min_find_out(5, 7, 7, 19)) == -8);
  CHECK(sm::post::subpixel_offset16(min_find_out(5, 19, 7, 7)) == 8);
  // flat: no offset; range ends: no offset
  CHECK(sm::post::subpixel_offset16(min_find_out(5, 7, 7, 7)) == 0);
  CHECK(sm::post::subpixel_offset16(min_find_out(0, kSsadNone, 7, 9)) == 0);
  CHECK(sm::post::subpixel_offset16(min_find_out(9, 9, 7, kSsadNone)) == 0);
}

TEST_CASE("a sampled parabola's vertex is recovered to 1/32 px", "[subpixel][sw]") {
  for (double v = 4.5; v < 5.5; v += 0.01) {
    auto f = [&](int d) {
      return static_cast<std::uint32_t>(std::lround(1000 * (d - v) * (d - v)));
    };
    const int d = static_cast<int>(std::lround(v));
    const int off = sm::post::subpixel_offset16(
        min_find_out(static_cast<std::uint16_t>(d), f(d - 1), f(d), f(d + 1)));
    INFO("vertex " << v);
    REQUIRE(std::abs(d + off / 16.0 - v) <= 1.0 / 32 + 0.003);
  }
}

TEST_CASE("to_disparity16 encodes 1/16 px and applies the uniqueness test", "[subpixel][sw]") {
  sm::Image<sm::MinFindOut> in(3, 1);
  in.at(0, 0) = min_find_out(4, 10, 0, 30, 50);
  in.at(1, 0) = min_find_out(2, 110, 100, 120, 115);  // (115 - 100) * 100 = 1500 < 20 * 100
  in.at(2, 0) = min_find_out(2, 110, 100, 120, 120);  // 2000 >= 2000: kept
  sm::post::DisparityOptions opt;
  opt.min_disparity = 3;
  auto out = sm::post::to_disparity16(in, opt);
  CHECK(out.at(0, 0) == 16 * 7);
  CHECK(out.at(1, 0) == 16 * 5);
  opt.subpixel = true;
  opt.uniqueness = 20;
  out = sm::post::to_disparity16(in, opt);
  CHECK(out.at(0, 0) == 16 * 7 - 4);
  CHECK(out.at(1, 0) == sm::limits::kDispInvalid);
  CHECK(out.at(2, 0) != sm::limits::kDispInvalid);
}
