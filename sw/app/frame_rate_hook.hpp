// SPDX-License-Identifier: MIT
// The board behind a host command: `detect --board FILE` runs every frame's configuration (the
// DSP's per-frame schedule, sm::FrameConfig) on that board's cycle models and reports the
// simulated frame rate of each frame. The SystemC part of the build installs the hook
// (systemc/app/detect_board.cpp); a build without it has none, and says so.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sm/golden/frame_config.hpp"

namespace sm::cli {

/// \brief What the board must match: the machine detect runs.
struct BoardMachine {
  int cameras = 0, width = 0, height = 0, disparities = 0, window = 0;
};

struct FrameRateHook {
  /// Reads the board and checks it against the machine; throws std::invalid_argument naming the
  /// field (before any frame is computed).
  std::function<void(const std::string& board_file, const BoardMachine& m)> check;
  /// Runs the frames' configurations on the board, one frame each, in order: the JSON of
  /// docs/postprocessing.md "Simulated frame rate" (board, per-frame fps, mean fps, bit-exact).
  std::function<nlohmann::json(const std::string& board_file, const BoardMachine& m,
                               const std::vector<FrameConfig>& frames)>
      run;
};

inline FrameRateHook& frame_rate_hook() {
  static FrameRateHook hook;
  return hook;
}

}  // namespace sm::cli
