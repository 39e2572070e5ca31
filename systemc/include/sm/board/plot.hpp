// SPDX-License-Identifier: MIT
// The sweep plot (PLplot through sm/sw/plot.hpp): frame rate and its bound against the swept
// parameter, Mpds/s on the right axis, failed points marked.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sm::board {

struct SweepPoint {
  std::string label;          ///< the swept value (or the board name)
  std::optional<double> fps;  ///< none: the point failed
  std::optional<double> mpds;
  std::optional<double> bound_fps;  ///< the lowest bound (docs/board.md "Bounds")
  std::string limit;                ///< its name
};

/// How the x axis of a sweep reads its labels: numbers (log2 when all are powers of two) or
/// names at positions 0, 1, 2 ...
struct SweepAxis {
  std::vector<double> x;
  bool numeric = false, log2 = false;
};
SweepAxis sweep_axis(const std::vector<SweepPoint>& points);

/// The plot (BGR image) titled with the board: measured frame rate (solid), the bound (dashed,
/// drawn after it, the limit named where it changes), Mpds/s on the right axis, failed points as
/// crosses on the x axis, a legend.
cv::Mat sweep_plot(const std::string& board, const std::string& xlabel,
                   const std::vector<SweepPoint>& points);

}  // namespace sm::board
