// SPDX-License-Identifier: MIT
// The cycle models of SAD, SSAD and min-finder against their Verilated RTL (sm_match_bench models
// of rtl/match): the same input beats under the same seeded random input gaps and output
// back-pressure give the same output beats in the same cycles (and the RTL's data equals the
// golden model, which the wrapper checks beat by beat), for 1, 3, 8 (and 16) lanes, two windows, two
// back-to-back frames, with and without stalls.
#include <catch2/catch.hpp>

#ifndef SM_BOARD_HAVE_MATCH_RTL
TEST_CASE("cycle models agree with the Verilated RTL", "[sc][rtl]") {
  WARN("SKIPPED: the matching units' Verilated models are not in this build (SM_RTL_UNITS)");
}
#else

#include <memory>
#include <random>
#include <string>
#include <vector>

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
};

/// Takes beats with random back-pressure and records the cycle of each.
class Sink : public sm::chan::Clocked {
 public:
  Sink(std::uint32_t seed, double p) : Clocked("sink"), gen_(seed), go_(p) {}
  void tick(std::uint64_t now) override {
    const bool go = go_(gen_);
    Beat b;
    if (go && in.PopNB(b)) got.push_back({now, b});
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

}  // namespace

TEST_CASE("cycle models agree with the Verilated RTL", "[sc][rtl]") {
#if __has_include("Vsm_match_bench_p16.h")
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
  Board b;
  b.cameras = cams;
  b.width = W;
  b.height = H;
  b.params.num_cameras = cams;
  b.params.width = W;
  b.params.height = H;
  b.params.disparities = D;
  b.params.window = window;
  Slot s;
  s.name = "u";
  s.kind = kind;
  s.lanes = lanes;
  s.d0 = 0, s.d1 = D, s.y0 = 0, s.y1 = H;
  // random camera images and a rectified table
  std::mt19937 gen(Catch::rngSeed() + 5);
  std::vector<sm::GreyImage> grey;
  std::vector<sm::lut::Baseline> bl;
  for (int c = 0; c < cams; ++c) {
    sm::GreyImage g(W, H);
    for (auto& v : g.pixels()) v = static_cast<std::uint8_t>(gen() & 255);
    grey.push_back(g);
    if (c > 0) bl.push_back({c % 2 ? 1.0 * c : -1.0 * c, 0.0});
  }
  const auto cfg = sm::PipelineConfig::make(b.params, sm::lut::rectified_table(W, H, bl, D));
  FrameData data(cfg, grey);
  data.want_subrange(0, D);
  data.prepare();
  // the unit's input stream: per pixel in raster order, G groups
  const int G = (D + lanes - 1) / lanes;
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
  const std::uint32_t seed = Catch::rngSeed() * 7 + static_cast<std::uint32_t>(lanes);
  sm::chan::Kernel k;
  auto build = [&](bool rtl) {
    Chain c;
    c.src = std::make_unique<Source>(beats, seed, p_go);
    c.sink = std::make_unique<Sink>(seed + 1, p_go);
    if (rtl) {
      c.unit = make_rtl_unit(b, s, data, H, 0);
    } else if (kind == Kind::Sad) {
      c.unit = std::make_unique<SadModel>("u", b, s);
    } else if (kind == Kind::Ssad) {
      c.unit = std::make_unique<SsadModel>("u", b, s, H, 0);
    } else {
      c.unit = std::make_unique<MinFindModel>("u", b, s, data);
    }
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
  };
  Chain model = build(false);
  Chain rtl = build(true);
  const std::size_t want = kind == Kind::MinFind ? std::size_t(frames) * W * H
                                                 : beats.size();
  std::uint64_t guard = 0;
  while (rtl.sink->got.size() < want || model.sink->got.size() < want) {
    k.step();
    REQUIRE(++guard < 200000);
  }
  for (int i = 0; i < 50; ++i) k.step();  // nothing more may come out
  REQUIRE(model.sink->got.size() == want);
  REQUIRE(rtl.sink->got.size() == want);
  std::size_t bad = 0, first = 0;
  for (std::size_t i = 0; i < want; ++i) {
    const Got& m = model.sink->got[i];
    const Got& r = rtl.sink->got[i];
    const bool same = m.cycle == r.cycle && m.b.x == r.b.x && m.b.y == r.b.y && m.b.g == r.b.g &&
                      m.b.sof == r.b.sof && m.b.eol == r.b.eol && m.b.eop == r.b.eop &&
                      m.b.mf.mf == r.b.mf.mf;
    if (!same && bad++ == 0) first = i;
  }
  if (bad > 0) {
    const Got& m = model.sink->got[first];
    const Got& r = rtl.sink->got[first];
    FAIL(bad << " of " << want << " output beats differ; first #" << first << ": model cycle "
              << m.cycle << " (" << m.b.x << ", " << m.b.y << ", g " << m.b.g << "), rtl cycle "
              << r.cycle << " (" << r.b.x << ", " << r.b.y << ", g " << r.b.g << ")");
  }
  // the activity counters agree too (the SSAD model also counts its flush slots as work, which
  // the wrapper cannot see from the pins: there only the output timing is compared)
  if (kind != Kind::Ssad) {
    CHECK(model.unit->activity().busy == rtl.unit->activity().busy);
    CHECK(model.unit->activity().stall == rtl.unit->activity().stall);
  }
  if (p_go == 1.0 && kind == Kind::Ssad) {
    // header: without stalls one frame every S = (W H + r (W + H)) G cycles
    const int r = window / 2;
    const std::uint64_t S = std::uint64_t(W * H + r * (W + H)) * std::uint64_t(G);
    CHECK(model.sink->got[want - 1].cycle - model.sink->got[want / 2 - 1].cycle == S);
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
#include "verilated.h"

namespace {

template <typename T>
void gput(T& port, int lsb, int width, std::uint64_t v) {
  if constexpr (std::is_integral_v<T>) {
    const std::uint64_t mask = (width >= 64 ? ~0ull : ((1ull << width) - 1)) << lsb;
    port = static_cast<T>((static_cast<std::uint64_t>(port) & ~mask) | ((v << lsb) & mask));
  } else {
    for (int i = 0; i < width; ++i) {
      const int b = lsb + i;
      const std::uint32_t bit = static_cast<std::uint32_t>((v >> i) & 1u);
      port[b / 32] = (port[b / 32] & ~(1u << (b % 32))) | (bit << (b % 32));
    }
  }
}
template <typename T>
std::uint64_t gget(const T& port, int lsb, int width) {
  if constexpr (std::is_integral_v<T>) {
    return (static_cast<std::uint64_t>(port) >> lsb) & (width >= 64 ? ~0ull : ((1ull << width) - 1));
  } else {
    std::uint64_t v = 0;
    for (int i = 0; i < width; ++i) {
      const int b = lsb + i;
      v |= static_cast<std::uint64_t>((port[b / 32] >> (b % 32)) & 1u) << i;
    }
    return v;
  }
}

/// sm_gc in the same thin wrapper as the matching units (test only).
template <typename M>
class RtlGc : public Unit {
 public:
  RtlGc(const FrameData& data, int lanes, const std::string& tag)
      : Unit("gc", Kind::Gc), data_(data), P_(lanes), N_(data.cameras()), W_(data.width()),
        H_(data.height()), D_(data.disparities()), G_((D_ + lanes - 1) / lanes),
        ctx_(std::make_unique<VerilatedContext>()) {
    // the tables, one hex word per line in address order (docs/rtl.md)
    namespace fs = std::filesystem;
    fs::create_directories(SM_TEST_TMP);
    std::vector<std::string> args{"test"};
    const auto& t = data.config().table;
    for (int c = 0; c < N_; ++c) {
      const std::string f = std::string(SM_TEST_TMP) + "/gc_" + tag + "_cam" + std::to_string(c) + ".hex";
      std::ofstream o(f);
      for (int d = 0; d < t.planes_of(c); ++d) {
        for (int y = 0; y < H_; ++y) {
          for (int x = 0; x < W_; ++x) {
            const auto e = t.at(c, d, x, y);
            const std::uint32_t w = (std::uint32_t(std::uint16_t(e.y16)) << 16) | std::uint16_t(e.x16);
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
    m_->tbl_wr_en_i = 0;
    m_->codes_valid_i = 0;
    m_->gc_ready_i = 0;
    m_->rst_ni = 0;
    for (int i = 0; i < 4; ++i) edge();
    m_->rst_ni = 1;
    edge();
    ins_ = {{"in", &in}};
    out_ = &out;
  }
  void tick(std::uint64_t) override {
    const bool valid = in.Valid();
    const bool oready = out.Ready();
    if (valid) {
      const Beat& b = in.Peek();
      gput(m_->codes_data_i, 4 * N_ + 1, 1, b.sof);
      gput(m_->codes_data_i, 4 * N_, 1, b.eol);
      for (int c = 0; c < N_; ++c) gput(m_->codes_data_i, 4 * c, 4, b.v[static_cast<std::size_t>(c)]);
    }
    m_->codes_valid_i = valid;
    m_->gc_ready_i = oready;
    m_->clk_i = 0;
    m_->eval();
    const bool fire_in = valid && m_->codes_ready_o;
    if (m_->gc_valid_o && oready) out.PushNB(take());
    if (fire_in) in.Pop();
    m_->clk_i = 1;
    m_->eval();
    mark(fire_in, valid && !fire_in);
  }
  ~RtlGc() override { m_->final(); }
  BeatIn in;
  BeatOut out;

 private:
  void edge() {
    m_->clk_i = 0;
    m_->eval();
    m_->clk_i = 1;
    m_->eval();
  }
  Beat take() {
    const int S = 8 * P_ * (N_ - 1);
    const auto& p = m_->gc_data_o;
    Beat b;
    b.frame = frame_;
    b.x = static_cast<std::uint16_t>(x_);
    b.y = static_cast<std::uint16_t>(y_);
    b.g = static_cast<std::uint16_t>(g_);
    b.sof = static_cast<std::uint8_t>(gget(p, S + 10, 1));
    b.eol = static_cast<std::uint8_t>(gget(p, S + 9, 1));
    b.eop = static_cast<std::uint8_t>(gget(p, S + 8, 1));
    if (gget(p, S, 8) != data_.base_sample(x_, y_)) ++bad;
    for (int l = 0; l < P_; ++l) {
      const int d = g_ * P_ + l;
      for (int c = 1; c < N_; ++c) {
        const std::uint64_t want = d < D_ ? data_.sample(c, d, x_, y_) : 0;
        if (gget(p, 8 * (l * (N_ - 1) + c - 1), 8) != want) ++bad;
      }
    }
    if (++g_ == G_) {
      g_ = 0;
      if (++x_ == W_) {
        x_ = 0;
        if (++y_ == H_) y_ = 0, ++frame_;
      }
    }
    return b;
  }
  const FrameData& data_;
  int P_, N_, W_, H_, D_, G_;
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<M> m_;
  int x_ = 0, y_ = 0, g_ = 0;
  std::uint32_t frame_ = 0;

 public:
  int bad = 0;  ///< sample mismatches against the golden model
};

}  // namespace

TEST_CASE("geometry-compensation model agrees with the Verilated sm_gc", "[sc][rtl]") {
  const int set = GENERATE(0, 1, 2, 3);
  const double p_go = GENERATE(1.0, 0.6);
  const int cams = set == 0 ? 2 : set == 1 ? 6 : set == 2 ? 3 : 6;
  const int lanes = set == 0 ? 1 : set == 1 ? 1 : set == 2 ? 3 : 8;
  const int W = 13, H = 9, D = 12, frames = 3;
  INFO("cameras " << cams << ", lanes " << lanes << ", p_go " << p_go);
  Board b;
  b.cameras = cams;
  b.width = W;
  b.height = H;
  b.params.num_cameras = cams;
  b.params.width = W;
  b.params.height = H;
  b.params.disparities = D;
  b.params.window = 1;
  Slot s;
  s.name = "gc";
  s.kind = Kind::Gc;
  s.lanes = lanes;
  s.d0 = 0, s.d1 = D, s.y0 = 0, s.y1 = H;
  std::mt19937 gen(Catch::rngSeed() + 11);
  std::vector<sm::GreyImage> grey;
  std::vector<sm::lut::Baseline> bl;
  for (int c = 0; c < cams; ++c) {
    sm::GreyImage g(W, H);
    for (auto& v : g.pixels()) v = static_cast<std::uint8_t>(gen() & 255);
    grey.push_back(g);
    if (c > 0) bl.push_back({0.37 * c, c % 2 ? 0.21 : -0.13});  // sub-pixel, both axes
  }
  const auto cfg = sm::PipelineConfig::make(b.params, sm::lut::rectified_table(W, H, bl, D));
  FrameData data(cfg, grey);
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
        for (int c = 0; c < cams; ++c) bt.v[static_cast<std::size_t>(c)] = data.codes()[static_cast<std::size_t>(c)].at(x, y);
        beats.push_back(bt);
      }
    }
  }
  const std::uint32_t seed = Catch::rngSeed() * 13 + static_cast<std::uint32_t>(set);
  sm::chan::Kernel k;
  std::vector<std::unique_ptr<sm::chan::Channel>> keep;
  auto wire = [&](sm::chan::Clocked* src, BeatOut& so, Unit* u, BeatIn& ui, Sink* snk) {
    auto a = std::make_unique<BeatBuffer>("a", 2);
    auto c = std::make_unique<BeatBuffer>("b", 2);
    so.bind(a.get());
    ui.bind(a.get());
    u->output()->bind(c.get());
    snk->in.bind(c.get());
    k.add(src);
    k.add(u);
    k.add(snk);
    k.add(a.get());
    k.add(c.get());
    keep.push_back(std::move(a));
    keep.push_back(std::move(c));
  };
  Source msrc(beats, seed, p_go), rsrc(beats, seed, p_go);
  Sink msink(seed + 1, p_go), rsink(seed + 1, p_go);
  GcModel model("gc", b, s, nullptr);
  std::unique_ptr<Unit> rtl;
  RtlGc<Vsm_gc_n2_p1>* r0 = nullptr;
  RtlGc<Vsm_gc_n6_p1>* r1 = nullptr;
  RtlGc<Vsm_gc_n3_p3>* r2 = nullptr;
  RtlGc<Vsm_gc_n6_p8>* r3 = nullptr;
  const std::string tag = std::to_string(set);
  if (set == 0) rtl.reset(r0 = new RtlGc<Vsm_gc_n2_p1>(data, lanes, tag));
  if (set == 1) rtl.reset(r1 = new RtlGc<Vsm_gc_n6_p1>(data, lanes, tag));
  if (set == 2) rtl.reset(r2 = new RtlGc<Vsm_gc_n3_p3>(data, lanes, tag));
  if (set == 3) rtl.reset(r3 = new RtlGc<Vsm_gc_n6_p8>(data, lanes, tag));
  wire(&msrc, msrc.out, &model, model.in, &msink);
  wire(&rsrc, rsrc.out, rtl.get(), *rtl->inputs().front().second, &rsink);
  const std::size_t want = std::size_t(frames) * W * H * std::size_t((D + lanes - 1) / lanes);
  std::uint64_t guard = 0;
  while (rsink.got.size() < want || msink.got.size() < want) {
    k.step();
    REQUIRE(++guard < 400000);
  }
  const int bad = r0 ? r0->bad : r1 ? r1->bad : r2 ? r2->bad : r3->bad;
  CHECK(bad == 0);
  std::size_t diff = 0, first = 0;
  for (std::size_t i = 0; i < want; ++i) {
    const Got& m = msink.got[i];
    const Got& r = rsink.got[i];
    const bool same = m.cycle == r.cycle && m.b.x == r.b.x && m.b.y == r.b.y && m.b.g == r.b.g &&
                      m.b.sof == r.b.sof && m.b.eol == r.b.eol && m.b.eop == r.b.eop;
    if (!same && diff++ == 0) first = i;
  }
  if (diff > 0) {
    FAIL(diff << " of " << want << " gc beats differ; first #" << first << ": model cycle "
              << msink.got[first].cycle << ", rtl cycle " << rsink.got[first].cycle);
  }
}
#endif
#endif  // SM_BOARD_HAVE_MATCH_RTL
