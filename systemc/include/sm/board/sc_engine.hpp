// SPDX-License-Identifier: MIT
// The SystemC engine of the board. Reference form: one SC_METHOD per module (sensitive to the
// rising edge, calling the module's tick) and one primitive channel whose update phase commits
// every FIFO at the edge: registered handshakes (pushed at t, visible at t + 1) in a single delta
// cycle per clock (the edge is a timed event, not an sc_clock: no falling edge to schedule).
// Fused form: one SC_METHOD ticks all modules and commits, `quantum` cycles per activation.
// SystemC elaborates once per process: call run_systemc at most once (the sweep forks).
#pragma once

#include <string>

#include "sm/board/board.hpp"

namespace sm::board {

/// Largest --quantum (cycles per activation of the fused engine).
constexpr unsigned kMaxQuantum = 1u << 20;

struct ScOptions {
  std::string trace;      ///< FST waveform file (sm/board/wave.hpp); empty: none
  bool progress = false;  ///< progress bar on stderr
  /// false: one SC_METHOD per module (the reference); true: one SC_METHOD ticking all modules
  /// (same cycles, fewer scheduler activations).
  bool fused = false;
  /// Fused engine only: cycles per activation of its SC_METHOD (temporal decoupling; 1 = a
  /// SystemC edge per cycle). Every cycle is evaluated whatever the quantum.
  unsigned quantum = 1;
};

/// Runs the board under the SystemC kernel until every frame is received; rethrows a module's
/// exception (overflow, watchdog) after stopping the kernel; std::invalid_argument for a bad
/// quantum. Returns the report.
Report run_systemc(BoardSim& sim, const ScOptions& opt);

}  // namespace sm::board
