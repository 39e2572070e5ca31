// SPDX-License-Identifier: MIT
// Simulation speed of the board (simulated cycles per wall-clock second):
//   1. the default board (configs/default.yaml), cycle models, SystemC engine and plain loop;
//   2. the matching chain SAD -> SSAD -> min-finder at 40 x 24, 16 disparities, 8 lanes, 6 cameras
//      (the size of the Verilated models): plain Verilator (the three units of sm_match_bench_p8
//      wired in a C++ loop), the same RTL in the board's SystemC wrappers, and the cycle models;
//   3. the scaled board with 1, 4 and 8 matching chains on the plain loop.
// SystemC elaborates once per process, so every SystemC figure is measured in a forked child.
#include <algorithm>
#include <array>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "sm/board/board.hpp"
#include "sm/board/sc_engine.hpp"
#include "sm/golden/beats.hpp"
#include "sm/golden/bit_pack.hpp"

#ifdef SM_BOARD_HAVE_MATCH_RTL
#include "Vsm_match_bench_p8.h"
#include "sm/board/rtl_units.hpp"
#include "verilated.h"
#endif

using namespace sm::board;

namespace {

/// What a forked run sends back.
struct Run {
  double cycles_per_s = -1;  ///< -1: the run failed
  std::uint64_t cycles = 0;
  bool bit_exact = false;
};

/// Runs f in a child process (SystemC elaborates once per process) and returns its Run.
Run forked(const std::function<Run()>& f) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    Run v;
    try {
      v = f();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
    }
    std::fflush(stdout);
    if (write(fd[1], &v, sizeof v) != sizeof v) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  Run v;
  if (read(fd[0], &v, sizeof v) != sizeof v) v = {};
  close(fd[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  return v;
}

Run run_of(const Report& r) { return {r.cycles_per_s, r.cycles, r.bit_exact}; }

std::unique_ptr<BoardSim> make(const Board& b) {
  return std::make_unique<BoardSim>(b, make_frame_data(b, builtin_input(b)));
}

[[maybe_unused]] std::string chain_board(const std::string& impl, int frames) {
  return "name: chain\nboard: {clock_mhz: 100, frames: " + std::to_string(frames) +
         "}\ncameras: {count: 6, width: 40, height: 24, pixel_clock_mhz: 100}\n"
         "pipeline: {disparities: 16, window: 13}\n"
         "crossbar:\n  link_width: 512\n  routes:\n"
         "    - {from: dig.out, to: front.in}\n    - {from: front.out, to: gc0.in}\n"
         "    - {from: gc0.out, to: sad0.in}\n    - {from: sad0.out, to: ssad0.in}\n"
         "    - {from: ssad0.out, to: mf0.in}\n    - {from: mf0.out, to: link.in}\n"
         "slots:\n  - {name: dig, module: digitizer}\n  - {name: front, module: front}\n"
         "  - {name: gc0, module: gc, lanes: 8}\n"
         "  - {name: sad0, module: sad, impl: " +
         impl +
         "}\n"
         "  - {name: ssad0, module: ssad, impl: " +
         impl +
         "}\n"
         "  - {name: mf0, module: min_find, impl: " +
         impl +
         "}\n"
         "  - {name: link, module: dsp_link}\n";
}

/// The board file cfg on every engine. Each variant runs in its own forked process, kRepeats
/// times, interleaved so that load changes hit every variant alike; the best run of each is
/// printed (the machine is shared).
void bench_engines(const std::string& cfg) {
  {
    constexpr int kRepeats = 3;
    Board b = load_board(cfg);
    b.frames = std::max(b.frames, 8);
    struct Variant {
      std::string label;
      ScOptions so;
      bool direct = false;
      double best = 0;
    };
    std::vector<Variant> vs;
    vs.push_back({"SystemC, an SC_METHOD per module", {}, false, 0});
    for (const unsigned q : {1u, 16u, 256u}) {
      ScOptions so;
      so.fused = true;
      so.quantum = q;
      vs.push_back({"SystemC fused, quantum " + std::to_string(q), so, false, 0});
    }
    vs.push_back({"plain loop", {}, true, 0});
    std::uint64_t cycles = 0;
    bool exact = true, same_cycles = true;
    for (int rep = 0; rep < kRepeats; ++rep) {
      for (auto& v : vs) {
        const Run r = forked([&] {
          auto sim = make(b);
          return run_of(v.direct ? sim->run_direct() : run_systemc(*sim, v.so));
        });
        exact = exact && r.bit_exact;
        if (cycles == 0) cycles = r.cycles;
        same_cycles = same_cycles && r.cycles == cycles;
        v.best = std::max(v.best, r.cycles_per_s);
      }
    }
    std::printf(
        "  board '%s', %d frames, %llu cycles (%s on every engine), bit-exact %s; best of "
        "%d runs each:\n",
        b.name.c_str(), b.frames, static_cast<unsigned long long>(cycles),
        same_cycles ? "the same" : "NOT the same", exact ? "yes" : "NO", kRepeats);
    for (const auto& v : vs) {
      std::printf("  %-52s %8.2f M cycles/s  (%.2fx the per-module engine, %.2fx the plain loop)\n",
                  ("board '" + b.name + "', " + v.label).c_str(), v.best / 1e6,
                  v.best / vs.front().best, v.best / vs.back().best);
    }
  }
}

/// The scaled board (640 x 480, 3 cameras, 64 disparities, 8 lanes, 200 MHz) with 1, 4 and 8
/// matching chains on the plain loop, 6 frames each, forked and interleaved, best of 3: the
/// simulation speed as the chains grow (the golden set-up is not timed).
void bench_chains() {
  std::ifstream f(std::string(SM_CONFIGS) + "/scaled.yaml");
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<int> chains{1, 4, 8};
  std::vector<double> best(chains.size(), 0);
  std::vector<std::uint64_t> cycles(chains.size(), 0);
  for (int rep = 0; rep < 3; ++rep) {
    for (std::size_t i = 0; i < chains.size(); ++i) {
      const Run r = forked([&] {
        Board b = parse_board(apply_overrides(
            text, {{"matching.chains", std::to_string(chains[i])}, {"board.frames", "6"}}));
        auto sim = make(b);
        return run_of(sim->run_direct());
      });
      best[i] = std::max(best[i], r.cycles_per_s);
      cycles[i] = r.cycles;
    }
  }
  for (std::size_t i = 0; i < chains.size(); ++i) {
    std::printf("  %-52s %8.2f M cycles/s  (%llu cycles; %.2fx the 1-chain board)\n",
                ("board 'scaled', " + std::to_string(chains[i]) + " chains, plain loop").c_str(),
                best[i] / 1e6, static_cast<unsigned long long>(cycles[i]), best[i] / best[0]);
  }
}

#ifdef SM_BOARD_HAVE_MATCH_RTL
/// The GC beats of one frame of the 6-camera, 8-lane chain board, packed as sm_sad reads them
/// (sm::beats::gc_bits; the header on top).
std::vector<std::array<std::uint32_t, 11>> chain_gc_beats(const FrameData& data, int W, int H) {
  constexpr int P = 8, G = 2, N = 6, S = sm::limits::kSampleBits * P * (N - 1);
  static_assert(sm::beats::gc_bits(P, N) <= 11 * 32);
  std::vector<std::array<std::uint32_t, 11>> gcw;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      for (int g = 0; g < G; ++g) {
        std::array<std::uint32_t, 11> w{};
        sm::bits::put_match_hdr(w, S + sm::limits::kSampleBits,
                                {x == 0 && y == 0 && g == 0, g == G - 1 && x == W - 1, g == G - 1});
        sm::bits::put(w, S, sm::limits::kSampleBits, data.base_sample(x, y));
        for (int l = 0; l < P; ++l) {
          for (int c = 1; c < N; ++c) {
            sm::bits::put(w, sm::limits::kSampleBits * (l * (N - 1) + c - 1),
                          sm::limits::kSampleBits, data.sample(c, g * P + l, x, y));
          }
        }
        gcw.push_back(w);
      }
    }
  }
  return gcw;
}

/// The matching chain's RTL (sm_match_bench_p8) wired in a plain C++ loop, no SystemC.
void bench_plain_verilator() {
  {
    const int frames = 200;
    Board b = parse_board(chain_board("model", 1));
    const BoardInput in = builtin_input(b);
    FrameData data(make_config(b, in), make_table_source(b, in), sm::digitize(in.cams));
    data.prepare();
    const int W = 40, H = 24;
    const auto gcw = chain_gc_beats(data, W, H);
    VerilatedContext ctx;
    Vsm_match_bench_p8 m(&ctx, "chain");
    m.ssad_cfg_width_i = W;
    m.ssad_cfg_height_i = H;
    m.ssad_cfg_disp_i = 16;
    m.ssad_cfg_window_i = 13;
    m.mf_cfg_disp_i = 16;
    m.rst_ni = 0;
    for (int i = 0; i < 3; ++i) {
      m.clk_i = 0;
      m.eval();
      m.clk_i = 1;
      m.eval();
    }
    m.rst_ni = 1;
    std::size_t next = 0, total = gcw.size() * frames, outs = 0;
    std::uint64_t cycles = 0;
    const auto t0 = std::chrono::steady_clock::now();
    while (outs < std::size_t(W) * H * frames) {
      m.sad_in_valid_i = next < total;
      if (next < total) {
        const auto& w = gcw[next % gcw.size()];
        for (int i = 0; i < 11; ++i) m.sad_in_data_i[i] = w[static_cast<std::size_t>(i)];
      }
      m.mf_out_ready_i = 1;
      m.clk_i = 0;
      m.eval();
      // registered boundaries: a copy per cycle is a wire
      m.ssad_in_valid_i = m.sad_out_valid_o;
      for (int i = 0; i < 3; ++i) m.ssad_in_data_i[i] = m.sad_out_data_o[i];
      m.sad_out_ready_i = m.ssad_in_ready_o;
      m.mf_in_valid_i = m.ssad_out_valid_o;
      for (int i = 0; i < 5; ++i) m.mf_in_data_i[i] = m.ssad_out_data_o[i];
      m.ssad_out_ready_i = m.mf_in_ready_o;
      m.eval();
      if (m.sad_in_valid_i && m.sad_in_ready_o) ++next;
      if (m.mf_out_valid_o) ++outs;
      m.clk_i = 1;
      m.eval();
      ++cycles;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  %-52s %8.2f M cycles/s  (%llu cycles, %d frames 40x24x16, 8 lanes)\n",
                "match chain RTL, plain Verilator loop", double(cycles) / s / 1e6,
                static_cast<unsigned long long>(cycles), frames);
    m.final();
  }
}

/// The same chain as a SystemC board, with the RTL wrappers and with the cycle models.
void bench_chain_boards() {
  for (const char* impl : {"rtl", "model"}) {
    const std::string text = chain_board(impl, 200);
    forked([&] {
      Board b = parse_board(text);
      auto sim = make(b);
      const Report r = run_systemc(*sim, {});
      std::printf("  %-52s %8.2f M cycles/s  (board of 7 modules, bit-exact %s)\n",
                  (std::string("match chain ") + impl + ", SystemC board").c_str(),
                  r.cycles_per_s / 1e6, r.bit_exact ? "yes" : "no");
      return run_of(r);
    });
  }
}
#endif

/// `--chains N [frames]`: only the scaled board with N chains, once, in this process: its wall
/// and CPU speed (for profiling, e.g. under perf record).
int bench_one(int chains, int frames) {
  std::ifstream f(std::string(SM_CONFIGS) + "/scaled.yaml");
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  Board b = parse_board(apply_overrides(text, {{"matching.chains", std::to_string(chains)},
                                               {"board.frames", std::to_string(frames)}}));
  auto sim = make(b);
  const std::clock_t c0 = std::clock();
  const Report r = sim->run_direct();
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf(
      "  board 'scaled', %d chains, %d frames, %llu cycles, bit-exact %s: %.2f M cycles/s "
      "wall, %.2f M cycles/s CPU\n",
      chains, frames, static_cast<unsigned long long>(r.cycles), r.bit_exact ? "yes" : "NO",
      r.cycles_per_s / 1e6, double(r.cycles) / cpu / 1e6);
  if (std::getenv("SM_BENCH_TABLE") != nullptr) std::printf("%s", r.to_table().c_str());
  return r.bit_exact ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2 && std::string(argv[1]) == "--chains") {
    return bench_one(std::stoi(argv[2]), argc > 3 ? std::stoi(argv[3]) : 6);
  }
  const std::string cfg = argc > 1 ? argv[1] : std::string(SM_CONFIGS) + "/default.yaml";
  install_rtl_units();
  std::printf("bench_board: simulated cycles per wall-clock second (2-core machine, shared)\n");
  bench_engines(cfg);
#ifdef SM_BOARD_HAVE_MATCH_RTL
  bench_plain_verilator();
  bench_chain_boards();
#endif
  bench_chains();
  return 0;
}
