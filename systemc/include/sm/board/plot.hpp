// SPDX-License-Identifier: MIT
// A small PNG plot (OpenCV drawing) of frame rate and Mpds/s against a swept parameter.
#pragma once

#include <string>
#include <vector>

namespace sm::board {

struct SweepPoint {
  std::string label;  ///< x-axis tick (the swept value or the board name)
  double fps = 0, mpds = 0, ideal_fps = 0;
};

/// Writes a PNG: frame rate (and the ideal bound, dashed) on the left axis, Mpds/s on the right.
void write_sweep_plot(const std::string& path, const std::string& title, const std::string& xlabel,
                      const std::vector<SweepPoint>& points);

}  // namespace sm::board
