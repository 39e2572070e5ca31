// SPDX-License-Identifier: MIT
// sm_log_conv against golden sm::log_convolve, bit for bit: kernel sides 3, 11 and 15 (one model
// each, MaxWidth = MaxHeight = 64; cfg_* give every frame size and kernel at run time), LoG kernels
// of several sigmas and random coefficient tables, odd frame sizes down to 1 x 1 and smaller than
// the kernel, random input gaps and output back-pressure, back-to-back frames, resets in
// mid-frame, the documented cycles-per-frame formula, and the marker assertion.
#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "Vsm_log_conv_s11.h"
#include "Vsm_log_conv_s15.h"
#include "Vsm_log_conv_s3.h"
#include "front_beats.hpp"
#include "sm/golden/pipeline.hpp"

using namespace sm::rtl;
using namespace sm::rtl::front;

namespace {

constexpr int kCoefBits = 12;

/// Loads frame size and kernel (the unit must be idle: after reset or after a whole frame).
template <typename Model>
void configure(Model& m, int w, int h, const sm::LogKernel& k) {
  m.cfg_width_i = static_cast<std::uint32_t>(w);
  m.cfg_height_i = static_cast<std::uint32_t>(h);
  for (std::size_t i = 0; i < k.coef.size(); ++i) {
    put_bits(m.cfg_coef_i.data(), static_cast<int>(i) * kCoefBits, kCoefBits,
             static_cast<std::uint32_t>(k.coef[i]) & 0xFFFu);
  }
}

std::vector<std::uint32_t> expected(const std::vector<sm::GreyImage>& frames,
                                    const sm::LogKernel& k) {
  std::vector<std::uint32_t> out;
  for (const auto& f : frames) {
    append_frame(out, sm::log_convolve(f, k),
                 [](std::uint32_t m, std::int32_t v) { return resp_beat(m, v); });
  }
  return out;
}

std::deque<std::uint32_t> input(const std::vector<sm::GreyImage>& frames) {
  std::deque<std::uint32_t> beats;
  for (const auto& f : frames) {
    append_frame(beats, f, [](std::uint32_t m, std::uint8_t g) { return grey_beat(m, g); });
  }
  return beats;
}

/// Runs the frames back to back through the model and requires the golden output bit for bit.
template <typename Model>
Run check_frames(Model& m, const std::vector<sm::GreyImage>& frames, const sm::LogKernel& k,
                 double p_in, double p_out, std::uint32_t salt) {
  const int w = frames.front().width();
  const int h = frames.front().height();
  configure(m, w, h, k);
  const std::vector<std::uint32_t> expect = expected(frames, k);
  Run r = drive(m, input(frames), expect.size(), p_in, p_out, salt);
  require_same<std::uint32_t>(
      expect, r.got, [&](std::size_t i) { return where_in_frames(i, w, h); },
      [](const std::uint32_t& b) { return show_beat(b, kRespBits, true, "resp"); });
  return r;
}

std::vector<sm::GreyImage> random_frames(int n, int w, int h, std::mt19937& g, bool binary) {
  std::vector<sm::GreyImage> frames;
  for (int i = 0; i < n; ++i) {
    auto img = sm::test::random_image<std::uint8_t>(w, h, 0, binary ? 1 : 255, g);
    if (binary) {
      for (auto& v : img.pixels()) v = static_cast<std::uint8_t>(v * 255);
    }
    frames.push_back(std::move(img));
  }
  return frames;
}

/// A random table whose positive and negative sums stay within 2056, so every response fits
/// signed 20 bits (the golden kernel rule), with single coefficients up to the 12-bit limits.
sm::LogKernel random_kernel_in_range(int size, std::mt19937& g) {
  sm::LogKernel k;
  k.size = size;
  k.coef.assign(static_cast<std::size_t>(size * size), 0);
  std::uniform_int_distribution<int> pos(0, size * size - 1);
  for (int sign : {1, -1}) {
    int budget = 2056;
    while (budget > 0) {
      const std::size_t i = static_cast<std::size_t>(pos(g));
      if (k.coef[i] != 0) {
        if (std::uniform_int_distribution<int>(0, 3)(g) == 0) break;  // table nearly full
        continue;
      }
      const int lim = std::min(budget, sign > 0 ? 2047 : 2048);
      const int v = std::uniform_int_distribution<int>(1, lim)(g);
      k.coef[i] = static_cast<std::int16_t>(sign * v);
      budget -= v;
    }
  }
  return k;
}

/// Any signed 12-bit table: the sum overflows 20 bits; the unit returns its low 20 bits.
sm::LogKernel random_kernel_full(int size, std::mt19937& g) {
  sm::LogKernel k;
  k.size = size;
  std::uniform_int_distribution<int> c(-2048, 2047);
  for (int i = 0; i < size * size; ++i) k.coef.push_back(static_cast<std::int16_t>(c(g)));
  return k;
}

/// Frame sizes: odd, tiny, single lines and columns, and smaller than every kernel.
const std::vector<std::pair<int, int>> kSizes = {{17, 9}, {5, 4},   {1, 1},   {1, 7}, {9, 1},
                                                 {2, 3},  {40, 24}, {13, 11}, {3, 16}};

template <typename Model>
void golden_kernels(int size) {
  Model m;
  reset(m);
  auto g = sm::test::rng(100u + static_cast<std::uint32_t>(size));
  const double p_in = GENERATE(1.0, 0.7, 0.3);
  const double p_out = GENERATE(1.0, 0.6, 0.25);
  std::uint32_t salt = 1;
  for (double sigma : {0.5, 1.0, 2.3, 4.0}) {
    const sm::LogKernel k = sm::make_log_kernel(size, sigma);
    for (const auto& [w, h] : kSizes) {
      INFO("size " << size << " sigma " << sigma << " frame " << w << "x" << h << " p_in " << p_in
                   << " p_out " << p_out);
      check_frames(m, random_frames(3, w, h, g, false), k, p_in, p_out, salt++);
    }
  }
}

template <typename Model>
void random_tables(int size) {
  Model m;
  reset(m);
  auto g = sm::test::rng(200u + static_cast<std::uint32_t>(size));
  std::uint32_t salt = 1000;
  for (int t = 0; t < 6; ++t) {
    const bool full = t % 2 == 1;
    const sm::LogKernel k = full ? random_kernel_full(size, g) : random_kernel_in_range(size, g);
    for (const auto& [w, h] : {std::pair{17, 9}, std::pair{4, 5}, std::pair{31, 20}}) {
      INFO("size " << size << " table " << t << (full ? " (full 12-bit)" : " (in range)")
                   << " frame " << w << "x" << h);
      const auto frames = random_frames(2, w, h, g, t < 4);
      if (!full) {  // the in-range tables really stress the 20-bit range
        for (const auto& f : frames) {
          const auto resp = sm::log_convolve(f, k);
          for (std::int32_t v : resp.pixels()) {
            REQUIRE(v >= -(1 << 19));
            REQUIRE(v < (1 << 19));
          }
        }
      }
      check_frames(m, frames, k, 0.8, 0.8, salt++);
    }
  }
}

/// No stalls: the measured span equals N W H + W min(R, H-1) + min(R, W-1) + 7 (header).
template <typename Model>
void throughput(int size) {
  Model m;
  reset(m);
  auto g = sm::test::rng(300u + static_cast<std::uint32_t>(size));
  const int r = size / 2;
  const sm::LogKernel k = sm::make_log_kernel(size, 1.0);
  std::uint32_t salt = 2000;
  for (const auto& [w, h] : kSizes) {
    for (int n : {1, 3}) {
      INFO("size " << size << " frame " << w << "x" << h << " frames " << n);
      const Run run = check_frames(m, random_frames(n, w, h, g, false), k, 1.0, 1.0, salt++);
      const std::uint64_t formula =
          static_cast<std::uint64_t>(n * w * h + w * std::min(r, h - 1) + std::min(r, w - 1) + 7);
      CHECK(run.span() == formula);
    }
  }
}

/// A reset at a random cycle of a frame (input or flush phase), then whole frames are exact again.
template <typename Model>
void mid_frame_reset(int size) {
  Model m;
  reset(m);
  auto g = sm::test::rng(400u + static_cast<std::uint32_t>(size));
  const sm::LogKernel k = sm::make_log_kernel(size, 1.3);
  std::uint32_t salt = 3000;
  for (int t = 0; t < 8; ++t) {
    const auto& [w, h] = kSizes[static_cast<std::size_t>(t) % kSizes.size()];
    const int w2 = t % 2 ? w : 19, h2 = t % 2 ? h : 7;
    INFO("size " << size << " trial " << t << " aborted " << w << "x" << h << " then " << w2 << "x"
                 << h2);
    const auto aborted = random_frames(2, w, h, g, false);
    configure(m, w, h, k);
    const std::uint64_t stop = std::uniform_int_distribution<std::uint64_t>(
        1, static_cast<std::uint64_t>(2 * w * h + w * (size / 2 + 1) + 10))(g);
    drive(m, input(aborted), 2 * aborted.front().size(), 0.8, 0.7, salt++, stop);
    reset(m);
    check_frames(m, random_frames(2, w2, h2, g, false), k, 0.8, 0.7, salt++);
  }
}

}  // namespace

TEST_CASE("sm_log_conv matches the golden LoG for sigma 0.5..4", "[rtl][log]") {
  const int size = GENERATE(3, 11, 15);
  if (size == 3) golden_kernels<Vsm_log_conv_s3>(size);
  if (size == 11) golden_kernels<Vsm_log_conv_s11>(size);
  if (size == 15) golden_kernels<Vsm_log_conv_s15>(size);
}

TEST_CASE("sm_log_conv random coefficient tables stress the 20-bit arithmetic", "[rtl][log]") {
  const int size = GENERATE(3, 11, 15);
  if (size == 3) random_tables<Vsm_log_conv_s3>(size);
  if (size == 11) random_tables<Vsm_log_conv_s11>(size);
  if (size == 15) random_tables<Vsm_log_conv_s15>(size);
}

TEST_CASE("sm_log_conv sustains 1 beat/cycle: cycles per frame equal the formula", "[rtl][log]") {
  const int size = GENERATE(3, 11, 15);
  if (size == 3) throughput<Vsm_log_conv_s3>(size);
  if (size == 11) throughput<Vsm_log_conv_s11>(size);
  if (size == 15) throughput<Vsm_log_conv_s15>(size);
}

TEST_CASE("sm_log_conv is exact again after a reset in mid-frame", "[rtl][log]") {
  const int size = GENERATE(3, 11, 15);
  if (size == 3) mid_frame_reset<Vsm_log_conv_s3>(size);
  if (size == 11) mid_frame_reset<Vsm_log_conv_s11>(size);
  if (size == 15) mid_frame_reset<Vsm_log_conv_s15>(size);
}

TEST_CASE("sm_log_conv asserts the line markers against cfg_width", "[rtl][log]") {
  Vsm_log_conv_s3 m;
  reset(m);
  configure(m, 5, 2, sm::make_log_kernel(3, 1.0));
  std::deque<std::uint32_t> beats;
  for (int i = 0; i < 10; ++i) beats.push_back(grey_beat(marks(i % 5, i / 5, 4), 7));  // eol at 4
  Verilated::fatalOnError(false);
  drive(m, beats, 10, 1.0, 1.0, 1, 40);
  const bool fired = Verilated::gotError();
  Verilated::gotError(false);
  Verilated::fatalOnError(true);
  CHECK(fired);
}
