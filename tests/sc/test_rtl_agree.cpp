// SPDX-License-Identifier: MIT
// The cycle models against their Verilated RTL: the same input beats under the same seeded random
// input gaps and output back-pressure give the same output beats in the same cycles (and the
// RTL's data equals the golden model, which the wrapper checks beat by beat), and the board's RTL
// wrappers count the same busy / stall / idle cycles and own cycles per frame as the models.
// - SAD, SSAD and min-finder (their own sm_sad / sm_ssad / sm_min_find models of rtl/match, the
//   board's impl: rtl wrappers): 1, 3, 8 (and 16) lanes, two
//   windows, two back-to-back frames, with and without stalls;
// - geometry compensation (sm_gc models of rtl/gc): 4 camera/lane sets, three frames;
// - the front (sm_front models of rtl/front: LoG + compressor of every camera, joined): kernel
//   sides 3 and 11, frames from 1 x 1 px to 64 x 64 px (also narrower or lower than the kernel
//   radius), 2 .. 6 cameras, two back-to-back frames, four stall patterns;
// - whole boards with the front, the SAD, the SSAD, the min-finder or all of them as RTL: the same
//   cycles, latency, bottleneck and per-module counters as with the models.
#include <catch2/catch.hpp>

#if !defined(SM_BOARD_HAVE_MATCH_RTL) && !defined(SM_BOARD_HAVE_FRONT_RTL)
TEST_CASE("cycle models agree with the Verilated RTL", "[sc][rtl]") {
  WARN("SKIPPED: no Verilated models of the board's units in this build (SM_RTL_UNITS)");
}
#else

#include <algorithm>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "board_text.hpp"
#include "sim_helpers.hpp"
#include "sm/board/rtl_units.hpp"
#include "sm/sw/lut.hpp"

using namespace sm::board;

namespace {

/// Offers beats with random gaps (the same decisions for every copy with the same seed).
class Source : public sm::chan::Clocked {
 public:
  Source(std::vector<Beat> beats, std::uint32_t seed, double p)
      : Clocked("src"), beats_(std::move(beats)), gen_(seed), go_(p) {}
  void tick(std::uint64_t) override {
    const bool go = go_(gen_);
    if (i_ < beats_.size() && go && out.Ready()) out.PushNB(beats_[i_++]);
  }
  BeatOut out;

 private:
  std::vector<Beat> beats_;
  std::size_t i_ = 0;
  std::mt19937 gen_;
  std::bernoulli_distribution go_;
};

struct Got {
  std::uint64_t cycle;
  Beat b;
  std::optional<MfExt> mf;  ///< *b.mf when it was taken (the producer reuses its storage)
};

/// Takes beats with random back-pressure and records the cycle of each.
class Sink : public sm::chan::Clocked {
 public:
  Sink(std::uint32_t seed, double p) : Clocked("sink"), gen_(seed), go_(p) {}
  void tick(std::uint64_t now) override {
    const bool go = go_(gen_);
    Beat b;
    if (go && in.PopNB(b)) {
      got.push_back({now, b, b.mf ? std::optional<MfExt>(*b.mf) : std::nullopt});
      got.back().b.mf = nullptr;
    }
  }
  BeatIn in;
  std::vector<Got> got;

 private:
  std::mt19937 gen_;
  std::bernoulli_distribution go_;
};

struct Chain {
  std::unique_ptr<Source> src;
  std::unique_ptr<Unit> unit;
  std::unique_ptr<Sink> sink;
  std::unique_ptr<BeatBuffer> a, b;
};

BeatIn& in_of(Unit& u) { return *u.inputs().front().second; }

/// The board of a one-unit test: cams cameras of W x H px, D disparities, the SSAD window.
Board unit_board(int cams, int W, int H, int D, int window) {
  Board b;
  b.cameras = cams;
  b.width = W;
  b.height = H;
  b.params.num_cameras = cams;
  b.params.width = W;
  b.params.height = H;
  b.params.disparities = D;
  b.params.window = window;
  return b;
}

/// Random camera images of the board (pixel(gen) draws each pixel, camera by camera in raster
/// order) and a rectified table of camera c's baseline(c): the golden data of a one-unit test.
template <typename Pixel, typename Baseline>
FrameData random_frame(const Board& b, std::uint32_t seed, Pixel pixel, Baseline baseline) {
  std::mt19937 gen(seed);
  std::vector<sm::GreyImage> grey;
  std::vector<sm::lut::Baseline> bl;
  for (int c = 0; c < b.cameras; ++c) {
    sm::GreyImage g(b.width, b.height);
    for (auto& v : g.pixels()) v = pixel(gen);
    grey.push_back(g);
    if (c > 0) bl.push_back(baseline(c));
  }
  const auto cfg = sm::PipelineConfig::make(
      b.params, sm::lut::rectified_table(b.width, b.height, bl, b.params.disparities));
  return FrameData(cfg, grey);
}

/// One beat per pixel in raster order, `frames` frames, v[c] = value(c, x, y) for c < cams.
template <typename Value>
std::vector<Beat> pixel_beats(int frames, int W, int H, int cams, Value value) {
  std::vector<Beat> beats;
  for (int f = 0; f < frames; ++f) {
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        Beat bt;
        bt.frame = static_cast<std::uint32_t>(f);
        bt.x = static_cast<std::uint16_t>(x);
        bt.y = static_cast<std::uint16_t>(y);
        bt.sof = x == 0 && y == 0;
        bt.eol = x == W - 1;
        for (int c = 0; c < cams; ++c) bt.v[static_cast<std::size_t>(c)] = value(c, x, y);
        beats.push_back(bt);
      }
    }
  }
  return beats;
}

/// A matching unit's input stream: per pixel in raster order G group beats, `frames` frames.
std::vector<Beat> group_beats(int frames, int W, int H, int G) {
  std::vector<Beat> beats;
  for (int f = 0; f < frames; ++f) {
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        for (int g = 0; g < G; ++g) {
          Beat bt;
          bt.frame = static_cast<std::uint32_t>(f);
          bt.x = static_cast<std::uint16_t>(x);
          bt.y = static_cast<std::uint16_t>(y);
          bt.g = static_cast<std::uint16_t>(g);
          bt.sof = x == 0 && y == 0 && g == 0;
          bt.eop = g == G - 1;
          bt.eol = bt.eop && x == W - 1;
          beats.push_back(bt);
        }
      }
    }
  }
  return beats;
}

/// source -> FIFO a -> unit -> FIFO b -> sink on k, under the seeded stall pattern: the source
/// offers a beat with probability p_in, the sink (seed + 1) takes one with probability p_out.
Chain chain(sm::chan::Kernel& k, std::unique_ptr<Unit> unit, const std::vector<Beat>& beats,
            std::uint32_t seed, double p_in, double p_out) {
  Chain c;
  c.src = std::make_unique<Source>(beats, seed, p_in);
  c.sink = std::make_unique<Sink>(seed + 1, p_out);
  c.unit = std::move(unit);
  c.a = std::make_unique<BeatBuffer>("a", 2);
  c.b = std::make_unique<BeatBuffer>("b", 2);
  c.src->out.bind(c.a.get());
  in_of(*c.unit).bind(c.a.get());
  c.unit->output()->bind(c.b.get());
  c.sink->in.bind(c.b.get());
  k.add(c.src.get());
  k.add(c.unit.get());
  k.add(c.sink.get());
  k.add(c.a.get());
  k.add(c.b.get());
  return c;
}

/// Steps k until both sinks hold `want` beats; fails when that takes `limit` cycles.
void run_until(sm::chan::Kernel& k, const Chain& model, const Chain& rtl, std::size_t want,
               std::uint64_t limit) {
  std::uint64_t guard = 0;
  while (rtl.sink->got.size() < want || model.sink->got.size() < want) {
    k.step();  // the library's wrappers throw on RTL data that differs from golden
    REQUIRE(++guard < limit);
  }
}

/// 50 more cycles, in which nothing more may come out.
void require_no_more(sm::chan::Kernel& k, const Chain& model, const Chain& rtl, std::size_t want) {
  for (int i = 0; i < 50; ++i) k.step();
  REQUIRE(model.sink->got.size() == want);
  REQUIRE(rtl.sink->got.size() == want);
}

/// Cycle, position and markers: what the output beats of model and RTL agree in.
bool same_position(const Got& m, const Got& r) {
  return m.cycle == r.cycle && m.b.x == r.b.x && m.b.y == r.b.y && m.b.g == r.b.g &&
         m.b.sof == r.b.sof && m.b.eol == r.b.eol && m.b.eop == r.b.eop;
}

/// The first `want` output beats of model and RTL must be `same` one by one: fails naming how many
/// differ and the first that does.
template <typename Same>
void require_same_beats(const Chain& model, const Chain& rtl, std::size_t want, Same same) {
  std::size_t bad = 0, first = 0;
  for (std::size_t i = 0; i < want; ++i) {
    if (!same(model.sink->got[i], rtl.sink->got[i]) && bad++ == 0) first = i;
  }
  if (bad > 0) {
    const Got& m = model.sink->got[first];
    const Got& r = rtl.sink->got[first];
    FAIL(bad << " of " << want << " output beats differ; first #" << first << ": model cycle "
             << m.cycle << " (" << m.b.x << ", " << m.b.y << ", g " << m.b.g << "), rtl cycle "
             << r.cycle << " (" << r.b.x << ", " << r.b.y << ", g " << r.b.g << ")");
  }
}

/// The activity counters and the own cycles per frame of model and RTL agree.
void check_same_activity(const Chain& model, const Chain& rtl) {
  CHECK(model.unit->activity().busy == rtl.unit->activity().busy);
  CHECK(model.unit->activity().stall == rtl.unit->activity().stall);
  CHECK(model.unit->activity().idle == rtl.unit->activity().idle);
  CHECK(rtl.unit->frame_cycles() > 0);
  CHECK(model.unit->frame_cycles() == rtl.unit->frame_cycles());
}

}  // namespace

#ifndef SM_BOARD_HAVE_MATCH_RTL
TEST_CASE("cycle models agree with the Verilated RTL", "[sc][rtl]") {
  WARN("SKIPPED: the matching units' Verilated models are not in this build (SM_RTL_UNITS)");
}
#else
TEST_CASE("cycle models agree with the Verilated RTL", "[sc][rtl]") {
#if __has_include("Vsm_sad_p16.h")
  const int lanes = GENERATE(1, 3, 8, 16);
#else
  const int lanes = GENERATE(1, 3, 8);
#endif
  const int window = GENERATE(3, 13);
  const double p_go = GENERATE(1.0, 0.6);
  const Kind kind = GENERATE(Kind::Sad, Kind::Ssad, Kind::MinFind);
  const int cams = lanes == 1 ? 2 : lanes == 3 ? 4 : lanes == 8 ? 6 : 3;
  const int W = 13, H = 9, D = 16, frames = 2;
  INFO("unit " << kind_name(kind) << ", lanes " << lanes << ", window " << window << ", p_go "
               << p_go);
  const Board b = unit_board(cams, W, H, D, window);
  Slot s;
  s.name = "u";
  s.kind = kind;
  s.lanes = lanes;
  s.d0 = 0, s.d1 = D, s.y0 = 0, s.y1 = H;
  // random camera images and a rectified table
  FrameData data = random_frame(
      b, Catch::rngSeed() + 5,
      [](std::mt19937& gen) { return static_cast<std::uint8_t>(gen() & 255); },
      [](int c) {
        return sm::lut::Baseline{c % 2 ? 1.0 * c : -1.0 * c, 0.0};
      });
  data.want_subrange(0, D);
  data.prepare();
  const int G = (D + lanes - 1) / lanes;
  const std::vector<Beat> beats = group_beats(frames, W, H, G);
  const std::uint32_t seed = Catch::rngSeed() * 7 + static_cast<std::uint32_t>(lanes);
  sm::chan::Kernel k;
  std::unique_ptr<Unit> unit;
  if (kind == Kind::Sad) {
    unit = std::make_unique<SadModel>("u", b, s);
  } else if (kind == Kind::Ssad) {
    unit = std::make_unique<SsadModel>("u", b, s, H, 0);
  } else {
    unit = std::make_unique<MinFindModel>("u", b, s, data);
  }
  Chain model = chain(k, std::move(unit), beats, seed, p_go, p_go);
  Chain rtl = chain(k, make_rtl_unit(b, s, data, H, 0), beats, seed, p_go, p_go);
  const std::size_t want = kind == Kind::MinFind ? std::size_t(frames) * W * H : beats.size();
  run_until(k, model, rtl, want, 200000);
  require_no_more(k, model, rtl, want);
  require_same_beats(model, rtl, want, [](const Got& m, const Got& r) {
    return same_position(m, r) && m.mf.has_value() == r.mf.has_value() &&
           (!m.mf || m.mf->mf == r.mf->mf);
  });
  // the activity counters agree too, and mean what docs/board.md says: a matching unit is busy
  // once per beat of input (the SSAD: per sequencer slot, flush slots included), so over whole
  // frames it is busy its own cycles per frame, frame after frame
  check_same_activity(model, rtl);
  CHECK(rtl.unit->activity().busy == std::uint64_t(frames) * rtl.unit->frame_cycles());
  const int r = window / 2;
  const std::uint64_t own =
      kind == Kind::Ssad ? std::uint64_t(W * H + r * (W + H)) * G : std::uint64_t(W * H) * G;
  CHECK(rtl.unit->frame_cycles() == own);
  if (p_go == 1.0) {
    // without stalls one frame every own-cycles-per-frame cycles (sm_ssad header: S = (W H +
    // r (W + H)) G; the SAD and the min-finder one input beat per cycle)
    CHECK(model.sink->got[want - 1].cycle - model.sink->got[want / 2 - 1].cycle == own);
  }
  if (kind == Kind::Ssad && p_go < 1.0) {
    CHECK(rtl.unit->activity().stall > 0);  // the back-pressure reaches the sequencer
  }
}

// ---------------------------------------------------------------- geometry compensation
#if __has_include("Vsm_gc_n2_p1.h")
#include <filesystem>
#include <fstream>

#include "Vsm_gc_n2_p1.h"
#include "Vsm_gc_n3_p3.h"
#include "Vsm_gc_n6_p1.h"
#include "Vsm_gc_n6_p8.h"
#include "sm/golden/bit_pack.hpp"
#include "sm/sw/compact_report.hpp"
#include "sm/sw/lut_io.hpp"
#include "verilated.h"

namespace {

using sm::bits::get;
using sm::bits::put;
constexpr int kCode = sm::limits::kCodeBits, kSamp = sm::limits::kSampleBits;

/// sm_gc in the same thin wrapper as the matching units (test only).
template <typename M>
class RtlGc : public Unit {
 public:
  /// `ct`: the compact table to load (sm_gc in compact mode); null: the full tables of `data`.
  RtlGc(const FrameData& data, int lanes, const std::string& tag,
        const sm::compact::CompactTable* ct = nullptr)
      : Unit("gc", Kind::Gc),
        data_(data),
        P_(lanes),
        N_(data.cameras()),
        W_(data.width()),
        H_(data.height()),
        D_(data.disparities()),
        G_((D_ + lanes - 1) / lanes),
        ctx_(std::make_unique<VerilatedContext>()) {
    // the tables, one hex word per line in address order (docs/rtl.md)
    namespace fs = std::filesystem;
    fs::create_directories(SM_TEST_TMP);
    std::vector<std::string> args{"test"};
    const auto& t = data.config().table;
    for (int c = 0; ct != nullptr && c < N_; ++c) {
      const std::string f = sm::lut_io::compact_hex_name(
          std::string(SM_TEST_TMP) + "/gc_compact_" + tag + "_" + std::to_string(::getpid()), c);
      std::ofstream(f) << sm::lut_io::compact_hex(*ct, c);
      args.push_back("+gc_compact_cam" + std::to_string(c) + "=" + f);
    }
    for (int c = 0; ct == nullptr && c < N_; ++c) {
      const std::string f =
          std::string(SM_TEST_TMP) + "/gc_" + tag + "_cam" + std::to_string(c) + ".hex";
      std::ofstream o(f);
      for (int d = 0; d < t.planes_of(c); ++d) {
        for (int y = 0; y < H_; ++y) {
          for (int x = 0; x < W_; ++x) {
            const auto e = t.at(c, d, x, y);
            const std::uint32_t w =
                (std::uint32_t(std::uint16_t(e.y16)) << 16) | std::uint16_t(e.x16);
            char buf[16];
            std::snprintf(buf, sizeof buf, "%08x\n", w);
            o << buf;
          }
        }
      }
      args.push_back("+gc_table_cam" + std::to_string(c) + "=" + f);
    }
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    ctx_->commandArgs(static_cast<int>(argv.size()), argv.data());
    m_ = std::make_unique<M>(ctx_.get(), "gc");
    m_->cfg_width_i = static_cast<std::uint16_t>(W_);
    m_->cfg_height_i = static_cast<std::uint16_t>(H_);
    m_->cfg_disp_i = static_cast<std::uint16_t>(D_);
    m_->cfg_grid_shift_i = static_cast<std::uint8_t>(ct != nullptr ? ct->grid_shift() : 0);
    m_->cfg_seg_shift_i = static_cast<std::uint8_t>(ct != nullptr ? ct->segment_shift() : 0);
    // every frame whole: the full region, every plane, no row offset
    sm::bits::clear(m_->cfg_step_i);
    m_->frm_x0_i = 0;
    m_->frm_y0_i = 0;
    m_->frm_width_i = static_cast<std::uint16_t>(W_);
    m_->frm_height_i = static_cast<std::uint16_t>(H_);
    m_->frm_first_i = 0;
    m_->frm_planes_i = static_cast<std::uint16_t>(D_);
    m_->roff_wr_en_i = 0;
    m_->tbl_wr_en_i = 0;
    m_->codes_valid_i = 0;
    m_->gc_ready_i = 0;
    rtl_reset(*m_, 4);
    ins_ = {{"in", &in}};
    out_ = &out;
  }
  /// A new frame configuration every frame: frame f uses plan[f mod n] (the epipolar steps of
  /// plan[0]); the frame configuration is presented until frm_take_o and each frame's row
  /// offsets are written (one row per cycle) while the frame before it runs. The samples are
  /// checked against sm::frame_samples of each configuration.
  void use_frames(std::vector<sm::FrameConfig> plan) {
    plan_ = std::move(plan);
    for (const sm::FrameConfig& fc : plan_) {
      expect_.push_back(sm::frame_samples(data_.table(), data_.codes(), fc));
    }
    for (int c = 1; c < N_; ++c) {
      const sm::EpiStep e = plan_.front().step(c);
      put(m_->cfg_step_i, 32 * (c - 1), 16, std::uint16_t(e.ex));
      put(m_->cfg_step_i, 32 * (c - 1) + 16, 16, std::uint16_t(e.ey));
    }
    queue_offsets(0);
    frame_dims(0);
  }
  void tick(std::uint64_t) override {
    const bool valid = in.Valid();
    const bool oready = out.Ready();
    if (!plan_.empty()) drive_frame();
    if (valid) {
      const Beat& b = in.Peek();
      // codes beat: one marker pair above the codes of every camera (sm::beats::joint_bits)
      put(m_->codes_data_i, kCode * N_ + sm::beats::kMark.lsb("sof"), 1, b.sof);
      put(m_->codes_data_i, kCode * N_ + sm::beats::kMark.lsb("eol"), 1, b.eol);
      for (int c = 0; c < N_; ++c)
        put(m_->codes_data_i, kCode * c, kCode, b.v[static_cast<std::size_t>(c)]);
    }
    m_->codes_valid_i = valid;
    m_->gc_ready_i = oready;
    m_->clk_i = 0;
    m_->eval();
    const bool fire_in = valid && m_->codes_ready_o;
    if (m_->gc_valid_o && oready) out.PushNB(take());
    if (fire_in) in.Pop();
    const bool take_cfg = !plan_.empty() && m_->frm_take_o;
    m_->clk_i = 1;
    m_->eval();
    if (take_cfg) queue_offsets(++takes_);  // the next frame's offsets, while this one runs
    mark(fire_in, valid && !fire_in);
  }
  ~RtlGc() override { m_->final(); }
  BeatIn in;
  BeatOut out;

 private:
  Beat take() {
    const int S = kSamp * P_ * (N_ - 1);  // the base sample's lsb
    const auto& p = m_->gc_data_o;
    Beat b;
    b.frame = frame_;
    b.x = static_cast<std::uint16_t>(x_);
    b.y = static_cast<std::uint16_t>(y_);
    b.g = static_cast<std::uint16_t>(g_);
    const sm::bits::Marks m = sm::bits::get_match_hdr(p, S + kSamp);
    b.sof = static_cast<std::uint8_t>(m.sof);
    b.eol = static_cast<std::uint8_t>(m.eol);
    b.eop = static_cast<std::uint8_t>(m.eop);
    const auto* ex = plan_.empty() ? nullptr : &expect_[frame_ % expect_.size()];
    const auto base = ex ? (*ex)[0][0].at(x_, y_) : data_.base_sample(x_, y_);
    if (get(p, S, kSamp) != base) ++bad;
    for (int l = 0; l < P_; ++l) {
      const int d = g_ * P_ + l;
      for (int c = 1; c < N_; ++c) {
        std::uint64_t want = 0;
        if (d < D_)
          want = ex ? (*ex)[std::size_t(c)][std::size_t(d)].at(x_, y_) : data_.sample(c, d, x_, y_);
        if (get(p, kSamp * (l * (N_ - 1) + c - 1), kSamp) != want) ++bad;
      }
    }
    if (++g_ == G_) {
      g_ = 0;
      if (++x_ == W_) {
        x_ = 0;
        if (++y_ == H_) {
          y_ = 0, ++frame_;
          if (!plan_.empty()) frame_dims(frame_);
        }
      }
    }
    return b;
  }
  /// The output stream's size of frame f.
  void frame_dims(std::uint32_t f) {
    const sm::FrameConfig& fc = plan_[f % plan_.size()];
    W_ = fc.width, H_ = fc.height, D_ = fc.planes, G_ = (D_ + P_ - 1) / P_;
  }
  /// Rows of frame f's offsets, written one per cycle from the next.
  void queue_offsets(std::uint32_t f) {
    const sm::FrameConfig& fc = plan_[f % plan_.size()];
    for (int y = 0; y < data_.height(); ++y) writes_.push_back({y, fc.offset16(y)});
  }
  /// The configuration of the next frame to be taken and one offset write.
  void drive_frame() {
    const sm::FrameConfig& fc = plan_[takes_ % plan_.size()];
    m_->frm_x0_i = static_cast<std::uint16_t>(fc.x0);
    m_->frm_y0_i = static_cast<std::uint16_t>(fc.y0);
    m_->frm_width_i = static_cast<std::uint16_t>(fc.width);
    m_->frm_height_i = static_cast<std::uint16_t>(fc.height);
    m_->frm_first_i = static_cast<std::uint16_t>(fc.first);
    m_->frm_planes_i = static_cast<std::uint16_t>(fc.planes);
    m_->roff_wr_en_i = !writes_.empty();
    if (!writes_.empty()) {
      m_->roff_wr_row_i = static_cast<std::uint16_t>(writes_.front().first);
      m_->roff_wr_data_i = static_cast<std::uint16_t>(writes_.front().second);
      writes_.pop_front();
    }
  }
  std::vector<sm::FrameConfig> plan_;
  std::vector<std::vector<std::vector<sm::GreyImage> > > expect_;
  std::deque<std::pair<int, std::int32_t> > writes_;
  std::uint32_t takes_ = 0;
  const FrameData& data_;
  int P_, N_, W_, H_, D_, G_;
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<M> m_;
  int x_ = 0, y_ = 0, g_ = 0;
  std::uint32_t frame_ = 0;

 public:
  int bad = 0;  ///< sample mismatches against the golden model
};

/// A gc slot over all D disparities and H rows.
Slot gc_slot(int lanes, int D, int H, bool compact) {
  Slot s;
  s.name = "gc";
  s.kind = Kind::Gc;
  s.lanes = lanes;
  s.compact = compact;
  s.d0 = 0, s.d1 = D, s.y0 = 0, s.y1 = H;
  return s;
}

/// Runs GcModel of slot s and the Verilated `rtl_unit` on `frames` frames of data's codes with
/// random back-pressure: the same output beats at the same cycles, and `*bad` (the RTL's sample
/// mismatches against the golden model, read after the run) zero.
void gc_agree(const Board& b, const Slot& s, const FrameData& data, std::unique_ptr<Unit> rtl_unit,
              const int* bad, int frames, std::uint32_t seed, double p_go) {
  const int W = b.width, H = b.height, D = s.d1 - s.d0;
  const std::vector<Beat> beats = pixel_beats(frames, W, H, b.cameras, [&](int c, int x, int y) {
    return data.codes()[static_cast<std::size_t>(c)].at(x, y);
  });
  sm::chan::Kernel k;
  Chain model = chain(k, std::make_unique<GcModel>("gc", b, s, nullptr), beats, seed, p_go, p_go);
  Chain rtl = chain(k, std::move(rtl_unit), beats, seed, p_go, p_go);
  const std::size_t want = std::size_t(frames) * W * H * std::size_t((D + s.lanes - 1) / s.lanes);
  run_until(k, model, rtl, want, 400000);
  CHECK(*bad == 0);
  require_same_beats(model, rtl, want, same_position);
}

}  // namespace

/// One of the four Verilated sm_gc models (set 0..3: (cameras, lanes) = (2, 1), (6, 1), (3, 3),
/// (6, 8)) on 13 x 9 px, 12 disparities, a random frame with sub-pixel baselines on both axes.
struct GcCase {
  int cams, lanes;
  Board b;
  Slot s;
  FrameData data;
  GcCase(int set, std::uint32_t salt)
      : cams(set == 0   ? 2
             : set == 1 ? 6
             : set == 2 ? 3
                        : 6),
        lanes(set == 0   ? 1
              : set == 1 ? 1
              : set == 2 ? 3
                         : 8),
        b(unit_board(cams, 13, 9, 12, 1)),
        s(gc_slot(lanes, 12, 9, false)),
        data(random_frame(
            b, Catch::rngSeed() + salt,
            [](std::mt19937& gen) { return static_cast<std::uint8_t>(gen() & 255); },
            [](int c) {
              return sm::lut::Baseline{0.37 * c, c % 2 ? 0.21 : -0.13};
            })) {}
  /// The Verilated model of the set, `setup` applied to it; `bad` points to its mismatch count.
  template <typename Setup>
  std::unique_ptr<Unit> rtl(int set, const std::string& tag, const int*& bad, Setup setup) const {
    std::unique_ptr<Unit> u;
    auto make = [&](auto* r) {
      setup(*r);
      bad = &r->bad;
      u.reset(r);
    };
    if (set == 0) make(new RtlGc<Vsm_gc_n2_p1>(data, lanes, tag));
    if (set == 1) make(new RtlGc<Vsm_gc_n6_p1>(data, lanes, tag));
    if (set == 2) make(new RtlGc<Vsm_gc_n3_p3>(data, lanes, tag));
    if (set == 3) make(new RtlGc<Vsm_gc_n6_p8>(data, lanes, tag));
    return u;
  }
};

TEST_CASE("geometry-compensation model agrees with the Verilated sm_gc", "[sc][rtl]") {
  const int set = GENERATE(0, 1, 2, 3);
  const double p_go = GENERATE(1.0, 0.6);
  const GcCase g(set, 11);
  INFO("cameras " << g.cams << ", lanes " << g.lanes << ", p_go " << p_go);
  const std::uint32_t seed = Catch::rngSeed() * 13 + static_cast<std::uint32_t>(set);
  const int* bad = nullptr;
  std::unique_ptr<Unit> rtl_unit = g.rtl(set, std::to_string(set), bad, [](auto&) {});
  gc_agree(g.b, g.s, g.data, std::move(rtl_unit), bad, 3, seed, p_go);
}

// A new frame configuration every frame (region, plane range, row offsets along sub-pixel
// epipolar steps) on GcModel (its FramePlan) and on sm_gc (frm_* ports, the row-offset memory
// written while the previous frame runs), under random back-pressure: the same beats in the same
// cycles, every sample equal to sm::frame_samples of its frame's configuration.
TEST_CASE("gc model agrees with the Verilated sm_gc under a new configuration every frame",
          "[sc][rtl][schedule]") {
  const int set = GENERATE(0, 1, 2, 3);
  const double p_go = GENERATE(1.0, 0.6);
  const GcCase g(set, 17);
  const int W = 13, H = 9, D = 12, frames = 6, cams = g.cams, lanes = g.lanes;
  INFO("cameras " << cams << ", lanes " << lanes << ", p_go " << p_go);
  std::mt19937 gen(Catch::rngSeed() * 7 + static_cast<std::uint32_t>(set));
  auto pick = [&gen](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(gen); };
  std::vector<sm::FrameConfig> plan;
  std::vector<sm::EpiStep> steps;
  for (int c = 1; c < cams; ++c) {
    steps.push_back({static_cast<std::int16_t>(pick(-9000, 9000)),
                     static_cast<std::int16_t>(pick(-5000, 5000))});
  }
  while (static_cast<int>(plan.size()) < frames) {
    sm::FrameConfig fc = sm::FrameConfig::whole(W, H, D);
    if (!plan.empty()) {  // frame 0 whole; the others any region and range of >= H + 2 beats
      fc.x0 = pick(0, W - 1), fc.y0 = pick(0, H - 1);
      fc.width = pick(1, W - fc.x0), fc.height = pick(1, H - fc.y0);
      fc.first = pick(0, D - 1), fc.planes = pick(1, D - fc.first);
      if (fc.width * fc.height * ((fc.planes + lanes - 1) / lanes) < H + 2) continue;
    }
    for (int y = 0; y < H; ++y) fc.row_offset16.push_back(pick(0, 16 * 8));
    fc.steps = steps;
    plan.push_back(fc);
  }
  FramePlan fp;
  std::size_t want = 0;
  for (const sm::FrameConfig& fc : plan) {
    fp.entries.push_back({fc.width, fc.height, fc.planes, &g.data});
    want += std::size_t(fc.width) * fc.height * std::size_t((fc.planes + lanes - 1) / lanes);
  }
  const std::vector<Beat> beats = pixel_beats(frames, W, H, cams, [&](int c, int x, int y) {
    return g.data.codes()[static_cast<std::size_t>(c)].at(x, y);
  });
  const int* bad = nullptr;
  std::unique_ptr<Unit> rtl_unit =
      g.rtl(set, "f" + std::to_string(set), bad, [&](auto& r) { r.use_frames(plan); });
  auto model_unit = std::make_unique<GcModel>("gc", g.b, g.s, nullptr);
  model_unit->set_plan(&fp);
  const std::uint32_t seed = Catch::rngSeed() * 13 + static_cast<std::uint32_t>(set);
  sm::chan::Kernel k;
  Chain model = chain(k, std::move(model_unit), beats, seed, p_go, p_go);
  Chain rtl = chain(k, std::move(rtl_unit), beats, seed, p_go, p_go);
  run_until(k, model, rtl, want, 400000);
  CHECK(*bad == 0);
  require_same_beats(model, rtl, want, same_position);
}

#if __has_include("Vsm_gc_compact_n3_p4.h")
#include "Vsm_gc_compact_n2_p1.h"
#include "Vsm_gc_compact_n3_p4.h"

// The gc slot's `table: compact` timing (Extra = 5 stages, GcFifoDepth + Extra FIFO beats)
// against sm_gc in compact mode, cycle by cycle; the samples against the golden model of the
// expanded compact table.
TEST_CASE("compact-table gc model agrees with the Verilated sm_gc in compact mode", "[sc][rtl]") {
  const int set = GENERATE(0, 1);
  const double p_go = GENERATE(1.0, 0.6);
  const int cams = set == 0 ? 2 : 3, lanes = set == 0 ? 1 : 4;
  const int W = 13, H = 9, D = 12, frames = 3;
  INFO("compact, cameras " << cams << ", lanes " << lanes << ", p_go " << p_go);
  const Board b = unit_board(cams, W, H, D, 1);
  const Slot s = gc_slot(lanes, D, H, true);
  std::vector<sm::lut::Baseline> bl;
  for (int c = 1; c < cams; ++c) bl.push_back({0.37 * c, c % 2 ? 0.21 : -0.13});
  const sm::compact::CompactTable ct =
      sm::compact_report::fit(sm::lut::RectifiedMapping(W, H, bl, D), 2, 2);
  std::mt19937 gen(Catch::rngSeed() + 23);
  std::vector<sm::GreyImage> grey;
  for (int c = 0; c < cams; ++c) {
    sm::GreyImage g(W, H);
    for (auto& v : g.pixels()) v = static_cast<std::uint8_t>(gen() & 255);
    grey.push_back(g);
  }
  const FrameData data(sm::PipelineConfig::make(b.params, sm::compact::expand(ct)), grey);
  const std::uint32_t seed = Catch::rngSeed() * 17 + static_cast<std::uint32_t>(set);
  std::unique_ptr<Unit> rtl_unit;
  RtlGc<Vsm_gc_compact_n2_p1>* r0 = nullptr;
  RtlGc<Vsm_gc_compact_n3_p4>* r1 = nullptr;
  const std::string tag = "c" + std::to_string(set);
  if (set == 0) rtl_unit.reset(r0 = new RtlGc<Vsm_gc_compact_n2_p1>(data, lanes, tag, &ct));
  if (set == 1) rtl_unit.reset(r1 = new RtlGc<Vsm_gc_compact_n3_p4>(data, lanes, tag, &ct));
  gc_agree(b, s, data, std::move(rtl_unit), r0 ? &r0->bad : &r1->bad, frames, seed, p_go);
}
#endif
#endif
#endif  // SM_BOARD_HAVE_MATCH_RTL

// ---------------------------------------------------------------- front (LoG + compressor, join)
#ifndef SM_BOARD_HAVE_FRONT_RTL
TEST_CASE("front model agrees with the Verilated sm_front", "[sc][rtl]") {
  WARN("SKIPPED: the front's Verilated models are not in this build (SM_RTL_UNITS)");
}
#else
TEST_CASE("front model agrees with the Verilated sm_front", "[sc][rtl]") {
  const int log_size = GENERATE(11, 3);
  // frame sizes: the board's usual shape, narrower and lower than the kernel radius, single pixel,
  // single line and column, the model's 64 px limits
  const auto size = GENERATE(std::pair{13, 9}, std::pair{4, 3}, std::pair{1, 1}, std::pair{2, 7},
                             std::pair{17, 1}, std::pair{1, 6}, std::pair{64, 5}, std::pair{6, 64});
  // (input, output) go probabilities: no stalls, both random, heavy back-pressure, a slow source
  const auto pace =
      GENERATE(std::pair{1.0, 1.0}, std::pair{0.6, 0.6}, std::pair{1.0, 0.3}, std::pair{0.3, 1.0});
  const int W = size.first, H = size.second, frames = 2;
  const int cams = 2 + (3 * W + H + log_size) % 5;  // 2 .. 6, each with both kernels
  const int R = log_size / 2;
  INFO("log_size " << log_size << ", " << W << " x " << H << ", cameras " << cams << ", p_in "
                   << pace.first << ", p_out " << pace.second);
  Board b = unit_board(cams, W, H, 2, 1);
  b.params.log_size = log_size;
  Slot s;
  s.name = "front";
  s.kind = Kind::Front;
  s.impl = "rtl";
  // low-contrast noise: LoG responses across the whole code range, not only codes 0 and 15
  const FrameData data = random_frame(
      b, Catch::rngSeed() + 17 + static_cast<std::uint32_t>(W * 100 + H),
      [](std::mt19937& gen) { return static_cast<std::uint8_t>(116 + gen() % 24); },
      [](int c) {
        return sm::lut::Baseline{1.0 * c, 0.0};
      });
  if (W * H >= 100) {  // the code check sees more than the saturated codes
    std::vector<int> seen(16, 0);
    for (auto v : data.codes()[0].pixels()) seen[v] = 1;
    CHECK(std::count(seen.begin(), seen.end(), 1) >= 8);
  }
  // the digitizer's output: pixels of every camera in raster order
  const std::vector<Beat> beats = pixel_beats(frames, W, H, cams, [&](int c, int x, int y) {
    return data.grey()[static_cast<std::size_t>(c)].at(x, y);
  });
  const std::uint32_t seed = Catch::rngSeed() * 19 + static_cast<std::uint32_t>(W * 7 + H);
  sm::chan::Kernel k;
  Chain model = chain(k, std::make_unique<FrontModel>("front", b, data), beats, seed, pace.first,
                      pace.second);
  Chain rtl = chain(k, make_rtl_unit(b, s, data, H, 0), beats, seed, pace.first, pace.second);
  const std::size_t want = beats.size();
  run_until(k, model, rtl, want, 200000);
  require_no_more(k, model, rtl, want);
  require_same_beats(model, rtl, want, [cams](const Got& m, const Got& r) {
    bool same = m.cycle == r.cycle && m.b.frame == r.b.frame && m.b.x == r.b.x && m.b.y == r.b.y &&
                m.b.sof == r.b.sof && m.b.eol == r.b.eol;
    for (std::size_t c = 0; c < static_cast<std::size_t>(cams); ++c) {
      same = same && m.b.v[c] == r.b.v[c];
    }
    return same;
  });
  check_same_activity(model, rtl);
  if (pace.first == 1.0 && pace.second == 1.0) {
    // sm_front header: N back-to-back frames take N W H + W min(R, H-1) + min(R, W-1) + 9
    // cycles from the first input transfer (cycle 1: the source's FIFO) to the last output
    // transfer (one cycle before the sink takes it)
    const std::uint64_t span = std::uint64_t(frames) * std::uint64_t(W * H) +
                               std::uint64_t(W * std::min(R, H - 1) + std::min(R, W - 1)) + 9;
    CHECK(rtl.sink->got.back().cycle - 1 == span);
  }
}

#endif  // SM_BOARD_HAVE_FRONT_RTL

// ---------------------------------------------------------------- whole boards, model vs RTL
namespace {

/// `text` with impl: rtl on the slots named in `rtl` (written as `{name: <slot>, module: ...}`).
std::string with_rtl(std::string text, const std::vector<std::string>& rtl) {
  for (const std::string& slot : rtl) {
    const std::string key = "{name: " + slot + ", ";
    const auto at = text.find(key);
    REQUIRE(at != std::string::npos);
    text.insert(text.find('}', at), ", impl: rtl");
  }
  return text;
}

/// The board `text` runs alike with the slots `rtl` as Verilated RTL and as cycle models: the
/// same cycles, latency, bottleneck, and per module the same busy / stall / idle counts and own
/// cycles per frame. Returns the model's report.
Report require_same_board(const std::string& text, const std::vector<std::string>& rtl) {
  REQUIRE(install_rtl_units());
  auto m = sm::board::test::make_sim(text);
  auto r = sm::board::test::make_sim(with_rtl(text, rtl));
  const Report rm = m.sim->run_direct();
  const Report rr = r.sim->run_direct();
  INFO(rr.to_table());
  CHECK(rr.bit_exact);
  CHECK(rr.cycles == rm.cycles);
  CHECK(rr.latency_first_cycles == rm.latency_first_cycles);
  CHECK(rr.bottleneck == rm.bottleneck);
  REQUIRE(rr.modules.size() == rm.modules.size());
  for (std::size_t i = 0; i < rm.modules.size(); ++i) {
    const ModuleReport& a = rm.modules[i];
    const ModuleReport& b = rr.modules[i];
    INFO("module " << a.name);
    REQUIRE(a.name == b.name);
    const bool is_rtl = std::find(rtl.begin(), rtl.end(), a.name) != rtl.end();
    CHECK(b.impl == (is_rtl ? "rtl" : "model"));
    CHECK(b.act.busy == a.act.busy);
    CHECK(b.act.stall == a.act.stall);
    CHECK(b.act.idle == a.act.idle);
    CHECK(b.frame_cycles == a.frame_cycles);
    if (is_rtl) CHECK(b.frame_cycles > 0);
  }
  return rm;
}

}  // namespace

#ifdef SM_BOARD_HAVE_FRONT_RTL
TEST_CASE("a board with the Verilated front runs like the one with its model", "[sc][rtl]") {
  // the small board of the other tests (3 cameras 40 x 24, LoG 11), once with front impl: rtl
  require_same_board(sm::board::test::small_board(40, 24, 16, 4), {"front"});
}
#endif

#ifdef SM_BOARD_HAVE_MATCH_RTL
TEST_CASE("a board with Verilated matching units runs like the one with its models", "[sc][rtl]") {
  // (cameras, lanes) of the Verilated models, 40 x 24 px, 16 disparities (16, 6 and 2 groups)
  const auto set = GENERATE(std::pair{2, 1}, std::pair{4, 3}, std::pair{6, 8});
  // which slots run as RTL: each unit alone, and all of them (with the front when it is built)
  std::vector<std::vector<std::string> > choices{{"sad0"}, {"ssad0"}, {"mf0"}};
#ifdef SM_BOARD_HAVE_FRONT_RTL
  choices.push_back({"front", "sad0", "ssad0", "mf0"});
#else
  choices.push_back({"sad0", "ssad0", "mf0"});
#endif
  const auto rtl = GENERATE_COPY(from_range(choices));
  // an unlimited host link (the SSAD's flush slots make it the bottleneck) and a slow one that
  // stalls the whole chain
  const bool slow_link = GENERATE(false, true);
  INFO(set.first << " cameras, " << set.second << " lanes, " << rtl.size() << " RTL slots, "
                 << (slow_link ? "slow" : "unlimited") << " host link");
  std::string text = sm::board::test::small_board(40, 24, 16, set.second, set.first);
  if (slow_link) {
    const std::string link = "{name: link, module: dsp_link}";
    text.replace(text.find(link), link.size(), "{name: link, module: dsp_link, link_mbytes_s: 20}");
  }
  const Report rm = require_same_board(text, rtl);
  CHECK(rm.bottleneck == (slow_link ? "link" : "ssad0"));
  for (const ModuleReport& mod : rm.modules) {
    if (mod.name == "mf0") CHECK((mod.act.stall > 0) == slow_link);
  }
}
#endif
#endif  // any RTL
