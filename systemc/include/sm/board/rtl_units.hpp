// SPDX-License-Identifier: MIT
// Verilated RTL of the matching units (sm_sad, sm_ssad, sm_min_find, each its own top-level model
// V<unit>_p<lanes> of rtl/match/unit.cmake, with the parameters of sm_match_bench_p<lanes>) and of
// the front (sm_front: LoG + compressor of every camera and their join, the sm_front_s3 /
// sm_front_s11 models of rtl/front/unit.cmake) in thin clocked wrappers with the board's In/Out
// ports: per cycle a wrapper drives valid/data from the input FIFO and ready from the output FIFOs,
// settles the model (clk low), transfers on valid && ready, and raises the clock. The wrapper
// builds each input beat's data from FrameData (packed once per beat position: every frame has the
// same input) and checks every output beat's data against it (an std::logic_error names unit,
// position and values on a mismatch); downstream it sends the same index beats as the cycle
// models, so a board can mix both. Matching models exist for 40 x 24 px, 16 disparities at most
// and (cameras, lanes) = (2, 1), (4, 3), (6, 8) (and (3, 16), 40 disparities, when built); the
// front model for 64 x 64 px at most, 2..6 cameras, log_size 3 or 11. Each wrapper counts busy /
// stall / idle cycles as its unit's cycle model does (the SSAD from its sequencer's fire and en;
// docs/board.md) and reports the model's own cycles per frame.
#pragma once

#include <memory>

#include "sm/board/models.hpp"

namespace sm::board {

/// A wrapper for slot s (kind front, sad, ssad or min_find; a matching unit sees `rows` rows from
/// y_offset on, the front the whole frame); throws std::invalid_argument when no model of this
/// build fits the slot's parameters.
std::unique_ptr<Unit> make_rtl_unit(const Board& b, const Slot& s, const FrameData& data, int rows,
                                    int y_offset);

/// One clock cycle of a Verilated model (ports clk_i, eval()) whose other inputs stay as they are:
/// clk low and settle, clk high and settle. For the board's wrappers (rtl_units_*.cpp) and the tests.
template <typename M>
void rtl_edge(M& m) {
  m.clk_i = 0;
  m.eval();
  m.clk_i = 1;
  m.eval();
}

/// The reset of a Verilated model (port rst_ni): `edges` cycles in reset, then one edge to leave it
/// (the units' ready rises at the first edge after reset).
template <typename M>
void rtl_reset(M& m, int edges) {
  m.rst_ni = 0;
  for (int i = 0; i < edges; ++i) rtl_edge(m);
  m.rst_ni = 1;
  rtl_edge(m);
}

}  // namespace sm::board
