// SPDX-License-Identifier: MIT
// The fused match stage equals the composition of the unit functions on random inputs and tables;
// a scene with one known disparity is found; parameters are validated when built; the front end
// split between threads equals its unit functions.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "../common/units.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/golden/table_source.hpp"

using sm::test::match_by_units;
using sm::test::require_equal;

TEST_CASE("match equals the composition of gc_remap, sad, ssad and min_find",
          "[pipeline][golden]") {
  const int cameras = GENERATE(2, 3, 6);
  const int window = GENERATE(1, 3, 13);
  const int disparities = GENERATE(1, 2, 7);
  const int kind =
      GENERATE(0, 1, 2);  // 0 pure shifts, 1 random entries, 2 shifts with a few random rows
  auto g = sm::test::rng(
      static_cast<std::uint32_t>(cameras * 1000 + window * 10 + disparities + kind * 7919));
  const int w = 23, h = 15;
  const sm::PipelineParams p = sm::test::match_params(w, h, cameras, disparities, window);
  sm::GcTable t(w, h, cameras, disparities);
  std::uniform_int_distribution<int> coord(-16 * 30, 16 * (w + 30));
  std::uniform_int_distribution<int> shift(-16 * 12, 16 * 12);
  std::uniform_int_distribution<int> pick(0, 9);
  for (int c = 0; c < cameras; ++c) {
    for (int d = 0; d < t.planes_of(c); ++d) {
      for (int y = 0; y < h; ++y) {
        const int sx = shift(g);
        const int sy = 16 * y + shift(g) / 4;
        const bool random_row = kind == 1 || (kind == 2 && pick(g) == 0);
        for (int x = 0; x < w; ++x) {
          const int x16 = random_row ? coord(g) : 16 * x + sx;
          const int y16 = random_row ? coord(g) * h / w : sy;
          t.at(c, d, x, y) =
              sm::GcEntry{static_cast<std::int16_t>(x16), static_cast<std::int16_t>(y16)};
        }
      }
    }
  }
  const sm::PipelineConfig cfg = sm::PipelineConfig::make(p, std::move(t));
  std::vector<sm::GreyImage> codes;
  for (int c = 0; c < cameras; ++c)
    codes.push_back(sm::test::random_image<std::uint8_t>(w, h, 0, 15, g));
  INFO("cameras " << cameras << " window " << window << " disparities " << disparities << " kind "
                  << kind);
  require_equal(match_by_units(cfg, codes), sm::match(cfg, codes));
}

TEST_CASE("a scene shifted by one known disparity is matched at that disparity",
          "[pipeline][golden]") {
  // Camera c at baseline (b_c, 0) sees the base texture moved by b_c * 5 px: SSAD(5) = 0.
  auto g = sm::test::rng(31);
  const int w = 80, h = 24, d0 = 5;
  const std::vector<int> b{1, 2, -1};
  const auto tex = sm::test::random_image<std::uint8_t>(w + 40, h, 0, 255, g);
  std::vector<sm::GreyImage> cams;
  for (int c = 0; c < 4; ++c) {
    const int bc = c == 0 ? 0 : b[static_cast<std::size_t>(c - 1)];
    sm::GreyImage img(w, h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) img.at(x, y) = tex.at(x + 20 + bc * d0, y);
    }
    cams.push_back(img);
  }
  sm::PipelineParams p;
  p.num_cameras = 4;
  p.width = w;
  p.height = h;
  p.disparities = 12;
  p.window = 5;
  sm::GcTable t(w, h, 4, 12);
  for (int c = 1; c < 4; ++c) {
    for (int d = 0; d < 12; ++d) {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          t.at(c, d, x, y) = sm::GcEntry{
              static_cast<std::int16_t>(16 * (x - b[static_cast<std::size_t>(c - 1)] * d)),
              static_cast<std::int16_t>(16 * y)};
        }
      }
    }
  }
  const auto cfg = sm::PipelineConfig::make(p, std::move(t));
  const auto out = sm::run_pipeline(cfg, cams);
  // Pixels whose window never samples outside any camera (max |b| d = 2 * 11 = 22 px, window 2 px,
  // LoG 5 px).
  for (int y = 0; y < h; ++y) {
    for (int x = 30; x < w - 30; ++x) {
      INFO("pixel (" << x << ", " << y << ")");
      REQUIRE(out.at(x, y).disp == d0);
      REQUIRE(out.at(x, y).best == 0);
      REQUIRE(out.at(x, y).second > 0);
    }
  }
}

TEST_CASE("pipeline parameters are validated when built, naming the field", "[pipeline][golden]") {
  sm::PipelineParams p;
  p.width = 32;
  p.height = 16;
  REQUIRE_NOTHROW(p.validate());
  auto bad = [&](auto mutate, const char* what) {
    sm::PipelineParams q = p;
    mutate(q);
    REQUIRE_THROWS_WITH(q.validate(), Catch::Contains(what));
  };
  bad([](auto& q) { q.num_cameras = 7; }, "num_cameras = 7");
  bad([](auto& q) { q.num_cameras = 1; }, "num_cameras = 1");
  bad([](auto& q) { q.width = 0; }, "width = 0");
  bad([](auto& q) { q.height = 2049; }, "height = 2049");
  bad([](auto& q) { q.log_size = 9 + 8; }, "log_size = 17");
  bad([](auto& q) { q.log_size = 10; }, "log_size = 10 must be odd");
  bad([](auto& q) { q.log_sigma = 0.1; }, "log_sigma");
  bad([](auto& q) { q.compress_scale = 0; }, "compress_scale = 0");
  bad([](auto& q) { q.disparities = 0; }, "disparities = 0");
  bad([](auto& q) { q.disparities = 257; }, "disparities = 257");
  bad([](auto& q) { q.window = 14; }, "window = 14");
  bad([](auto& q) { q.window = 12; }, "window = 12 must be odd");

  SECTION("a table of the wrong shape is rejected") {
    REQUIRE_THROWS_WITH(sm::PipelineConfig::make(p, sm::GcTable(31, 16, 2, 64)),
                        Catch::Contains("table size"));
    REQUIRE_THROWS_WITH(sm::PipelineConfig::make(p, sm::GcTable(32, 16, 3, 64)),
                        Catch::Contains("table cameras"));
    REQUIRE_THROWS_WITH(sm::PipelineConfig::make(p, sm::GcTable(32, 16, 2, 63)),
                        Catch::Contains("table disparities"));
  }
  SECTION("cameras that do not match the configuration are rejected") {
    const auto cfg = sm::PipelineConfig::make(p, sm::GcTable(32, 16, 2, 64));
    REQUIRE_THROWS_WITH(sm::run_pipeline(cfg, std::vector<sm::GreyImage>(3, sm::GreyImage(32, 16))),
                        Catch::Contains("cameras = 3"));
    REQUIRE_THROWS_WITH(sm::run_pipeline(cfg, std::vector<sm::GreyImage>(2, sm::GreyImage(30, 16))),
                        Catch::Contains("30x16"));
  }
}

TEST_CASE("the front end split into row bands per thread equals the unit functions",
          "[pipeline][golden]") {
  // Each thread takes one row band of every camera (digitizer, then LoG and compressor, whose
  // bands read the rows around them): every band boundary, heights below the thread count, LoG
  // sizes 3..15, colour and grey inputs.
  const int cameras = GENERATE(2, 5);
  const int threads = GENERATE(1, 2, 3, 7);
  const bool colour = GENERATE(true, false);
  auto g = sm::test::rng(static_cast<std::uint32_t>(5000 + cameras * 100 + threads * 2 + colour));
  std::uniform_int_distribution<int> width(1, 40), height(1, 20), half(1, 7);
  const int w = width(g), h = height(g);
  sm::PipelineParams p = sm::test::match_params(w, h, cameras, 3, 3);
  p.log_size = 2 * half(g) + 1;
  const sm::PipelineConfig cfg = sm::PipelineConfig::make_front(p);
  const sm::ShiftSource src(w, h, cameras, 3, std::vector<std::int32_t>((cameras - 1) * 3, 16),
                            std::vector<std::int32_t>((cameras - 1) * 3, -16));
  std::vector<sm::RgbImage> rgb;
  std::vector<sm::GreyImage> grey;
  for (int c = 0; c < cameras; ++c) {
    const auto ch = [&] { return sm::test::random_image<std::uint8_t>(w, h, 0, 255, g); };
    const sm::GreyImage r = ch(), gr = ch(), b = ch();
    sm::RgbImage img(w, h);
    for (std::size_t i = 0; i < img.size(); ++i)
      img.data()[i] = sm::Rgb{r.data()[i], gr.data()[i], b.data()[i]};
    rgb.push_back(img);
    grey.push_back(r);
  }
  INFO("cameras " << cameras << " threads " << threads << " " << w << "x" << h << " LoG "
                  << p.log_size << (colour ? " colour" : " grey"));
  sm::PipelineTrace trace;
  const sm::Image<sm::MinFindOut> got = colour ? sm::run_pipeline(cfg, src, rgb, threads, &trace)
                                               : sm::run_pipeline(cfg, src, grey, threads, &trace);
  const std::vector<sm::GreyImage> expect_grey = colour ? sm::digitize(rgb) : grey;
  REQUIRE(trace.grey.size() == static_cast<std::size_t>(cameras));
  std::vector<sm::GreyImage> codes;
  for (std::size_t c = 0; c < expect_grey.size(); ++c) {
    const sm::Image<std::int32_t> response = sm::log_convolve(expect_grey[c], cfg.kernel);
    codes.push_back(sm::compress(response, cfg.compress));
    REQUIRE(trace.grey[c].pixels() == expect_grey[c].pixels());
    REQUIRE(trace.response[c].pixels() == response.pixels());
    REQUIRE(trace.codes[c].pixels() == codes.back().pixels());
  }
  // the match stage by the composition of its unit functions (the specification), not the
  // streaming matcher the pipeline itself runs
  require_equal(sm::test::match_by_units(p, src.materialise(), codes), got);
}
