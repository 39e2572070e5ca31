// SPDX-License-Identifier: MIT
// Confidence measures worked out by hand: the texture measure on ramps, SSAD sharpness, the peak
// ratio, the combined measure's three factors, and the bad-pixel-against-coverage curve (with
// ties); every rejected input.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "../common/min_find_out.hpp"
#include "sm/sw/confidence.hpp"

using sm::limits::kSsadNone;
namespace conf = sm::confidence;

namespace {

using sm::test::min_find_out;

conf::Options options(std::vector<sm::lut::Baseline> b) {
  conf::Options o;
  o.baselines = std::move(b);
  return o;
}

}  // namespace

TEST_CASE("texture measure: the slope of a ramp along the epipolar direction", "[confidence][sw]") {
  // grey = 3 x + 2 y + 10: the smoothed derivative along x is 3 grey levels / px, along y 2.
  sm::GreyImage ramp(40, 40);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 40; ++x) ramp.at(x, y) = static_cast<std::uint8_t>(3 * x + 2 * y + 10);
  }
  const auto horizontal = conf::texture(ramp, options({{1, 0}, {-1, 0}}));
  CHECK(horizontal.at(20, 20) == Approx(3.0).epsilon(1e-4));
  const auto vertical = conf::texture(ramp, options({{0, 1}}));
  CHECK(vertical.at(20, 20) == Approx(2.0).epsilon(1e-4));
  const auto el = conf::texture(ramp, options({{1, 0}, {0, 0.5}}));
  CHECK(el.at(20, 20) == Approx(3.0).epsilon(1e-4));  // the larger of the two directions
  const auto diagonal = conf::texture(ramp, options({{1, 1}}));
  CHECK(diagonal.at(20, 20) == Approx(5.0 / std::sqrt(2.0)).epsilon(1e-4));
  // A flat image has no texture; the replicated border keeps the edge of a ramp finite.
  const sm::GreyImage flat(16, 16, 90);
  CHECK(conf::texture(flat, options({{1, 0}})).at(8, 8) == Approx(0.0).margin(1e-4));
}

TEST_CASE("SSAD sharpness and peak ratio by hand", "[confidence][sw]") {
  sm::Image<sm::MinFindOut> m(5, 1);
  m.at(0, 0) = min_find_out(4, 30, 10, 20, 50);
  m.at(1, 0) = min_find_out(0, kSsadNone, 10, 25, 40);  // left end of the range
  m.at(2, 0) = min_find_out(7, 16, 10, kSsadNone, 12);  // right end
  m.at(3, 0) = min_find_out(3, 9, 0, 9, 6);             // C1 = 0 counts as 1
  m.at(4, 0) = min_find_out(1, 30, 20, 40, kSsadNone);  // no C2
  const auto s = conf::sharpness(m);
  CHECK(s.at(0, 0) == 30.0f);  // 30 + 20 - 2 * 10
  CHECK(s.at(1, 0) == 30.0f);  // 2 (25 - 10)
  CHECK(s.at(2, 0) == 12.0f);  // 2 (16 - 10)
  const auto p = conf::peak_ratio(m);
  CHECK(p.at(0, 0) == Approx(4.0));  // (50 - 10) / 10
  CHECK(p.at(2, 0) == Approx(0.2));
  CHECK(p.at(3, 0) == Approx(6.0));
  CHECK(std::isinf(p.at(4, 0)));
}

TEST_CASE("combined measure: margin x texture x edge factors", "[confidence][sw]") {
  conf::Options o = options({{1, 0}, {2, 0}});  // 2 pairs
  o.window = 3;
  o.ssad_floor = 2.0;  // F = 2 * 9 * 2 = 36
  o.texture_half = 1.0;
  o.edge_factor = 0.25;
  o.edge_jump = 2;
  sm::Image<sm::MinFindOut> m(12, 5, min_find_out(5, 200, 100, 200, 300));
  sm::Image<float> tex(12, 5, 2.0f);  // windowed mean 2: factor 4 / (4 + 1) = 0.8
  // A depth jump: columns 8.. are 3 indices nearer. The near side of the jump is column 8; half
  // a window (1 px) around it is columns 7..9.
  for (int y = 0; y < 5; ++y) {
    for (int x = 8; x < 12; ++x) m.at(x, y).disp = 8;
  }
  m.at(2, 2).second = kSsadNone;  // no competitor: margin factor 1
  const auto c = conf::combined(m, tex, o);
  const double margin = (300.0 - 100) / (300 + 36);  // m / (1 + m), m = 200 / 136
  CHECK(c.at(3, 2) == Approx(margin * 0.8));
  CHECK(c.at(2, 2) == Approx(0.8));
  CHECK(c.at(6, 2) == Approx(margin * 0.8));         // far side: 2 columns from the near side
  CHECK(c.at(7, 2) == Approx(margin * 0.8 * 0.25));  // within half a window of column 8
  CHECK(c.at(9, 2) == Approx(margin * 0.8 * 0.25));
  CHECK(c.at(10, 2) == Approx(margin * 0.8));
  o.edge_jump = 4;  // a 3-index step is no jump then
  CHECK(conf::combined(m, tex, o).at(8, 2) == Approx(margin * 0.8));
  // Featureless: C1 = C2 = 0 and no texture give 0, not NaN.
  sm::Image<sm::MinFindOut> z(3, 3, min_find_out(1, 0, 0, 0, 0));
  const auto cz = conf::combined(z, sm::Image<float>(3, 3, 0.0f), o);
  CHECK(cz.at(1, 1) == 0.0f);
}

TEST_CASE("bad-pixel rate against coverage, ties broken at random on average", "[confidence][sw]") {
  // 10 known pixels in a row (no border); estimates 0 px, truth 0 or 5 px (bad where 5).
  const int n = 10;
  sm::Image<float> c(n, 1);
  sm::Image<std::uint16_t> disp(n, 1, 0), gt(n, 1);
  const bool bad[n] = {false, false, true, false, true, false, false, true, true, false};
  for (int x = 0; x < n; ++x) {
    c.at(x, 0) = static_cast<float>(n - x);                              // most confident first
    gt.at(x, 0) = static_cast<std::uint16_t>(bad[x] ? 5 * 16 : 16 / 2);  // 0.5 px: good
  }
  const auto r = conf::bad_vs_coverage(c, disp, gt, 16, {0.2, 0.5, 0.9, 1.0}, 0);
  REQUIRE(r.size() == 4);
  CHECK(r[0].kept == 2);
  CHECK(r[0].bad_rate == 0.0);
  CHECK(r[1].bad_rate == Approx(2.0 / 5));  // pixels 0..4: bad 2, 4
  CHECK(r[2].bad_rate == Approx(4.0 / 9));  // pixels 0..8
  CHECK(r[3].bad_rate == Approx(4.0 / 10));
  CHECK(r[1].threshold == 6.0f);
  // All tied: every coverage sees the overall rate, whatever the pixel order.
  const sm::Image<float> same(n, 1, 1.0f);
  for (const auto& p : conf::bad_vs_coverage(same, disp, gt, 16, {0.1, 0.5, 1.0}, 0)) {
    CHECK(p.bad_rate == Approx(0.4));
  }
  // Invalid estimates are bad; unknown truth (0) is left out.
  disp.at(0, 0) = sm::limits::kDispInvalid;
  gt.at(9, 0) = 0;
  const auto inv = conf::bad_vs_coverage(c, disp, gt, 16, {1.0 / 9}, 0);
  CHECK(inv[0].kept == 1);
  CHECK(inv[0].bad_rate == 1.0);
}

TEST_CASE("confidence inputs and options are checked", "[confidence][sw]") {
  const sm::Image<float> c(4, 4, 1.0f);
  const sm::Image<std::uint16_t> d(4, 4, 16), gt(4, 4, 16), gt5(5, 4, 16);
  REQUIRE_THROWS_WITH(conf::bad_vs_coverage(c, d, gt5, 16, {0.5}, 0),
                      Catch::Contains("ground truth is 5x4 but the disparity is 4x4"));
  REQUIRE_THROWS_WITH(conf::bad_vs_coverage(sm::Image<float>(3, 4), d, gt, 16, {0.5}, 0),
                      Catch::Contains("confidence is 3x4"));
  REQUIRE_THROWS_WITH(conf::bad_vs_coverage(c, d, gt, 16, {1.5}, 0),
                      Catch::Contains("coverage = 1.5"));
  REQUIRE_THROWS_WITH(conf::bad_vs_coverage(c, d, gt, 0, {0.5}, 0),
                      Catch::Contains("gt_scale = 0"));
  REQUIRE_THROWS_WITH(conf::bad_vs_coverage(sm::Image<float>(), d, gt, 16, {0.5}, 0),
                      Catch::Contains("empty"));
  REQUIRE_THROWS_WITH(conf::bad_vs_coverage(c, d, sm::Image<std::uint16_t>(4, 4, 0), 16, {0.5}, 0),
                      Catch::Contains("no known"));
  conf::Options o = options({{1, 0}});
  const sm::Image<sm::MinFindOut> m(4, 4);
  const sm::GreyImage base5(5, 4);
  REQUIRE_THROWS_WITH(conf::compute(base5, m, o),
                      Catch::Contains("base image is 5x4 but the min-finder output is 4x4"));
  REQUIRE_THROWS_WITH(conf::compute(sm::GreyImage(), sm::Image<sm::MinFindOut>(), o),
                      Catch::Contains("min-finder output is empty"));
  REQUIRE_THROWS_WITH(conf::combined(m, sm::Image<float>(4, 5), o),
                      Catch::Contains("texture map is 4x5"));
  o.window = 4;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("confidence window = 4"));
  o = options({});
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("confidence baselines = 0"));
  o = options({{0, 0}});
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("baseline #1 is (0, 0)"));
  o = options({{1, 0}});
  o.sigma = 9;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("confidence sigma = 9"));
  o = options({{1, 0}});
  o.edge_factor = 0;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("edge_factor"));
  o = options({{1, 0}});
  o.texture_half = -1;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("texture_half"));
}
