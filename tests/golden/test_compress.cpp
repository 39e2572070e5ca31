// SPDX-License-Identifier: MIT
// Compressor: the default curve's thresholds by hand, sign symmetry, saturation, validation.
#include <catch2/catch.hpp>

#include "../common/random.hpp"

#include "sm/golden/pipeline.hpp"

TEST_CASE("default compressor thresholds follow 8 s atanh(k / 8)", "[compress][golden]") {
  const sm::CompressTable t = sm::make_compress_table(1000);
  // round(8000 atanh(k / 8)), k = 1..7, worked out with a calculator.
  const std::int32_t pos[7] = {1005, 2043, 3154, 4394, 5865, 7784, 10832};
  CHECK(t.threshold[7] == 0);
  for (int k = 1; k <= 7; ++k) {
    CHECK(t.threshold[static_cast<std::size_t>(7 + k)] == pos[k - 1]);
    CHECK(t.threshold[static_cast<std::size_t>(7 - k)] == 1 - pos[k - 1]);
  }
}

TEST_CASE("compressor codes are monotone, sign-symmetric and saturate", "[compress][golden]") {
  const int scale = GENERATE(1, 7, 700, 32767);
  const sm::CompressTable t = sm::make_compress_table(scale);
  INFO("scale " << scale);
  CHECK(sm::compress_one(0, t) == 8);
  CHECK(sm::compress_one(-1, t) == 7);
  CHECK(sm::compress_one(-(1 << 19), t) == 0);
  CHECK(sm::compress_one((1 << 19) - 1, t) == 15);
  int last = 0;
  for (std::int32_t r = -20 * scale - 50; r <= 20 * scale + 50; r += std::max(1, scale / 8)) {
    const int c = sm::compress_one(r, t);
    REQUIRE(c >= last);
    last = c;
    if (r > 0) REQUIRE(sm::compress_one(-r, t) == 15 - c);
  }
}

TEST_CASE("compress maps every pixel through the table", "[compress][golden]") {
  sm::Image<std::int32_t> resp(3, 1);
  resp.at(0, 0) = -5000;
  resp.at(1, 0) = 0;
  resp.at(2, 0) = 1005;
  const auto codes = sm::compress(resp, sm::make_compress_table(1000));
  CHECK(codes.at(0, 0) == 3);  // -5000 >= 1 - 5865 but < 1 - 4394: 7 - 4
  CHECK(codes.at(1, 0) == 8);
  CHECK(codes.at(2, 0) == 9);
}

TEST_CASE("compress equals compress_one on every pixel of random responses", "[compress][golden]") {
  auto g = sm::test::rng(55);
  const int lim = (1 << (sm::limits::kLogRespBits - 1)) - 1;
  for (int scale : {1, 37, 700, 32767}) {
    const auto resp = sm::test::random_image<std::int32_t>(67, 5, -lim - 1, lim, g);
    const sm::CompressTable t = sm::make_compress_table(scale);
    const sm::GreyImage codes = sm::compress(resp, t);
    for (std::size_t i = 0; i < resp.size(); ++i) {
      REQUIRE(int{codes.data()[i]} == int{sm::compress_one(resp.data()[i], t)});
    }
  }
}

TEST_CASE("compressor tables are validated", "[compress][golden]") {
  REQUIRE_THROWS_WITH(sm::make_compress_table(0), Catch::Contains("compress_scale = 0"));
  REQUIRE_THROWS_WITH(sm::make_compress_table(32768), Catch::Contains("compress_scale = 32768"));
  sm::CompressTable t = sm::make_compress_table(10);
  t.threshold[9] = t.threshold[8];
  REQUIRE_THROWS_WITH(t.validate(), Catch::Contains("threshold[9]"));
}
