// SPDX-License-Identifier: MIT
// sm_gc testbench helpers shared by the full-table (test_gc.cpp) and compact-mode
// (test_gc_compact.cpp) testbenches: random code images and their codes beats, the expected
// flattened output of golden sm::gc_remap and a description of any flattened index, model
// construction and the table write port, a stream driver with random input gaps and output
// back-pressure that records the cycle of every output transfer, the cycles-per-frame recurrence
// of docs/rtl.md "sm_gc: cycles per frame" with its checks, and a probe for the run-time
// assertions.
//
// Models are described by a traits struct T (GcTraits below): T::Model (the Verilated sm_gc
// class), T::kCams, T::kLanes and T::kName. Geometries G are any struct with the fields w, h, d (image width,
// height, disparity count); the caller sets the model's cfg_*_i ports for them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "harness.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm::rtl::gc {

/// The traits of a Verilated sm_gc model M built for Cams cameras and Lanes lanes.
template <typename M, int Cams, int Lanes>
struct GcTraits {
  using Model = M;
  static constexpr int kCams = Cams, kLanes = Lanes;
  static inline const std::string kName = "n" + std::to_string(Cams) + "_p" + std::to_string(Lanes);
};

template <typename I>
std::size_t sz(I v) {
  return static_cast<std::size_t>(v);
}

// Header constants of sm_gc.sv without Extra (full tables; compact mode adds Extra = 5 to both):
// latency from the last input beat to the first output beat, and cycles from issuing a frame's
// last beat until its buffer may be written again.
inline constexpr int kLatency = 7;
inline constexpr int kFreeDelay = 3;

// ---- port access for any Verilator port type (CData .. QData, VlWide)
using sm::bits::get;
inline constexpr int kCode = sm::limits::kCodeBits, kSamp = sm::limits::kSampleBits;

/// SM_TEST_TMP, created if missing.
inline std::string tmp_dir() {
  const std::string dir = SM_TEST_TMP;
  std::filesystem::create_directories(dir);
  return dir;
}

// ---- models
/// Sets the plusargs (args[0] is the program name), constructs the model and drives its inputs
/// idle (clock low, out of reset, no codes, no output ready, write port off). The caller sets the
/// cfg_*_i ports and evaluates it (the $readmemh initial blocks run then).
template <typename Model>
std::unique_ptr<Model> new_model(const std::vector<std::string>& args) {
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  Verilated::commandArgs(static_cast<int>(argv.size()), argv.data());
  auto m = std::make_unique<Model>();
  m->clk_i = 0;
  m->rst_ni = 1;
  m->codes_valid_i = 0;
  m->gc_ready_i = 0;
  m->tbl_wr_en_i = 0;
  m->tbl_wr_cam_i = 0;
  m->tbl_wr_addr_i = 0;
  m->tbl_wr_data_i = 0;
  return m;
}

/// Writes words[c][a] of every camera c at every address a through the tbl_wr_* port (one word a
/// cycle, camera by camera, address order), then turns the port off.
template <typename Model>
void write_tables(Model& m, const std::vector<std::vector<std::uint32_t>>& words) {
  for (std::size_t c = 0; c < words.size(); ++c) {
    for (std::size_t a = 0; a < words[c].size(); ++a) {
      m.tbl_wr_en_i = 1;
      m.tbl_wr_cam_i = static_cast<std::uint8_t>(c);
      m.tbl_wr_addr_i = static_cast<std::uint16_t>(a);
      m.tbl_wr_data_i = words[c][a];
      settle(m);
      rise(m);
    }
  }
  m.tbl_wr_en_i = 0;
}

// ---- stream contents
inline int groups(int d, int lanes) { return (d + lanes - 1) / lanes; }

inline std::vector<sm::GreyImage> random_codes(int w, int h, int cams, std::mt19937& gen) {
  std::uniform_int_distribution<int> code(0, 15);
  std::vector<sm::GreyImage> out;
  for (int c = 0; c < cams; ++c) {
    sm::GreyImage img(w, h);
    for (auto& p : img.pixels()) p = static_cast<std::uint8_t>(code(gen));
    out.push_back(std::move(img));
  }
  return out;
}

/// One codes beat {sof, eol, codes[N-1:0][3:0]} per pixel of every frame.
inline std::deque<std::uint64_t> input_beats(
    const std::vector<std::vector<sm::GreyImage>>& frames) {
  std::deque<std::uint64_t> beats;
  for (const auto& codes : frames) {
    const int n = static_cast<int>(codes.size());
    const int w = codes[0].width(), h = codes[0].height();
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        std::uint64_t b = 0;
        for (int c = 0; c < n; ++c) sm::bits::put(b, kCode * c, kCode, codes[sz(c)].at(x, y));
        sm::bits::put(b, kCode * n + beats::kMark.lsb("eol"), 1, x == w - 1);
        sm::bits::put(b, kCode * n + beats::kMark.lsb("sof"), 1, x == 0 && y == 0);
        beats.push_back(b);
      }
    }
  }
  return beats;
}

/// Fields per output beat in the flattened form: header (sof eol eop), base, then samp[l][c-1]
/// in lane-major order.
inline int fields(int cams, int lanes) { return 2 + lanes * (cams - 1); }

/// Expected flattened output of one frame from golden gc_remap (= gc_sample per pixel).
inline void expect_frame(const std::vector<sm::GreyImage>& codes, const sm::GcTable& t, int lanes,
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
          for (int c = 1; c < n; ++c) out.push_back(d < dn ? s[sz(c)][sz(d)].at(x, y) : 0u);
        }
      }
    }
  }
}

/// Golden expectation for frames through table t.
inline std::vector<std::uint32_t> expect_all(const std::vector<std::vector<sm::GreyImage>>& frames,
                                             const sm::GcTable& t, int lanes) {
  std::vector<std::uint32_t> e;
  for (const auto& f : frames) expect_frame(f, t, lanes, e);
  return e;
}

/// Describes flattened index i of a run of equal-geometry frames: frame, pixel, disparity, camera.
template <typename G>
std::function<std::string(std::size_t)> describe(G g, int cams, int lanes) {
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

inline std::string show(const std::uint32_t& v) { return std::to_string(v); }

// ---- stream driver
struct RunResult {
  std::vector<std::uint32_t> got;         // flattened, as expect_frame
  std::vector<std::uint64_t> out_cycles;  // cycle of every output transfer
  std::uint64_t first_in = 0;             // cycle of the first input transfer
  std::uint64_t cycles = 0;
};

/// One cycle up to the edge: offers the next beat of src (if its pacer lets it), drives gc_ready_i
/// and settles; whether the beat is taken at the edge.
template <typename Model>
bool offer(Model& m, Source<std::uint64_t>& src, bool gc_ready) {
  const bool v = src.valid();
  m.codes_valid_i = v;
  m.codes_data_i =
      static_cast<std::remove_reference_t<decltype(m.codes_data_i)>>(v ? src.data() : 0);
  m.gc_ready_i = gc_ready;
  settle(m);
  return m.codes_valid_i && m.codes_ready_o;
}

/// Streams frames of geometry g through a reset (or idle) model configured for g, with input gaps
/// (p_in) and output back-pressure (p_out), until every output beat arrived (and a few cycles
/// more, proving nothing else comes out and the unit goes idle). `stalled` names the unit in the
/// watchdog message.
template <typename T, typename G>
RunResult stream(typename T::Model& m, G g, const std::vector<std::vector<sm::GreyImage>>& frames,
                 double p_in, double p_out, std::uint32_t salt, const char* stalled) {
  constexpr int kN = T::kCams, kP = T::kLanes;
  const int out_bits = beats::gc_bits(kP, kN);
  const std::size_t beats = frames.size() * sz(g.w * g.h * groups(g.d, kP));
  Source<std::uint64_t> src(input_beats(frames), Pacer(salt, p_in));
  Sink<int> sink(Pacer(salt + 1, p_out));
  Watchdog dog(2000);
  RunResult r;
  std::size_t n_out = 0;
  bool any_in = false;
  int tail = 0;
  for (std::uint64_t cycle = 0; n_out < beats || tail < 20; ++cycle) {
    if (n_out >= beats) ++tail;
    const bool in_fire = offer(m, src, sink.ready());
    const bool out_fire = m.gc_valid_o && m.gc_ready_i;
    if (in_fire && !any_in) {
      any_in = true;
      r.first_in = cycle;
    }
    if (out_fire) {
      REQUIRE(n_out < beats);  // nothing beyond the expected beats
      const int hdr = out_bits - beats::kMatchHdrBits;
      r.got.push_back(static_cast<std::uint32_t>(get(m.gc_data_o, hdr, beats::kMatchHdrBits)));
      r.got.push_back(static_cast<std::uint32_t>(get(m.gc_data_o, kSamp * kP * (kN - 1), kSamp)));
      for (int l = 0; l < kP; ++l) {
        for (int c = 1; c < kN; ++c) {
          r.got.push_back(
              static_cast<std::uint32_t>(get(m.gc_data_o, kSamp * (l * (kN - 1) + c - 1), kSamp)));
        }
      }
      r.out_cycles.push_back(cycle);
      ++n_out;
    }
    rise(m);
    src.taken(in_fire);
    r.cycles = cycle + 1;
    if (in_fire || out_fire || n_out >= beats) dog.kick();
    dog.tick(stalled);
  }
  settle(m);
  CHECK(m.idle_o == 1);
  return r;
}

/// n_frames random frames of geometry g through a model configured for g, every output beat
/// bit-exact against golden gc_remap through table t.
template <typename T, typename G>
void check_frames(typename T::Model& m, G g, const sm::GcTable& t, int n_frames, double p_in,
                  double p_out, std::uint32_t salt, std::mt19937& gen, const char* stalled) {
  std::vector<std::vector<sm::GreyImage>> frames;
  for (int f = 0; f < n_frames; ++f) frames.push_back(random_codes(g.w, g.h, T::kCams, gen));
  const RunResult r = stream<T>(m, g, frames, p_in, p_out, salt, stalled);
  require_same<std::uint32_t>(expect_all(frames, t, T::kLanes), r.got,
                              describe(g, T::kCams, T::kLanes), show);
}

/// Offers the beats of src (input gaps as its pacer says, output ready from out_pacer) until
/// stop_after of them were taken; the caller then resets the unit in mid-frame.
template <typename Model>
void feed_until(Model& m, Source<std::uint64_t>& src, Pacer& out_pacer, std::size_t stop_after) {
  Watchdog dog(5000);
  while (src.sent() < stop_after) {
    const bool in_fire = offer(m, src, out_pacer.go());
    rise(m);
    src.taken(in_fire);
    if (in_fire) dog.kick();
    dog.tick("sm_gc input stalled before the reset");
  }
}

// ---- cycles per frame
/// The cycle of the last output transfer of every frame with no stalls, counted from the first
/// input transfer (the recurrence stated in sm_gc.sv; extra = Extra).
template <typename G>
std::vector<std::int64_t> predicted_last_out(G g, int lanes, int n_frames, int extra) {
  const std::int64_t wh = g.w * g.h, whg = wh * groups(g.d, lanes);
  const std::int64_t none = -(std::int64_t{1} << 40);
  std::vector<std::int64_t> w(sz(n_frames)), l(sz(n_frames));
  for (int k = 0; k < n_frames; ++k) {
    const std::size_t i = sz(k);
    const std::int64_t w_prev = k >= 1 ? w[i - 1] : 0;
    const std::int64_t l_prev = k >= 1 ? l[i - 1] : none;
    const std::int64_t l_prev2 = k >= 2 ? l[i - 2] : none;
    w[i] = std::max(w_prev + 1, l_prev2 + kFreeDelay + extra + 1) + wh - 1;
    l[i] = std::max(w[i] + 1, l_prev + 1) + whg - 1;
  }
  std::vector<std::int64_t> out;
  for (std::int64_t v : l) out.push_back(v + kLatency + extra - 2);
  return out;
}

/// Checks the output cycles of n_frames back-to-back frames of geometry g streamed without
/// stalls against docs/rtl.md "sm_gc: cycles per frame" (extra = Extra): the recurrence, its
/// closed forms, one output beat per cycle within a frame, and the latency of the first beat.
template <typename G>
void check_cycles(const RunResult& r, G g, int lanes, int n_frames, int extra) {
  const std::int64_t wh = g.w * g.h, whg = wh * groups(g.d, lanes);
  const std::vector<std::int64_t> last = predicted_last_out(g, lanes, n_frames, extra);
  std::vector<std::int64_t> measured;
  for (int f = 0; f < n_frames; ++f) {
    measured.push_back(static_cast<std::int64_t>(r.out_cycles[sz((f + 1) * whg - 1)]) -
                       static_cast<std::int64_t>(r.first_in));
  }
  CHECK(measured == last);
  // The closed forms of the header: W H + W H G + 6 + Extra for one frame, and
  // W H + F W H G + 6 + Extra back to back when W H (G - 1) >= 3 + Extra.
  const std::int64_t cycles = measured.back() + 1;
  if (n_frames == 1) CHECK(cycles == wh + whg + 6 + extra);
  if (whg >= wh + kFreeDelay + extra) CHECK(cycles == wh + n_frames * whg + 6 + extra);
  // Within a frame the output never pauses (1 beat per cycle).
  for (int f = 0; f < n_frames; ++f) {
    const std::size_t a = sz(f * whg);
    CHECK(r.out_cycles[a + sz(whg) - 1] - r.out_cycles[a] == static_cast<std::uint64_t>(whg - 1));
  }
  // The first beat of the first frame comes Latency + Extra cycles after its last input beat.
  CHECK(static_cast<std::int64_t>(r.out_cycles[0] - r.first_in) == wh - 1 + kLatency + extra);
}

// ---- assertions
/// Offers the codes beats to a reset, configured model (output always ready) with Verilator's
/// fatal-on-error off, runs 4 cycles more, and tells whether an assertion fired.
template <typename Model>
bool assertion_fires(Model& m, std::initializer_list<std::uint32_t> beats) {
  m.gc_ready_i = 1;
  settle(m);
  rise(m);  // the input slice leaves reset
  Verilated::fatalOnError(false);
  for (std::uint32_t b : beats) {
    m.codes_valid_i = 1;
    m.codes_data_i = static_cast<std::remove_reference_t<decltype(m.codes_data_i)>>(b);
    settle(m);
    REQUIRE(m.codes_ready_o == 1);
    rise(m);
  }
  m.codes_valid_i = 0;
  for (int i = 0; i < 4; ++i) {
    settle(m);
    rise(m);
  }
  const bool fired = Verilated::gotError();
  Verilated::gotError(false);
  Verilated::fatalOnError(true);
  return fired;
}

}  // namespace sm::rtl::gc
