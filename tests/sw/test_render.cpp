// SPDX-License-Identifier: MIT
// Renderer: ground truth from the scene geometry by hand, and views that agree with it.
#include <cmath>

#include <catch2/catch.hpp>

#include "sm/golden/pipeline.hpp"
#include "sm/sw/eval.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/post.hpp"
#include "sm/sw/render.hpp"

TEST_CASE("ground truth is f B / z of the surface hit", "[render][sw]") {
  sm::render::Rig rig = sm::render::default_rig();
  rig.supersample = 1;
  rig.noise_sigma = 0;
  const auto r = sm::render::render(sm::render::default_scene(), rig);
  REQUIRE(r.images.size() == 3);
  REQUIRE(r.gt16.same_size(384, 288));
  // Pixel (191, 10) sees the back wall at z = 12: d = 400 * 0.1 / 12 px.
  CHECK(r.gt16.at(191, 10) == std::lround(16 * 40.0 / 12));
  // The front face of box b (x 0.1..0.9 m, y -0.6..1.2 m, z = 2.5 m) covers x = 191.5 + 400 x / 2.5.
  CHECK(r.gt16.at(270, 150) == std::lround(16 * 40.0 / 2.5));
  // The ground (y = 1.2 m) at the bottom row, left of every box: z = 400 * 1.2 / (287 - 143.5).
  CHECK(r.gt16.at(10, 287) == std::lround(16 * 40.0 * 143.5 / (400 * 1.2)));
  CHECK(r.max_disparity == Approx(16.0).margin(1e-9));
}

TEST_CASE("other views show the base pixel at x - bx d", "[render][sw]") {
  sm::render::Rig rig = sm::render::default_rig();
  rig.supersample = 1;
  rig.noise_sigma = 0;
  const auto r = sm::render::render(sm::render::default_scene(), rig);
  const auto base = sm::digitize(r.images);
  double err_true = 0, err_off = 0;
  int n = 0;
  for (int y = 20; y < 268; y += 3) {
    for (int x = 40; x < 344; x += 3) {
      const double d = r.gt16.at(x, y) / 16.0;
      for (int c = 1; c < 3; ++c) {
        const double bx = rig.cameras[static_cast<std::size_t>(c - 1)].bx;
        const int xt = static_cast<int>(std::lround(x - bx * d));
        const int xo = static_cast<int>(std::lround(x - bx * (d + 3)));
        err_true += std::abs(base[0].at(x, y) - base[static_cast<std::size_t>(c)].at(xt, y));
        err_off += std::abs(base[0].at(x, y) - base[static_cast<std::size_t>(c)].at(xo, y));
        ++n;
      }
    }
  }
  // Rounding d to a pixel and occlusions leave a small residue; a wrong disparity does not match.
  CHECK(err_true / n < 0.35 * err_off / n);
}

TEST_CASE("rig parameters are validated", "[render][sw]") {
  sm::render::Rig rig = sm::render::default_rig();
  rig.cameras.clear();
  REQUIRE_THROWS_WITH(rig.validate(), Catch::Contains("rig cameras = 1"));
  rig = sm::render::default_rig();
  rig.width = 0;
  REQUIRE_THROWS_AS(rig.validate(), std::invalid_argument);
  rig = sm::render::default_rig();
  rig.supersample = 9;
  REQUIRE_THROWS_WITH(rig.validate(), Catch::Contains("supersample = 9"));
}

TEST_CASE("an L-shaped trinocular rig renders and matches end to end", "[render][sw]") {
  // Base, one camera to the right (1, 0) and one below (0, 1): the vertical pair sees the boxes'
  // horizontal edges that a line rig cannot.
  sm::render::Rig rig = sm::render::default_rig();
  rig.cameras = {sm::lut::Baseline{1, 0}, sm::lut::Baseline{0, 1}};
  rig.width = 192;
  rig.height = 144;
  rig.focal_px = 200;
  const auto r = sm::render::render(sm::render::default_scene(), rig);
  sm::PipelineParams p;
  p.num_cameras = 3;
  p.width = rig.width;
  p.height = rig.height;
  p.disparities = 16;
  const auto cfg = sm::PipelineConfig::make(
      p, sm::lut::rectified_table(p.width, p.height, rig.cameras, p.disparities));
  const auto disp = sm::post::to_disparity16(sm::run_pipeline(cfg, r.images), {});
  const auto s = sm::eval::score(disp, r.gt16, 16, 8);
  INFO("bad>1 " << s.bad1);
  CHECK(s.known > 15000);
  CHECK(s.bad1 < 0.08);
}
