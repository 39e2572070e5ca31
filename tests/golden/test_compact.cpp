// SPDX-License-Identifier: MIT
// Compact geometry-compensation tables: interpolation and rounding by hand, a pure translation
// expands to the exact rectified entries, expand() equals the per-entry definition bit for bit on
// random tables, and every bad field is rejected.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "sm/golden/compact.hpp"

using sm::compact::CompactTable;
using sm::compact::Node;

namespace {
constexpr std::int32_t kOne = 1 << sm::compact::kFracBits;  // 1 px
}

TEST_CASE("compact grid geometry and sizes", "[compact][golden]") {
  const CompactTable t(640, 480, 3, 64, 3, 4);
  CHECK(t.grid_w() == 81);  // nodes at x = 0, 8, ..., 640: the last one at or beyond x = 639
  CHECK(t.grid_h() == 61);
  CHECK(t.segments_of(0) == 1);
  CHECK(t.segments_of(2) == 4);
  CHECK(t.bytes() == 81u * 61u * 8u + 2u * 4u * 81u * 61u * 16u);
  const CompactTable odd(9, 5, 2, 5, 2, 1);  // 9 px: nodes 0, 4, 8 plus one beyond
  CHECK(odd.grid_w() == 4);
  CHECK(odd.grid_h() == 3);
  CHECK(odd.segments_of(1) == 3);  // planes {0, 1}, {2, 3}, {4}
}

TEST_CASE("bilinear interpolation and rounding of the compact form, by hand", "[compact][golden]") {
  CompactTable t(8, 8, 2, 4, 2, 2);  // 4 px grid, one segment of 4 disparities
  SECTION("exact bilinear weights") {
    t.node(1, 0, 1, 0).x = 4 * kOne;
    t.node(1, 0, 1, 1).x = 4 * kOne;
    // (1, 1): u = v = 1 -> top = 4 * 1 = 4 px * 65536, val = 4 (3 + 1) -> 1 px.
    CHECK(sm::compact::interpolate(t, 1, 0, 1, 1).x == kOne);
    CHECK(sm::compact::entry(t, 1, 0, 1, 1).x16 == 16);
    CHECK(sm::compact::interpolate(t, 1, 0, 3, 2).x == 3 * kOne);
  }
  SECTION("round half up after the interpolation") {
    t.node(1, 0, 1, 0).x = 3;  // 3 / 2^16 px at node (1, 0)
    // (2, 0): u = 2 -> top = 3 * 2 = 6, val = 6 * 4 = 24 = 1.5 * 16 -> 2.
    CHECK(sm::compact::interpolate(t, 1, 0, 2, 0).x == 2);
    t.node(1, 0, 1, 0).x = -3;  // -1.5 -> -1 (half up, arithmetic shift)
    CHECK(sm::compact::interpolate(t, 1, 0, 2, 0).x == -1);
    t.node(1, 0, 1, 0).x = 5;  // u = 1: 5 / 4 = 1.25 -> 1; u = 3: 15 / 4 = 3.75 -> 4
    CHECK(sm::compact::interpolate(t, 1, 0, 1, 0).x == 1);
    CHECK(sm::compact::interpolate(t, 1, 0, 3, 0).x == 4);
  }
  SECTION("steps are added once per disparity of the segment") {
    for (int j = 0; j < t.grid_h(); ++j) {
      for (int i = 0; i < t.grid_w(); ++i) {
        t.node(1, 0, i, j).x = 5 * kOne;
        t.node(1, 0, i, j).sx = -kOne / 4;  // -0.25 px per disparity
        t.node(1, 0, i, j).y = 2 * kOne;
        t.node(1, 0, i, j).sy = kOne / 16 + 1;
      }
    }
    CHECK(sm::compact::entry(t, 1, 0, 3, 3).x16 == 80);
    CHECK(sm::compact::entry(t, 1, 3, 3, 3).x16 == 80 - 12);  // 5 - 0.75 px
    CHECK(sm::compact::entry(t, 1, 3, 3, 3).y16 == 32 + 3);   // 2 + 3 (1/16 + 2^-16) px
  }
}

TEST_CASE("fixed point to entry: round half up, saturate into the margin", "[compact][golden]") {
  using sm::compact::to_entry;
  CHECK(to_entry(2048, 100) == 1);  // exactly 1/32 px -> 1/16
  CHECK(to_entry(2047, 100) == 0);
  CHECK(to_entry(-2048, 100) == 0);  // -1/32 -> 0 (half up)
  CHECK(to_entry(-2049, 100) == -1);
  CHECK(to_entry(std::int64_t{10} * kOne, 100) == 160);
  CHECK(to_entry(std::int64_t{-1000} * kOne, 100) == -16 * 256);
  CHECK(to_entry(std::int64_t{1000} * kOne, 100) == 16 * (99 + 256));
  CHECK(to_entry(std::int64_t{4000} * kOne, 2048) == 32767);
}

TEST_CASE("a translation on the grid expands to the exact rectified entries", "[compact][golden]") {
  // Camera 1 at baseline (1, 0): X = 16 x - 16 d, Y = 16 y for d = 0..D-1; camera 2 at (0, -2):
  // Y = 16 y + 32 d. Nodes hold the exact mapping, so every entry must be exact.
  const int w = 37, h = 23, d = 11;
  CompactTable t(w, h, 3, d, 3, 2);
  for (int c = 0; c < 3; ++c) {
    for (int s = 0; s < t.segments_of(c); ++s) {
      const int k0 = s << t.segment_shift();
      for (int j = 0; j < t.grid_h(); ++j) {
        for (int i = 0; i < t.grid_w(); ++i) {
          Node& n = t.node(c, s, i, j);
          n.x = i * 8 * kOne;
          n.y = j * 8 * kOne;
          if (c == 1) {
            n.x -= k0 * kOne;
            n.sx = -kOne;
          } else if (c == 2) {
            n.y += 2 * k0 * kOne;
            n.sy = 2 * kOne;
          }
        }
      }
    }
  }
  const sm::GcTable full = sm::compact::expand(t);
  const int lo = -16 * 256;
  for (int k = 0; k < d; ++k) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        CHECK(full.at(0, k, x, y) ==
              sm::GcEntry{static_cast<std::int16_t>(16 * x), static_cast<std::int16_t>(16 * y)});
        REQUIRE(full.at(1, k, x, y).x16 == std::max(lo, 16 * x - 16 * k));
        REQUIRE(full.at(1, k, x, y).y16 == 16 * y);
        REQUIRE(full.at(2, k, x, y).x16 == 16 * x);
        REQUIRE(full.at(2, k, x, y).y16 == 16 * y + 32 * k);
      }
    }
  }
}

TEST_CASE("expand equals the per-entry definition on random compact tables", "[compact][golden]") {
  auto g = sm::test::rng(77);
  const int gshift = GENERATE(2, 3, 6);
  const int tshift = GENERATE(0, 2, 8);
  std::uniform_int_distribution<int> wd(1, 70), hd(1, 40), dd(1, 20), cd(2, 6);
  std::uniform_int_distribution<std::int32_t> pos(-40 * kOne, 100 * kOne);
  std::uniform_int_distribution<std::int32_t> step(-3 * kOne, 3 * kOne);
  const int w = wd(g), h = hd(g), disp = dd(g), cams = cd(g);
  INFO("w " << w << " h " << h << " disparities " << disp << " cameras " << cams << " g " << gshift
            << " t " << tshift);
  CompactTable t(w, h, cams, disp, gshift, tshift);
  for (int c = 0; c < cams; ++c) {
    for (int s = 0; s < t.segments_of(c); ++s) {
      for (int j = 0; j < t.grid_h(); ++j) {
        for (int i = 0; i < t.grid_w(); ++i) {
          Node& n = t.node(c, s, i, j);
          n.x = pos(g);
          n.y = pos(g);
          n.sx = c == 0 ? 0 : step(g);
          n.sy = c == 0 ? 0 : step(g);
        }
      }
    }
  }
  const sm::GcTable full = sm::compact::expand(t);
  REQUIRE_NOTHROW(full.validate());
  long mismatches = 0;
  for (int c = 0; c < cams; ++c) {
    for (int k = 0; k < full.planes_of(c); ++k) {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const sm::GcEntry want = sm::compact::entry(t, c, k, x, y);
          if (!(full.at(c, k, x, y) == want)) {
            if (mismatches == 0) {
              UNSCOPED_INFO("first mismatch camera "
                            << c << " plane " << k << " (" << x << ", " << y << "): expected "
                            << want.x16 << "," << want.y16 << " got " << full.at(c, k, x, y).x16
                            << "," << full.at(c, k, x, y).y16);
            }
            ++mismatches;
          }
        }
      }
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("compact tables reject bad fields", "[compact][golden]") {
  REQUIRE_THROWS_WITH(CompactTable(64, 48, 2, 8, 1, 3), Catch::Contains("grid_shift = 1"));
  REQUIRE_THROWS_WITH(CompactTable(64, 48, 2, 8, 7, 3), Catch::Contains("grid_shift = 7"));
  REQUIRE_THROWS_WITH(CompactTable(64, 48, 2, 8, 4, 9), Catch::Contains("segment_shift = 9"));
  REQUIRE_THROWS_WITH(CompactTable(64, 48, 1, 8, 4, 3), Catch::Contains("compact cameras = 1"));
  REQUIRE_THROWS_WITH(CompactTable(0, 48, 2, 8, 4, 3), Catch::Contains("compact width = 0"));
  CompactTable t(64, 48, 2, 8, 4, 3);
  t.node(0, 0, 1, 2).sx = 5;
  REQUIRE_THROWS_WITH(t.validate(),
                      Catch::Contains("camera 0 segment 0 node (1, 2) step = (5, 0)"));
  REQUIRE_THROWS_AS(sm::compact::expand(t), std::invalid_argument);
  t.node(0, 0, 1, 2).sx = 0;
  t.node(1, 0, 3, 1).x = sm::compact::kPosLimit + 1;
  REQUIRE_THROWS_WITH(t.validate(), Catch::Contains("camera 1 segment 0 node (3, 1) position"));
  t.node(1, 0, 3, 1).x = 0;
  t.node(1, 0, 0, 0).sy = -sm::compact::kStepLimit - 1;
  REQUIRE_THROWS_WITH(t.validate(), Catch::Contains("step = (0, -16777216)"));
}
