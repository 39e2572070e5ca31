// SPDX-License-Identifier: MIT
// sm_sad against golden sm::sad: random GC samples (and the extremes 0 / 240, up to SAD 1200),
// 2, 4, 6 and 3 cameras with 1, 3, 8 and 16 lanes, disparity counts that are and are not
// multiples of the lanes, random input gaps and output back-pressure, back-to-back frames, a reset
// in mid-frame, and the cycles-per-frame formula without stalls.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "match_beats.hpp"

using namespace sm::rtl;
using namespace sm::rtl::match;

namespace {

enum class Samples { kRandom, kExtremes, kMax };

struct Frames {
  std::vector<Geo> geo;
  std::vector<Bits> in;
  std::vector<LaneBeat> expect;
  std::vector<std::size_t> beats;
};

/// One frame of GC beats from random samples; lanes with d >= D carry zero samples (as the GC
/// sends them) and the expected SAD of every lane, those included, is golden sm::sad.
void add_frame(Frames& fr, const Geo& g, int cams, Samples kind, std::mt19937& gen) {
  std::uniform_int_distribution<int> any(0, 240);
  std::bernoulli_distribution coin(0.5);
  auto sample = [&](bool base) -> std::uint8_t {
    switch (kind) {
      case Samples::kRandom: return static_cast<std::uint8_t>(any(gen));
      case Samples::kExtremes: return coin(gen) ? 240 : 0;
      case Samples::kMax: return base ? 0 : 240;
    }
    return 0;
  };
  const int planes = g.groups() * g.p;
  sm::GreyImage base(g.w, g.h);
  for (auto& v : base.pixels()) v = sample(true);
  // samples[d][c - 1]
  std::vector<std::vector<sm::GreyImage>> samples(static_cast<std::size_t>(planes));
  std::vector<sm::Image<std::uint16_t>> sad;
  for (int d = 0; d < planes; ++d) {
    for (int c = 1; c < cams; ++c) {
      sm::GreyImage s(g.w, g.h, 0);
      if (d < g.d) {
        for (auto& v : s.pixels()) v = sample(false);
      }
      samples[static_cast<std::size_t>(d)].push_back(std::move(s));
    }
    sad.push_back(sm::sad(base, samples[static_cast<std::size_t>(d)]));
  }
  const auto expect = lane_frame(g, [&](int x, int y, int d) {
    return std::uint32_t{sad[static_cast<std::size_t>(d)].at(x, y)};
  });
  std::size_t i = 0;
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < g.w; ++x) {
      for (int grp = 0; grp < g.groups(); ++grp, ++i) {
        std::vector<int> samp;
        for (int l = 0; l < g.p; ++l) {
          for (int c = 1; c < cams; ++c) {
            samp.push_back(
                samples[static_cast<std::size_t>(grp * g.p + l)][static_cast<std::size_t>(c - 1)]
                    .at(x, y));
          }
        }
        fr.in.push_back(pack_gc(expect[i], base.at(x, y), samp, g.p, cams));
      }
    }
  }
  fr.expect.insert(fr.expect.end(), expect.begin(), expect.end());
  fr.geo.push_back(g);
  fr.beats.push_back(g.beats());
}

template <typename M>
std::vector<LaneBeat> run(M& m, const Frames& fr, const Pace& pace, Trace* trace = nullptr) {
  SadIo<M> io;
  const Trace t = drive(m, io, fr.in, frame_index(fr.beats), fr.expect.size(), pace);
  std::vector<LaneBeat> got;
  for (const Bits& b : t.got) got.push_back(unpack_lanes(b, io.kLanes, sm::limits::kSadBits));
  if (trace) *trace = t;
  return got;
}

/// Sizes and disparity counts of a run: odd, tiny, D below / equal to / above / not a multiple
/// of the lanes.
std::vector<Geo> geos(int p) {
  return {{17, 9, 5, p},
          {1, 1, 1, p},
          {5, 3, disp_for(p, 13, 40), p},
          {6, 4, disp_for(p, 8, 17), p},
          {3, 7, disp_for(p, 16, 33), p},
          {2, 1, 3, p}};
}

}  // namespace

TEST_CASE("sm_sad equals golden sm::sad under random gaps and back-pressure", "[rtl][sad]") {
  const int lanes = GENERATE(SM_MATCH_LANES);
  const auto pace =
      GENERATE(Pace{1.0, 1.0, 11}, Pace{0.6, 0.5, 12}, Pace{0.3, 0.9, 13}, Pace{0.9, 0.2, 14});
  with_model(lanes, [&](auto& m) {
    using M = M_of<decltype(m)>;
    const int cams = Bench<M>::kCams;
    INFO("lanes " << lanes << " cameras " << cams << " p_in " << pace.p_in << " p_out "
                  << pace.p_out);
    auto gen = sm::test::rng(static_cast<std::uint32_t>(100 + lanes + 10 * pace.salt));
    Frames fr;
    const auto sizes = geos(lanes);
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      add_frame(fr, sizes[i], cams, i % 3 == 1 ? Samples::kExtremes : Samples::kRandom, gen);
    }
    add_frame(fr, {7, 5, 9, lanes}, cams, Samples::kMax, gen);
    const auto got = run(m, fr, pace);
    require_same_lanes(fr.expect, got, fr.geo);
    if (cams == 6) {
      CHECK(fr.expect.back().v.front() == 1200);  // the largest SAD went through
    }
  });
}

TEST_CASE("sm_sad sustains one beat per cycle: B = W H G cycles per frame", "[rtl][sad]") {
  const int lanes = GENERATE(SM_MATCH_LANES);
  with_model(lanes, [&](auto& m) {
    using M = M_of<decltype(m)>;
    auto gen = sm::test::rng(static_cast<std::uint32_t>(200 + lanes));
    Frames fr;
    for (const Geo& g : geos(lanes)) add_frame(fr, g, Bench<M>::kCams, Samples::kRandom, gen);
    Trace t;
    const auto got = run(m, fr, Pace{1.0, 1.0, 21}, &t);
    require_same_lanes(fr.expect, got, fr.geo);
    std::size_t first = 0;
    for (std::size_t f = 0; f < fr.geo.size(); ++f) {
      const std::size_t last = first + fr.beats[f] - 1;
      INFO("frame " << f << " " << fr.geo[f].str());
      // Last output edge - first input edge = B; the next frame starts B edges later.
      CHECK(t.out_edge[last] - t.in_edge[first] == fr.beats[f]);
      if (f + 1 < fr.geo.size()) CHECK(t.in_edge[last + 1] - t.in_edge[first] == fr.beats[f]);
      first = last + 1;
    }
  });
}

TEST_CASE("sm_sad after a reset in mid-frame is again bit-exact", "[rtl][sad]") {
  const int lanes = GENERATE(1, 8, 16);
  with_model(lanes, [&](auto& m) {
    using M = M_of<decltype(m)>;
    auto gen = sm::test::rng(static_cast<std::uint32_t>(300 + lanes));
    Frames first;
    add_frame(first, {17, 9, disp_for(lanes, 13, 40), lanes}, Bench<M>::kCams, Samples::kRandom,
              gen);
    SadIo<M> io;
    // Stop in the middle of the frame with beats in flight, back-pressure holding them.
    drive(m, io, first.in, frame_index(first.beats), first.expect.size(), Pace{0.8, 0.3, 31},
          first.in.size() / 2, 3);
    reset(m);
    CHECK(m.sad_in_ready_o == 0);
    CHECK(m.sad_out_valid_o == 0);
    Frames fr;
    add_frame(fr, {5, 3, 5, lanes}, Bench<M>::kCams, Samples::kRandom, gen);
    add_frame(fr, {17, 9, disp_for(lanes, 13, 33), lanes}, Bench<M>::kCams, Samples::kExtremes,
              gen);
    require_same_lanes(fr.expect, run(m, fr, Pace{0.7, 0.7, 32}), fr.geo);
  });
}
