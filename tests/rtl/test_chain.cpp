// SPDX-License-Identifier: MIT
// The whole RTL chain (digitizer -> LoG -> compressor -> geometry compensation -> SAD -> SSAD ->
// min-finder) on the Tsukuba five views, bit-exact with the golden pipeline, frame for frame:
// two back-to-back frames (the views, then the views flipped upside down, which keeps the rig's
// horizontal epipolar geometry), random gaps on every camera and random back-pressure.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <catch2/catch.hpp>

#include "../common/data.hpp"
#include "Vsm_chain_tsukuba.h"
#include "harness.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"

using namespace sm::rtl;
namespace fs = std::filesystem;

namespace {

constexpr int kCams = 5;
constexpr int kRgbBits = 26;

/// One hex word {y16, x16} per line, camera 0: y W + x; camera c: (d H + y) W + x (docs/rtl.md).
std::string write_table(const sm::GcTable& t, int cam, const fs::path& dir) {
  const fs::path f = dir / ("chain_table_cam" + std::to_string(cam) + ".hex");
  std::FILE* fp = std::fopen(f.c_str(), "w");
  REQUIRE(fp != nullptr);
  for (int d = 0; d < t.planes_of(cam); ++d) {
    for (int y = 0; y < t.height(); ++y) {
      const sm::GcEntry* e = t.row(cam, d, y);
      for (int x = 0; x < t.width(); ++x) {
        std::fprintf(fp, "%04x%04x\n", static_cast<unsigned>(static_cast<std::uint16_t>(e[x].y16)),
                     static_cast<unsigned>(static_cast<std::uint16_t>(e[x].x16)));
      }
    }
  }
  std::fclose(fp);
  return f.string();
}

struct RgbBeat {
  bool sof, eol;
  sm::Rgb p;
};

sm::RgbImage flip(const sm::RgbImage& img) {
  sm::RgbImage out(img.width(), img.height());
  for (int y = 0; y < img.height(); ++y) {
    std::copy(img.row(img.height() - 1 - y), img.row(img.height() - 1 - y) + img.width(),
              out.row(y));
  }
  return out;
}

}  // namespace

TEST_CASE("the RTL chain on Tsukuba is bit-exact with the golden pipeline", "[rtl][chain]") {
  const std::string dir = sm::test::shared_data() + "/tsukuba/";
  const char* names[kCams] = {"col3", "col4", "col5", "col2", "col1"};
  std::vector<sm::RgbImage> views;
  for (const char* n : names) {
    const std::string f = dir + "scene1.row3." + n + ".ppm";
    if (!fs::exists(f)) {
      std::cout << "SKIPPED: " << f
                << " not found (the shared data folder is missing: set SM_SHARED_DATA)"
                << std::endl;
      return;
    }
    views.push_back(sm::io::read_rgb(f, n));
  }
  const int w = views[0].width(), h = views[0].height();
  sm::PipelineParams p;
  p.num_cameras = kCams;
  p.width = w;
  p.height = h;
  p.disparities = 16;
  const std::vector<sm::lut::Baseline> base{{1, 0}, {2, 0}, {-1, 0}, {-2, 0}};
  const auto cfg = sm::PipelineConfig::make(p, sm::lut::rectified_table(w, h, base, 16));

  std::vector<std::vector<sm::RgbImage>> frames{views, {}};
  for (const auto& v : views) frames[1].push_back(flip(v));
  std::vector<sm::MinFindOut> expect;
  for (const auto& f : frames) {
    const auto out = sm::run_pipeline(cfg, f);
    expect.insert(expect.end(), out.pixels().begin(), out.pixels().end());
  }

  fs::create_directories(SM_TEST_TMP);
  std::vector<std::string> args{"test_chain"};
  for (int c = 0; c < kCams; ++c) {
    args.push_back("+gc_table_cam" + std::to_string(c) + "=" +
                   write_table(cfg.table, c, SM_TEST_TMP));
  }
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  Verilated::commandArgs(static_cast<int>(argv.size()), argv.data());

  auto m = std::make_unique<Vsm_chain_tsukuba>();
  m->cfg_width_i = static_cast<std::uint32_t>(w);
  m->cfg_height_i = static_cast<std::uint32_t>(h);
  m->cfg_disp_i = 16;
  m->cfg_window_i = static_cast<std::uint32_t>(p.window);
  for (std::size_t i = 0; i < cfg.kernel.coef.size(); ++i) {
    put_bits(m->cfg_coef_i.data(), static_cast<int>(i) * 12, 12,
             static_cast<std::uint64_t>(cfg.kernel.coef[i]) & 0xFFF);
  }
  for (int k = 0; k < 15; ++k) {
    put_bits(
        m->cfg_thr_i.data(), k * 20, 20,
        static_cast<std::uint64_t>(cfg.compress.threshold[static_cast<std::size_t>(k)]) & 0xFFFFF);
  }

  std::vector<Source<RgbBeat>> cams;
  for (int c = 0; c < kCams; ++c) {
    std::deque<RgbBeat> beats;
    for (const auto& f : frames) {
      const auto& img = f[static_cast<std::size_t>(c)];
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x)
          beats.push_back(RgbBeat{x == 0 && y == 0, x == w - 1, img.at(x, y)});
      }
    }
    cams.emplace_back(std::move(beats), Pacer(static_cast<std::uint32_t>(100 + c), 0.9));
  }
  Sink<sm::MinFindOut> sink(Pacer(200, 0.8));
  std::vector<int> markers;  // sof * 2 + eol of every output beat
  reset(*m);
  Watchdog dog(200000);
  std::uint64_t cycles = 0;
  while (sink.got().size() < expect.size()) {
    for (int c = 0; c < kCams; ++c) {
      const bool v = cams[static_cast<std::size_t>(c)].valid();
      m->cam_valid_i = (m->cam_valid_i & ~(1u << c)) | (static_cast<std::uint32_t>(v) << c);
      if (!cams[static_cast<std::size_t>(c)].done()) {
        const RgbBeat& b = cams[static_cast<std::size_t>(c)].data();
        const std::uint64_t word = (std::uint64_t{b.sof} << 25) | (std::uint64_t{b.eol} << 24) |
                                   (std::uint64_t{b.p.r} << 16) | (std::uint64_t{b.p.g} << 8) |
                                   b.p.b;
        put_bits(m->cam_data_i.data(), c * kRgbBits, kRgbBits, word);
      }
    }
    m->mf_ready_i = sink.ready();
    settle(*m);
    std::uint32_t fired = 0;
    for (int c = 0; c < kCams; ++c) {
      if (((m->cam_valid_i >> c) & 1u) && ((m->cam_ready_o >> c) & 1u)) fired |= 1u << c;
    }
    if (m->mf_valid_o && m->mf_ready_i) {
      const std::uint32_t* o = m->mf_data_o.data();
      sm::MinFindOut r;
      r.second = static_cast<std::uint32_t>(get_bits(o, 0, 18));
      r.right = static_cast<std::uint32_t>(get_bits(o, 18, 18));
      r.left = static_cast<std::uint32_t>(get_bits(o, 36, 18));
      r.best = static_cast<std::uint32_t>(get_bits(o, 54, 18));
      r.disp = static_cast<std::uint16_t>(get_bits(o, 72, 8));
      markers.push_back(static_cast<int>(get_bits(o, 81, 1) * 2 + get_bits(o, 80, 1)));
      sink.take(r);
      dog.kick();
    }
    rise(*m);
    for (int c = 0; c < kCams; ++c) cams[static_cast<std::size_t>(c)].taken((fired >> c) & 1u);
    if (fired) dog.kick();
    dog.tick("sm_chain: no camera beat taken and no min-finder beat out");
    ++cycles;
  }
  std::cout << "sm_chain Tsukuba: 2 frames " << w << "x" << h << " x 16 disparities, 5 cameras, "
            << cycles << " cycles" << std::endl;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  require_same<sm::MinFindOut>(
      expect, sink.got(),
      [&](std::size_t i) {
        return "frame " + std::to_string(i / n) + " (" +
               std::to_string(i % n % static_cast<std::size_t>(w)) + ", " +
               std::to_string(i % n / static_cast<std::size_t>(w)) + ")";
      },
      [](const sm::MinFindOut& v) {
        return "d " + std::to_string(v.disp) + " C1 " + std::to_string(v.best) + " L " +
               std::to_string(v.left) + " R " + std::to_string(v.right) + " C2 " +
               std::to_string(v.second);
      });
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const std::size_t px = i % n;
    const int want = (px == 0 ? 2 : 0) +
                     (px % static_cast<std::size_t>(w) == static_cast<std::size_t>(w - 1) ? 1 : 0);
    INFO("output beat " << i);
    REQUIRE(markers[i] == want);
  }
}
