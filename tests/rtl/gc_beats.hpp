// SPDX-License-Identifier: MIT
// sm_gc testbench helpers shared by the full-table (test_gc.cpp) and compact-mode
// (test_gc_compact.cpp) testbenches: random code images and their codes beats, the expected
// flattened output of golden sm::gc_remap and a description of any flattened index, model
// construction and the table write port, a stream driver with random input gaps and output
// back-pressure that records the cycle of every output transfer, the per-frame configuration
// (a plan of sm::FrameConfig per frame, driven on the frm_* ports until each take, its row offsets
// written through the row-offset port while the previous frame runs) with the expected beats of
// golden sm::frame_samples, the cycles-per-frame recurrence of docs/rtl.md "sm_gc: cycles per
// frame" with its checks, and a probe for the run-time assertions.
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
#include "sm/golden/frame_config.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/golden/table_source.hpp"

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
  m->roff_wr_en_i = 0;
  m->roff_wr_row_i = 0;
  m->roff_wr_data_i = 0;
  sm::bits::clear(m->cfg_step_i);
  return m;
}

/// Drives the frm_* ports with fc's region and plane range.
template <typename Model>
void put_frame(Model& m, const sm::FrameConfig& fc) {
  m.frm_x0_i = static_cast<std::uint16_t>(fc.x0);
  m.frm_y0_i = static_cast<std::uint16_t>(fc.y0);
  m.frm_width_i = static_cast<std::uint16_t>(fc.width);
  m.frm_height_i = static_cast<std::uint16_t>(fc.height);
  m.frm_first_i = static_cast<std::uint16_t>(fc.first);
  m.frm_planes_i = static_cast<std::uint16_t>(fc.planes);
}

/// Drives cfg_step_i with the epipolar steps of fc (camera c at [(c - 1) 32 +: 32]).
template <typename Model>
void put_steps(Model& m, const sm::FrameConfig& fc, int cams) {
  sm::bits::clear(m.cfg_step_i);
  for (int c = 1; c < cams; ++c) {
    const sm::EpiStep e = fc.step(c);
    sm::bits::put(m.cfg_step_i, 32 * (c - 1), 16, static_cast<std::uint16_t>(e.ex));
    sm::bits::put(m.cfg_step_i, 32 * (c - 1) + 16, 16, static_cast<std::uint16_t>(e.ey));
  }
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

// ---- per-frame configuration
/// The frame configurations of a run. Frame f is matched under fc[f] (row_offset16 empty = all 0,
/// else one per image row). Its offsets reach the row-offset memory through the write port from
/// frame f - 1's take on (from the start of the run for f = 0): every row in which the idle bank
/// differs, and random rows rewritten with their value (at least one write). A `keep` frame gets
/// no writes: the unit must keep frame f - 1's offsets, which fc[f] repeats. cfg_step_i is
/// quasi-static: every fc[f].steps must be equal.
struct FramePlan {
  std::vector<sm::FrameConfig> fc;
  std::vector<bool> keep;  ///< frame f gets no offset writes; empty = none
  double p_wr = 1.0;       ///< probability that a pending offset write is driven in a cycle
  /// Frame f's input is offered only once its offset writes are done; without the gate they must
  /// be done by its take (checked), which writes without gaps always are.
  bool gate = true;
  bool is_keep(std::size_t f) const { return f < keep.size() && keep[f]; }
};

/// n whole frames of w x h x d without offset writes (the memory reads 0 from reset).
inline FramePlan whole_plan(int w, int h, int d, std::size_t n) {
  FramePlan p;
  p.fc.assign(n, sm::FrameConfig::whole(w, h, d));
  p.keep.assign(n, true);
  return p;
}

/// Output beats of a frame: width height ceil(planes / P).
inline std::int64_t frame_beats(const sm::FrameConfig& fc, int lanes) {
  return std::int64_t{fc.width} * fc.height * groups(fc.planes, lanes);
}

/// The offsets of every image row (h of them) that fc stands for.
inline std::vector<std::int32_t> offsets_of(const sm::FrameConfig& fc, int h) {
  return fc.row_offset16.empty() ? std::vector<std::int32_t>(sz(h), 0) : fc.row_offset16;
}

/// Epipolar steps of cams - 1 cameras: integer baselines (multiples of 4096, every sample moved by
/// whole 1/16 px multiples of the offset), fractional and any Q4.12 value, mixed.
inline std::vector<sm::EpiStep> random_steps(int cams, std::mt19937& gen) {
  std::uniform_int_distribution<int> kind(0, 2), whole(-3, 3), any(-32768, 32767);
  std::vector<sm::EpiStep> st;
  for (int c = 1; c < cams; ++c) {
    const int k = kind(gen);
    const auto pick = [&] { return k == 0 ? 4096 * whole(gen) : k == 1 ? any(gen) / 8 : any(gen); };
    st.push_back(sm::EpiStep{static_cast<std::int16_t>(pick()), static_cast<std::int16_t>(pick())});
  }
  return st;
}

/// Row offsets of an h-row image: all 0 (empty), small random (up to 40 px), a ramp (a road
/// profile) or anywhere in 0..32767.
inline std::vector<std::int32_t> random_offsets(int h, std::mt19937& gen) {
  const int kind = std::uniform_int_distribution<int>(0, 3)(gen);
  if (kind == 0) return {};
  std::uniform_int_distribution<int> small(0, 16 * 40), any(0, sm::kMaxRowOffset16);
  const int slope = std::uniform_int_distribution<int>(0, 40)(gen);
  std::vector<std::int32_t> v(sz(h));
  for (int y = 0; y < h; ++y) v[sz(y)] = kind == 1 ? small(gen) : kind == 2 ? slope * y : any(gen);
  return v;
}

/// A random plan of n frames over a w x h image, a table of d planes and `cams` cameras: regions
/// of 1 px, one row, one column, the whole image or anything between; plane ranges of 1 plane,
/// all planes or any (last groups partial or not) for which first_ok(first, planes) holds (each
/// region kind among the first 6 frames, each plane kind among the first 4, in random order); new
/// row offsets for most frames, the previous ones kept for some (none written); one set of steps.
inline FramePlan random_plan(int w, int h, int d, int cams, int n, std::mt19937& gen,
                             const std::function<bool(int, int)>& first_ok) {
  const auto rnd = [&gen](int lo, int hi) {
    return std::uniform_int_distribution<int>(lo, hi)(gen);
  };
  FramePlan p;
  const std::vector<sm::EpiStep> steps = random_steps(cams, gen);
  std::vector<int> kinds{0, 1, 2, 3, 4, 5}, plane_kinds{0, 1, 2, 3};
  std::shuffle(kinds.begin(), kinds.end(), gen);
  std::shuffle(plane_kinds.begin(), plane_kinds.end(), gen);
  for (int f = 0; f < n; ++f) {
    sm::FrameConfig fc;
    const int kind = f < 6 ? kinds[sz(f)] : rnd(0, 5);
    fc.width = kind == 0 || kind == 2 ? 1 : kind == 3 ? w : rnd(1, w);
    fc.height = kind == 0 || kind == 1 ? 1 : kind == 3 ? h : rnd(1, h);
    fc.x0 = rnd(0, w - fc.width);
    fc.y0 = rnd(0, h - fc.height);
    do {
      const int pk = f < 4 ? plane_kinds[sz(f)] : rnd(0, 3);
      fc.first = pk == 2 ? 0 : rnd(0, d - 1);
      fc.planes = pk == 0 ? 1 : pk == 2 ? d : rnd(1, d - fc.first);
    } while (!first_ok(fc.first, fc.planes));
    const bool keep = f >= 1 && rnd(0, 3) == 0;
    fc.row_offset16 = keep ? p.fc.back().row_offset16 : random_offsets(h, gen);
    fc.steps = steps;
    fc.validate(w, h, d, cams);
    p.fc.push_back(std::move(fc));
    p.keep.push_back(keep);
  }
  return p;
}

/// Six frames of configuration `base` over an h-row image with random offsets (up to 12 px) A,
/// B, B, B, C, C: B is written while frame 0 runs and C while frame 3 runs; frames 2, 3 and 5 get
/// no writes (they keep the previous offsets). Offset writes are driven with probability p_wr.
inline FramePlan switch_plan(const sm::FrameConfig& base, int h, double p_wr, std::mt19937& gen) {
  std::vector<std::int32_t> offs[3];
  for (auto& o : offs) {
    for (int y = 0; y < h; ++y) o.push_back(std::uniform_int_distribution<int>(0, 16 * 12)(gen));
  }
  const int which[] = {0, 1, 1, 1, 2, 2};
  FramePlan plan;
  for (int f = 0; f < 6; ++f) {
    plan.fc.push_back(base);
    plan.fc.back().row_offset16 = offs[which[f]];
    plan.keep.push_back(f >= 1 && which[f] == which[f - 1]);
  }
  plan.p_wr = p_wr;
  return plan;
}

/// Drives a plan's frame configurations and offset writes cycle by cycle, with a model of the
/// two banks (both 0 and bank 0 in use after reset, or after runs of whole plans) that decides
/// which rows to write, and checks at every take that the bank in use holds the plan's offsets.
class FrameDriver {
 public:
  FrameDriver(const FramePlan& plan, int image_h, std::uint32_t salt)
      : plan_(plan), h_(image_h), pacer_(salt, plan.p_wr), gen_(Catch::rngSeed() + salt) {
    bank_[0].assign(sz(h_), 0);
    bank_[1] = bank_[0];
    queue_writes();
  }
  /// Whether the input of frame f may be offered (a keep frame needs no writes).
  bool may_offer(std::size_t f) const {
    return !plan_.gate || plan_.is_keep(f) || static_cast<std::int64_t>(f) <= ready_;
  }
  /// One cycle before the edge: the configuration of the next frame to take on frm_*, the take
  /// (frm_take_o depends on registers only), then a pending offset write. Settles the model.
  template <typename Model>
  void drive(Model& m) {
    put_frame(m, plan_.fc[std::min(taken_, plan_.fc.size() - 1)]);
    m.roff_wr_en_i = 0;
    settle(m);
    if (m.frm_take_o) on_take();
    if (!pending_.empty() && pacer_.go()) {
      const auto [row, v] = pending_.front();
      pending_.pop_front();
      m.roff_wr_en_i = 1;
      m.roff_wr_row_i = static_cast<std::uint16_t>(row);
      m.roff_wr_data_i = static_cast<std::uint16_t>(v);
      bank_[1 - use_][sz(row)] = v;  // the bank not in use (after this cycle's swap)
      dirty_ = true;
      if (pending_.empty()) ready_ = static_cast<std::int64_t>(taken_);
      settle(m);
    }
  }
  std::size_t taken() const { return taken_; }

 private:
  void on_take() {
    REQUIRE(taken_ < plan_.fc.size());  // no frame beyond the plan
    REQUIRE(pending_.empty());          // its offsets were all written before its take
    if (dirty_) use_ = 1 - use_;
    dirty_ = false;
    INFO("frame " << taken_);
    REQUIRE(bank_[use_] == offsets_of(plan_.fc[taken_], h_));
    ++taken_;
    queue_writes();
  }
  /// The writes that make the idle bank hold the offsets of frame taken_.
  void queue_writes() {
    const std::size_t f = taken_;
    if (f >= plan_.fc.size() || plan_.is_keep(f)) {
      ready_ = static_cast<std::int64_t>(f);
      return;
    }
    const std::vector<std::int32_t> want = offsets_of(plan_.fc[f], h_);
    const std::vector<std::int32_t>& idle = bank_[1 - use_];
    std::uniform_int_distribution<int> eighth(0, 7);
    for (int y = 0; y < h_; ++y) {
      if (idle[sz(y)] != want[sz(y)] || eighth(gen_) == 0) pending_.emplace_back(y, want[sz(y)]);
    }
    if (pending_.empty()) {
      const int y = std::uniform_int_distribution<int>(0, h_ - 1)(gen_);
      pending_.emplace_back(y, want[sz(y)]);
    }
  }

  const FramePlan& plan_;
  int h_;
  Pacer pacer_;
  std::mt19937 gen_;
  std::vector<std::int32_t> bank_[2];
  int use_ = 0;
  bool dirty_ = false;
  std::deque<std::pair<int, std::int32_t>> pending_;
  std::size_t taken_ = 0;
  std::int64_t ready_ = -1;  ///< the last frame whose offsets are in place
};

/// Expected flattened output of one frame under fc from golden sm::frame_samples through t (for
/// a whole frame: gc_remap, gc_sample per pixel).
inline void expect_frame(const std::vector<sm::GreyImage>& codes, const sm::GcTable& t,
                         const sm::FrameConfig& fc, int lanes, std::vector<std::uint32_t>& out) {
  const sm::FullTableSource src(&t);
  const std::vector<std::vector<sm::GreyImage>> s = sm::frame_samples(src, codes, fc);
  const int n = t.num_cameras(), g_count = groups(fc.planes, lanes);
  for (int j = 0; j < fc.height; ++j) {
    for (int i = 0; i < fc.width; ++i) {
      for (int g = 0; g < g_count; ++g) {
        const bool sof = i == 0 && j == 0 && g == 0;
        const bool eop = g == g_count - 1;
        const bool eol = eop && i == fc.width - 1;
        out.push_back((sof ? 4u : 0u) | (eol ? 2u : 0u) | (eop ? 1u : 0u));
        out.push_back(s[0][0].at(i, j));
        for (int l = 0; l < lanes; ++l) {
          const int k = g * lanes + l;
          for (int c = 1; c < n; ++c) out.push_back(k < fc.planes ? s[sz(c)][sz(k)].at(i, j) : 0u);
        }
      }
    }
  }
}

/// Golden expectation for the frames of a plan through table t.
inline std::vector<std::uint32_t> expect_all(const std::vector<std::vector<sm::GreyImage>>& frames,
                                             const sm::GcTable& t, const FramePlan& plan,
                                             int lanes) {
  std::vector<std::uint32_t> e;
  for (std::size_t f = 0; f < frames.size(); ++f) expect_frame(frames[f], t, plan.fc[f], lanes, e);
  return e;
}

/// Golden expectation for whole frames through table t.
inline std::vector<std::uint32_t> expect_all(const std::vector<std::vector<sm::GreyImage>>& frames,
                                             const sm::GcTable& t, int lanes) {
  return expect_all(frames, t, whole_plan(t.width(), t.height(), t.disparities(), frames.size()),
                    lanes);
}

/// Describes flattened index i of a plan's output: frame, configuration, pixel, plane, camera
/// (frames beyond the plan repeat its last configuration).
inline std::function<std::string(std::size_t)> describe(const FramePlan& plan, int cams,
                                                        int lanes) {
  return [=](std::size_t i) {
    const std::size_t k = sz(fields(cams, lanes));
    std::size_t beat = i / k, frame = 0;
    const std::size_t f = i % k;
    while (frame + 1 < plan.fc.size() && beat >= sz(frame_beats(plan.fc[frame], lanes))) {
      beat -= sz(frame_beats(plan.fc[frame], lanes));
      ++frame;
    }
    const sm::FrameConfig& fc = plan.fc[frame];
    frame += beat / sz(frame_beats(fc, lanes));
    beat %= sz(frame_beats(fc, lanes));
    const int gsz = groups(fc.planes, lanes);
    const int pixel = static_cast<int>(beat) / gsz, grp = static_cast<int>(beat) % gsz;
    std::ostringstream os;
    os << "frame " << frame << " (region " << fc.x0 << "," << fc.y0 << " " << fc.width << "x"
       << fc.height << ", planes " << fc.first << "+" << fc.planes << ") region pixel (i, j) = ("
       << pixel % fc.width << ", " << pixel / fc.width << ") group " << grp;
    if (f == 0) {
      os << " header {sof, eol, eop}";
    } else if (f == 1) {
      os << " base sample";
    } else {
      const int j = static_cast<int>(f) - 2;
      os << " plane index k " << grp * lanes + j / (cams - 1) << " camera " << j % (cams - 1) + 1;
    }
    return os.str();
  };
}

/// Describes flattened index i of a run of equal-geometry whole frames.
template <typename G>
std::function<std::string(std::size_t)> describe(G g, int cams, int lanes) {
  return describe(whole_plan(g.w, g.h, g.d, 1), cams, lanes);
}

inline std::string show(const std::uint32_t& v) { return std::to_string(v); }

// ---- stream driver
struct RunResult {
  std::vector<std::uint32_t> got;         // flattened, as expect_frame
  std::vector<std::uint64_t> out_cycles;  // cycle of every output transfer
  std::uint64_t first_in = 0;             // cycle of the first input transfer
  std::uint64_t cycles = 0;
};

/// One cycle up to the edge: offers the next beat of src (if allowed and its pacer lets it),
/// drives gc_ready_i and settles; whether the beat is taken at the edge.
template <typename Model>
bool offer(Model& m, Source<std::uint64_t>& src, bool gc_ready, bool allow = true) {
  const bool v = allow && src.valid();
  m.codes_valid_i = v;
  m.codes_data_i =
      static_cast<std::remove_reference_t<decltype(m.codes_data_i)>>(v ? src.data() : 0);
  m.gc_ready_i = gc_ready;
  settle(m);
  return m.codes_valid_i && m.codes_ready_o;
}

/// Streams the full-size code frames through an idle model configured for their size (cfg_*),
/// frame f under plan.fc[f] (the driver sets cfg_step_i first), with input gaps (p_in) and output
/// back-pressure (p_out), until every output beat arrived (and a few cycles more, proving nothing
/// else comes out and the unit goes idle). `stalled` names the unit in the watchdog message.
template <typename T>
RunResult stream_plan(typename T::Model& m, const FramePlan& plan,
                      const std::vector<std::vector<sm::GreyImage>>& frames, double p_in,
                      double p_out, std::uint32_t salt, const char* stalled) {
  constexpr int kN = T::kCams, kP = T::kLanes;
  REQUIRE(plan.fc.size() == frames.size());
  const int out_bits = beats::gc_bits(kP, kN);
  const int img_w = frames[0][0].width(), img_h = frames[0][0].height();
  std::size_t beats = 0;
  for (const sm::FrameConfig& fc : plan.fc) beats += sz(frame_beats(fc, kP));
  put_steps(m, plan.fc[0], kN);
  FrameDriver drv(plan, img_h, salt + 2);
  Source<std::uint64_t> src(input_beats(frames), Pacer(salt, p_in));
  Sink<int> sink(Pacer(salt + 1, p_out));
  Watchdog dog(2000);
  RunResult r;
  std::size_t n_out = 0;
  bool any_in = false;
  int tail = 0;
  for (std::uint64_t cycle = 0; n_out < beats || tail < 20; ++cycle) {
    if (n_out >= beats) ++tail;
    drv.drive(m);
    const bool allow = drv.may_offer(src.sent() / sz(img_w * img_h));
    const bool in_fire = offer(m, src, sink.ready(), allow);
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
  CHECK(drv.taken() == frames.size());
  CHECK(m.idle_o == 1);
  return r;
}

/// Streams whole frames of geometry g (the model configured for g).
template <typename T, typename G>
RunResult stream(typename T::Model& m, G g, const std::vector<std::vector<sm::GreyImage>>& frames,
                 double p_in, double p_out, std::uint32_t salt, const char* stalled) {
  return stream_plan<T>(m, whole_plan(g.w, g.h, g.d, frames.size()), frames, p_in, p_out, salt,
                        stalled);
}

/// Random full-size frames through a model configured for table t's size, frame f under
/// plan.fc[f]: every output beat bit-exact against golden sm::frame_samples through t.
template <typename T>
RunResult check_plan(typename T::Model& m, const sm::GcTable& t, const FramePlan& plan, double p_in,
                     double p_out, std::uint32_t salt, std::mt19937& gen, const char* stalled) {
  std::vector<std::vector<sm::GreyImage>> frames;
  for (std::size_t f = 0; f < plan.fc.size(); ++f) {
    frames.push_back(random_codes(t.width(), t.height(), T::kCams, gen));
  }
  RunResult r = stream_plan<T>(m, plan, frames, p_in, p_out, salt, stalled);
  require_same<std::uint32_t>(expect_all(frames, t, plan, T::kLanes), r.got,
                              describe(plan, T::kCams, T::kLanes), show);
  return r;
}

/// n_frames random whole frames of geometry g through a model configured for g, every output beat
/// bit-exact against golden gc_remap through table t.
template <typename T, typename G>
void check_frames(typename T::Model& m, G g, const sm::GcTable& t, int n_frames, double p_in,
                  double p_out, std::uint32_t salt, std::mt19937& gen, const char* stalled) {
  check_plan<T>(m, t, whole_plan(g.w, g.h, g.d, sz(n_frames)), p_in, p_out, salt, gen, stalled);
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
/// input transfer (the recurrence stated in sm_gc.sv; wh = W H the input frame, match[k] the
/// matching beats of frame k, width height G', extra = Extra).
inline std::vector<std::int64_t> predicted_last_out(std::int64_t wh,
                                                    const std::vector<std::int64_t>& match,
                                                    int extra) {
  const std::int64_t none = -(std::int64_t{1} << 40);
  const std::size_t n = match.size();
  std::vector<std::int64_t> w(n), l(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t w_prev = i >= 1 ? w[i - 1] : 0;
    const std::int64_t l_prev = i >= 1 ? l[i - 1] : none;
    const std::int64_t l_prev2 = i >= 2 ? l[i - 2] : none;
    w[i] = std::max(w_prev + 1, l_prev2 + kFreeDelay + extra + 1) + wh - 1;
    l[i] = std::max(w[i] + 1, l_prev + 1) + match[i] - 1;
  }
  std::vector<std::int64_t> out;
  for (std::int64_t v : l) out.push_back(v + kLatency + extra - 2);
  return out;
}

/// Checks the output cycles of a plan's frames (input frames of wh pixels) streamed without
/// stalls against docs/rtl.md "sm_gc: cycles per frame": the recurrence with every frame's
/// matching time, one output beat per cycle within a frame, and the latency of the first beat.
inline void check_plan_cycles(const RunResult& r, std::int64_t wh, const FramePlan& plan, int lanes,
                              int extra) {
  std::vector<std::int64_t> match;
  for (const sm::FrameConfig& fc : plan.fc) match.push_back(frame_beats(fc, lanes));
  const std::vector<std::int64_t> last = predicted_last_out(wh, match, extra);
  std::vector<std::int64_t> measured;
  std::size_t a = 0;
  for (std::int64_t beats : match) {
    const std::size_t e = a + sz(beats) - 1;
    measured.push_back(static_cast<std::int64_t>(r.out_cycles[e]) -
                       static_cast<std::int64_t>(r.first_in));
    // Within a frame the output never pauses (1 beat per cycle).
    CHECK(r.out_cycles[e] - r.out_cycles[a] == static_cast<std::uint64_t>(beats - 1));
    a = e + 1;
  }
  CHECK(measured == last);
  // The first beat of the first frame comes Latency + Extra cycles after its last input beat.
  CHECK(static_cast<std::int64_t>(r.out_cycles[0] - r.first_in) == wh - 1 + kLatency + extra);
}

/// Checks the output cycles of n_frames back-to-back whole frames of geometry g streamed without
/// stalls (extra = Extra): check_plan_cycles and the closed forms of the header.
template <typename G>
void check_cycles(const RunResult& r, G g, int lanes, int n_frames, int extra) {
  const std::int64_t wh = g.w * g.h, whg = wh * groups(g.d, lanes);
  check_plan_cycles(r, wh, whole_plan(g.w, g.h, g.d, sz(n_frames)), lanes, extra);
  // The closed forms of the header: W H + W H G + 6 + Extra for one frame, and
  // W H + F W H G + 6 + Extra back to back when W H (G - 1) >= 3 + Extra.
  const std::int64_t cycles = static_cast<std::int64_t>(r.out_cycles.back() - r.first_in) + 1;
  if (n_frames == 1) CHECK(cycles == wh + whg + 6 + extra);
  if (whg >= wh + kFreeDelay + extra) CHECK(cycles == wh + n_frames * whg + 6 + extra);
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
