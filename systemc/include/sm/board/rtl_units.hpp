// SPDX-License-Identifier: MIT
// Verilated RTL of the matching units (sm_sad, sm_ssad, sm_min_find, through the sm_match_bench
// models of rtl/match/unit.cmake) in a thin clocked wrapper with the board's In/Out ports: per
// cycle it drives valid/data from the input FIFO and ready from the output FIFOs, settles the
// model (clk low), transfers on valid && ready, and raises the clock. The wrapper builds each input
// beat's data from FrameData and checks every output beat's data against it (an std::logic_error
// names unit, position and values on a mismatch); downstream it sends the same index beats as the
// cycle models, so a board can mix both. Models exist for 40 x 24 px, 16 disparities at most and
// (cameras, lanes) = (2, 1), (4, 3), (6, 8).
#pragma once

#include <memory>

#include "sm/board/models.hpp"

namespace sm::board {

/// A wrapper for slot s (kind sad, ssad or min_find) seeing `rows` rows from y_offset on;
/// throws std::invalid_argument when no model fits the slot's parameters.
std::unique_ptr<Unit> make_rtl_unit(const Board& b, const Slot& s, const FrameData& data, int rows,
                                    int y_offset);

}  // namespace sm::board
