// SPDX-License-Identifier: MIT
// sm_gc (geometry compensation): every output beat (markers, base sample, every sample of every
// lane and camera) bit-exact against golden sm::gc_remap / sm::gc_sample, for identity,
// rectified-rig and random tables (points outside the image, fractional positions, any int16
// value), 2..6 cameras, 1, 3 and 8 lanes, disparity counts that are and are not multiples of the
// lane count, odd and degenerate image sizes, random input gaps and output back-pressure,
// back-to-back frames, run-time size changes on one table memory, the table write port, a reset in
// mid-frame, the exact cycles-per-frame recurrence of the header without stalls, a marker
// assertion, and the per-frame configuration: a new random region, plane range and row offsets
// every frame (offsets written while the previous frame runs), every beat against golden
// sm::frame_samples and the cycles against the recurrence with each frame's matching time, and the
// row-offset banks (a write shows at the next frame, no writes keep the offsets).
//
// Tables reach the model as the RTL sees them: one hex file per camera (one 8-digit word
// {y16, x16} per line, docs/rtl.md address order) under SM_TEST_TMP, named by the plusargs
// +gc_table_cam<c>=<file> that Verilated::commandArgs sets before each model is constructed (each
// model loads them when it first evaluates; several models per process work).
#include <catch2/catch.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "Vsm_gc_interp.h"
#include "Vsm_gc_n2_p1.h"
#include "Vsm_gc_n3_p3.h"
#include "Vsm_gc_n6_p1.h"
#include "Vsm_gc_n6_p8.h"
#include "gc_beats.hpp"
#include "harness.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/lut.hpp"

using namespace sm::rtl;
using namespace sm::rtl::gc;

namespace {

// The memory sizes every model is built with (rtl/gc/unit.cmake).
constexpr int kMaxW = 32;
constexpr int kMaxH = 24;
constexpr int kMaxD = 12;

using N2P1 = GcTraits<Vsm_gc_n2_p1, 2, 1>;
using N6P1 = GcTraits<Vsm_gc_n6_p1, 6, 1>;
using N3P3 = GcTraits<Vsm_gc_n3_p3, 3, 3>;
using N6P8 = GcTraits<Vsm_gc_n6_p8, 6, 8>;

// ---- tables as the memories hold them: one word vector per camera, docs/rtl.md layout
struct TableImage {
  std::vector<std::vector<std::uint32_t>> cam;  // cam[c][address]
};

std::uint32_t word_of(sm::GcEntry e) {
  return (static_cast<std::uint32_t>(static_cast<std::uint16_t>(e.y16)) << 16) |
         static_cast<std::uint32_t>(static_cast<std::uint16_t>(e.x16));
}
sm::GcEntry entry_of(std::uint32_t w) {
  return sm::GcEntry{static_cast<std::int16_t>(static_cast<std::uint16_t>(w & 0xFFFFu)),
                     static_cast<std::int16_t>(static_cast<std::uint16_t>(w >> 16))};
}

/// Camera 0 at y W + x, camera c >= 1 at (d H + y) W + x.
TableImage image_of(const sm::GcTable& t) {
  TableImage img;
  img.cam.resize(sz(t.num_cameras()));
  for (int c = 0; c < t.num_cameras(); ++c) {
    auto& v = img.cam[sz(c)];
    for (int d = 0; d < t.planes_of(c); ++d) {
      for (int y = 0; y < t.height(); ++y) {
        for (int x = 0; x < t.width(); ++x) v.push_back(word_of(t.at(c, d, x, y)));
      }
    }
  }
  return img;
}

/// The table the RTL sees when the memories hold img and the configuration is W x H x D.
sm::GcTable table_of(const TableImage& img, int w, int h, int d_count) {
  sm::GcTable t(w, h, static_cast<int>(img.cam.size()), d_count);
  for (int c = 0; c < t.num_cameras(); ++c) {
    for (int d = 0; d < t.planes_of(c); ++d) {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const std::size_t a = (sz(d) * sz(h) + sz(y)) * sz(w) + sz(x);
          t.at(c, d, x, y) = entry_of(img.cam[sz(c)].at(a));
        }
      }
    }
  }
  return t;
}

/// Random entries: mostly near or inside the image with fractional positions, some far outside
/// (inside the 256 px margin), a few anywhere in int16 (the RTL must clamp any value).
sm::GcTable random_table(int w, int h, int cams, int d_count, std::mt19937& gen) {
  sm::GcTable t(w, h, cams, d_count);
  std::uniform_int_distribution<int> kind(0, 19);
  std::uniform_int_distribution<int> near_x(-40, 16 * (w - 1) + 40);
  std::uniform_int_distribution<int> near_y(-40, 16 * (h - 1) + 40);
  std::uniform_int_distribution<int> far_x(-16 * 256, 16 * (w - 1 + 256));
  std::uniform_int_distribution<int> far_y(-16 * 256, 16 * (h - 1 + 256));
  std::uniform_int_distribution<int> any(-32768, 32767);
  for (int c = 0; c < cams; ++c) {
    for (int d = 0; d < t.planes_of(c); ++d) {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const int k = kind(gen);
          int ex = near_x(gen), ey = near_y(gen);
          if (k >= 15 && k < 18) {
            ex = far_x(gen);
            ey = far_y(gen);
          } else if (k == 18) {
            ex = any(gen);
          } else if (k == 19) {
            ey = any(gen);
          }
          t.at(c, d, x, y) =
              sm::GcEntry{static_cast<std::int16_t>(ex), static_cast<std::int16_t>(ey)};
        }
      }
    }
  }
  return t;
}

/// Random words for every address of the memories (kMaxW x kMaxH x kMaxD), any int16 values
/// biased towards the small image sizes used with them.
TableImage random_image(int cams, std::mt19937& gen) {
  const sm::GcTable t = random_table(kMaxW, kMaxH, cams, kMaxD, gen);
  return image_of(t);
}

/// Writes one hex file per camera and returns their names (unique per process and call).
std::vector<std::string> write_table_files(const TableImage& img, const std::string& tag) {
  static int serial = 0;
  std::vector<std::string> files;
  const std::string stem =
      tmp_dir() + "/gc_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(serial++);
  for (std::size_t c = 0; c < img.cam.size(); ++c) {
    const std::string f = stem + "_cam" + std::to_string(c) + ".hex";
    std::FILE* fp = std::fopen(f.c_str(), "w");
    REQUIRE(fp != nullptr);
    for (std::uint32_t w : img.cam[c]) std::fprintf(fp, "%08x\n", w);
    std::fclose(fp);
    files.push_back(f);
  }
  return files;
}

/// Sets the plusargs, constructs the model and evaluates it once (the $readmemh initial blocks
/// run then), then removes the files. An empty image loads nothing (memories stay zero).
template <typename T>
std::unique_ptr<typename T::Model> make_model(const TableImage& img) {
  std::vector<std::string> args{"test_rtl_gc"};
  std::vector<std::string> files;
  if (!img.cam.empty()) {
    REQUIRE(img.cam.size() == sz(T::kCams));
    files = write_table_files(img, T::kName);
    for (std::size_t c = 0; c < files.size(); ++c) {
      args.push_back("+gc_table_cam" + std::to_string(c) + "=" + files[c]);
    }
  }
  auto m = new_model<typename T::Model>(args);
  m->cfg_width_i = 1;
  m->cfg_height_i = 1;
  m->cfg_disp_i = 1;
  put_frame(*m, sm::FrameConfig::whole(1, 1, 1));
  m->eval();
  for (const auto& f : files) std::filesystem::remove(f);
  return m;
}

// ---- configuration and checked runs (tests/rtl/gc_beats.hpp drives the streams)
struct Geometry {
  int w = 1, h = 1, d = 1;
};

template <typename T>
void put_cfg(typename T::Model& m, Geometry g) {
  m.cfg_width_i = static_cast<std::uint16_t>(g.w);
  m.cfg_height_i = static_cast<std::uint16_t>(g.h);
  m.cfg_disp_i = static_cast<std::uint16_t>(g.d);
  put_frame(m, sm::FrameConfig::whole(g.w, g.h, g.d));  // the whole frame, every plane
}

template <typename T>
void check_run(typename T::Model& m, const sm::GcTable& t, int n_frames, double p_in, double p_out,
               std::uint32_t salt, std::mt19937& gen) {
  const Geometry g{t.width(), t.height(), t.disparities()};
  put_cfg<T>(m, g);
  check_frames<T>(m, g, t, n_frames, p_in, p_out, salt, gen, "sm_gc output stalled");
}

}  // namespace

TEMPLATE_TEST_CASE("sm_gc matches gc_remap: identity, rectified and random tables", "[rtl][gc]",
                   N2P1, N6P1, N3P3, N6P8) {
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  std::mt19937 gen(Catch::rngSeed() + 11u * kN + kP);
  // Disparity counts: a multiple of P, not a multiple, 1 and the maximum.
  const int d_mult = std::min(kMaxD, 2 * kP) / kP * kP;
  const int d_odd = kP == 1 ? 7 : std::min(kMaxD, kP + 1 + kP / 2);
  struct Case {
    const char* name;
    int w, h, d;
    double p_in, p_out;
  };
  const Case c = GENERATE_COPY(values<Case>({
      {"identity", 13, 7, d_mult, 0.7, 0.6},
      {"identity", 31, 17, d_odd, 1.0, 1.0},
      {"rectified", 31, 17, d_odd, 0.5, 0.8},
      {"rectified_min3", 17, 9, d_mult, 0.9, 0.4},
      {"rectified_frac", 20, 11, kMaxD, 0.6, 0.6},
      {"random", 23, 11, d_odd, 0.6, 0.5},
      {"random", 32, 24, kMaxD, 0.8, 0.7},
      {"random", 1, 1, 1, 0.5, 0.5},
      {"random", 1, 9, d_odd, 0.7, 0.3},
      {"random", 9, 1, d_mult, 0.3, 0.9},
      {"random", 2, 2, kMaxD, 1.0, 0.5},
      {"random", 15, 5, d_odd, 1.0, 0.1},  // the output FIFO fills: the credits hold the issue
  }));
  INFO("model " << TestType::kName << " table " << c.name << " " << c.w << "x" << c.h << " D "
                << c.d << " p_in " << c.p_in << " p_out " << c.p_out);
  const std::string name = c.name;
  sm::GcTable t;
  if (name == "identity") {
    t = sm::GcTable(c.w, c.h, kN, c.d);
  } else if (name.rfind("rectified", 0) == 0) {
    std::vector<sm::lut::Baseline> b{{1, 0}, {2, 0}, {-1, 0}, {0, 1}, {1, 1}};
    if (name == "rectified_frac") b = {{0.5, 0}, {-1.25, 0.5}, {0.3, -0.7}, {1.5, 0}, {0, -0.25}};
    b.resize(kN - 1);
    t = sm::lut::rectified_table(c.w, c.h, b, c.d, name == "rectified_min3" ? 3 : 0);
  } else {
    t = random_table(c.w, c.h, kN, c.d, gen);
  }
  auto m = make_model<TestType>(image_of(t));
  reset(*m);
  check_run<TestType>(*m, t, 2, c.p_in, c.p_out, 100u + static_cast<std::uint32_t>(c.w * 7 + c.d),
                      gen);
}

TEMPLATE_TEST_CASE("sm_gc: run-time sizes on one table memory, back-to-back frames", "[rtl][gc]",
                   N2P1, N6P8) {
  // One memory image, read as a different table for every configured W x H x D (the layout uses
  // the configured sizes); the configuration changes only while the unit is idle.
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  std::mt19937 gen(Catch::rngSeed() + 23u * kN + kP);
  const TableImage img = random_image(kN, gen);
  auto m = make_model<TestType>(img);
  reset(*m);
  const Geometry sizes[] = {{13, 7, 5},   {31, 17, 9}, {1, 1, 1},
                            {32, 24, 12}, {5, 3, 8},   {17, 9, 2}};
  std::uint32_t salt = 300;
  for (const Geometry& g : sizes) {
    INFO("model " << TestType::kName << " " << g.w << "x" << g.h << " D " << g.d);
    const sm::GcTable t = table_of(img, g.w, g.h, g.d);
    check_run<TestType>(*m, t, 3, 0.8, 0.6, salt++, gen);
  }
}

TEMPLATE_TEST_CASE("sm_gc: reset in mid-frame, then exact again", "[rtl][gc]", N2P1, N3P3, N6P8) {
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  const int stop_after = GENERATE(40, 171 + 60, 2 * 171 + 5);  // inputs taken before the reset
  std::mt19937 gen(Catch::rngSeed() + 37u * kN + kP);
  const Geometry g{19, 9, kP == 1 ? 5 : std::min(kMaxD, 2 * kP - 1)};
  const sm::GcTable t = random_table(g.w, g.h, kN, g.d, gen);
  auto m = make_model<TestType>(image_of(t));
  INFO("model " << TestType::kName << " reset after " << stop_after << " input beats");
  reset(*m);
  put_cfg<TestType>(*m, g);
  // Three frames offered with gaps and back-pressure; the reset comes in the middle of the input
  // (first frame, second frame while the first is matched, third frame).
  std::vector<std::vector<sm::GreyImage>> frames;
  for (int f = 0; f < 3; ++f) frames.push_back(random_codes(g.w, g.h, kN, gen));
  Source<std::uint64_t> src(input_beats(frames), Pacer(7, 0.7));
  Pacer out_pacer(8, 0.5);
  feed_until(*m, src, out_pacer, sz(stop_after));
  m->codes_valid_i = 0;
  m->gc_ready_i = 0;
  m->rst_ni = 0;
  settle(*m);
  CHECK(m->codes_ready_o == 0);
  CHECK(m->gc_valid_o == 0);
  reset(*m);
  check_run<TestType>(*m, t, 2, 0.6, 0.6, 9, gen);
}

TEMPLATE_TEST_CASE("sm_gc throughput without stalls equals the header's formula", "[rtl][gc]", N2P1,
                   N6P1, N3P3, N6P8) {
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  std::mt19937 gen(Catch::rngSeed() + 41u * kN + kP);
  // G = 1, G >= 2, a tiny frame (the writer waits for a buffer even with G = 2).
  const Geometry g = GENERATE_COPY(
      Geometry{31, 17, kP}, Geometry{13, 7, 2 * kP + 1 <= kMaxD ? 2 * kP + 1 : kMaxD},
      Geometry{1, 1, 1}, Geometry{2, 1, std::min(kMaxD, 2 * kP)}, Geometry{32, 24, kMaxD});
  const int n_frames = GENERATE(1, 4);
  INFO("model " << TestType::kName << " " << g.w << "x" << g.h << " D " << g.d << " frames "
                << n_frames);
  const sm::GcTable t = random_table(g.w, g.h, kN, g.d, gen);
  auto m = make_model<TestType>(image_of(t));
  reset(*m);
  std::vector<std::vector<sm::GreyImage>> frames;
  for (int f = 0; f < n_frames; ++f) frames.push_back(random_codes(g.w, g.h, kN, gen));
  put_cfg<TestType>(*m, g);
  const RunResult r = stream<TestType>(*m, g, frames, 1.0, 1.0, 5, "sm_gc output stalled");
  require_same<std::uint32_t>(expect_all(frames, t, kP), r.got, describe(g, kN, kP), show);
  check_cycles(r, g, kP, n_frames, 0);  // Extra = 0 with full tables
}

TEMPLATE_TEST_CASE("sm_gc: a new frame configuration every frame equals frame_samples",
                   "[rtl][gc][frame]", N2P1, N6P1, N3P3, N6P8) {
  // 8 frames back to back, each with a new random region, plane range and row offsets (written
  // through the port while the previous frame runs; some frames keep the previous offsets), one
  // random table and set of epipolar steps. With stalls: every beat; without: also the cycles of
  // every frame (the recurrence with the region's matching time width height G').
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  const bool stalls = GENERATE(true, false);
  const int seed = GENERATE(range(0, 3));
  std::mt19937 gen(Catch::rngSeed() + 61u * kN + 7u * kP + 1000u * static_cast<unsigned>(seed));
  const Geometry g{seed == 2 ? kMaxW : 23, seed == 2 ? kMaxH : 11, kMaxD};
  const sm::GcTable t = random_table(g.w, g.h, kN, g.d, gen);
  FramePlan plan = random_plan(g.w, g.h, g.d, kN, 8, gen, [](int, int) { return true; });
  plan.gate = stalls;
  plan.p_wr = stalls ? 0.6 : 1.0;
  INFO("model " << TestType::kName << " " << g.w << "x" << g.h << " D " << g.d << " seed " << seed
                << (stalls ? " with stalls" : " without stalls"));
  auto m = make_model<TestType>(image_of(t));
  reset(*m);
  put_cfg<TestType>(*m, g);
  const RunResult r = check_plan<TestType>(*m, t, plan, stalls ? 0.7 : 1.0, stalls ? 0.6 : 1.0,
                                           71u + seed, gen, "sm_gc output stalled");
  if (!stalls) check_plan_cycles(r, g.w * g.h, plan, kP, 0);
}

TEMPLATE_TEST_CASE("sm_gc: offsets written during a frame show at the next, kept without writes",
                   "[rtl][gc][frame]", N2P1, N3P3) {
  // One region and plane range, integer and fractional steps; offsets A, then B written while
  // frame 0 runs (frame 0 must still see A in every row), then two frames without writes (both
  // keep B), C, and again no writes. A write to the bank in use, a swap without writes or a
  // missing swap changes some frame's samples.
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  std::mt19937 gen(Catch::rngSeed() + 81u * kN + kP);
  const Geometry g{21, 13, kMaxD};
  const sm::GcTable t = random_table(g.w, g.h, kN, g.d, gen);
  sm::FrameConfig base{2, 1, 17, 11, 1, kMaxD - 2, {}, {}};
  base.steps = {sm::EpiStep{-4096, 0}, sm::EpiStep{1536, -700}};
  base.steps.resize(kN - 1);
  const FramePlan plan = switch_plan(base, g.h, 0.5, gen);
  auto m = make_model<TestType>(image_of(t));
  reset(*m);
  put_cfg<TestType>(*m, g);
  check_plan<TestType>(*m, t, plan, 0.8, 0.7, 91, gen, "sm_gc output stalled");
}

TEST_CASE("sm_gc: tables loaded through the write port", "[rtl][gc]") {
  std::mt19937 gen(Catch::rngSeed() + 51u);
  const Geometry g{11, 5, 6};
  const sm::GcTable t = random_table(g.w, g.h, N3P3::kCams, g.d, gen);
  auto m = make_model<N3P3>(TableImage{});  // no plusargs: the memories start empty
  reset(*m);
  write_tables(*m, image_of(t).cam);
  check_run<N3P3>(*m, t, 2, 0.7, 0.7, 61, gen);
}

TEST_CASE("sm_gc: the marker assertion fires on a wrong eol", "[rtl][gc]") {
  auto m = make_model<N2P1>(TableImage{});
  reset(*m);
  put_cfg<N2P1>(*m, Geometry{4, 2, 1});
  // Pixel 0 with sof, pixel 1 with eol although the line is 4 wide.
  const bool fired = assertion_fires(*m, {1u << 9, 1u << 8});
  CHECK(fired);
}

TEST_CASE("sm_gc_interp equals gc_sample on all 2^24 inputs", "[rtl][gc]") {
  // A 2 x 2 code image and the entry (fx, fy) / 16 px make gc_sample interpolate exactly
  // p00 p10 p01 p11 with the fractions fx, fy.
  Vsm_gc_interp m;
  sm::GreyImage q(2, 2);
  std::uint64_t mismatches = 0;
  std::uint32_t first = 0;
  for (std::uint32_t i = 0; i < (1u << 24); ++i) {
    const std::uint8_t p00 = i & 15, p10 = (i >> 4) & 15, p01 = (i >> 8) & 15, p11 = (i >> 12) & 15;
    const std::uint8_t fx = (i >> 16) & 15, fy = (i >> 20) & 15;
    q.at(0, 0) = p00;
    q.at(1, 0) = p10;
    q.at(0, 1) = p01;
    q.at(1, 1) = p11;
    m.p00_i = p00;
    m.p10_i = p10;
    m.p01_i = p01;
    m.p11_i = p11;
    m.fx_i = fx;
    m.fy_i = fy;
    m.eval();
    const std::uint8_t expect =
        sm::gc_sample(q, sm::GcEntry{static_cast<std::int16_t>(fx), static_cast<std::int16_t>(fy)});
    if (m.samp_o != expect && mismatches++ == 0) first = i;
  }
  INFO("first mismatch at input word 0x" << std::hex << first);
  CHECK(mismatches == 0);
}
