// SPDX-License-Identifier: MIT
// sm_gc in compact mode (Compact = 1): every output beat (markers, base sample, every sample of
// every lane and camera) bit-exact against golden sm::gc_remap through the full table that
// sm::compact::expand makes of the compact table, for random compact tables within the documented
// node ranges (extremes, sub-pixel positions, points far outside the image that hit the clamp)
// and one fitted to a real rig (sm::compact_report::fit), grid shifts 2..6, several segment
// shifts, 3 cameras x 4 lanes and 2 cameras x 1 lane, random input gaps and output back-pressure,
// back-to-back frames, run-time configuration changes with node memories loaded through the write
// port, a reset in mid-frame, the exact cycles-per-frame recurrence of sm_gc.sv (Extra = 5), the
// segment-rule assertions (table and frame plane range), and the per-frame configuration as in
// test_gc.cpp (random regions, plane ranges, offsets every frame; the row-offset banks).
//
// Node memories reach the model as the RTL sees them: one sm::lut_io::compact_hex file per camera
// under SM_TEST_TMP, named by the plusargs +gc_compact_cam<c>=<file>.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "Vsm_gc_compact_n2_p1.h"
#include "Vsm_gc_compact_n3_p4.h"
#include "gc_beats.hpp"
#include "harness.hpp"
#include "sm/golden/compact.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/compact_report.hpp"
#include "sm/sw/lut_io.hpp"
#include "sm/sw/rig.hpp"

using namespace sm::rtl;
using namespace sm::rtl::gc;

namespace {

// The memory sizes both models are built with (rtl/compact/unit.cmake): MinGridShift 2,
// MaxSegs = MaxDisp.
constexpr int kMaxW = 32;
constexpr int kMaxH = 24;
constexpr int kMaxD = 16;
// Extra of sm_gc.sv in compact mode: cycles added to its latency and to the buffer free delay.
constexpr int kExtra = 5;

using N3P4 = GcTraits<Vsm_gc_compact_n3_p4, 3, 4>;
using N2P1 = GcTraits<Vsm_gc_compact_n2_p1, 2, 1>;

std::int32_t rnd(std::mt19937& gen, std::int64_t lo, std::int64_t hi) {
  return static_cast<std::int32_t>(std::uniform_int_distribution<std::int64_t>(lo, hi)(gen));
}

// ---- compact tables
struct Geometry {
  int w = 1, h = 1, d = 1, g = 2, t = 8;
};

enum class Mode { kNear, kMixed, kExtreme };

/// Random nodes. kNear: a plausible rig (base near the identity, other cameras moving about
/// -1 px per disparity) with sub-pixel jitter, many points leaving the image; kMixed: a quarter of
/// the nodes anywhere in the node ranges; kExtreme: every node at or near the range limits.
sm::compact::CompactTable random_compact(Geometry geo, int cams, Mode mode, std::mt19937& gen) {
  using namespace sm::compact;
  CompactTable t(geo.w, geo.h, cams, geo.d, geo.g, geo.t);
  const std::int64_t f = std::int64_t{1} << kFracBits;
  for (int c = 0; c < cams; ++c) {
    for (int s = 0; s < t.segments_of(c); ++s) {
      for (int j = 0; j < t.grid_h(); ++j) {
        for (int i = 0; i < t.grid_w(); ++i) {
          Node& n = t.node(c, s, i, j);
          const bool wild = mode == Mode::kExtreme || (mode == Mode::kMixed && rnd(gen, 0, 3) == 0);
          if (wild) {
            n.x = rnd(gen, 0, 2) == 0 ? rnd(gen, -kPosLimit, kPosLimit)
                                      : (rnd(gen, 0, 1) ? kPosLimit : -kPosLimit);
            n.y = rnd(gen, 0, 2) == 0 ? rnd(gen, -kPosLimit, kPosLimit)
                                      : (rnd(gen, 0, 1) ? kPosLimit : -kPosLimit);
            if (c > 0) {
              n.sx = rnd(gen, 0, 1) ? (rnd(gen, 0, 1) ? kStepLimit : -kStepLimit)
                                    : rnd(gen, -kStepLimit, kStepLimit);
              n.sy = rnd(gen, -kStepLimit, kStepLimit);
            }
          } else {
            const std::int64_t x0 = (std::int64_t{i} << geo.g) * f;
            const std::int64_t y0 = (std::int64_t{j} << geo.g) * f;
            const std::int64_t k0 = std::int64_t{s} << geo.t;  // first plane of the segment
            const std::int64_t sx = c == 0 ? 0 : rnd(gen, -3 * f / 2, f / 4);
            const std::int64_t sy = c == 0 ? 0 : rnd(gen, -f / 5, f / 5);
            n.x = static_cast<std::int32_t>(x0 + k0 * sx + rnd(gen, -3 * f, 3 * f));
            n.y = static_cast<std::int32_t>(y0 + k0 * sy + rnd(gen, -2 * f, 2 * f));
            n.sx = static_cast<std::int32_t>(sx);
            n.sy = static_cast<std::int32_t>(sy);
          }
        }
      }
    }
  }
  t.validate();
  return t;
}

/// A compact table fitted to a real rig: configs/rigs/line3.yaml (3 cameras, barrel distortion,
/// small rotations) scaled to a kMaxW x kMaxH image, its first `cams` cameras.
sm::compact::CompactTable fitted_compact(int cams, int d_count, int g, int t) {
  const std::filesystem::path file = std::filesystem::path(SM_CONFIGS) / "rigs/line3.yaml";
  sm::rig::Rig rig = sm::rig::load(file.string());
  std::vector<std::string> names;
  for (int c = 0; c < cams; ++c) names.push_back(rig.cameras[sz(c)].name);
  rig = rig.select(names);
  const double scale = static_cast<double>(kMaxW) / rig.cameras[0].width;
  for (auto& cam : rig.cameras) {
    cam.width = kMaxW;
    cam.height = kMaxH;
    cam.K.topRows(2) *= scale;
  }
  rig.validate();
  const sm::rig::RigMapping mapping(rig, d_count);
  return sm::compact_report::fit(mapping, g, t);
}

/// The node words of every camera, in address order (sm::lut_io::compact_hex parsed back).
std::vector<std::vector<std::uint32_t>> node_words(const sm::compact::CompactTable& t) {
  std::vector<std::vector<std::uint32_t>> words(sz(t.num_cameras()));
  for (int c = 0; c < t.num_cameras(); ++c) {
    std::istringstream text(sm::lut_io::compact_hex(t, c));
    std::string line;
    while (std::getline(text, line)) {
      words[sz(c)].push_back(static_cast<std::uint32_t>(std::stoul(line, nullptr, 16)));
    }
  }
  return words;
}

template <typename T>
void put_cfg(typename T::Model& m, Geometry g) {
  m.cfg_width_i = static_cast<std::uint16_t>(g.w);
  m.cfg_height_i = static_cast<std::uint16_t>(g.h);
  m.cfg_disp_i = static_cast<std::uint16_t>(g.d);
  m.cfg_grid_shift_i = static_cast<std::uint8_t>(g.g);
  m.cfg_seg_shift_i = static_cast<std::uint8_t>(g.t);
  put_frame(m, sm::FrameConfig::whole(g.w, g.h, g.d));  // the whole frame, every plane
}

Geometry geometry_of(const sm::compact::CompactTable& t) {
  return Geometry{t.width(), t.height(), t.disparities(), t.grid_shift(), t.segment_shift()};
}

/// Writes sm::lut_io::compact_hex of every camera, sets the plusargs, constructs the model and
/// evaluates it once (the $readmemh initial blocks run then), then removes the files. A null
/// table loads nothing (the memories stay zero).
template <typename T>
std::unique_ptr<typename T::Model> make_model(const sm::compact::CompactTable* t) {
  static int serial = 0;
  std::vector<std::string> args{"test_rtl_gc_compact"};
  std::vector<std::string> files;
  if (t != nullptr) {
    REQUIRE(t->num_cameras() == T::kCams);
    const std::string stem = tmp_dir() + "/gc_compact_" + T::kName + "_" +
                             std::to_string(::getpid()) + "_" + std::to_string(serial++);
    for (int c = 0; c < T::kCams; ++c) {
      files.push_back(sm::lut_io::compact_hex_name(stem, c));
      std::ofstream(files.back()) << sm::lut_io::compact_hex(*t, c);
      args.push_back("+gc_compact_cam" + std::to_string(c) + "=" + files.back());
    }
  }
  auto m = new_model<typename T::Model>(args);
  put_cfg<T>(*m, t != nullptr ? geometry_of(*t) : Geometry{});
  m->eval();
  for (const auto& f : files) std::filesystem::remove(f);
  return m;
}

/// Loads every camera's node words through the tbl_wr_* port (word address order).
template <typename T>
void load_through_port(typename T::Model& m, const sm::compact::CompactTable& t) {
  write_tables(m, node_words(t));
}

template <typename T>
void check_run(typename T::Model& m, const sm::compact::CompactTable& ct, int n_frames, double p_in,
               double p_out, std::uint32_t salt, std::mt19937& gen) {
  const Geometry g = geometry_of(ct);
  const sm::GcTable full = sm::compact::expand(ct);
  put_cfg<T>(m, g);
  check_frames<T>(m, g, full, n_frames, p_in, p_out, salt, gen, "sm_gc (compact) output stalled");
}

}  // namespace

TEMPLATE_TEST_CASE("sm_gc compact mode matches gc_remap of compact::expand", "[rtl][gc][compact]",
                   N3P4, N2P1) {
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  std::mt19937 gen(Catch::rngSeed() + 13u * kN + kP);
  // Segment shifts that obey the segment rule for P = 4 (t >= 2, or 2^t >= D); P = 1 also runs
  // t = 0 and 1.
  const int t_small = kP == 1 ? 0 : 2;
  struct Case {
    const char* name;
    Geometry geo;
    Mode mode;
    double p_in, p_out;
  };
  const Case c = GENERATE_COPY(values<Case>({
      {"near", {13, 7, 8, 2, t_small}, Mode::kNear, 0.7, 0.6},
      {"near", {31, 17, 13, 3, 3}, Mode::kNear, 1.0, 1.0},
      {"near", {32, 24, 16, 4, 8}, Mode::kNear, 0.6, 0.6},
      {"near", {20, 11, 10, 5, 2}, Mode::kNear, 0.8, 0.7},
      {"near", {23, 9, 7, 6, 4}, Mode::kNear, 0.6, 0.5},
      {"near", {17, 9, 5, 2, kP == 1 ? 1 : 8}, Mode::kNear, 0.9, 0.4},
      {"mixed", {23, 11, 11, 2, t_small}, Mode::kMixed, 0.6, 0.5},
      {"mixed", {32, 24, 16, 3, 2}, Mode::kMixed, 0.8, 0.7},
      {"extreme", {19, 13, 9, 3, 2}, Mode::kExtreme, 0.7, 0.8},
      {"near", {1, 1, 1, 2, 0}, Mode::kNear, 0.5, 0.5},
      {"near", {1, 9, 6, 2, t_small}, Mode::kNear, 0.7, 0.3},
      {"near", {9, 1, 4, 3, 2}, Mode::kNear, 0.3, 0.9},
      {"mixed", {15, 5, 7, 2, 3}, Mode::kMixed, 1.0, 0.1},  // the FIFO fills: credits hold issue
  }));
  INFO("model " << TestType::kName << " " << c.name << " " << c.geo.w << "x" << c.geo.h << " D "
                << c.geo.d << " g " << c.geo.g << " t " << c.geo.t << " p_in " << c.p_in
                << " p_out " << c.p_out);
  const sm::compact::CompactTable ct = random_compact(c.geo, kN, c.mode, gen);
  auto m = make_model<TestType>(&ct);
  reset(*m);
  check_run<TestType>(*m, ct, 2, c.p_in, c.p_out, 100u + static_cast<std::uint32_t>(c.geo.w * 7),
                      gen);
}

TEMPLATE_TEST_CASE("sm_gc compact mode: a table fitted to a real rig", "[rtl][gc][compact]", N3P4,
                   N2P1) {
  constexpr int kN = TestType::kCams;
  std::mt19937 gen(Catch::rngSeed() + 17u * kN);
  const auto [g, t] = GENERATE(std::pair{2, 2}, std::pair{3, 4});
  INFO("model " << TestType::kName << " g " << g << " t " << t);
  const sm::compact::CompactTable ct = fitted_compact(kN, kMaxD, g, t);
  auto m = make_model<TestType>(&ct);
  reset(*m);
  check_run<TestType>(*m, ct, 2, 0.8, 0.7, 77, gen);
}

TEMPLATE_TEST_CASE(
    "sm_gc compact mode: configurations changed while idle, tables loaded "
    "through the write port",
    "[rtl][gc][compact]", N3P4, N2P1) {
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  std::mt19937 gen(Catch::rngSeed() + 29u * kN + kP);
  auto m = make_model<TestType>(nullptr);
  reset(*m);
  const Geometry sizes[] = {{11, 5, 6, 2, kP == 1 ? 0 : 2},
                            {32, 24, 16, 6, 3},
                            {5, 3, 12, 2, 4},
                            {17, 9, 2, 3, kP == 1 ? 0 : 1}};
  std::uint32_t salt = 300;
  for (const Geometry& geo : sizes) {
    INFO("model " << TestType::kName << " " << geo.w << "x" << geo.h << " D " << geo.d << " g "
                  << geo.g << " t " << geo.t);
    const sm::compact::CompactTable ct = random_compact(geo, kN, Mode::kMixed, gen);
    put_cfg<TestType>(*m, geo);
    load_through_port<TestType>(*m, ct);
    check_run<TestType>(*m, ct, 3, 0.8, 0.6, salt++, gen);
  }
}

TEST_CASE("sm_gc compact mode: reset in mid-frame, then exact again", "[rtl][gc][compact]") {
  std::mt19937 gen(Catch::rngSeed() + 37u);
  const Geometry geo{19, 13, 12, 2, 2};
  const sm::compact::CompactTable ct = random_compact(geo, N3P4::kCams, Mode::kNear, gen);
  auto m = make_model<N3P4>(&ct);
  reset(*m);
  // Two frames offered; the reset comes while the first is matched and the second written.
  std::vector<std::vector<sm::GreyImage>> frames;
  for (int f = 0; f < 2; ++f) frames.push_back(random_codes(geo.w, geo.h, N3P4::kCams, gen));
  Source<std::uint64_t> src(input_beats(frames), Pacer(7, 0.7));
  Pacer out_pacer(8, 0.5);
  feed_until(*m, src, out_pacer, sz(geo.w * geo.h + 60));
  m->codes_valid_i = 0;
  reset(*m);
  check_run<N3P4>(*m, ct, 2, 0.6, 0.6, 9, gen);
}

TEMPLATE_TEST_CASE("sm_gc compact mode: throughput without stalls equals the header's formula",
                   "[rtl][gc][compact]", N3P4, N2P1) {
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  std::mt19937 gen(Catch::rngSeed() + 41u * kN + kP);
  // G = 1, G >= 2, tiny frames (the writer waits for a buffer), the largest frame.
  const Geometry geo = GENERATE_COPY(Geometry{31, 17, kP, 3, 2}, Geometry{13, 7, 2 * kP + 1, 2, 8},
                                     Geometry{1, 1, 1, 2, 0}, Geometry{2, 1, 2 * kP, 4, 8},
                                     Geometry{32, 24, kMaxD, 2, kP == 1 ? 0 : 2});
  const int n_frames = GENERATE(1, 4);
  INFO("model " << TestType::kName << " " << geo.w << "x" << geo.h << " D " << geo.d << " frames "
                << n_frames);
  const sm::compact::CompactTable ct = random_compact(geo, kN, Mode::kNear, gen);
  auto m = make_model<TestType>(&ct);
  reset(*m);
  std::vector<std::vector<sm::GreyImage>> frames;
  for (int f = 0; f < n_frames; ++f) frames.push_back(random_codes(geo.w, geo.h, kN, gen));
  put_cfg<TestType>(*m, geo);
  const RunResult r =
      stream<TestType>(*m, geo, frames, 1.0, 1.0, 5, "sm_gc (compact) output stalled");
  const sm::GcTable full = sm::compact::expand(ct);
  require_same<std::uint32_t>(expect_all(frames, full, kP), r.got, describe(geo, kN, kP), show);
  check_cycles(r, geo, kP, n_frames, kExtra);
}

TEMPLATE_TEST_CASE("sm_gc compact mode: a new frame configuration every frame equals frame_samples",
                   "[rtl][gc][compact][frame]", N3P4, N2P1) {
  // 8 frames back to back, each with a new random region, plane range (first a multiple of P or
  // the range in one segment: no group straddles a segment) and row offsets written through the
  // port while the previous frame runs, a random compact table and steps; with stalls every beat
  // against sm::frame_samples of compact::expand, without also the cycles of every frame.
  constexpr int kN = TestType::kCams, kP = TestType::kLanes;
  const bool stalls = GENERATE(true, false);
  const Geometry geo = GENERATE_COPY(Geometry{23, 11, 16, 2, kP == 1 ? 0 : 2},
                                     Geometry{32, 24, 13, 3, 3}, Geometry{17, 9, 9, 4, 8});
  std::mt19937 gen(Catch::rngSeed() + 67u * kN + kP + 7u * static_cast<unsigned>(geo.w));
  const sm::compact::CompactTable ct = random_compact(geo, kN, Mode::kNear, gen);
  const sm::GcTable full = sm::compact::expand(ct);
  const auto no_straddle = [t = geo.t](int first, int planes) {
    return (first >> t) == ((first + planes - 1) >> t) || first % kP == 0;
  };
  FramePlan plan = random_plan(geo.w, geo.h, geo.d, kN, 8, gen, no_straddle);
  plan.gate = stalls;
  plan.p_wr = stalls ? 0.6 : 1.0;
  INFO("model " << TestType::kName << " " << geo.w << "x" << geo.h << " D " << geo.d << " g "
                << geo.g << " t " << geo.t << (stalls ? " with stalls" : " without stalls"));
  auto m = make_model<TestType>(&ct);
  reset(*m);
  put_cfg<TestType>(*m, geo);
  const RunResult r = check_plan<TestType>(*m, full, plan, stalls ? 0.7 : 1.0, stalls ? 0.6 : 1.0,
                                           73u, gen, "sm_gc (compact) output stalled");
  if (!stalls) check_plan_cycles(r, geo.w * geo.h, plan, kP, kExtra);
}

TEST_CASE("sm_gc compact mode: offsets written during a frame show at the next",
          "[rtl][gc][compact][frame]") {
  // As the full-table test: A, B written while frame 0 runs, two frames keeping B, C, one
  // keeping C; planes 4..11 cross segments of 4 (first a multiple of P = 4).
  std::mt19937 gen(Catch::rngSeed() + 83u);
  const Geometry geo{19, 13, 12, 2, 2};
  const sm::compact::CompactTable ct = random_compact(geo, N3P4::kCams, Mode::kNear, gen);
  const sm::FrameConfig base{1, 2, 17, 10, 4, 8, {}, {{-4096, 0}, {2048, 333}}};
  const FramePlan plan = switch_plan(base, geo.h, 0.5, gen);
  auto m = make_model<N3P4>(&ct);
  reset(*m);
  put_cfg<N3P4>(*m, geo);
  check_plan<N3P4>(*m, sm::compact::expand(ct), plan, 0.8, 0.7, 93, gen,
                   "sm_gc (compact) output stalled");
}

TEST_CASE("sm_gc compact mode: the frame segment assertion fires", "[rtl][gc][compact]") {
  // 4 lanes, segments of 4 planes, D = 12: first = 2 with 6 planes straddles (group 0 holds
  // planes 2..5), first = 4 with 8 planes or first = 5 with 3 planes does not.
  const auto fires = [](int first, int planes) {
    auto m = make_model<N3P4>(nullptr);
    reset(*m);
    put_cfg<N3P4>(*m, Geometry{4, 2, 12, 2, 2});
    put_frame(*m, sm::FrameConfig{0, 0, 4, 2, first, planes, {}, {}});
    std::initializer_list<std::uint32_t> frame{
        1u << (4 * N3P4::kCams + 1), 0, 0, 1u << (4 * N3P4::kCams), 0, 0, 0,
        1u << (4 * N3P4::kCams)};
    return assertion_fires(*m, frame);
  };
  CHECK_FALSE(fires(4, 8));
  CHECK_FALSE(fires(5, 3));
  CHECK(fires(2, 6));
}

TEST_CASE("sm_gc compact mode: the segment-rule assertion fires", "[rtl][gc][compact]") {
  // 4 lanes, D = 8: with segments of 2^1 = 2 disparities group 0 (d 0..3) straddles segments 0
  // and 1 (the assertion must fire); with 2^2 = 4 every group lies in one segment (it must not).
  const auto fires = [](int t) {
    auto m = make_model<N3P4>(nullptr);
    reset(*m);
    put_cfg<N3P4>(*m, Geometry{4, 2, 8, 2, t});
    // Pixel 0 with sof: the unit leaves idle.
    return assertion_fires(*m, {1u << (4 * N3P4::kCams + 1)});
  };
  CHECK_FALSE(fires(2));
  CHECK(fires(1));
}
