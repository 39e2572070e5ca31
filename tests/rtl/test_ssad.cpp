// SPDX-License-Identifier: MIT
// sm_ssad against golden sm::ssad: random SAD planes 0..1200 and the maximum 1200 everywhere,
// windows 1, 3 and 13 (and every odd window in a mixed run), 1, 3, 8 and 16 lanes, disparity counts
// that are and are not multiples of the lanes, odd sizes including images narrower and shorter
// than the window, random gaps and back-pressure, back-to-back frames whose configuration
// changes between frames, resets in mid-frame and in the flush, the cycles-per-frame formula
// (W H + r (W + H)) G without stalls, and the marker assertion.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "match_beats.hpp"

using namespace sm::rtl;
using namespace sm::rtl::match;

namespace {

enum class Plane { kRandom, kMax, kSparse };

struct Frames {
  std::vector<SsadCfg> cfg;
  std::vector<Geo> geo;
  std::vector<Bits> in;
  std::vector<LaneBeat> expect;
  std::vector<std::size_t> beats;
};

/// One frame of SAD beats; every lane (those with d >= D too) carries a random plane and expects
/// golden sm::ssad of it.
void add_frame(Frames& fr, const SsadCfg& c, Plane kind, std::mt19937& gen) {
  const Geo& g = c.geo;
  const int planes = g.groups() * g.p;
  std::uniform_int_distribution<int> any(0, 1200);
  std::bernoulli_distribution rare(0.05);
  std::vector<sm::Image<std::uint16_t>> sad, ssad_in;
  std::vector<sm::Image<std::uint32_t>> ssad;
  for (int d = 0; d < planes; ++d) {
    sm::Image<std::uint16_t> s(g.w, g.h);
    for (auto& v : s.pixels()) {
      switch (kind) {
        case Plane::kRandom: v = static_cast<std::uint16_t>(any(gen)); break;
        case Plane::kMax: v = 1200; break;
        case Plane::kSparse: v = static_cast<std::uint16_t>(rare(gen) ? any(gen) : 0); break;
      }
    }
    ssad.push_back(sm::ssad(s, c.window));
    sad.push_back(std::move(s));
  }
  const auto in = lane_frame(g, [&](int x, int y, int d) {
    return std::uint32_t{sad[static_cast<std::size_t>(d)].at(x, y)};
  });
  const auto expect = lane_frame(
      g, [&](int x, int y, int d) { return ssad[static_cast<std::size_t>(d)].at(x, y); });
  for (const LaneBeat& b : in) fr.in.push_back(pack_lanes(b, sm::limits::kSadBits));
  fr.expect.insert(fr.expect.end(), expect.begin(), expect.end());
  fr.cfg.push_back(c);
  fr.geo.push_back(g);
  fr.beats.push_back(g.beats());
}

template <typename M>
std::vector<LaneBeat> run(M& m, const Frames& fr, const Pace& pace, Trace* trace = nullptr) {
  SsadIo<M> io;
  io.frames = fr.cfg;
  const Trace t = drive(m, io, fr.in, frame_index(fr.beats), fr.expect.size(), pace);
  std::vector<LaneBeat> got;
  for (const Bits& b : t.got) got.push_back(unpack_lanes(b, io.kLanes, sm::limits::kSsadBits));
  if (trace) *trace = t;
  return got;
}

/// Sizes of a run at one window: odd, tiny, narrower / shorter than the window, the largest.
std::vector<SsadCfg> cfgs(int p, int window) {
  return {{{17, 9, 5, p}, window},
          {{1, 1, 1, p}, window},
          {{5, 3, disp_for(p, 13, 40), p}, window},
          {{3, 13, disp_for(p, 8, 17), p}, window},
          {{12, 2, disp_for(p, 16, 33), p}, window},
          {{40, 24, 3, p}, window}};
}

}  // namespace

TEST_CASE("sm_ssad equals golden sm::ssad under random gaps and back-pressure", "[rtl][ssad]") {
  const int lanes = GENERATE(SM_MATCH_LANES);
  const int window = GENERATE(1, 3, 13);
  const auto pace = GENERATE(Pace{1.0, 1.0, 41}, Pace{0.5, 0.6, 42}, Pace{0.9, 0.25, 43});
  with_model(lanes, [&](auto& m) {
    INFO("lanes " << lanes << " window " << window << " p_in " << pace.p_in << " p_out "
                  << pace.p_out);
    auto gen = sm::test::rng(static_cast<std::uint32_t>(400 + lanes + 10 * window + pace.salt));
    Frames fr;
    const auto all = cfgs(lanes, window);
    for (std::size_t i = 0; i < all.size(); ++i) {
      add_frame(fr, all[i], i == 2 ? Plane::kSparse : Plane::kRandom, gen);
    }
    require_same_lanes(fr.expect, run(m, fr, pace), fr.geo);
  });
}

TEST_CASE("sm_ssad reaches the top of the range: SAD 1200 everywhere, window 13", "[rtl][ssad]") {
  const int lanes = GENERATE(1, 8, 16);
  with_model(lanes, [&](auto& m) {
    auto gen = sm::test::rng(static_cast<std::uint32_t>(500 + lanes));
    Frames fr;
    add_frame(fr, {{17, 15, 13, lanes}, 13}, Plane::kMax, gen);
    add_frame(fr, {{40, 24, disp_for(lanes, 16, 40), lanes}, 13}, Plane::kMax, gen);
    const auto got = run(m, fr, Pace{0.8, 0.8, 51});
    require_same_lanes(fr.expect, got, fr.geo);
    // Pixel (8, 7) of the first frame has its whole window inside: 169 x 1200.
    const std::size_t beat = (7u * 17u + 8u) * static_cast<std::size_t>(fr.geo[0].groups());
    REQUIRE(got.size() > beat);
    CHECK(got[beat].v[0] == 202800u);
  });
}

TEST_CASE("sm_ssad back-to-back frames with a new configuration every frame", "[rtl][ssad]") {
  const int lanes = GENERATE(SM_MATCH_LANES);
  const auto pace = GENERATE(Pace{1.0, 1.0, 61}, Pace{0.7, 0.4, 62});
  with_model(lanes, [&](auto& m) {
    using M = M_of<decltype(m)>;
    INFO("lanes " << lanes << " p_in " << pace.p_in << " p_out " << pace.p_out);
    auto gen = sm::test::rng(static_cast<std::uint32_t>(600 + lanes + pace.salt));
    std::uniform_int_distribution<int> wd(1, 23), hd(1, 15), dd(1, Bench<M>::kMaxDisp), rd(0, 6);
    Frames fr;
    for (int window = 1; window <= 13; window += 2) {
      add_frame(fr, {{9, 7, 4, lanes}, window}, Plane::kRandom, gen);
    }
    for (int i = 0; i < 20; ++i) {
      const SsadCfg c{{wd(gen), hd(gen), dd(gen), lanes}, 2 * rd(gen) + 1};
      add_frame(fr, c, Plane::kRandom, gen);
    }
    require_same_lanes(fr.expect, run(m, fr, pace), fr.geo);
  });
}

TEST_CASE("sm_ssad cycles per frame: (W H + r (W + H)) G without stalls", "[rtl][ssad]") {
  const int lanes = GENERATE(SM_MATCH_LANES);
  with_model(lanes, [&](auto& m) {
    auto gen = sm::test::rng(static_cast<std::uint32_t>(700 + lanes));
    Frames fr;
    for (const SsadCfg& c :
         {SsadCfg{{17, 9, 5, lanes}, 1}, SsadCfg{{17, 9, 5, lanes}, 13},
          SsadCfg{{1, 1, 1, lanes}, 13}, SsadCfg{{5, 3, disp_for(lanes, 13, 33), lanes}, 3},
          SsadCfg{{40, 24, disp_for(lanes, 16, 40), lanes}, 7}, SsadCfg{{2, 6, 9, lanes}, 11}}) {
      add_frame(fr, c, Plane::kRandom, gen);
    }
    Trace t;
    const auto got = run(m, fr, Pace{1.0, 1.0, 71}, &t);
    require_same_lanes(fr.expect, got, fr.geo);
    std::size_t first = 0;
    for (std::size_t f = 0; f < fr.cfg.size(); ++f) {
      const std::size_t last = first + fr.beats[f] - 1;
      INFO("frame " << f << " " << fr.cfg[f].str() << ": S = " << fr.cfg[f].slots());
      // The first input beat at edge E, the last output beat at E + S + 1, the next frame's
      // first input beat at E + S.
      CHECK(t.out_edge[last] - t.in_edge[first] == fr.cfg[f].slots() + 1);
      if (f + 1 < fr.cfg.size()) CHECK(t.in_edge[last + 1] - t.in_edge[first] == fr.cfg[f].slots());
      first = last + 1;
    }
  });
}

TEST_CASE("sm_ssad after a reset in mid-frame or in the flush is again bit-exact", "[rtl][ssad]") {
  const int lanes = GENERATE(1, 8, 16);
  const bool in_flush = GENERATE(false, true);
  with_model(lanes, [&](auto& m) {
    INFO("lanes " << lanes << (in_flush ? " reset in the flush" : " reset in mid-frame"));
    auto gen = sm::test::rng(static_cast<std::uint32_t>(800 + lanes + in_flush));
    Frames first;
    add_frame(first, {{17, 9, disp_for(lanes, 13, 40), lanes}, 13}, Plane::kRandom, gen);
    SsadIo<M_of<decltype(m)>> io;
    io.frames = first.cfg;
    // All input beats taken and a few flush cycles run, or half of the frame.
    const std::size_t stop = in_flush ? first.in.size() : first.in.size() / 2;
    drive(m, io, first.in, frame_index(first.beats), first.expect.size(), Pace{0.8, 0.5, 81}, stop,
          in_flush ? 40 : 3);
    reset(m);
    CHECK(m.ssad_in_ready_o == 0);
    CHECK(m.ssad_out_valid_o == 0);
    Frames fr;
    add_frame(fr, {{5, 3, 5, lanes}, 3}, Plane::kRandom, gen);
    add_frame(fr, {{17, 9, disp_for(lanes, 13, 33), lanes}, 13}, Plane::kRandom, gen);
    require_same_lanes(fr.expect, run(m, fr, Pace{0.7, 0.7, 82}), fr.geo);
  });
}

TEST_CASE("sm_ssad asserts the in-band markers against the configuration", "[rtl][ssad]") {
  with_model(1, [&](auto& m) {
    auto gen = sm::test::rng(900);
    Frames fr;
    add_frame(fr, {{5, 3, 2, 1}, 3}, Plane::kRandom, gen);
    // A line one pixel short: eol arrives on pixel 3 of 5.
    LaneBeat b = unpack_lanes(fr.in[3 * 2 + 1], 1, sm::limits::kSadBits);
    b.eol = true;
    fr.in[3 * 2 + 1] = pack_lanes(b, sm::limits::kSadBits);
    SsadIo<M_of<decltype(m)>> io;
    io.frames = fr.cfg;
    Verilated::fatalOnError(false);
    drive(m, io, fr.in, frame_index(fr.beats), fr.expect.size(), Pace{1.0, 1.0, 91}, fr.in.size(),
          30);
    const bool fired = Verilated::gotError();
    Verilated::gotError(false);
    Verilated::fatalOnError(true);
    CHECK(fired);
  });
}
