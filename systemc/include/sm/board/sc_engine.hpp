// SPDX-License-Identifier: MIT
// The SystemC engine of the board: an sc_clock, one SC_METHOD per module (sensitive to the rising
// edge, calling the module's tick), and one primitive channel whose update phase commits every
// FIFO at the edge: the registered handshakes of CONVENTIONS.md section 8 in a single delta cycle
// per clock. SystemC elaborates once per process: call run_systemc at most once (the sweep forks).
#pragma once

#include <string>

#include "sm/board/board.hpp"

namespace sm::board {

struct ScOptions {
  std::string trace;     ///< waveform file (.vcd; .fst is converted with vcd2fst when present)
  bool progress = false; ///< progress bar on stderr
  /// false: one SC_METHOD per module (the reference); true: one SC_METHOD ticking all modules
  /// (same cycles, fewer scheduler activations).
  bool fused = false;
};

/// Runs the board under the SystemC kernel until every frame is received; rethrows a module's
/// exception (overflow, watchdog) after stopping the kernel. Returns the report.
Report run_systemc(BoardSim& sim, const ScOptions& opt);

/// A note on how --trace was honoured (empty if no trace).
std::string trace_note();

}  // namespace sm::board
