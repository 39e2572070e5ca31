// SPDX-License-Identifier: MIT
// sm_gc_compact: every emitted entry equals sm::compact::expand bit for bit, for random compact
// tables (several grid / segment shifts, odd sizes, D 1..9), with random output back-pressure,
// back-to-back frames, a reset in mid-frame, and the documented cycles-per-frame formula.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "Vsm_gc_compact.h"
#include "harness.hpp"
#include "sm/golden/compact.hpp"
#include "verilated.h"

using namespace sm::rtl;

namespace {

struct Cfg {
  int w, h, d, g, t;
};

struct Beat {
  std::uint32_t data = 0;
  bool sof = false, eof = false;
  bool operator==(const Beat& o) const { return data == o.data && sof == o.sof && eof == o.eof; }
};

std::int32_t rnd(std::mt19937& gen, std::int64_t lo, std::int64_t hi) {
  return static_cast<std::int32_t>(std::uniform_int_distribution<std::int64_t>(lo, hi)(gen));
}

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
  // Camera 0: identity-ish (unused by the RTL, expand() validates it).
  for (int j = 0; j < t.grid_h(); ++j)
    for (int i = 0; i < t.grid_w(); ++i) {
      t.node(0, 0, i, j).x = (i << c.g) << kFracBits;
      t.node(0, 0, i, j).y = (j << c.g) << kFracBits;
    }
  return t;
}

void write_hex(const sm::compact::CompactTable& t, const std::string& path) {
  std::ofstream f(path);
  REQUIRE(f);
  char buf[16];
  for (int s = 0; s < t.segments_of(1); ++s)
    for (int j = 0; j < t.grid_h(); ++j)
      for (int i = 0; i < t.grid_w(); ++i) {
        const auto& n = t.node(1, s, i, j);
        for (std::int32_t v : {n.x, n.y, n.sx, n.sy}) {
          std::snprintf(buf, sizeof buf, "%08x\n", static_cast<std::uint32_t>(v));
          f << buf;
        }
      }
}

struct Run {
  std::vector<Beat> got;
  std::uint64_t busy_cycles = 0;
};

// Runs one frame (start pulse, then collects n entries); abort_after > 0 stops after that many
// entries have been received.
Run frame(Vsm_gc_compact& m, const Cfg& c, double p_out, std::uint32_t salt,
          std::size_t abort_after = 0) {
  const std::size_t n = static_cast<std::size_t>(c.w) * c.h * c.d;
  Sink<Beat> sink(Pacer(salt, p_out));
  Watchdog dog(200);
  Run r;
  m.start_i = 1;
  while (sink.got().size() < n) {
    m.ready_i = sink.ready();
    settle(m);
    if (m.busy_o) ++r.busy_cycles;
    const bool fire = m.valid_o && m.ready_i;
    if (fire) sink.take(Beat{m.data_o, m.sof_o != 0, m.eof_o != 0});
    rise(m);
    m.start_i = 0;
    if (fire) dog.kick();
    dog.tick("sm_gc_compact output stalled");
    if (abort_after && sink.got().size() >= abort_after) break;
  }
  // A few idle cycles: nothing more comes out.
  for (int i = 0; i < 25 && !abort_after; ++i) {
    m.ready_i = 1;
    settle(m);
    REQUIRE_FALSE(m.valid_o);
    rise(m);
  }
  r.got = sink.got();
  return r;
}

std::vector<Beat> expected(const sm::compact::CompactTable& t) {
  const sm::GcTable full = sm::compact::expand(t);
  std::vector<Beat> e;
  const std::size_t n = static_cast<std::size_t>(t.width()) * t.height() * t.disparities();
  for (int y = 0; y < t.height(); ++y)
    for (int x = 0; x < t.width(); ++x)
      for (int k = 0; k < t.disparities(); ++k) {
        const sm::GcEntry g = full.at(1, k, x, y);
        Beat b;
        b.data = static_cast<std::uint16_t>(g.x16) |
                 (static_cast<std::uint32_t>(static_cast<std::uint16_t>(g.y16)) << 16);
        b.sof = e.empty();
        b.eof = e.size() + 1 == n;
        e.push_back(b);
      }
  return e;
}

void check(const std::vector<Beat>& e, const std::vector<Beat>& got, const Cfg& c) {
  require_same<Beat>(
      e, got,
      [&](std::size_t i) {
        const std::size_t k = i % c.d, px = i / c.d;
        return "(x " + std::to_string(px % c.w) + ", y " + std::to_string(px / c.w) + ", k " +
               std::to_string(k) + ")";
      },
      [](const Beat& b) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "x16 %d y16 %d sof %d eof %d",
                      static_cast<std::int16_t>(b.data & 0xFFFF),
                      static_cast<std::int16_t>(b.data >> 16), b.sof, b.eof);
        return std::string(buf);
      });
}

}  // namespace

TEST_CASE("sm_gc_compact matches sm::compact::expand", "[rtl][compact]") {
  const Cfg c = GENERATE(Cfg{13, 9, 5, 2, 1}, Cfg{13, 9, 9, 3, 8}, Cfg{20, 11, 7, 2, 0},
                         Cfg{20, 11, 1, 6, 0}, Cfg{17, 10, 9, 4, 2}, Cfg{5, 3, 4, 5, 3},
                         Cfg{20, 11, 8, 3, 3}, Cfg{1, 1, 3, 2, 1}, Cfg{32, 16, 16, 2, 2});
  const double p_out = GENERATE(1.0, 0.4);
  INFO("W " << c.w << " H " << c.h << " D " << c.d << " g " << c.g << " t " << c.t << " p_out "
            << p_out);
  std::mt19937 gen(Catch::rngSeed() * 7919u + c.w * 131u + c.d * 17u + c.g * 5u + c.t +
                   (p_out < 1.0 ? 1000u : 0u));
  const sm::compact::CompactTable table = random_table(c, gen);
  const std::filesystem::path dir = SM_TEST_TMP;
  std::filesystem::create_directories(dir);
  const std::string hex = (dir / "compact_cam1.hex").string();
  write_hex(table, hex);
  const std::string arg = "+gc_compact_cam=" + hex;
  const char* argv[] = {"test_compact_rtl", arg.c_str()};
  Verilated::commandArgs(2, argv);
  Vsm_gc_compact m;
  m.cfg_width_i = c.w;
  m.cfg_height_i = c.h;
  m.cfg_disp_i = c.d;
  m.cfg_grid_shift_i = c.g;
  m.cfg_seg_shift_i = c.t;
  m.start_i = 0;
  m.ready_i = 0;
  m.load_we_i = 0;
  m.load_addr_i = 0;
  m.load_data_i = 0;
  reset(m);
  const std::vector<Beat> e = expected(table);
  const int segs = ((c.d - 1) >> c.t) + 1;

  // Frame 1, then a reset in mid-frame, then two frames back to back.
  Run r1 = frame(m, c, p_out, 11);
  check(e, r1.got, c);
  if (p_out >= 1.0) {
    const std::uint64_t formula = static_cast<std::uint64_t>(c.w) * c.h * (18 * segs + c.d);
    CHECK(r1.busy_cycles == formula);
  }
  frame(m, c, p_out, 12, e.size() / 2 + 1);
  reset(m);
  Run r2 = frame(m, c, p_out, 13);
  check(e, r2.got, c);
  Run r3 = frame(m, c, 1.0 - p_out / 2, 14);
  check(e, r3.got, c);
}
