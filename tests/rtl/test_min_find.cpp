// SPDX-License-Identifier: MIT
// sm_min_find against golden sm::min_find: random SSAD vectors with many ties (values from a
// small range) and wide ranges, 1, 3, 8 and 16 lanes, disparity counts 1 .. 40 (that
// are and are not multiples of the lanes) changing from frame to frame, ignored lanes carrying
// garbage that would win if it were not ignored, random gaps and back-pressure, a reset in
// mid-frame, and the cycles-per-frame formula without stalls.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "match_beats.hpp"

using namespace sm::rtl;
using namespace sm::rtl::match;

namespace {

struct Frames {
  std::vector<int> disp;
  std::vector<Geo> geo;
  std::vector<Bits> in;
  std::vector<MfBeat> expect;
  std::vector<std::size_t> beats;
};

void add_frame(Frames& fr, const Geo& g, std::uint32_t range, std::mt19937& gen) {
  std::uniform_int_distribution<std::uint32_t> val(0, range);
  std::uniform_int_distribution<std::uint32_t> junk(0, sm::limits::kSsadNone);
  std::uniform_int_distribution<int> pick(0, 3);
  const int planes = g.groups() * g.p;
  std::vector<std::vector<std::uint32_t>> v(g.pixels());
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    for (int d = 0; d < planes; ++d) {
      if (d < g.d) {
        v[i].push_back(val(gen));
      } else {  // ignored lane: 0, 1, NONE or anything
        const int k = pick(gen);
        v[i].push_back(k == 0 ? 0u : k == 1 ? 1u : k == 2 ? sm::limits::kSsadNone : junk(gen));
      }
    }
    MfBeat e;
    e.sof = i == 0;
    e.eol = i % static_cast<std::size_t>(g.w) == static_cast<std::size_t>(g.w - 1);
    e.o = sm::min_find(v[i].data(), g.d);
    fr.expect.push_back(e);
  }
  const auto in = lane_frame(g, [&](int x, int y, int d) {
    return v[static_cast<std::size_t>(y * g.w + x)][static_cast<std::size_t>(d)];
  });
  for (const LaneBeat& b : in) fr.in.push_back(pack_lanes(b, sm::limits::kSsadBits));
  fr.disp.push_back(g.d);
  fr.geo.push_back(g);
  fr.beats.push_back(g.beats());
}

template <typename M>
std::vector<MfBeat> run(M& m, const Frames& fr, const Pace& pace, Trace* trace = nullptr) {
  MfIo<M> io;
  io.disp = fr.disp;
  const Trace t = drive(m, io, fr.in, frame_index(fr.beats), fr.expect.size(), pace);
  std::vector<MfBeat> got;
  for (const Bits& b : t.got) got.push_back(unpack_mf(b));
  if (trace) *trace = t;
  return got;
}

std::vector<Geo> geos(int p) {
  return {{7, 5, 1, p},
          {5, 4, 2, p},
          {6, 5, 3, p},
          {7, 3, 5, p},
          {4, 6, disp_for(p, 8, 17), p},
          {9, 5, disp_for(p, 13, 33), p},
          {5, 7, disp_for(p, 16, 40), p},
          {1, 1, disp_for(p, 4, 16), p}};
}

}  // namespace

TEST_CASE("sm_min_find equals golden sm::min_find under random gaps and back-pressure",
          "[rtl][min_find]") {
  const int lanes = GENERATE(SM_MATCH_LANES);
  const std::uint32_t range = GENERATE(2u, 5u, 1000u, 202800u);  // few values: many ties
  const auto pace = GENERATE(Pace{1.0, 1.0, 101}, Pace{0.5, 0.5, 102}, Pace{0.9, 0.2, 103});
  with_model(lanes, [&](auto& m) {
    INFO("lanes " << lanes << " range 0.." << range << " p_in " << pace.p_in << " p_out "
                  << pace.p_out);
    auto gen = sm::test::rng(static_cast<std::uint32_t>(1000 + lanes + range + pace.salt));
    Frames fr;
    for (const Geo& g : geos(lanes)) add_frame(fr, g, range, gen);
    require_same_mf(fr.expect, run(m, fr, pace), fr.geo);
  });
}

TEST_CASE("sm_min_find sustains one beat per cycle: B = W H G cycles per frame",
          "[rtl][min_find]") {
  const int lanes = GENERATE(SM_MATCH_LANES);
  with_model(lanes, [&](auto& m) {
    auto gen = sm::test::rng(static_cast<std::uint32_t>(1100 + lanes));
    Frames fr;
    for (const Geo& g : geos(lanes)) add_frame(fr, g, 7, gen);
    Trace t;
    const auto got = run(m, fr, Pace{1.0, 1.0, 111}, &t);
    require_same_mf(fr.expect, got, fr.geo);
    std::size_t first_in = 0, first_out = 0;
    for (std::size_t f = 0; f < fr.geo.size(); ++f) {
      const std::size_t last_out = first_out + fr.geo[f].pixels() - 1;
      INFO("frame " << f << " " << fr.geo[f].str());
      // Last output edge - first input edge = B + 1; the next frame starts B edges later.
      CHECK(t.out_edge[last_out] - t.in_edge[first_in] == fr.beats[f] + 1);
      if (f + 1 < fr.geo.size()) {
        CHECK(t.in_edge[first_in + fr.beats[f]] - t.in_edge[first_in] == fr.beats[f]);
      }
      first_in += fr.beats[f];
      first_out = last_out + 1;
    }
  });
}

TEST_CASE("sm_min_find after a reset in mid-frame is again bit-exact", "[rtl][min_find]") {
  const int lanes = GENERATE(SM_MATCH_LANES);
  with_model(lanes, [&](auto& m) {
    auto gen = sm::test::rng(static_cast<std::uint32_t>(1200 + lanes));
    Frames first;
    add_frame(first, {9, 5, disp_for(lanes, 13, 40), lanes}, 5, gen);
    MfIo<M_of<decltype(m)>> io;
    io.disp = first.disp;
    // Stop inside a pixel (not on a group boundary where possible), back-pressure holding beats.
    drive(m, io, first.in, frame_index(first.beats), first.expect.size(), Pace{0.8, 0.3, 121},
          first.in.size() / 2 + 1, 3);
    reset(m);
    CHECK(m.mf_in_ready_o == 0);
    CHECK(m.mf_out_valid_o == 0);
    Frames fr;
    add_frame(fr, {5, 3, 16, lanes}, 3, gen);
    add_frame(fr, {9, 5, disp_for(lanes, 13, 33), lanes}, 1000, gen);
    require_same_mf(fr.expect, run(m, fr, Pace{0.7, 0.7, 122}), fr.geo);
  });
}
