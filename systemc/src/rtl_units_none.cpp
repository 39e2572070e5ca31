// SPDX-License-Identifier: MIT
// Built when neither the matching units' nor the front's Verilated models are part of the build
// (SM_RTL_UNITS without "match" and "front"): boards with impl: rtl are rejected with a clear
// message by BoardSim.
#include "sm/board/board.hpp"

namespace sm::board {
/// No RTL wrappers in this build.
bool install_rtl_units() { return false; }
}  // namespace sm::board
