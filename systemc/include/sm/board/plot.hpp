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
  /// The value on the plot's x axis (the first --set axis); empty: the label
  std::string x;
  /// The other axes' values ("lanes=4 window=7"): one line per distinct text; empty: one line
  std::string series;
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
/// crosses on the x axis, a legend. Points of several series (a grid over more than one axis):
/// one line per series against the x axis, each with its bound dashed in black, drawn after all
/// the lines; more than 8 series (a random sample): markers only.
cv::Mat sweep_plot(const std::string& board, const std::string& xlabel,
                   const std::vector<SweepPoint>& points);

/// The Pareto front of points with several objectives: v[i][k] is objective k of point i,
/// maximise[k] its sense. Point i is on the front unless another point is at least as good in
/// every objective and better in one; a point with a non-finite objective is never on it (and
/// dominates none).
std::vector<bool> pareto_front(const std::vector<std::vector<double>>& v,
                               const std::vector<bool>& maximise);

/// One point of the Pareto scatter plot.
struct ScatterPoint {
  double x = 0, y = 0;
  std::string label;
  bool front = false;  ///< on the Pareto front: highlighted and labelled
};

/// The scatter plot (BGR image) of two objectives, titled with the board and the objectives
/// (`objectives`, e.g. "fps, -lut, -power_w"): every point, the front's points highlighted,
/// joined in order of x and labelled, a legend; the axis labels carry their units.
cv::Mat pareto_plot(const std::string& board, const std::string& objectives,
                    const std::string& xlabel, const std::string& ylabel,
                    const std::vector<ScatterPoint>& points);

}  // namespace sm::board
