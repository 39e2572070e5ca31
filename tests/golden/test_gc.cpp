// SPDX-License-Identifier: MIT
// Geometry compensation: identity and one-pixel tables, bilinear weights and rounding by hand,
// the out-of-image rule and the table margin check.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "sm/golden/pipeline.hpp"

using sm::GcEntry;

namespace {
GcEntry at16(int x16, int y16) {
  return GcEntry{static_cast<std::int16_t>(x16), static_cast<std::int16_t>(y16)};
}
}  // namespace

TEST_CASE("the identity table reproduces the codes in 4.4 fixed point", "[gc][golden]") {
  auto g = sm::test::rng(21);
  const auto codes = sm::test::random_image<std::uint8_t>(17, 9, 0, 15, g);
  const sm::GcTable t(17, 9, 3, 4);
  for (int c = 0; c < 3; ++c) {
    const auto out = sm::gc_remap(codes, t, c, c == 0 ? 0 : 3);
    for (int y = 0; y < 9; ++y) {
      for (int x = 0; x < 17; ++x) REQUIRE(out.at(x, y) == 16 * codes.at(x, y));
    }
  }
}

TEST_CASE("a table that moves by exactly one pixel reproduces the shifted image", "[gc][golden]") {
  auto g = sm::test::rng(22);
  const auto codes = sm::test::random_image<std::uint8_t>(12, 8, 0, 15, g);
  sm::GcTable t(12, 8, 2, 1);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 12; ++x) t.at(1, 0, x, y) = at16(16 * (x + 1), 16 * (y - 1));
  }
  const auto out = sm::gc_remap(codes, t, 1, 0);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 12; ++x) {
      // Beyond the right and top edges the border pixel is replicated.
      const int sx = std::min(x + 1, 11);
      const int sy = std::max(y - 1, 0);
      REQUIRE(out.at(x, y) == 16 * codes.at(sx, sy));
    }
  }
}

TEST_CASE("bilinear weights and rounding worked out by hand", "[gc][golden]") {
  sm::GreyImage codes(2, 2, 0);
  SECTION("half a pixel in x is the exact mean") {
    codes.at(0, 0) = 3;
    codes.at(1, 0) = 10;
    CHECK(sm::gc_sample(codes, at16(8, 0)) == 8 * (3 + 10));
  }
  SECTION("a quarter pixel in x: 12 p0 + 4 p1") {
    codes.at(0, 0) = 5;
    codes.at(1, 0) = 9;
    CHECK(sm::gc_sample(codes, at16(4, 0)) == 12 * 5 + 4 * 9);
  }
  SECTION("(1/16, 1/16): v = 225 p00 + 15 p10 + 15 p01 + p11, rounded half up") {
    codes.at(1, 1) = 8;  // v = 8: (8 + 8) >> 4 = 1
    CHECK(sm::gc_sample(codes, at16(1, 1)) == 1);
    codes.at(1, 1) = 7;  // v = 7: (7 + 8) >> 4 = 0
    CHECK(sm::gc_sample(codes, at16(1, 1)) == 0);
    codes.at(0, 0) = 15;
    codes.at(1, 0) = 15;
    codes.at(0, 1) = 15;
    codes.at(1, 1) = 15;  // v = 256 * 15: exactly 240
    CHECK(sm::gc_sample(codes, at16(1, 1)) == 240);
  }
  SECTION("(9/16, 3/16) with all four neighbours") {
    codes.at(0, 0) = 1;
    codes.at(1, 0) = 2;
    codes.at(0, 1) = 4;
    codes.at(1, 1) = 8;
    // top = 16 + 9 = 25, bot = 64 + 36 = 100, v = 400 + 3 * 75 = 625, (625 + 8) >> 4 = 39
    CHECK(sm::gc_sample(codes, at16(9, 3)) == 39);
  }
}

TEST_CASE("samples outside the image clamp the coordinate into it", "[gc][golden]") {
  auto g = sm::test::rng(23);
  const auto codes = sm::test::random_image<std::uint8_t>(6, 5, 0, 15, g);
  CHECK(sm::gc_sample(codes, at16(-100, 20)) == sm::gc_sample(codes, at16(0, 20)));
  CHECK(sm::gc_sample(codes, at16(-1, -1)) == 16 * codes.at(0, 0));
  CHECK(sm::gc_sample(codes, at16(16 * 5 + 7, 16 * 4 + 300)) == 16 * codes.at(5, 4));
  CHECK(sm::gc_sample(codes, at16(16 * 5 + 9, 8)) == sm::gc_sample(codes, at16(16 * 5, 8)));
}

TEST_CASE("table entries beyond the margin are rejected, naming the entry", "[gc][golden]") {
  sm::GcTable t(10, 4, 2, 3);
  const int m = 16 * sm::limits::kGcMargin;
  t.at(1, 2, 7, 3) = at16(-m, 16 * 3 + m);
  CHECK_NOTHROW(t.validate());
  t.at(1, 2, 7, 3) = at16(16 * 9 + m, -m);
  CHECK_NOTHROW(t.validate());
  t.at(1, 2, 7, 3) = at16(-m - 1, 0);
  REQUIRE_THROWS_WITH(t.validate(), Catch::Contains("camera 1 disparity 2 pixel (7, 3)"));
  t.at(1, 2, 7, 3) = at16(0, 16 * 3 + m + 1);
  REQUIRE_THROWS_AS(t.validate(), std::invalid_argument);
}

TEST_CASE("table sizes are validated", "[gc][golden]") {
  REQUIRE_THROWS_WITH(sm::GcTable(0, 4, 2, 3), Catch::Contains("table width = 0"));
  REQUIRE_THROWS_WITH(sm::GcTable(4, 4, 7, 3), Catch::Contains("table cameras = 7"));
  REQUIRE_THROWS_WITH(sm::GcTable(4, 4, 2, 0), Catch::Contains("table disparities = 0"));
  REQUIRE_THROWS_WITH(sm::GcTable(2048, 2048, 6, 256), Catch::Contains("table bytes"));
}
