// SPDX-License-Identifier: MIT
// sm_gc (geometry compensation): every output beat (markers, base sample, every sample of every
// lane and camera) bit-exact against golden sm::gc_remap / sm::gc_sample, for identity,
// rectified-rig and random tables (points outside the image, fractional positions, any int16
// value), 2..6 cameras, 1, 3 and 8 lanes, disparity counts that are and are not multiples of the
// lane count, odd and degenerate image sizes, random input gaps and output back-pressure,
// back-to-back frames, run-time size changes on one table memory, the table write port, a reset in
// mid-frame, the exact cycles-per-frame recurrence of the header without stalls, and a marker
// assertion.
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
#include <sstream>
#include <type_traits>

#include "Vsm_gc_interp.h"
#include "Vsm_gc_n2_p1.h"
#include "Vsm_gc_n3_p3.h"
#include "Vsm_gc_n6_p1.h"
#include "Vsm_gc_n6_p8.h"
#include "harness.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/lut.hpp"

using namespace sm::rtl;

namespace {

template <typename I>
std::size_t sz(I v) {
  return static_cast<std::size_t>(v);
}

// The memory sizes every model is built with (rtl/gc/unit.cmake).
constexpr int kMaxW = 32;
constexpr int kMaxH = 24;
constexpr int kMaxD = 12;
// Header constants of sm_gc.sv: latency from the last input beat to the first output beat, and
// cycles from issuing a frame's last beat until its buffer may be written again.
constexpr int kLatency = 7;
constexpr int kFreeDelay = 3;

struct N2P1 {
  using Model = Vsm_gc_n2_p1;
  static constexpr int kCams = 2, kLanes = 1;
  static constexpr const char* kName = "n2_p1";
};
struct N6P1 {
  using Model = Vsm_gc_n6_p1;
  static constexpr int kCams = 6, kLanes = 1;
  static constexpr const char* kName = "n6_p1";
};
struct N3P3 {
  using Model = Vsm_gc_n3_p3;
  static constexpr int kCams = 3, kLanes = 3;
  static constexpr const char* kName = "n3_p3";
};
struct N6P8 {
  using Model = Vsm_gc_n6_p8;
  static constexpr int kCams = 6, kLanes = 8;
  static constexpr const char* kName = "n6_p8";
};

// ---- port access for any Verilator port type (CData .. QData, VlWide)
template <typename T>
std::uint64_t get_field(const T& port, int lsb, int width) {
  if constexpr (std::is_integral_v<T>) {
    const std::uint64_t mask = width >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << width) - 1;
    return (static_cast<std::uint64_t>(port) >> lsb) & mask;
  } else {
    return get_bits(port.data(), lsb, width);
  }
}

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

std::vector<sm::GreyImage> random_codes(int w, int h, int cams, std::mt19937& gen) {
  std::uniform_int_distribution<int> code(0, 15);
  std::vector<sm::GreyImage> out;
  for (int c = 0; c < cams; ++c) {
    sm::GreyImage img(w, h);
    for (auto& p : img.pixels()) p = static_cast<std::uint8_t>(code(gen));
    out.push_back(std::move(img));
  }
  return out;
}

std::string tmp_dir() {
  const std::string dir = SM_TEST_TMP;
  std::filesystem::create_directories(dir);
  return dir;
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
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  Verilated::commandArgs(static_cast<int>(argv.size()), argv.data());
  auto m = std::make_unique<typename T::Model>();
  m->clk_i = 0;
  m->rst_ni = 1;
  m->codes_valid_i = 0;
  m->gc_ready_i = 0;
  m->tbl_wr_en_i = 0;
  m->tbl_wr_cam_i = 0;
  m->tbl_wr_addr_i = 0;
  m->tbl_wr_data_i = 0;
  m->cfg_width_i = 1;
  m->cfg_height_i = 1;
  m->cfg_disp_i = 1;
  m->eval();
  for (const auto& f : files) std::filesystem::remove(f);
  return m;
}

// ---- stream contents
struct Geometry {
  int w = 1, h = 1, d = 1;
};

int groups(int d, int lanes) { return (d + lanes - 1) / lanes; }

/// One codes beat {sof, eol, codes[N-1:0][3:0]} per pixel of every frame.
std::deque<std::uint64_t> input_beats(const std::vector<std::vector<sm::GreyImage>>& frames) {
  std::deque<std::uint64_t> beats;
  for (const auto& codes : frames) {
    const int n = static_cast<int>(codes.size());
    const int w = codes[0].width(), h = codes[0].height();
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        std::uint64_t b = 0;
        for (int c = 0; c < n; ++c) b |= std::uint64_t{codes[sz(c)].at(x, y)} << (4 * c);
        b |= std::uint64_t{x == w - 1} << (4 * n);
        b |= std::uint64_t{x == 0 && y == 0} << (4 * n + 1);
        beats.push_back(b);
      }
    }
  }
  return beats;
}

/// Fields per output beat in the flattened form: header (sof eol eop), base, then samp[l][c-1]
/// in lane-major order.
int fields(int cams, int lanes) { return 2 + lanes * (cams - 1); }

/// Expected flattened output of one frame from golden gc_remap (= gc_sample per pixel).
void expect_frame(const std::vector<sm::GreyImage>& codes, const sm::GcTable& t, int lanes,
                  std::vector<std::uint32_t>& out) {
  const int n = t.num_cameras(), w = t.width(), h = t.height(), dn = t.disparities();
  const sm::GreyImage base = sm::gc_remap(codes[0], t, 0, 0);
  std::vector<std::vector<sm::GreyImage>> s(sz(n));
  for (int c = 1; c < n; ++c) {
    for (int d = 0; d < dn; ++d) s[sz(c)].push_back(sm::gc_remap(codes[sz(c)], t, c, d));
  }
  const int g_count = groups(dn, lanes);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int g = 0; g < g_count; ++g) {
        const bool sof = x == 0 && y == 0 && g == 0;
        const bool eop = g == g_count - 1;
        const bool eol = eop && x == w - 1;
        out.push_back((sof ? 4u : 0u) | (eol ? 2u : 0u) | (eop ? 1u : 0u));
        out.push_back(base.at(x, y));
        for (int l = 0; l < lanes; ++l) {
          const int d = g * lanes + l;
          for (int c = 1; c < n; ++c) {
            out.push_back(d < dn ? s[sz(c)][sz(d)].at(x, y) : 0u);
          }
        }
      }
    }
  }
}

/// Describes flattened index i of a run of equal-geometry frames: frame, pixel, disparity, camera.
std::function<std::string(std::size_t)> describe(Geometry g, int cams, int lanes) {
  return [=](std::size_t i) {
    const std::size_t k = sz(fields(cams, lanes));
    const std::size_t beat = i / k, f = i % k;
    const std::size_t per_frame = sz(g.w * g.h * groups(g.d, lanes));
    const std::size_t frame = beat / per_frame, r = beat % per_frame;
    const int gsz = groups(g.d, lanes);
    const int pixel = static_cast<int>(r) / gsz, grp = static_cast<int>(r) % gsz;
    std::ostringstream os;
    os << "frame " << frame << " (x, y) = (" << pixel % g.w << ", " << pixel / g.w << ") group "
       << grp;
    if (f == 0) {
      os << " header {sof, eol, eop}";
    } else if (f == 1) {
      os << " base sample";
    } else {
      const int j = static_cast<int>(f) - 2;
      os << " disparity " << grp * lanes + j / (cams - 1) << " camera " << j % (cams - 1) + 1;
    }
    return os.str();
  };
}

std::string show(const std::uint32_t& v) { return std::to_string(v); }

struct RunResult {
  std::vector<std::uint32_t> got;         // flattened, as expect_frame
  std::vector<std::uint64_t> out_cycles;  // cycle of every output transfer
  std::uint64_t first_in = 0;             // cycle of the first input transfer
  std::uint64_t cycles = 0;
};

template <typename T>
void put_cfg(typename T::Model& m, Geometry g) {
  m.cfg_width_i = static_cast<std::uint16_t>(g.w);
  m.cfg_height_i = static_cast<std::uint16_t>(g.h);
  m.cfg_disp_i = static_cast<std::uint16_t>(g.d);
}

/// Streams frames through a reset (or idle) model until `beats` output beats arrived (and a few
/// cycles more, proving nothing else comes out and the unit goes idle).
template <typename T>
RunResult stream(typename T::Model& m, Geometry g,
                 const std::vector<std::vector<sm::GreyImage>>& frames, double p_in, double p_out,
                 std::uint32_t salt) {
  constexpr int kN = T::kCams, kP = T::kLanes;
  const int out_bits = 11 + 8 * kP * (kN - 1);
  const std::size_t beats = frames.size() * sz(g.w * g.h * groups(g.d, kP));
  put_cfg<T>(m, g);
  Source<std::uint64_t> src(input_beats(frames), Pacer(salt, p_in));
  Sink<int> sink(Pacer(salt + 1, p_out));
  Watchdog dog(2000);
  RunResult r;
  std::size_t n_out = 0;
  bool any_in = false;
  int tail = 0;
  for (std::uint64_t cycle = 0; n_out < beats || tail < 20; ++cycle) {
    if (n_out >= beats) ++tail;
    const bool v = src.valid();
    m.codes_valid_i = v;
    m.codes_data_i =
        static_cast<std::remove_reference_t<decltype(m.codes_data_i)>>(v ? src.data() : 0);
    m.gc_ready_i = sink.ready();
    settle(m);
    const bool in_fire = m.codes_valid_i && m.codes_ready_o;
    const bool out_fire = m.gc_valid_o && m.gc_ready_i;
    if (in_fire && !any_in) {
      any_in = true;
      r.first_in = cycle;
    }
    if (out_fire) {
      REQUIRE(n_out < beats);  // nothing beyond the expected beats
      r.got.push_back(static_cast<std::uint32_t>(get_field(m.gc_data_o, out_bits - 3, 3)));
      r.got.push_back(static_cast<std::uint32_t>(get_field(m.gc_data_o, 8 * kP * (kN - 1), 8)));
      for (int l = 0; l < kP; ++l) {
        for (int c = 1; c < kN; ++c) {
          r.got.push_back(
              static_cast<std::uint32_t>(get_field(m.gc_data_o, 8 * (l * (kN - 1) + c - 1), 8)));
        }
      }
      r.out_cycles.push_back(cycle);
      ++n_out;
    }
    rise(m);
    src.taken(in_fire);
    r.cycles = cycle + 1;
    if (in_fire || out_fire || n_out >= beats) dog.kick();
    dog.tick("sm_gc output stalled");
  }
  settle(m);
  CHECK(m.idle_o == 1);
  return r;
}

/// Golden expectation for frames through table image img at geometry g.
std::vector<std::uint32_t> expect_all(const std::vector<std::vector<sm::GreyImage>>& frames,
                                      const sm::GcTable& t, int lanes) {
  std::vector<std::uint32_t> e;
  for (const auto& f : frames) expect_frame(f, t, lanes, e);
  return e;
}

template <typename T>
void check_run(typename T::Model& m, const sm::GcTable& t, int n_frames, double p_in, double p_out,
               std::uint32_t salt, std::mt19937& gen) {
  const Geometry g{t.width(), t.height(), t.disparities()};
  std::vector<std::vector<sm::GreyImage>> frames;
  for (int f = 0; f < n_frames; ++f) frames.push_back(random_codes(g.w, g.h, T::kCams, gen));
  const RunResult r = stream<T>(m, g, frames, p_in, p_out, salt);
  require_same<std::uint32_t>(expect_all(frames, t, T::kLanes), r.got,
                              describe(g, T::kCams, T::kLanes), show);
}

/// The cycle of the last output transfer of every frame with no stalls, counted from the first
/// input transfer (the recurrence stated in sm_gc.sv).
std::vector<std::int64_t> predicted_last_out(Geometry g, int lanes, int n_frames) {
  const std::int64_t wh = g.w * g.h, whg = wh * groups(g.d, lanes);
  const std::int64_t none = -(std::int64_t{1} << 40);
  std::vector<std::int64_t> w(sz(n_frames)), l(sz(n_frames));
  for (int k = 0; k < n_frames; ++k) {
    const std::size_t i = sz(k);
    const std::int64_t w_prev = k >= 1 ? w[i - 1] : 0;
    const std::int64_t l_prev = k >= 1 ? l[i - 1] : none;
    const std::int64_t l_prev2 = k >= 2 ? l[i - 2] : none;
    w[i] = std::max(w_prev + 1, l_prev2 + kFreeDelay + 1) + wh - 1;
    l[i] = std::max(w[i] + 1, l_prev + 1) + whg - 1;
  }
  std::vector<std::int64_t> out;
  for (std::int64_t v : l) out.push_back(v + kLatency - 2);
  return out;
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
  Watchdog dog(5000);
  while (src.sent() < sz(stop_after)) {
    const bool v = src.valid();
    m->codes_valid_i = v;
    m->codes_data_i =
        static_cast<std::remove_reference_t<decltype(m->codes_data_i)>>(v ? src.data() : 0);
    m->gc_ready_i = out_pacer.go();
    settle(*m);
    const bool in_fire = m->codes_valid_i && m->codes_ready_o;
    rise(*m);
    src.taken(in_fire);
    if (in_fire) dog.kick();
    dog.tick("sm_gc input stalled before the reset");
  }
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
  const RunResult r = stream<TestType>(*m, g, frames, 1.0, 1.0, 5);
  require_same<std::uint32_t>(expect_all(frames, t, kP), r.got, describe(g, kN, kP), show);
  const std::int64_t wh = g.w * g.h, whg = wh * groups(g.d, kP);
  const std::vector<std::int64_t> last = predicted_last_out(g, kP, n_frames);
  std::vector<std::int64_t> measured;
  for (int f = 0; f < n_frames; ++f) {
    measured.push_back(static_cast<std::int64_t>(r.out_cycles[sz((f + 1) * whg - 1)]) -
                       static_cast<std::int64_t>(r.first_in));
  }
  CHECK(measured == last);
  // The closed forms of the header.
  const std::int64_t cycles = measured.back() + 1;
  if (n_frames == 1) CHECK(cycles == wh + whg + 6);
  if (whg >= wh + kFreeDelay) CHECK(cycles == wh + n_frames * whg + 6);
  // Within a frame the output never pauses (1 beat per cycle).
  for (int f = 0; f < n_frames; ++f) {
    const std::size_t a = sz(f * whg);
    CHECK(r.out_cycles[a + sz(whg) - 1] - r.out_cycles[a] == static_cast<std::uint64_t>(whg - 1));
  }
  // The first beat of the first frame comes kLatency cycles after its last input beat.
  CHECK(static_cast<std::int64_t>(r.out_cycles[0] - r.first_in) == wh - 1 + kLatency);
}

TEST_CASE("sm_gc: tables loaded through the write port", "[rtl][gc]") {
  std::mt19937 gen(Catch::rngSeed() + 51u);
  const Geometry g{11, 5, 6};
  const sm::GcTable t = random_table(g.w, g.h, N3P3::kCams, g.d, gen);
  auto m = make_model<N3P3>(TableImage{});  // no plusargs: the memories start empty
  reset(*m);
  const TableImage img = image_of(t);
  for (std::size_t c = 0; c < img.cam.size(); ++c) {
    for (std::size_t a = 0; a < img.cam[c].size(); ++a) {
      m->tbl_wr_en_i = 1;
      m->tbl_wr_cam_i = static_cast<std::uint8_t>(c);
      m->tbl_wr_addr_i = static_cast<std::uint16_t>(a);
      m->tbl_wr_data_i = img.cam[c][a];
      settle(*m);
      rise(*m);
    }
  }
  m->tbl_wr_en_i = 0;
  check_run<N3P3>(*m, t, 2, 0.7, 0.7, 61, gen);
}

TEST_CASE("sm_gc: the marker assertion fires on a wrong eol", "[rtl][gc]") {
  auto m = make_model<N2P1>(TableImage{});
  reset(*m);
  put_cfg<N2P1>(*m, Geometry{4, 2, 1});
  m->gc_ready_i = 1;
  settle(*m);
  rise(*m);  // the input slice leaves reset
  Verilated::fatalOnError(false);
  // Pixel 0 with sof, pixel 1 with eol although the line is 4 wide.
  const std::uint32_t beats[] = {1u << 9, 1u << 8};
  for (std::uint32_t b : beats) {
    m->codes_valid_i = 1;
    m->codes_data_i = static_cast<std::uint16_t>(b);
    settle(*m);
    REQUIRE(m->codes_ready_o == 1);
    rise(*m);
  }
  m->codes_valid_i = 0;
  for (int i = 0; i < 4; ++i) {
    settle(*m);
    rise(*m);
  }
  const bool fired = Verilated::gotError();
  Verilated::gotError(false);
  Verilated::fatalOnError(true);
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
