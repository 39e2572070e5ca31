// SPDX-License-Identifier: MIT
// Digitizer: the RGB-to-grey formula by hand, camera count and size checks.
#include <catch2/catch.hpp>

#include "sm/golden/pipeline.hpp"

using sm::Rgb;

TEST_CASE("rgb_to_grey follows (77 R + 150 G + 29 B + 128) >> 8", "[digitizer][golden]") {
  CHECK(sm::rgb_to_grey(Rgb{0, 0, 0}) == 0);
  CHECK(sm::rgb_to_grey(Rgb{255, 255, 255}) == 255);
  CHECK(sm::rgb_to_grey(Rgb{255, 0, 0}) == 77);   // (19635 + 128) >> 8
  CHECK(sm::rgb_to_grey(Rgb{0, 255, 0}) == 149);  // (38250 + 128) >> 8
  CHECK(sm::rgb_to_grey(Rgb{0, 0, 255}) == 29);   // (7395 + 128) >> 8
  CHECK(sm::rgb_to_grey(Rgb{10, 20, 30}) == 18);  // (770 + 3000 + 870 + 128) >> 8 = 4768 >> 8
  SECTION("grey stays grey: the weights sum to 256") {
    for (int g = 0; g < 256; ++g) {
      const auto v = static_cast<std::uint8_t>(g);
      REQUIRE(sm::rgb_to_grey(Rgb{v, v, v}) == g);
    }
  }
}

TEST_CASE("digitize checks camera count and sizes", "[digitizer][golden]") {
  const sm::RgbImage cam(8, 6, Rgb{10, 20, 30});
  SECTION("2 and 6 cameras are legal, output is the grey image") {
    for (int n : {2, 6}) {
      const auto out = sm::digitize(std::vector<sm::RgbImage>(static_cast<std::size_t>(n), cam));
      REQUIRE(out.size() == static_cast<std::size_t>(n));
      CHECK(out[1] == sm::GreyImage(8, 6, 18));
    }
  }
  SECTION("1 and 7 cameras are rejected") {
    REQUIRE_THROWS_WITH(sm::digitize(std::vector<sm::RgbImage>(1, cam)),
                        Catch::Contains("cameras = 1"));
    REQUIRE_THROWS_WITH(sm::digitize(std::vector<sm::RgbImage>(7, cam)),
                        Catch::Contains("cameras = 7"));
  }
  SECTION("cameras of different sizes are rejected, naming the camera") {
    std::vector<sm::RgbImage> cams{cam, cam, sm::RgbImage(9, 6)};
    REQUIRE_THROWS_WITH(sm::digitize(cams), Catch::Contains("camera 2 is 9x6"));
  }
  SECTION("images larger than 2048 are rejected") {
    std::vector<sm::GreyImage> cams(2, sm::GreyImage(2049, 2));
    REQUIRE_THROWS_AS(sm::digitize(cams), std::invalid_argument);
    std::vector<sm::GreyImage> ok(2, sm::GreyImage(2048, 2));
    REQUIRE_NOTHROW(sm::digitize(ok));
  }
}
