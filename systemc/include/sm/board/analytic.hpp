// SPDX-License-Identifier: MIT
// The closed-form cycles per frame of a board (docs/board.md "Analytic mode"): the steady-state
// interval between frames that the cycle models give, from the board file alone, without
// simulating.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sm/board/config.hpp"
#include "sm/board/cost.hpp"

namespace sm::board {

/// One term of the analytic frame period: the cycles per frame one part of the board needs.
struct AnalyticTerm {
  std::string name;  ///< camera, front, a chain's gc or ssad slot, merge, link
  std::uint64_t cycles = 0;
  std::string formula;  ///< the formula with the board's numbers
};

/// The analytic frame period of a board, measured as simulate measures it.
struct Analytic {
  /// (end of the last frame - end of the first) / (frames - 1), the frame ends from the frame
  /// recurrence (docs/board.md "Analytic mode"); needs board.frames >= 2
  double cycles_per_frame = 0;
  std::uint64_t largest_term = 0;  ///< the largest term alone (the steady state without gating)
  std::string limit;  ///< the largest term's name, or "frame buffers" when the gating adds to it
  std::vector<AnalyticTerm> terms;
  double fps = 0;   ///< clock / cycles_per_frame
  double mpds = 0;  ///< W x H x D x fps / 10^6
  /// What the recurrence leaves out on this board (empty: none); the figure is then the
  /// largest term where that term is the larger.
  std::vector<std::string> not_modelled;
};

/// The analytic cycles per frame of a validated board with board.frames >= 2.
Analytic analytic_frame(const Board& b);

/// The cycle at which each of `frames` frames ends at the host link, up to a constant offset:
/// the frame recurrence of docs/board.md "Analytic mode".
std::vector<std::uint64_t> analytic_frame_ends(const Board& b, int frames);

/// The cost of board `b` at the analytic frame rate `a` without a run: the resources, on-chip
/// bits, table bytes and table bandwidth of docs/cost.md (the FIFOs from the routes, as the
/// board builds them). The energy needs a run's activity: energy and power are left out (0).
CostReport analytic_cost(const Board& b, const Analytic& a);

}  // namespace sm::board
