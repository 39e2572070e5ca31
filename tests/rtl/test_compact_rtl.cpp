// SPDX-License-Identifier: MIT
// sm_gc_compact (the per-camera coordinate generator of sm_gc's compact mode, camera >= 1, 4
// lanes): every entry it delivers equals sm::compact::expand bit for bit, for random compact
// tables within the documented node ranges (extremes included, sub-pixel positions, points far
// outside the image that hit the clamp), every grid shift 2..6 and segment shifts 0..8, odd
// sizes, cells issued in random order one per cycle, the node memory loaded by $readmemh from
// sm::lut_io::compact_hex and through the write port; and the latency of 6 cycles.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "Vsm_gc_compact.h"
#include "harness.hpp"
#include "sm/golden/compact.hpp"
#include "sm/sw/lut_io.hpp"
#include "verilated.h"

using namespace sm::rtl;

namespace {

// Model parameters (rtl/compact/unit.cmake) and the header's latency.
constexpr int kLanes = 4;
constexpr int kNodes = 1024;
constexpr int kLatency = 6;

struct Cfg {
  int w, h, d, g, t;
};

std::int32_t rnd(std::mt19937& gen, std::int64_t lo, std::int64_t hi) {
  return static_cast<std::int32_t>(std::uniform_int_distribution<std::int64_t>(lo, hi)(gen));
}

/// Random nodes of camera 1: near the image (sub-pixel, some beyond the 256 px margin), mixed, or
/// at the extremes of the node ranges.
sm::compact::CompactTable random_table(const Cfg& c, std::mt19937& gen) {
  using namespace sm::compact;
  CompactTable t(c.w, c.h, 2, c.d, c.g, c.t);
  const int mode = rnd(gen, 0, 2);  // 0: near the image, 1: mixed, 2: extremes
  for (int s = 0; s < t.segments_of(1); ++s) {
    for (int j = 0; j < t.grid_h(); ++j) {
      for (int i = 0; i < t.grid_w(); ++i) {
        Node& n = t.node(1, s, i, j);
        const bool extreme = mode == 2 || (mode == 1 && rnd(gen, 0, 3) == 0);
        if (extreme) {
          n.x = rnd(gen, 0, 1) ? kPosLimit : -kPosLimit;
          if (rnd(gen, 0, 1)) n.x = rnd(gen, -kPosLimit, kPosLimit);
          n.y = rnd(gen, -kPosLimit, kPosLimit);
          n.sx = rnd(gen, 0, 1) ? kStepLimit : -kStepLimit;
          n.sy = rnd(gen, -kStepLimit, kStepLimit);
        } else {
          const std::int64_t f = std::int64_t{1} << kFracBits;
          n.x = rnd(gen, -270 * f, (c.w + 270) * f);
          n.y = rnd(gen, -270 * f, (c.h + 270) * f);
          n.sx = rnd(gen, -3 * f, 3 * f);
          n.sy = rnd(gen, -f, f);
        }
      }
    }
  }
  return t;
}

struct Slot {
  int x, y, s, jk;  // pixel, segment, plane of lane 0 within the segment
};

/// Drives one cell per cycle in random order and compares every lane whose plane exists.
void check_all(Vsm_gc_compact& m, const sm::compact::CompactTable& t, std::mt19937& gen) {
  const sm::GcTable full = sm::compact::expand(t);
  const int g = t.grid_shift(), seg = 1 << t.segment_shift(), d_count = t.disparities();
  const int gw = t.grid_w(), gh = t.grid_h();
  std::vector<Slot> slots;
  for (int y = 0; y < t.height(); ++y) {
    for (int x = 0; x < t.width(); ++x) {
      for (int s = 0; s < t.segments_of(1); ++s) {
        for (int jk = 0; jk < seg && s * seg + jk < d_count; jk += kLanes) {
          slots.push_back(Slot{x, y, s, jk});
        }
      }
    }
  }
  std::shuffle(slots.begin(), slots.end(), gen);
  m.cfg_grid_shift_i = static_cast<std::uint8_t>(g);
  m.gw_i = static_cast<std::uint16_t>(gw);
  m.xhi_i = static_cast<std::uint16_t>(std::min(32767, 16 * (t.width() - 1) + 4096));
  m.yhi_i = static_cast<std::uint16_t>(std::min(32767, 16 * (t.height() - 1) + 4096));
  std::uint64_t compared = 0, mismatches = 0;
  std::string first;
  for (std::size_t n = 0; n < slots.size() + kLatency; ++n) {
    if (n < slots.size()) {
      const Slot& sl = slots[n];
      m.node_i = static_cast<std::uint16_t>(((sl.s * gh + (sl.y >> g)) * gw) + (sl.x >> g));
      m.u_i = static_cast<std::uint8_t>(sl.x & ((1 << g) - 1));
      m.v_i = static_cast<std::uint8_t>(sl.y & ((1 << g) - 1));
      m.jk_i = static_cast<std::uint8_t>(sl.jk);
    }
    settle(m);
    if (n >= static_cast<std::size_t>(kLatency)) {
      const Slot& sl = slots[n - kLatency];
      for (int l = 0; l < kLanes; ++l) {
        const int k = sl.s * seg + sl.jk + l;
        if (sl.jk + l >= seg || k >= d_count) continue;
        const std::uint32_t word = static_cast<std::uint32_t>(get_bits(m.ent_o.data(), 32 * l, 32));
        const sm::GcEntry e = full.at(1, k, sl.x, sl.y);
        const std::uint32_t expect =
            static_cast<std::uint16_t>(e.x16) |
            (static_cast<std::uint32_t>(static_cast<std::uint16_t>(e.y16)) << 16);
        ++compared;
        if (word != expect && mismatches++ == 0) {
          char buf[160];
          std::snprintf(buf, sizeof buf,
                        "(x %d, y %d, k %d): expected x16 %d y16 %d, got x16 %d y16 %d", sl.x, sl.y,
                        k, e.x16, e.y16, static_cast<std::int16_t>(word & 0xFFFFu),
                        static_cast<std::int16_t>(word >> 16));
          first = buf;
        }
      }
    }
    rise(m);
  }
  INFO("first mismatch " << first);
  CHECK(compared == static_cast<std::uint64_t>(t.width()) * t.height() * d_count);
  CHECK(mismatches == 0);
}

std::string write_hex(const sm::compact::CompactTable& t) {
  static int serial = 0;
  const std::filesystem::path dir = SM_TEST_TMP;
  std::filesystem::create_directories(dir);
  const std::string path = (dir / ("compact_gen_" + std::to_string(::getpid()) + "_" +
                                   std::to_string(serial++) + "_cam1_compact.hex"))
                               .string();
  std::ofstream(path) << sm::lut_io::compact_hex(t, 1);
  return path;
}

}  // namespace

TEST_CASE("sm_gc_compact delivers the entries of sm::compact::expand", "[rtl][compact]") {
  const Cfg c = GENERATE(Cfg{13, 9, 5, 2, 1}, Cfg{13, 9, 9, 3, 8}, Cfg{20, 11, 7, 2, 0},
                         Cfg{20, 11, 1, 6, 0}, Cfg{17, 10, 9, 4, 2}, Cfg{5, 3, 4, 5, 3},
                         Cfg{20, 11, 8, 3, 3}, Cfg{1, 1, 3, 2, 1}, Cfg{32, 16, 16, 2, 2},
                         Cfg{64, 40, 256, 6, 8}, Cfg{31, 7, 33, 4, 5}, Cfg{2, 2, 12, 2, 0});
  INFO("W " << c.w << " H " << c.h << " D " << c.d << " g " << c.g << " t " << c.t);
  std::mt19937 gen(Catch::rngSeed() * 7919u + c.w * 131u + c.d * 17u + c.g * 5u + c.t);
  const sm::compact::CompactTable table = random_table(c, gen);
  REQUIRE(table.nodes_of(1) <= static_cast<std::size_t>(kNodes));
  const std::string hex = write_hex(table);
  const std::string arg = "+gc_compact_cam1=" + hex;
  const char* argv[] = {"test_compact_rtl", arg.c_str()};
  Verilated::commandArgs(2, argv);
  auto m = std::make_unique<Vsm_gc_compact>();
  m->wr_en_i = 0;
  m->clk_i = 0;
  m->eval();  // the $readmemh initial block runs
  std::filesystem::remove(hex);
  check_all(*m, table, gen);
}

TEST_CASE("sm_gc_compact: node memory loaded through the write port", "[rtl][compact]") {
  const Cfg c{23, 13, 11, 3, 2};
  std::mt19937 gen(Catch::rngSeed() + 4242u);
  const sm::compact::CompactTable table = random_table(c, gen);
  const char* argv[] = {"test_compact_rtl"};
  Verilated::commandArgs(1, argv);
  auto m = std::make_unique<Vsm_gc_compact>();
  // The words of compact_hex, in address order ((s Gh + j) Gw + i) * 4 + word.
  std::istringstream text(sm::lut_io::compact_hex(table, 1));
  std::string line;
  std::uint32_t addr = 0;
  while (std::getline(text, line)) {
    m->wr_en_i = 1;
    m->wr_addr_i = static_cast<std::uint16_t>(addr++);
    m->wr_data_i = static_cast<std::uint32_t>(std::stoul(line, nullptr, 16));
    settle(*m);
    rise(*m);
  }
  m->wr_en_i = 0;
  REQUIRE(addr == 4 * table.nodes_of(1));
  check_all(*m, table, gen);
}
