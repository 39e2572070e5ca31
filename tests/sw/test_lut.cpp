// SPDX-License-Identifier: MIT
// Rectified-rig tables: entries by hand for line and L rigs, fractional baselines, saturation.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "sm/sw/lut.hpp"

using sm::lut::Baseline;

TEST_CASE("rectified tables move each camera by its baseline times the disparity", "[lut][sw]") {
  const auto t = sm::lut::rectified_table(
      40, 30, {Baseline{1, 0}, Baseline{-2, 0}, Baseline{0, 1}, Baseline{0.5, -0.25}}, 8, 3);
  REQUIRE(t.num_cameras() == 5);
  REQUIRE(t.disparities() == 8);
  for (int k : {0, 4, 7}) {
    const int d = 3 + k;  // min_disparity 3
    for (int y : {0, 13, 29}) {
      for (int x : {0, 17, 39}) {
        CHECK(t.at(0, k, x, y) ==
              sm::GcEntry{static_cast<std::int16_t>(16 * x), static_cast<std::int16_t>(16 * y)});
        CHECK(t.at(1, k, x, y).x16 == 16 * x - 16 * d);
        CHECK(t.at(1, k, x, y).y16 == 16 * y);
        CHECK(t.at(2, k, x, y).x16 == 16 * x + 32 * d);
        CHECK(t.at(3, k, x, y).x16 == 16 * x);
        CHECK(t.at(3, k, x, y).y16 == 16 * y - 16 * d);
        CHECK(t.at(4, k, x, y).x16 == 16 * x - 8 * d);
        CHECK(t.at(4, k, x, y).y16 == 16 * y + 4 * d);
      }
    }
  }
  REQUIRE_NOTHROW(t.validate());
}

TEST_CASE("entries beyond the margin saturate without changing any sample", "[lut][sw]") {
  // Baseline 40 x 120 disparities moves 4800 px: far beyond the 256 px margin.
  const int w = 24, h = 6;
  const auto t = sm::lut::rectified_table(w, h, {Baseline{40, 3}}, 120);
  REQUIRE_NOTHROW(t.validate());
  CHECK(t.at(1, 119, 0, 0).x16 == -16 * sm::limits::kGcMargin);
  CHECK(t.at(1, 119, 0, 0).y16 == -16 * sm::limits::kGcMargin);
  auto g = sm::test::rng(41);
  const auto codes = sm::test::random_image<std::uint8_t>(w, h, 0, 15, g);
  for (int k = 0; k < 120; k += 7) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        // The unsaturated coordinate, clamped into int16 only, samples the same pixel.
        const long ux = std::clamp<long>(16L * x - 16L * 40 * k, -32768, 32767);
        const long uy = std::clamp<long>(16L * y - 16L * 3 * k, -32768, 32767);
        const sm::GcEntry raw{static_cast<std::int16_t>(ux), static_cast<std::int16_t>(uy)};
        REQUIRE(sm::gc_sample(codes, t.at(1, k, x, y)) == sm::gc_sample(codes, raw));
      }
    }
  }
}

TEST_CASE("rectified table arguments are validated", "[lut][sw]") {
  REQUIRE_THROWS_WITH(sm::lut::rectified_table(10, 10, {}, 4),
                      Catch::Contains("table cameras = 1"));
  REQUIRE_THROWS_WITH(sm::lut::rectified_table(10, 10, {Baseline{1, 0}}, 0),
                      Catch::Contains("table disparities = 0"));
  REQUIRE_THROWS_WITH(sm::lut::rectified_table(10, 10, {Baseline{1, 0}}, 4, -1),
                      Catch::Contains("min_disparity = -1"));
}
