// SPDX-License-Identifier: MIT
// The per-frame configuration (region, plane range, row offsets along epipolar steps): the fast
// match_frame against the textbook match_frame_reference on random configurations, tables (shift
// rows, explicit entries, compact), images, windows and camera counts; the whole configuration
// against the match stage without one; integer steps against a table built for the offset
// disparity; and every refused field.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "../common/random_tables.hpp"
#include "../common/units.hpp"
#include "sm/golden/frame_config.hpp"

namespace {

/// A random full table: every entry anywhere in the margin band.
sm::GcTable random_full(int w, int h, int cameras, int nd, std::mt19937& g) {
  sm::GcTable t(w, h, cameras, nd);
  const int m = sm::limits::kGcMargin * sm::limits::kSubpix;
  std::uniform_int_distribution<int> px(-m, 16 * (w - 1) + m), py(-m, 16 * (h - 1) + m);
  std::uniform_int_distribution<int> near_x(-40, 16 * w + 40), near_y(-40, 16 * h + 40);
  std::uniform_int_distribution<int> pick(0, 7);
  for (int c = 0; c < cameras; ++c) {
    for (int d = 0; d < (c == 0 ? 1 : nd); ++d) {
      for (int y = 0; y < h; ++y) {
        sm::GcEntry* e = t.row(c, d, y);
        for (int x = 0; x < w; ++x) {
          const bool far = pick(g) == 0;
          e[x] = sm::GcEntry{static_cast<std::int16_t>(far ? px(g) : near_x(g)),
                             static_cast<std::int16_t>(far ? py(g) : near_y(g))};
        }
      }
    }
  }
  return t;
}

/// A random configuration of an image w x h, table of nd planes: any region, any plane range, row
/// offsets none, constant or random (some at the limits), steps zero, integer or any Q4.12.
sm::FrameConfig random_config(int w, int h, int nd, int cameras, std::mt19937& g) {
  auto uni = [&g](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g); };
  sm::FrameConfig fc;
  fc.x0 = uni(0, w - 1);
  fc.y0 = uni(0, h - 1);
  fc.width = uni(1, w - fc.x0);
  fc.height = uni(1, h - fc.y0);
  fc.first = uni(0, nd - 1);
  fc.planes = uni(1, nd - fc.first);
  const int kind = uni(0, 3);
  if (kind > 0) {
    const int c0 = uni(0, 16 * 40);
    for (int y = 0; y < h; ++y) {
      const int pick = uni(0, 20);
      fc.row_offset16.push_back(kind == 1   ? c0
                                : pick == 0 ? sm::kMaxRowOffset16
                                : pick == 1 ? 0
                                            : uni(0, 16 * 50));
    }
  }
  if (kind > 0 || uni(0, 1) == 1) {
    for (int c = 1; c < cameras; ++c) {
      const bool integer = uni(0, 1) == 1;
      fc.steps.push_back(
          sm::EpiStep{static_cast<std::int16_t>(integer ? 4096 * uni(-2, 2) : uni(-32768, 32767)),
                      static_cast<std::int16_t>(integer ? 4096 * uni(-1, 1) : uni(-32768, 32767))});
    }
  }
  return fc;
}

}  // namespace

TEST_CASE("match_frame equals the textbook frame on random configurations", "[frame][golden]") {
  auto g = sm::test::rng(7101);
  auto uni = [&g](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g); };
  for (int trial = 0; trial < 60; ++trial) {
    const int w = uni(1, 37), h = uni(1, 23), cameras = uni(2, 6), nd = uni(1, 19);
    const int window = 2 * uni(0, 6) + 1;
    const sm::PipelineParams p = sm::test::match_params(w, h, cameras, nd, window);
    const std::vector<sm::GreyImage> codes = sm::test::random_codes(w, h, cameras, g);
    const sm::FrameConfig fc = random_config(w, h, nd, cameras, g);
    const int kind = trial % 4;
    INFO("trial " << trial << " " << w << "x" << h << " cams " << cameras << " D " << nd
                  << " window " << window << " source " << kind << " " << fc.key());
    std::unique_ptr<sm::GcSource> src;
    if (kind == 0) {
      src = std::make_unique<sm::ShiftSource>(sm::test::random_shifts(w, h, cameras, nd, g));
    } else if (kind == 1) {
      src = std::make_unique<sm::FullTableSource>(random_full(w, h, cameras, nd, g));
    } else if (kind == 2) {
      src = std::make_unique<sm::CompactSource>(sm::test::random_compact(w, h, cameras, nd, g));
    } else {  // a shift table materialised: explicit entries, saturated into the band
      src = std::make_unique<sm::FullTableSource>(
          sm::test::random_shifts(w, h, cameras, nd, g).materialise());
    }
    const auto expect = sm::match_frame_reference(p, *src, codes, fc);
    REQUIRE(expect.width() == fc.width);
    REQUIRE(expect.height() == fc.height);
    for (int threads : {1, 3}) {
      sm::test::require_equal(expect, sm::match_frame(p, *src, codes, fc, threads));
    }
  }
}

TEST_CASE("the whole configuration is the machine without one", "[frame][golden]") {
  auto g = sm::test::rng(7102);
  for (int trial = 0; trial < 8; ++trial) {
    const int w = 5 + 4 * trial, h = 3 + 2 * trial, cameras = 2 + trial % 5, nd = 1 + 3 * trial;
    const sm::PipelineParams p = sm::test::match_params(w, h, cameras, nd, 2 * (trial % 7) + 1);
    const sm::GcTable table = random_full(w, h, cameras, nd, g);
    const std::vector<sm::GreyImage> codes = sm::test::random_codes(w, h, cameras, g);
    sm::FrameConfig fc = sm::FrameConfig::whole(w, h, nd);
    REQUIRE(fc.is_whole(w, h, nd));
    // Steps without offsets move nothing.
    fc.steps.assign(static_cast<std::size_t>(cameras - 1), sm::EpiStep{4096, -8192});
    const sm::FullTableSource src(&table);
    sm::test::require_equal(sm::test::match_by_units(p, table, codes),
                            sm::match_frame(p, src, codes, fc, 2));
  }
}

TEST_CASE("integer steps and row offsets equal a table built for the offset disparity",
          "[frame][golden]") {
  // A rectified rig with cameras at integer baselines: plane k at disparity k px, row y moved by
  // off16(y) / 16 px, equals a table whose row y has plane k at k + off16(y) / 16 px.
  auto g = sm::test::rng(7103);
  auto uni = [&g](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g); };
  for (int trial = 0; trial < 12; ++trial) {
    const int w = uni(8, 40), h = uni(4, 20), nd = uni(2, 12), cameras = 3;
    const std::vector<std::pair<int, int>> base{{1, 0}, {uni(-2, 2), uni(0, 1)}};
    sm::FrameConfig fc = sm::FrameConfig::whole(w, h, nd);
    for (int y = 0; y < h; ++y) fc.row_offset16.push_back(uni(0, 16 * 20));
    sm::GcTable rect(w, h, cameras, nd), moved(w, h, cameras, nd);
    for (int c = 1; c < cameras; ++c) {
      const auto [bx, by] = base[static_cast<std::size_t>(c - 1)];
      fc.steps.push_back(sm::EpiStep{sm::epi_step_of(bx, "bx"), sm::epi_step_of(by, "by")});
      for (int k = 0; k < nd; ++k) {
        for (int y = 0; y < h; ++y) {
          const int off = fc.row_offset16[static_cast<std::size_t>(y)];
          for (int x = 0; x < w; ++x) {
            auto sat = [](int v) { return static_cast<std::int16_t>(std::clamp(v, -4096, 8000)); };
            rect.row(c, k, y)[x] =
                sm::GcEntry{sat(16 * x - 16 * k * bx), sat(16 * y - 16 * k * by)};
            moved.row(c, k, y)[x] =
                sm::GcEntry{sat(16 * x - (16 * k + off) * bx), sat(16 * y - (16 * k + off) * by)};
          }
        }
      }
    }
    const sm::PipelineParams p = sm::test::match_params(w, h, cameras, nd, 2 * uni(0, 6) + 1);
    const std::vector<sm::GreyImage> codes = sm::test::random_codes(w, h, cameras, g);
    sm::test::require_equal(sm::test::match_by_units(p, moved, codes),
                            sm::match_frame(p, sm::FullTableSource(&rect), codes, fc));
  }
}

TEST_CASE("a bad frame configuration names its field", "[frame][golden]") {
  const int w = 20, h = 10, nd = 8, cams = 3;
  auto bad = [&](auto edit, const char* what) {
    sm::FrameConfig fc = sm::FrameConfig::whole(w, h, nd);
    edit(fc);
    REQUIRE_THROWS_WITH(fc.validate(w, h, nd, cams), Catch::Contains(what));
  };
  bad([](sm::FrameConfig& f) { f.x0 = -1; }, "frame x0 = -1");
  bad([](sm::FrameConfig& f) { f.x0 = 5; }, "frame width = 20");
  bad([](sm::FrameConfig& f) { f.height = 0; }, "frame height = 0");
  bad([](sm::FrameConfig& f) { f.y0 = 10; }, "frame y0 = 10");
  bad([](sm::FrameConfig& f) { f.first = 8; }, "frame first plane = 8");
  bad([](sm::FrameConfig& f) { f.first = 1; }, "frame planes = 8");
  bad([](sm::FrameConfig& f) { f.row_offset16.assign(9, 0); }, "frame row offsets = 9");
  bad(
      [](sm::FrameConfig& f) {
        f.row_offset16.assign(10, 0);
        f.row_offset16[4] = 32768;
      },
      "frame row offset of row 4 = 32768");
  bad([](sm::FrameConfig& f) { f.steps.assign(1, {}); }, "frame epipolar steps = 1");
  REQUIRE_THROWS_WITH(sm::epi_step_of(8.0, "bx"), Catch::Contains("bx = 8"));
  REQUIRE_THROWS_WITH(sm::epi_step_of(std::nan(""), "by"), Catch::Contains("by = nan"));
  REQUIRE(sm::epi_step_of(-0.5, "b") == -2048);
  REQUIRE(sm::epi_shift(3, 2048) == 2);    // 1.5 rounds up
  REQUIRE(sm::epi_shift(3, -2048) == -1);  // -1.5 rounds up to -1
}
