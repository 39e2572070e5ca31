// SPDX-License-Identifier: MIT
// Waveforms of a board run as an FST file (GTKWave / Surfer), written with GTKWave's fstapi (the
// copy Debian's verilator package ships). Sampled after every clock edge by any engine, so the
// file holds every cycle whatever the engine or the SystemC quantum. Signals (docs/board.md
// "Waveforms"): per FIFO its level and one-cycle push / pop strobes, per module its state
// (0 idle, 1 busy, 2 stalled), and the frames received by the DSP link. Time: one board clock
// period per cycle, in ps (rounded to a whole ps).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sm::board {

class BoardSim;

class WaveTrace {
 public:
  /// Opens `path` (std::runtime_error naming it if it cannot be created); the destructor
  /// flushes and closes it.
  WaveTrace(const std::string& path, const BoardSim& sim);
  ~WaveTrace();
  WaveTrace(const WaveTrace&) = delete;
  WaveTrace& operator=(const WaveTrace&) = delete;
  /// Records cycle `cycle`: call right after the edge that ends it (BoardSim::after_edge).
  void sample(std::uint64_t cycle);
  /// A FIFO or module name as a signal / SystemC object name: every character but [A-Za-z0-9_]
  /// becomes '_' ("gc0.out->sad0.in" -> "gc0_out__sad0_in").
  static std::string signal_name(std::string s);

 private:
  struct Sig {
    std::uint32_t handle = 0;
    int width = 1;
    std::uint64_t last = ~0ull;
  };
  void emit(Sig& s, std::uint64_t v);
  const BoardSim& sim_;
  void* ctx_ = nullptr;
  std::uint64_t period_ps_ = 1;
  std::vector<Sig> sig_;
  std::vector<std::uint64_t> pushes_, pops_;
  std::vector<unsigned> levels_;
  std::string bits_;
};

}  // namespace sm::board
