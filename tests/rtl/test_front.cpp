// SPDX-License-Identifier: MIT
// sm_digitizer and sm_compress against the golden model (sm::rgb_to_grey, sm::compress_one) bit for
// bit, under random input gaps and output back-pressure, back-to-back frames, a reset in
// mid-stream and with no stalls at 1 beat/cycle; then the front chain digitizer -> LoG (Size 11)
// -> compressor against sm::compress(sm::log_convolve(sm::digitize(...))).
#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "Vsm_compress.h"
#include "Vsm_digitizer.h"
#include "Vsm_log_conv_s11.h"
#include "front_beats.hpp"
#include "sm/golden/limits.hpp"
#include "sm/golden/pipeline.hpp"

using namespace sm::rtl;
using namespace sm::rtl::front;

namespace {

constexpr int kThr = sm::limits::kNumThresholds;

sm::RgbImage random_rgb(int w, int h, std::mt19937& g) {
  sm::RgbImage img(w, h);
  std::uniform_int_distribution<int> d(0, 255);
  for (auto& p : img.pixels()) {
    p.r = static_cast<std::uint8_t>(d(g));
    p.g = static_cast<std::uint8_t>(d(g));
    p.b = static_cast<std::uint8_t>(d(g));
  }
  return img;
}

/// Every grey level (v, v, v), then the corners of the RGB cube.
sm::RgbImage special_rgb() {
  sm::RgbImage img(16, 17);
  for (int v = 0; v < 256; ++v) {
    const auto c = static_cast<std::uint8_t>(v);
    img.at(v % 16, v / 16) = sm::Rgb{c, c, c};
  }
  for (int i = 0; i < 8; ++i) {
    img.at(i, 16) = sm::Rgb{static_cast<std::uint8_t>(i & 1 ? 255 : 0),
                            static_cast<std::uint8_t>(i & 2 ? 255 : 0),
                            static_cast<std::uint8_t>(i & 4 ? 255 : 0)};
  }
  return img;
}

std::deque<std::uint32_t> rgb_input(const std::vector<sm::RgbImage>& frames) {
  std::deque<std::uint32_t> beats;
  for (const auto& f : frames) {
    append_frame(beats, f, [](std::uint32_t m, sm::Rgb p) { return rgb_beat(m, p); });
  }
  return beats;
}

std::vector<std::uint32_t> grey_expected(const std::vector<sm::RgbImage>& frames) {
  std::vector<std::uint32_t> out;
  for (const auto& f : frames) {
    append_frame(out, f,
                 [](std::uint32_t m, sm::Rgb p) { return grey_beat(m, sm::rgb_to_grey(p)); });
  }
  return out;
}

Run check_digitizer(Vsm_digitizer& m, const std::vector<sm::RgbImage>& frames, double p_in,
                    double p_out, std::uint32_t salt) {
  const auto expect = grey_expected(frames);
  Run r = drive(m, rgb_input(frames), expect.size(), p_in, p_out, salt);
  const int w = frames.front().width(), h = frames.front().height();
  require_same<std::uint32_t>(
      expect, r.got, [&](std::size_t i) { return where_in_frames(i, w, h); },
      [](const std::uint32_t& b) { return show_beat(b, 8, false, "grey"); });
  return r;
}

void configure(Vsm_compress& m, const sm::CompressTable& t) {
  for (int k = 0; k < kThr; ++k) {
    put_bits(m.cfg_thr_i.data(), k * kRespBits, kRespBits,
             static_cast<std::uint32_t>(t.threshold[static_cast<std::size_t>(k)]) & kRespMask);
  }
}

/// Responses: random over the whole signed 20-bit range, every threshold and its neighbours, the
/// extremes; laid out as a w-wide frame.
sm::Image<std::int32_t> responses(const sm::CompressTable& t, int w, std::mt19937& g) {
  std::vector<std::int32_t> v;
  std::uniform_int_distribution<std::int32_t> any(-(1 << 19), (1 << 19) - 1);
  for (int i = 0; i < 300; ++i) v.push_back(any(g));
  for (std::int32_t th : t.threshold) {
    for (int d = -1; d <= 1; ++d) {
      v.push_back(std::clamp(th + d, -(1 << 19), (1 << 19) - 1));
    }
  }
  v.push_back(-(1 << 19));
  v.push_back((1 << 19) - 1);
  v.push_back(0);
  std::shuffle(v.begin(), v.end(), g);
  const int h =
      static_cast<int>((v.size() + static_cast<std::size_t>(w) - 1) / static_cast<std::size_t>(w));
  sm::Image<std::int32_t> img(w, h);
  for (std::size_t i = 0; i < img.size(); ++i) img.data()[i] = v[i % v.size()];
  return img;
}

/// A random strictly ascending table in the signed 20-bit range (sometimes narrow, sometimes wide).
sm::CompressTable random_table(std::mt19937& g) {
  const int span = std::uniform_int_distribution<int>(0, 1)(g) ? 40 : (1 << 20) - 1;
  const int lo = std::uniform_int_distribution<int>(-(1 << 19), (1 << 19) - span)(g);
  std::vector<std::int32_t> v;
  std::uniform_int_distribution<std::int32_t> d(lo, lo + span - 1);
  while (v.size() < static_cast<std::size_t>(kThr)) {
    const std::int32_t x = d(g);
    if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
  }
  std::sort(v.begin(), v.end());
  sm::CompressTable t;
  std::copy(v.begin(), v.end(), t.threshold.begin());
  t.validate();
  return t;
}

Run check_compress(Vsm_compress& m, const sm::CompressTable& t,
                   const std::vector<sm::Image<std::int32_t>>& frames, double p_in, double p_out,
                   std::uint32_t salt) {
  configure(m, t);
  std::deque<std::uint32_t> in;
  std::vector<std::uint32_t> expect;
  for (const auto& f : frames) {
    append_frame(in, f, [](std::uint32_t mk, std::int32_t v) { return resp_beat(mk, v); });
    append_frame(expect, f, [&](std::uint32_t mk, std::int32_t v) {
      return code_beat(mk, sm::compress_one(v, t));
    });
  }
  Run r = drive(m, in, expect.size(), p_in, p_out, salt);
  const int w = frames.front().width(), h = frames.front().height();
  require_same<std::uint32_t>(
      expect, r.got, [&](std::size_t i) { return where_in_frames(i, w, h); },
      [](const std::uint32_t& b) { return show_beat(b, 4, false, "code"); });
  return r;
}

}  // namespace

TEST_CASE("sm_digitizer matches the golden BT.601 weights", "[rtl][digitizer]") {
  const double p_in = GENERATE(1.0, 0.6, 0.25);
  const double p_out = GENERATE(1.0, 0.5, 0.2);
  INFO("p_in " << p_in << " p_out " << p_out);
  Vsm_digitizer m;
  reset(m);
  auto g = sm::test::rng(1);
  check_digitizer(m, {special_rgb()}, p_in, p_out, 1);
  for (const auto& [w, h] : {std::pair{17, 9}, std::pair{1, 5}, std::pair{33, 1}}) {
    INFO("frame " << w << "x" << h);
    check_digitizer(m, {random_rgb(w, h, g), random_rgb(w, h, g), random_rgb(w, h, g)}, p_in, p_out,
                    2);
  }
}

TEST_CASE("sm_digitizer sustains 1 beat/cycle and recovers from a reset", "[rtl][digitizer]") {
  Vsm_digitizer m;
  reset(m);
  auto g = sm::test::rng(2);
  // N beats in N + 1 cycles (1 cycle latency), back-to-back frames.
  CHECK(check_digitizer(m, {random_rgb(40, 24, g), random_rgb(40, 24, g)}, 1.0, 1.0, 3).span() ==
        2 * 40 * 24 + 1);
  const auto aborted = rgb_input({random_rgb(17, 9, g)});
  drive(m, aborted, aborted.size(), 0.7, 0.3, 4, 37);
  reset(m);
  check_digitizer(m, {random_rgb(17, 9, g)}, 0.7, 0.5, 5);
}

TEST_CASE("sm_compress matches the golden thresholds", "[rtl][compress]") {
  const double p_in = GENERATE(1.0, 0.6, 0.25);
  const double p_out = GENERATE(1.0, 0.5, 0.2);
  INFO("p_in " << p_in << " p_out " << p_out);
  Vsm_compress m;
  reset(m);
  auto g = sm::test::rng(3);
  std::uint32_t salt = 10;
  for (int scale : {1, 2, 7, 100, 700, 1000, sm::limits::kMaxCompressScale}) {
    INFO("scale " << scale);
    const sm::CompressTable t = sm::make_compress_table(scale);
    check_compress(m, t, {responses(t, 23, g), responses(t, 23, g)}, p_in, p_out, salt++);
  }
  for (int i = 0; i < 6; ++i) {
    INFO("random table " << i);
    const sm::CompressTable t = random_table(g);
    check_compress(m, t, {responses(t, 17, g)}, p_in, p_out, salt++);
  }
}

TEST_CASE("sm_compress sustains 1 beat/cycle and recovers from a reset", "[rtl][compress]") {
  Vsm_compress m;
  reset(m);
  auto g = sm::test::rng(4);
  const sm::CompressTable t = sm::make_compress_table(700);
  const auto f = responses(t, 20, g);
  CHECK(check_compress(m, t, {f, f, f}, 1.0, 1.0, 20).span() == 3 * f.size() + 1);
  configure(m, t);
  std::deque<std::uint32_t> in;
  append_frame(in, f, [](std::uint32_t mk, std::int32_t v) { return resp_beat(mk, v); });
  drive(m, in, in.size(), 0.6, 0.4, 21, 50);
  reset(m);
  check_compress(m, sm::make_compress_table(300), {responses(t, 20, g)}, 0.6, 0.4, 22);
}

TEST_CASE("sm_compress asserts an ascending table", "[rtl][compress]") {
  Vsm_compress m;
  reset(m);
  sm::CompressTable t = sm::make_compress_table(700);
  std::swap(t.threshold[3], t.threshold[4]);
  configure(m, t);
  Verilated::fatalOnError(false);
  drive(m, {resp_beat(3, 5)}, 1, 1.0, 1.0, 30);
  const bool fired = Verilated::gotError();
  Verilated::gotError(false);
  Verilated::fatalOnError(true);
  CHECK(fired);
}

TEST_CASE("front chain digitizer -> LoG 11 -> compressor matches the golden front end",
          "[rtl][front]") {
  const double p_in = GENERATE(1.0, 0.5);
  const double p_out = GENERATE(1.0, 0.4);
  INFO("p_in " << p_in << " p_out " << p_out);
  auto g = sm::test::rng(5);
  const int w = 29, h = 13;
  // Smooth images with some texture, so that codes cover the whole 0..15 range.
  std::vector<sm::RgbImage> frames;
  for (int f = 0; f < 3; ++f) {
    sm::RgbImage img(w, h);
    std::uniform_int_distribution<int> noise(-12, 12);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const int base = (x * 9 + y * 5 + f * 40) % 256;
        auto ch = [&](int o) {
          return static_cast<std::uint8_t>(std::clamp(base + o + noise(g), 0, 255));
        };
        img.at(x, y) = sm::Rgb{ch(0), ch(20), ch(-20)};
      }
    }
    frames.push_back(std::move(img));
  }
  const sm::LogKernel kernel = sm::make_log_kernel(11, 1.0);
  const sm::CompressTable table = sm::make_compress_table(700);
  std::vector<std::uint32_t> expect;
  for (const auto& grey : sm::digitize(frames)) {
    append_frame(expect, sm::compress(sm::log_convolve(grey, kernel), table),
                 [](std::uint32_t mk, std::uint8_t c) { return code_beat(mk, c); });
  }

  Vsm_digitizer dig;
  Vsm_log_conv_s11 log;
  Vsm_compress cmp;
  reset(dig);
  reset(log);
  reset(cmp);
  log.cfg_width_i = w;
  log.cfg_height_i = h;
  for (std::size_t i = 0; i < kernel.coef.size(); ++i) {
    put_bits(log.cfg_coef_i.data(), static_cast<int>(i) * 12, 12,
             static_cast<std::uint32_t>(kernel.coef[i]) & 0xFFFu);
  }
  configure(cmp, table);

  Source<std::uint32_t> src(rgb_input(frames), Pacer(40, p_in));
  Sink<std::uint32_t> sink(Pacer(41, p_out));
  Watchdog dog(5000);
  std::vector<std::uint32_t> got;
  while (got.size() < expect.size()) {
    // No unit has a combinational path from an input to an output, so the outputs read after
    // the last edge are what every neighbour sees before the next one.
    dig.valid_i = src.valid();
    dig.data_i = src.done() ? 0 : src.data();
    dig.ready_i = log.ready_o;
    log.valid_i = dig.valid_o;
    log.data_i = dig.data_o;
    log.ready_i = cmp.ready_o;
    cmp.valid_i = log.valid_o;
    cmp.data_i = log.data_o;
    cmp.ready_i = sink.ready();
    settle(dig);
    settle(log);
    settle(cmp);
    const bool in_fire = dig.valid_i && dig.ready_o;
    const bool out_fire = cmp.valid_o && cmp.ready_i;
    if (out_fire) got.push_back(cmp.data_o);
    rise(dig);
    rise(log);
    rise(cmp);
    src.taken(in_fire);
    if (in_fire || out_fire) dog.kick();
    dog.tick("front chain stalled");
  }
  std::vector<int> histogram(16, 0);
  for (std::uint32_t b : expect) ++histogram[b & 15u];
  const auto used = std::count_if(histogram.begin(), histogram.end(), [](int n) { return n > 0; });
  CHECK(used >= 12);  // the chain exercises most codes
  require_same<std::uint32_t>(
      expect, got, [&](std::size_t i) { return where_in_frames(i, w, h); },
      [](const std::uint32_t& b) { return show_beat(b, 4, false, "code"); });
}
