// SPDX-License-Identifier: MIT
// Testbench helpers of the matching units (sm_sad, sm_ssad, sm_min_find), Verilated together in
// the wrapper sm_match_bench, one model per lane count: payload packing for the matching streams
// (docs/rtl.md), golden frames in stream order, a per-lane / per-pixel comparison that names the
// first mismatching (frame, x, y, d), and a stream driver with random gaps, random back-pressure,
// per-frame configuration and the edge of every transfer (for the cycles-per-frame checks).
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "Vsm_match_bench_p1.h"
#include "Vsm_match_bench_p16.h"
#include "Vsm_match_bench_p3.h"
#include "Vsm_match_bench_p8.h"
#include <string_view>

#include "harness.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm::rtl::match {

using limits::kSadBits;
using limits::kSsadBits;
using limits::kSsadNone;

// ---------------------------------------------------------------- models
/// The bench models (rtl/match/unit.cmake): lanes, cameras of the SAD unit, largest D.
template <typename M>
struct Bench;
template <>
struct Bench<Vsm_match_bench_p1> {
  static constexpr int kLanes = 1, kCams = 2, kMaxDisp = 16;
};
template <>
struct Bench<Vsm_match_bench_p3> {
  static constexpr int kLanes = 3, kCams = 4, kMaxDisp = 16;
};
template <>
struct Bench<Vsm_match_bench_p8> {
  static constexpr int kLanes = 8, kCams = 6, kMaxDisp = 16;
};
template <>
struct Bench<Vsm_match_bench_p16> {
  static constexpr int kLanes = 16, kCams = 3, kMaxDisp = 40;
};
/// Lane counts of the bench models.
#define SM_MATCH_LANES 1, 3, 8, 16
/// The model type behind a generic lambda's `auto& m`.
template <typename T>
using M_of = std::remove_cv_t<std::remove_reference_t<T>>;

inline constexpr int kMaxWidth = 40, kMaxHeight = 24;  // unit.cmake

/// A disparity count for a model with `lanes` lanes: d, or alt16 for the 16-lane model (up to 40
/// disparities), so that a sweep sees several groups per pixel on every model.
inline int disp_for(int lanes, int d, int alt16) { return lanes == 16 ? alt16 : d; }

/// Calls f(model) with a fresh model of the given lane count, reset first.
template <typename F>
void with_model(int lanes, F&& f) {
  auto run = [&](auto model) {
    model->rst_ni = 1;
    reset(*model);
    f(*model);
    model->final();
  };
  switch (lanes) {
    case 1: run(std::make_unique<Vsm_match_bench_p1>()); break;
    case 3: run(std::make_unique<Vsm_match_bench_p3>()); break;
    case 8: run(std::make_unique<Vsm_match_bench_p8>()); break;
    case 16: run(std::make_unique<Vsm_match_bench_p16>()); break;
    default: FAIL("no bench model with " << lanes << " lanes");
  }
}

// ---------------------------------------------------------------- payload bits
/// A payload as 32-bit words, LSB first (the VlWide layout).
class Bits {
 public:
  explicit Bits(int width = 0)
      : width_(width), w_(static_cast<std::size_t>(std::max(2, (width + 31) / 32 + 1)), 0u) {}
  void set(int lsb, int width, std::uint64_t v) { put_bits(w_.data(), lsb, width, v); }
  std::uint64_t get(int lsb, int width) const { return get_bits(w_.data(), lsb, width); }
  std::uint32_t word(std::size_t i) const { return i < w_.size() ? w_[i] : 0u; }
  void set_word(std::size_t i, std::uint32_t v) {
    if (i < w_.size()) w_[i] = v;
  }
  int width() const { return width_; }
  static Bits random(int width, std::mt19937& g) {
    Bits b(width);
    for (int i = 0; i < width; i += 32) b.set(i, std::min(32, width - i), g());
    return b;
  }

 private:
  int width_;
  std::vector<std::uint32_t> w_;
};

template <typename T, std::enable_if_t<std::is_integral<T>::value, int> = 0>
void store(T& port, const Bits& b) {
  port = static_cast<T>(b.get(0, 8 * static_cast<int>(sizeof(T))));
}
template <std::size_t N>
void store(VlWide<N>& port, const Bits& b) {
  for (std::size_t i = 0; i < N; ++i) port.at(i) = b.word(i);
}
template <typename T, std::enable_if_t<std::is_integral<T>::value, int> = 0>
Bits load(const T& port, int width) {
  Bits b(width);
  b.set(0, width, static_cast<std::uint64_t>(port));
  return b;
}
template <std::size_t N>
Bits load(const VlWide<N>& port, int width) {
  Bits b(width);
  for (std::size_t i = 0; i < N; ++i) b.set_word(i, port.at(i));
  return b;
}

// ---------------------------------------------------------------- stream geometry
/// One frame of a matching stream: W x H pixels, D disparities in groups of P lanes.
struct Geo {
  int w = 1, h = 1, d = 1, p = 1;
  int groups() const { return (d + p - 1) / p; }
  std::size_t pixels() const { return static_cast<std::size_t>(w) * static_cast<std::size_t>(h); }
  std::size_t beats() const { return pixels() * static_cast<std::size_t>(groups()); }
  std::string str() const {
    return std::to_string(w) + "x" + std::to_string(h) + " D " + std::to_string(d) + " P " +
           std::to_string(p);
  }
};

/// Beat of a matching stream with one value per lane (SAD, SSAD).
struct LaneBeat {
  bool sof = false, eol = false, eop = false;
  std::vector<std::uint32_t> v;
};

/// Markers of beat (x, y, g) of a frame.
inline void mark(LaneBeat& b, const Geo& g, int x, int y, int grp) {
  b.sof = x == 0 && y == 0 && grp == 0;
  b.eop = grp == g.groups() - 1;
  b.eol = b.eop && x == g.w - 1;
}

/// The beats of one frame in stream order; lane l of group grp carries value(x, y, grp P + l).
inline std::vector<LaneBeat> lane_frame(const Geo& g,
                                        const std::function<std::uint32_t(int, int, int)>& value) {
  std::vector<LaneBeat> out;
  out.reserve(g.beats());
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < g.w; ++x) {
      for (int grp = 0; grp < g.groups(); ++grp) {
        LaneBeat b;
        mark(b, g, x, y, grp);
        for (int l = 0; l < g.p; ++l) b.v.push_back(value(x, y, grp * g.p + l));
        out.push_back(b);
      }
    }
  }
  return out;
}

/// The header {sof, eol, eop} (beats::kMatchHdr) of a matching beat at bit `at`.
inline void set_hdr(Bits& out, int at, const LaneBeat& b) {
  out.set(at + beats::kMatchHdr.lsb("eop"), 1, b.eop);
  out.set(at + beats::kMatchHdr.lsb("eol"), 1, b.eol);
  out.set(at + beats::kMatchHdr.lsb("sof"), 1, b.sof);
}

inline Bits pack_lanes(const LaneBeat& b, int lane_bits) {
  const int p = static_cast<int>(b.v.size());
  Bits out(beats::kMatchHdrBits + lane_bits * p);
  for (int l = 0; l < p; ++l) out.set(l * lane_bits, lane_bits, b.v[static_cast<std::size_t>(l)]);
  set_hdr(out, lane_bits * p, b);
  return out;
}

inline LaneBeat unpack_lanes(const Bits& bits, int lanes, int lane_bits) {
  LaneBeat b;
  for (int l = 0; l < lanes; ++l) {
    b.v.push_back(static_cast<std::uint32_t>(bits.get(l * lane_bits, lane_bits)));
  }
  const int at = lane_bits * lanes;
  b.eop = bits.get(at + beats::kMatchHdr.lsb("eop"), 1) != 0;
  b.eol = bits.get(at + beats::kMatchHdr.lsb("eol"), 1) != 0;
  b.sof = bits.get(at + beats::kMatchHdr.lsb("sof"), 1) != 0;
  return b;
}

/// GC beat: sof, eol, eop, base[7:0], samp[P-1:0][N-2:0][7:0] (samp[l][c-1] is camera c).
inline Bits pack_gc(const LaneBeat& m, int base, const std::vector<int>& samp, int lanes,
                    int cams) {
  const int n = lanes * (cams - 1), s = limits::kSampleBits;
  Bits out(beats::gc_bits(lanes, cams));
  for (int i = 0; i < n; ++i)
    out.set(s * i, s, static_cast<std::uint64_t>(samp[static_cast<std::size_t>(i)]));
  out.set(s * n, s, static_cast<std::uint64_t>(base));
  set_hdr(out, s * n + s, m);
  return out;
}

/// mf_beat_t: sof, eol, disp[7:0], best, left, right, second [17:0] each.
struct MfBeat {
  bool sof = false, eol = false;
  MinFindOut o;
  friend bool operator==(const MfBeat& a, const MfBeat& b) {
    return a.sof == b.sof && a.eol == b.eol && a.o == b.o;
  }
};
inline constexpr int kMfBits = beats::kMfBeat.bits();
/// Field f of an mf_beat_t.
inline std::uint64_t mf_field(const Bits& bits, std::string_view f) {
  return bits.get(beats::kMfBeat.lsb(f), beats::kMfBeat.width(f));
}
inline MfBeat unpack_mf(const Bits& bits) {
  MfBeat b;
  b.o.second = static_cast<std::uint32_t>(mf_field(bits, "second"));
  b.o.right = static_cast<std::uint32_t>(mf_field(bits, "right"));
  b.o.left = static_cast<std::uint32_t>(mf_field(bits, "left"));
  b.o.best = static_cast<std::uint32_t>(mf_field(bits, "best"));
  b.o.disp = static_cast<std::uint16_t>(mf_field(bits, "disp"));
  const int m = beats::kMfBeat.lsb("m");
  b.eol = bits.get(m + beats::kMark.lsb("eol"), 1) != 0;
  b.sof = bits.get(m + beats::kMark.lsb("sof"), 1) != 0;
  return b;
}
inline std::string show_mf(const MfBeat& b) {
  auto v = [](std::uint32_t x) { return x == kSsadNone ? std::string("NONE") : std::to_string(x); };
  std::ostringstream s;
  s << "{sof " << b.sof << " eol " << b.eol << " disp " << b.o.disp << " best " << v(b.o.best)
    << " left " << v(b.o.left) << " right " << v(b.o.right) << " second " << v(b.o.second) << "}";
  return s.str();
}

// ---------------------------------------------------------------- comparison
/// One lane of one beat, with the beat's markers: what the per-lane comparison looks at.
struct LaneVal {
  bool sof = false, eol = false, eop = false;
  std::uint32_t v = 0;
  friend bool operator==(const LaneVal& a, const LaneVal& b) {
    return a.sof == b.sof && a.eol == b.eol && a.eop == b.eop && a.v == b.v;
  }
};
inline std::vector<LaneVal> flatten(const std::vector<LaneBeat>& beats) {
  std::vector<LaneVal> out;
  for (const LaneBeat& b : beats) {
    for (std::uint32_t v : b.v) out.push_back({b.sof, b.eol, b.eop, v});
  }
  return out;
}
inline std::string show_lane(const LaneVal& v) {
  return "{sof " + std::to_string(v.sof) + " eol " + std::to_string(v.eol) + " eop " +
         std::to_string(v.eop) + " value " + std::to_string(v.v) + "}";
}

/// Names the frame, pixel and disparity of lane i of a run of frames (lanes = beats x P).
inline std::string where_lane(const std::vector<Geo>& frames, std::size_t i) {
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const Geo& g = frames[f];
    const std::size_t n = g.beats() * static_cast<std::size_t>(g.p);
    if (i < n) {
      const std::size_t beat = i / static_cast<std::size_t>(g.p);
      const int lane = static_cast<int>(i % static_cast<std::size_t>(g.p));
      const std::size_t pix = beat / static_cast<std::size_t>(g.groups());
      const int grp = static_cast<int>(beat % static_cast<std::size_t>(g.groups()));
      return "frame " + std::to_string(f) + " (x " +
             std::to_string(pix % static_cast<std::size_t>(g.w)) + ", y " +
             std::to_string(pix / static_cast<std::size_t>(g.w)) + ", d " +
             std::to_string(grp * g.p + lane) + ") [" + g.str() + "]";
    }
    i -= n;
  }
  return "past the last frame (lane " + std::to_string(i) + ")";
}
inline std::string where_pixel(const std::vector<Geo>& frames, std::size_t i) {
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const Geo& g = frames[f];
    if (i < g.pixels()) {
      return "frame " + std::to_string(f) + " (x " +
             std::to_string(i % static_cast<std::size_t>(g.w)) + ", y " +
             std::to_string(i / static_cast<std::size_t>(g.w)) + ") [" + g.str() + "]";
    }
    i -= g.pixels();
  }
  return "past the last frame (pixel " + std::to_string(i) + ")";
}

inline void require_same_lanes(const std::vector<LaneBeat>& expect,
                               const std::vector<LaneBeat>& got, const std::vector<Geo>& frames) {
  require_same<LaneVal>(
      flatten(expect), flatten(got), [&](std::size_t i) { return where_lane(frames, i); },
      show_lane);
}
inline void require_same_mf(const std::vector<MfBeat>& expect, const std::vector<MfBeat>& got,
                            const std::vector<Geo>& frames) {
  require_same<MfBeat>(
      expect, got, [&](std::size_t i) { return where_pixel(frames, i); }, show_mf);
}

// ---------------------------------------------------------------- stream driver
/// What a run saw: the output payloads and the edge (cycle index) of every transfer.
struct Trace {
  std::vector<Bits> got;
  std::vector<std::uint64_t> in_edge, out_edge;
  std::uint64_t cycles = 0;
};

struct Pace {
  double p_in = 1.0, p_out = 1.0;
  std::uint32_t salt = 1;
};

/// Drives one unit of the bench. Io provides in(m, valid, bits), in_ready(m),
/// out_ready(m, ready), out_valid(m), out_data(m) -> Bits, in_width(), cfg(m, frame).
/// frame_of[i] is the frame of input beat i: cfg(m, frame_of[next beat]) is applied every cycle,
/// i.e. a frame's configuration is present from the moment the previous frame's last beat was
/// taken. Runs until n_out beats came out, or (stop_after_in) until that many input beats were
/// taken and `linger` more cycles passed.
template <typename M, typename Io>
Trace drive(M& m, Io& io, const std::vector<Bits>& in, const std::vector<int>& frame_of,
            std::size_t n_out, const Pace& pace,
            std::size_t stop_after_in = std::numeric_limits<std::size_t>::max(), int linger = 0) {
  Source<Bits> src(std::deque<Bits>(in.begin(), in.end()), Pacer(pace.salt, pace.p_in));
  Sink<Bits> sink(Pacer(pace.salt + 77, pace.p_out));
  std::mt19937 junk(Catch::rngSeed() + pace.salt * 31u);
  Watchdog dog(20000);
  Trace t;
  int after_stop = 0;
  for (;;) {
    if (t.got.size() >= n_out) break;
    if (src.sent() >= stop_after_in && after_stop++ >= linger) break;
    const bool may_send = src.sent() < stop_after_in;
    const bool valid = may_send && src.valid();
    const std::size_t next = std::min(src.sent(), in.empty() ? 0 : in.size() - 1);
    io.cfg(m, frame_of.empty() ? 0 : frame_of[next]);
    io.in(m, valid, valid ? src.data() : Bits::random(io.in_width(), junk));
    const bool ready = sink.ready();
    io.out_ready(m, ready);
    settle(m);
    const bool in_fire = valid && io.in_ready(m);
    const bool out_fire = io.out_valid(m) && ready;
    if (out_fire) {
      t.got.push_back(io.out_data(m));
      t.out_edge.push_back(t.cycles);
    }
    rise(m);
    src.taken(in_fire);
    if (in_fire) t.in_edge.push_back(t.cycles);
    ++t.cycles;
    if (in_fire || out_fire) dog.kick();
    dog.tick("matching unit stalled after " + std::to_string(src.sent()) + " input and " +
             std::to_string(t.got.size()) + " output beats");
  }
  io.in(m, false, Bits(io.in_width()));
  return t;
}

// ---------------------------------------------------------------- the units' ports in the bench
template <typename M>
struct SadIo {
  static constexpr int kLanes = Bench<M>::kLanes, kCams = Bench<M>::kCams;
  int in_width() const { return beats::gc_bits(kLanes, kCams); }
  void cfg(M&, int) {}
  void in(M& m, bool v, const Bits& b) {
    m.sad_in_valid_i = v;
    store(m.sad_in_data_i, b);
  }
  bool in_ready(M& m) const { return m.sad_in_ready_o; }
  void out_ready(M& m, bool r) { m.sad_out_ready_i = r; }
  bool out_valid(M& m) const { return m.sad_out_valid_o; }
  Bits out_data(M& m) const { return load(m.sad_out_data_o, beats::sad_bits(kLanes)); }
};

/// SSAD configuration of one frame.
struct SsadCfg {
  Geo geo;
  int window = 1;
  std::string str() const { return geo.str() + " window " + std::to_string(window); }
  /// Slots per frame: (W H + r (W + H)) G, the documented cycles-per-frame formula.
  std::uint64_t slots() const {
    const std::uint64_t r = static_cast<std::uint64_t>(window / 2);
    const std::uint64_t w = static_cast<std::uint64_t>(geo.w),
                        h = static_cast<std::uint64_t>(geo.h);
    return (w * h + r * (w + h)) * static_cast<std::uint64_t>(geo.groups());
  }
};

template <typename M>
struct SsadIo {
  static constexpr int kLanes = Bench<M>::kLanes;
  std::vector<SsadCfg> frames;
  int in_width() const { return beats::sad_bits(kLanes); }
  void cfg(M& m, int f) {
    const SsadCfg& c = frames[static_cast<std::size_t>(f)];
    m.ssad_cfg_width_i = static_cast<std::uint8_t>(c.geo.w);
    m.ssad_cfg_height_i = static_cast<std::uint8_t>(c.geo.h);
    m.ssad_cfg_disp_i = static_cast<std::uint8_t>(c.geo.d);
    m.ssad_cfg_window_i = static_cast<std::uint8_t>(c.window);
  }
  void in(M& m, bool v, const Bits& b) {
    m.ssad_in_valid_i = v;
    store(m.ssad_in_data_i, b);
  }
  bool in_ready(M& m) const { return m.ssad_in_ready_o; }
  void out_ready(M& m, bool r) { m.ssad_out_ready_i = r; }
  bool out_valid(M& m) const { return m.ssad_out_valid_o; }
  Bits out_data(M& m) const { return load(m.ssad_out_data_o, beats::ssad_bits(kLanes)); }
};

template <typename M>
struct MfIo {
  static constexpr int kLanes = Bench<M>::kLanes;
  std::vector<int> disp;  // D per frame
  int in_width() const { return beats::ssad_bits(kLanes); }
  void cfg(M& m, int f) {
    m.mf_cfg_disp_i = static_cast<std::uint8_t>(disp[static_cast<std::size_t>(f)]);
  }
  void in(M& m, bool v, const Bits& b) {
    m.mf_in_valid_i = v;
    store(m.mf_in_data_i, b);
  }
  bool in_ready(M& m) const { return m.mf_in_ready_o; }
  void out_ready(M& m, bool r) { m.mf_out_ready_i = r; }
  bool out_valid(M& m) const { return m.mf_out_valid_o; }
  Bits out_data(M& m) const { return load(m.mf_out_data_o, kMfBits); }
};

/// Frame index of every input beat of a run of frames.
inline std::vector<int> frame_index(const std::vector<std::size_t>& beats_per_frame) {
  std::vector<int> out;
  for (std::size_t f = 0; f < beats_per_frame.size(); ++f) {
    out.insert(out.end(), beats_per_frame[f], static_cast<int>(f));
  }
  return out;
}

}  // namespace sm::rtl::match
