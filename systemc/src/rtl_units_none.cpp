// SPDX-License-Identifier: MIT
// Built when the matching units' Verilated models are not part of the build (SM_RTL_UNITS without
// "match"): boards with impl: rtl are rejected with a clear message by BoardSim.
#include "sm/board/board.hpp"

namespace sm::board {
/// No RTL wrappers in this build.
bool install_rtl_units() { return false; }
}  // namespace sm::board
