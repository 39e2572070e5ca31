// SPDX-License-Identifier: MIT
// LoG convolver: kernel properties, impulse response, constant images, replicated borders.
#include <algorithm>

#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "sm/golden/pipeline.hpp"

TEST_CASE("LoG kernels are zero-sum, symmetric, positive-centred and in range", "[log][golden]") {
  const int size = GENERATE(3, 5, 7, 9, 11, 13, 15);
  const double sigma = GENERATE(0.5, 1.0, 2.0, 4.0);
  const sm::LogKernel k = sm::make_log_kernel(size, sigma);
  INFO("size " << size << " sigma " << sigma);
  REQUIRE(k.size == size);
  int sum = 0;
  for (auto c : k.coef) {
    sum += c;
    REQUIRE(std::abs(int{c}) < 2048);
  }
  CHECK(sum == 0);
  const int r = size / 2;
  CHECK(k.at(r, r) > 0);
  CHECK(k.at(r, r) == *std::max_element(k.coef.begin(), k.coef.end()));
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      REQUIRE(k.at(x, y) == k.at(size - 1 - x, y));
      REQUIRE(k.at(x, y) == k.at(y, x));
    }
  }
  // Rounding moves the positive sum by at most half a unit per coefficient.
  CHECK(std::abs(k.positive_sum() - 1024) <= size * size / 2 + 1);
}

TEST_CASE("LoG of an impulse is the kernel scaled by the impulse", "[log][golden]") {
  const sm::LogKernel k = sm::make_log_kernel(11, 1.0);
  sm::GreyImage img(31, 29, 0);
  img.at(15, 14) = 255;
  const auto out = sm::log_convolve(img, k);
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      const int dx = x - 15, dy = y - 14;
      const int expect = (std::abs(dx) <= 5 && std::abs(dy) <= 5) ? 255 * k.at(5 - dx, 5 - dy) : 0;
      REQUIRE(out.at(x, y) == expect);
    }
  }
}

TEST_CASE("LoG of a constant image is zero, borders included", "[log][golden]") {
  const int size = GENERATE(3, 11, 15);
  const auto out = sm::log_convolve(sm::GreyImage(9, 5, 200), sm::make_log_kernel(size, 1.5));
  for (auto v : out.pixels()) REQUIRE(v == 0);
}

TEST_CASE("LoG borders replicate the edge pixels", "[log][golden]") {
  auto g = sm::test::rng(11);
  const sm::GreyImage img = sm::test::random_image<std::uint8_t>(13, 7, 0, 255, g);
  const sm::LogKernel k = sm::make_log_kernel(7, 1.0);
  const auto out = sm::log_convolve(img, k);
  // Direct sum with clamped coordinates, the definition in docs/pipeline.md.
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      int acc = 0;
      for (int ky = 0; ky < 7; ++ky) {
        for (int kx = 0; kx < 7; ++kx) {
          const int sx = std::clamp(x + kx - 3, 0, img.width() - 1);
          const int sy = std::clamp(y + ky - 3, 0, img.height() - 1);
          acc += k.at(kx, ky) * img.at(sx, sy);
        }
      }
      REQUIRE(out.at(x, y) == acc);
    }
  }
}

TEST_CASE("log_convolve equals the convolution sum, symmetric and asymmetric kernels",
          "[log][golden]") {
  auto g = sm::test::rng(31);
  for (int size : {3, 7, 11, 15}) {
    for (bool skew : {false, true}) {
      sm::LogKernel k = sm::make_log_kernel(size, 1.3);
      if (skew) k.coef[1] = static_cast<std::int16_t>(k.coef[1] + 3);  // breaks the mirror
      const int w = 1 + size * 2, h = 2 + size;
      const sm::GreyImage img = sm::test::random_image<std::uint8_t>(w, h, 0, 255, g);
      const sm::Image<std::int32_t> got = sm::log_convolve(img, k);
      const int r = size / 2;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          std::int32_t sum = 0;
          for (int ky = 0; ky < size; ++ky) {
            for (int kx = 0; kx < size; ++kx) {
              sum += k.at(kx, ky) *
                     img.at(std::clamp(x + kx - r, 0, w - 1), std::clamp(y + ky - r, 0, h - 1));
            }
          }
          INFO("size " << size << " skew " << skew << " at " << x << ", " << y);
          REQUIRE(got.at(x, y) == sum);
        }
      }
    }
  }
}

TEST_CASE("LoG parameters are validated", "[log][golden]") {
  REQUIRE_THROWS_WITH(sm::make_log_kernel(2, 1.0), Catch::Contains("log_size = 2"));
  REQUIRE_THROWS_WITH(sm::make_log_kernel(17, 1.0), Catch::Contains("log_size = 17"));
  REQUIRE_THROWS_WITH(sm::make_log_kernel(8, 1.0), Catch::Contains("must be odd"));
  REQUIRE_THROWS_WITH(sm::make_log_kernel(11, 0.4), Catch::Contains("log_sigma"));
  REQUIRE_THROWS_WITH(sm::make_log_kernel(11, 4.5), Catch::Contains("log_sigma"));
}
