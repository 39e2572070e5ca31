// SPDX-License-Identifier: MIT
// The three matching units chained, SAD -> SSAD -> min-finder (wired in C++ between the registered
// boundaries of one bench model), against the fused golden match stage sm::match on random code
// images and random geometry-compensation tables (the GC samples come from golden sm::gc_remap):
// 2, 4, 6 and 3 cameras with 1, 3, 8 and 16 lanes, windows 1, 3 and 13, random gaps and
// back-pressure, two frames back to back.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "match_beats.hpp"

using namespace sm::rtl;
using namespace sm::rtl::match;

namespace {

struct Case {
  int w, h, d, window;
};

/// A random rig: mostly shifted rows with sub-pixel jitter (a rectified rig), some entries
/// anywhere inside the margin.
sm::GcTable random_table(int w, int h, int cams, int disp, std::mt19937& gen) {
  sm::GcTable t(w, h, cams, disp);
  std::uniform_int_distribution<int> jitter(-24, 24);
  std::uniform_int_distribution<int> xs(-16 * 256, 16 * (w - 1 + 256));
  std::uniform_int_distribution<int> ys(-16 * 256, 16 * (h - 1 + 256));
  std::bernoulli_distribution wild(0.1);
  for (int c = 0; c < cams; ++c) {
    for (int d = 0; d < t.planes_of(c); ++d) {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          sm::GcEntry& e = t.at(c, d, x, y);
          if (wild(gen)) {
            e = {static_cast<std::int16_t>(xs(gen)), static_cast<std::int16_t>(ys(gen))};
          } else {
            e = {static_cast<std::int16_t>(16 * (x - c * d) + jitter(gen)),
                 static_cast<std::int16_t>(16 * y + (c % 2 ? jitter(gen) : 0))};
          }
        }
      }
    }
  }
  t.validate();
  return t;
}

struct Frame {
  std::vector<Bits> in;  // GC beats
  std::vector<MfBeat> expect;
};

Frame make_frame(const Case& k, int lanes, int cams, std::mt19937& gen) {
  sm::PipelineParams p;
  p.num_cameras = cams;
  p.width = k.w;
  p.height = k.h;
  p.disparities = k.d;
  p.window = k.window;
  const auto config = sm::PipelineConfig::make(p, random_table(k.w, k.h, cams, k.d, gen));
  std::vector<sm::GreyImage> codes;
  for (int c = 0; c < cams; ++c)
    codes.push_back(sm::test::random_image<std::uint8_t>(k.w, k.h, 0, 15, gen));
  const auto golden = sm::match(config, codes);
  const sm::GreyImage base = sm::gc_remap(codes[0], config.table, 0, 0);
  std::vector<std::vector<sm::GreyImage>> samp(static_cast<std::size_t>(cams));
  for (int c = 1; c < cams; ++c) {
    for (int d = 0; d < k.d; ++d)
      samp[static_cast<std::size_t>(c)].push_back(
          sm::gc_remap(codes[static_cast<std::size_t>(c)], config.table, c, d));
  }
  Frame f;
  const Geo g{k.w, k.h, k.d, lanes};
  for (int y = 0; y < k.h; ++y) {
    for (int x = 0; x < k.w; ++x) {
      for (int grp = 0; grp < g.groups(); ++grp) {
        LaneBeat m;
        mark(m, g, x, y, grp);
        std::vector<int> s;
        for (int l = 0; l < lanes; ++l) {
          const int d = grp * lanes + l;
          for (int c = 1; c < cams; ++c) {  // the GC sends zeros on lanes d >= D
            s.push_back(
                d < k.d ? samp[static_cast<std::size_t>(c)][static_cast<std::size_t>(d)].at(x, y)
                        : 0);
          }
        }
        f.in.push_back(pack_gc(m, base.at(x, y), s, lanes, cams));
      }
      MfBeat e;
      e.sof = x == 0 && y == 0;
      e.eol = x == k.w - 1;
      e.o = golden.at(x, y);
      f.expect.push_back(e);
    }
  }
  return f;
}

/// Runs GC beats through SAD -> SSAD -> min-finder; returns the min-finder beats.
template <typename M>
std::vector<MfBeat> run_chain(M& m, const Case& k, const std::vector<Bits>& in, std::size_t n_out,
                              const Pace& pace) {
  constexpr int kLanes = Bench<M>::kLanes, kCams = Bench<M>::kCams;
  Source<Bits> src(std::deque<Bits>(in.begin(), in.end()), Pacer(pace.salt, pace.p_in));
  Sink<Bits> sink(Pacer(pace.salt + 5, pace.p_out));
  Watchdog dog(20000);
  std::vector<MfBeat> got;
  m.ssad_cfg_width_i = static_cast<std::uint8_t>(k.w);
  m.ssad_cfg_height_i = static_cast<std::uint8_t>(k.h);
  m.ssad_cfg_disp_i = static_cast<std::uint8_t>(k.d);
  m.ssad_cfg_window_i = static_cast<std::uint8_t>(k.window);
  m.mf_cfg_disp_i = static_cast<std::uint8_t>(k.d);
  while (got.size() < n_out) {
    const bool valid = src.valid();
    m.sad_in_valid_i = valid;
    store(m.sad_in_data_i, valid ? src.data() : Bits(beats::gc_bits(kLanes, kCams)));
    const bool ready = sink.ready();
    m.mf_out_ready_i = ready;
    settle(m);
    // The wires between the units: every valid_o/data_o/ready_o is a register output.
    m.ssad_in_valid_i = m.sad_out_valid_o;
    m.ssad_in_data_i = m.sad_out_data_o;
    m.sad_out_ready_i = m.ssad_in_ready_o;
    m.mf_in_valid_i = m.ssad_out_valid_o;
    m.mf_in_data_i = m.ssad_out_data_o;
    m.ssad_out_ready_i = m.mf_in_ready_o;
    settle(m);
    const bool in_fire = valid && m.sad_in_ready_o;
    const bool out_fire = m.mf_out_valid_o && ready;
    if (out_fire) got.push_back(unpack_mf(load(m.mf_out_data_o, kMfBits)));
    rise(m);
    src.taken(in_fire);
    if (in_fire || out_fire) dog.kick();
    dog.tick("matching chain stalled");
  }
  return got;
}

}  // namespace

TEST_CASE("SAD -> SSAD -> min-finder equals golden sm::match on random codes and tables",
          "[rtl][match]") {
  const int lanes = GENERATE(SM_MATCH_LANES);
  const int window = GENERATE(1, 3, 13);
  const auto k = GENERATE_COPY(Case{17, 9, 5, window}, Case{6, 11, disp_for(lanes, 16, 40), window},
                               Case{5, 3, disp_for(lanes, 13, 17), window});
  with_model(lanes, [&](auto& m) {
    using M = M_of<decltype(m)>;
    INFO("lanes " << lanes << " cameras " << Bench<M>::kCams << " " << k.w << "x" << k.h << " D "
                  << k.d << " window " << k.window);
    auto gen = sm::test::rng(static_cast<std::uint32_t>(1300 + lanes + 10 * window + k.d));
    const Frame a = make_frame(k, lanes, Bench<M>::kCams, gen);
    const Frame b = make_frame(k, lanes, Bench<M>::kCams, gen);
    std::vector<Bits> in = a.in;
    in.insert(in.end(), b.in.begin(), b.in.end());
    std::vector<MfBeat> expect = a.expect;
    expect.insert(expect.end(), b.expect.begin(), b.expect.end());
    const Geo g{k.w, k.h, k.d, lanes};
    const auto got = run_chain(m, k, in, expect.size(), Pace{0.7, 0.6, 131});
    require_same_mf(expect, got, {g, g});
  });
}
