// SPDX-License-Identifier: MIT
// The fast paths against the unit functions: the row sampler against gc_sample, the bounded match
// stage (shift and compact sources, 16- and 32-bit sums, 1..7 threads) against the composition of
// gc_remap, sad, ssad and min_find, on random inputs, sizes (every lane boundary of the fused
// window-sum and min-finder kernel), windows 1..13 and 2..6 cameras.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "../common/random_tables.hpp"
#include "../common/units.hpp"
#include "sm/golden/compact.hpp"
#include "sm/golden/table_source.hpp"

using sm::test::random_codes;
using sm::test::random_compact;
using sm::test::random_shifts;

TEST_CASE("the row sampler equals gc_sample on shift rows and on explicit rows",
          "[table_source][golden]") {
  auto g = sm::test::rng(101);
  std::uniform_int_distribution<int> size(1, 70);
  std::uniform_int_distribution<int> coord(-16 * 300, 16 * 300);
  std::uniform_int_distribution<int> pick(0, 3);
  for (int trial = 0; trial < 200; ++trial) {
    const int w = size(g), h = size(g) / 3 + 1;
    const sm::GreyImage codes = sm::test::random_image<std::uint8_t>(w, h, 0, 15, g);
    const sm::RowSampler sampler(codes);
    sm::GcRow row;
    std::vector<sm::GcEntry> entries(static_cast<std::size_t>(w));
    const int x0 = coord(g), y0 = coord(g) / 8;
    const int kind = pick(g);  // 0 shift, 1 explicit shift, 2 random entries, 3 far shift
    for (int x = 0; x < w; ++x) {
      const int x16 = kind == 2 ? coord(g) : x0 + 16 * x;
      entries[static_cast<std::size_t>(x)] =
          sm::GcEntry{static_cast<std::int16_t>(std::clamp(x16, -32768, 32767)),
                      static_cast<std::int16_t>(kind == 2 ? coord(g) / 8 : y0)};
    }
    if (kind == 0 || kind == 3) {
      row.shift = true;
      row.x16 = kind == 3 ? x0 * 200 : x0;
      row.y16 = kind == 3 ? -y0 * 300 : y0;
    } else {
      row.entries = entries.data();
    }
    std::vector<std::uint8_t> got(static_cast<std::size_t>(w));
    sampler.sample(row, got.data());
    for (int x = 0; x < w; ++x) {
      const sm::GcEntry e =
          row.shift
              ? sm::GcEntry{static_cast<std::int16_t>(std::clamp(row.x16 + 16 * x, -32768, 32767)),
                            static_cast<std::int16_t>(std::clamp(row.y16, -32768, 32767))}
              : entries[static_cast<std::size_t>(x)];
      INFO("trial " << trial << " kind " << kind << " size " << w << "x" << h << " x " << x);
      REQUIRE(int{got[static_cast<std::size_t>(x)]} == int{sm::gc_sample(codes, e)});
    }
  }
}

TEST_CASE("the bounded match stage equals the unit functions: shift source",
          "[table_source][golden]") {
  const int cameras = GENERATE(2, 3, 4, 5, 6);
  const int window = GENERATE(1, 3, 5, 7, 9, 11, 13);
  auto g = sm::test::rng(static_cast<std::uint32_t>(2000 + cameras * 20 + window));
  std::uniform_int_distribution<int> size(1, 41), disp(1, 9), thr(1, 7);
  const int w = size(g), h = size(g) / 2 + 1, nd = disp(g), threads = thr(g);
  const sm::PipelineParams p = sm::test::match_params(w, h, cameras, nd, window);
  const sm::ShiftSource src = random_shifts(w, h, cameras, nd, g);
  const std::vector<sm::GreyImage> codes = random_codes(w, h, cameras, g);
  INFO("cameras " << cameras << " window " << window << " " << w << "x" << h << " disparities "
                  << nd << " threads " << threads);
  const sm::Image<sm::MinFindOut> expect = sm::test::match_by_units(p, src.materialise(), codes);
  sm::test::require_equal(expect, sm::match(p, src, codes, threads));
  sm::test::require_equal(expect, sm::match(p, sm::FullTableSource(src.materialise()), codes, 1));
}

TEST_CASE("the fused window sum and min-finder equal the unit functions at every lane boundary",
          "[table_source][golden]") {
  // The fused kernel works on whole vectors of 8..32 pixels (16- and 32-bit sums, 32- or 64-byte
  // vectors): widths just below, at and above 1, 2 and 3 vectors of every size, so the last,
  // partial vector of a row is hit in every position, with 1..13 windows and 1..12 disparities.
  const int cameras = GENERATE(2, 3, 6);
  const int w = GENERATE(7, 8, 9, 15, 16, 17, 31, 32, 33, 47, 63, 64, 65, 95, 97);
  auto g = sm::test::rng(static_cast<std::uint32_t>(4000 + cameras * 200 + w));
  std::uniform_int_distribution<int> height(1, 9), disp(1, 12), win(0, 6);
  const int h = height(g), nd = disp(g), window = 2 * win(g) + 1;
  const sm::PipelineParams p = sm::test::match_params(w, h, cameras, nd, window);
  const sm::ShiftSource src = random_shifts(w, h, cameras, nd, g);
  const std::vector<sm::GreyImage> codes = random_codes(w, h, cameras, g);
  INFO("cameras " << cameras << " window " << window << " " << w << "x" << h << " disparities "
                  << nd);
  sm::test::require_equal(sm::test::match_by_units(p, src.materialise(), codes),
                          sm::match(p, src, codes, 1));
}

TEST_CASE("the bounded match stage equals the unit functions: compact source row by row",
          "[table_source][golden]") {
  const int cameras = GENERATE(2, 4, 6);
  const int window = GENERATE(1, 5, 13);
  auto g = sm::test::rng(static_cast<std::uint32_t>(3000 + cameras * 20 + window));
  std::uniform_int_distribution<int> size(1, 37), disp(1, 11), thr(1, 4);
  const int w = size(g), h = size(g) / 2 + 1, nd = disp(g), threads = thr(g);
  const sm::PipelineParams p = sm::test::match_params(w, h, cameras, nd, window);
  const sm::compact::CompactTable table = random_compact(w, h, cameras, nd, g);
  const sm::CompactSource src(table);
  const std::vector<sm::GreyImage> codes = random_codes(w, h, cameras, g);
  INFO("cameras " << cameras << " window " << window << " " << w << "x" << h << " disparities "
                  << nd << " threads " << threads << " grid " << table.grid_shift() << " segment "
                  << table.segment_shift());
  sm::test::require_equal(sm::test::match_by_units(p, sm::compact::expand(table), codes),
                          sm::match(p, src, codes, threads));
}

TEST_CASE("the 16-bit sums hold the largest SSAD: codes at the extremes",
          "[table_source][golden]") {
  // Base all 0, the other cameras all 15: every SAD is (N - 1) 240, every interior SSAD
  // (N - 1) 240 window^2 -- 40560 for 2 cameras and window 13 (16-bit path), 81120 for 3
  // (32-bit path): a wrong choice of width would wrap and change the result.
  const int cameras = GENERATE(2, 3);
  const int w = 40, h = 20, nd = 3;
  const sm::PipelineParams p = sm::test::match_params(w, h, cameras, nd, 13);
  std::vector<sm::GreyImage> codes(static_cast<std::size_t>(cameras), sm::GreyImage(w, h, 15));
  codes[0] = sm::GreyImage(w, h, 0);
  for (int x = 0; x < w; x += 3) codes[1].at(x, 5) = 0;  // a few smaller values, an inner minimum
  const sm::ShiftSource src(w, h, cameras, nd, std::vector<std::int32_t>((cameras - 1) * nd, 0),
                            std::vector<std::int32_t>((cameras - 1) * nd, 0));
  const sm::Image<sm::MinFindOut> got = sm::match(p, src, codes, 2);
  sm::test::require_equal(sm::test::match_by_units(p, src.materialise(), codes), got);
  CHECK(got.at(20, 12).best == static_cast<std::uint32_t>((cameras - 1) * 240 * 169));
}

TEST_CASE("the thread count is checked and does not change the result", "[table_source][golden]") {
  auto g = sm::test::rng(77);
  const int w = 33, h = 9, cameras = 3, nd = 5;
  const sm::PipelineParams p = sm::test::match_params(w, h, cameras, nd, 7);
  const sm::ShiftSource src = random_shifts(w, h, cameras, nd, g);
  const std::vector<sm::GreyImage> codes = random_codes(w, h, cameras, g);
  const sm::Image<sm::MinFindOut> one = sm::match(p, src, codes, 1);
  for (int t : {2, 3, 9, 64}) sm::test::require_equal(one, sm::match(p, src, codes, t));
  CHECK_THROWS_WITH(sm::match(p, src, codes, 0), "threads = 0 is out of range [1, 256]");
  CHECK_THROWS_WITH(sm::match(p, src, codes, 257), "threads = 257 is out of range [1, 256]");
  const sm::ShiftSource other = random_shifts(w, h, cameras, nd + 1, g);
  CHECK_THROWS_WITH(sm::match(p, other, codes, 1),
                    Catch::Contains("table disparities = 6 is out of range [5, 5]"));
}
