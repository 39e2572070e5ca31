// SPDX-License-Identifier: MIT
// SAD and SSAD: constant images give known sums, the window is clipped at the borders.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "sm/golden/pipeline.hpp"

TEST_CASE("SAD sums |sample - base| over the non-base cameras", "[sad][golden]") {
  const sm::GreyImage base(5, 4, 100);
  const std::vector<sm::GreyImage> others{sm::GreyImage(5, 4, 130), sm::GreyImage(5, 4, 40),
                                          sm::GreyImage(5, 4, 100)};
  const auto s = sm::sad(base, others);
  for (auto v : s.pixels()) REQUIRE(v == 30 + 60 + 0);
  SECTION("the largest SAD: five cameras at 240 against 0") {
    const auto m =
        sm::sad(sm::GreyImage(2, 2, 0), std::vector<sm::GreyImage>(5, sm::GreyImage(2, 2, 240)));
    for (auto v : m.pixels()) REQUIRE(v == 1200);
  }
}

TEST_CASE("SSAD of a constant SAD plane counts the in-image window pixels", "[ssad][golden]") {
  const int window = GENERATE(1, 3, 5, 13);
  const int r = window / 2;
  const int w = 20, h = 17, s = 7;
  const auto out = sm::ssad(sm::Image<std::uint16_t>(w, h, s), window);
  INFO("window " << window);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int cols = std::min(w - 1, x + r) - std::max(0, x - r) + 1;
      const int rows = std::min(h - 1, y + r) - std::max(0, y - r) + 1;
      REQUIRE(out.at(x, y) == static_cast<std::uint32_t>(s * cols * rows));
    }
  }
  CHECK(out.at(10, 8) == static_cast<std::uint32_t>(s * window * window));
  CHECK(out.at(0, 0) == static_cast<std::uint32_t>(s * (r + 1) * (r + 1)));
}

TEST_CASE("SSAD of an impulse is the window square around it", "[ssad][golden]") {
  sm::Image<std::uint16_t> sad(15, 15, 0);
  sad.at(7, 6) = 1;
  const auto out = sm::ssad(sad, 5);
  for (int y = 0; y < 15; ++y) {
    for (int x = 0; x < 15; ++x) {
      REQUIRE(out.at(x, y) == ((std::abs(x - 7) <= 2 && std::abs(y - 6) <= 2) ? 1u : 0u));
    }
  }
}

TEST_CASE("SSAD windows are odd 1..13", "[ssad][golden]") {
  const sm::Image<std::uint16_t> sad(4, 4, 1);
  REQUIRE_THROWS_WITH(sm::ssad(sad, 14), Catch::Contains("window = 14"));
  REQUIRE_THROWS_WITH(sm::ssad(sad, 15), Catch::Contains("window = 15"));
  REQUIRE_THROWS_WITH(sm::ssad(sad, 4), Catch::Contains("must be odd"));
  REQUIRE_THROWS_WITH(sm::ssad(sad, 0), Catch::Contains("window = 0"));
}
