// SPDX-License-Identifier: MIT
// Line plots and colour bars drawn with PLplot (cairo memory device) into OpenCV images, so that
// callers write them with their other outputs (io::OutputTransaction::add_png).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sm::plot {

/// An RGB colour, 0..255 per channel.
struct Rgb {
  int r = 0, g = 0, b = 0;
};

enum class Line { solid, dashed, dotted, none };
enum class Marker { none, circle, square, cross, triangle };

/// One curve. Points with a non-finite y are skipped (the line breaks there).
struct Series {
  std::vector<double> x, y;
  std::string label;  ///< legend text; empty = not in the legend
  Rgb colour{0, 0, 0};
  Line line = Line::solid;
  Marker marker = Marker::none;
  double width = 1.0;       ///< line width (PLplot units, about 1 px at 900 px wide)
  bool right_axis = false;  ///< plotted against the right-hand y axis
};

/// A text label at data coordinates (left y axis), drawn centred above the point.
struct Note {
  double x = 0, y = 0;
  std::string text;
  Rgb colour{0, 0, 0};
};

struct Axis {
  std::string label;  ///< include the unit, e.g. "frame rate (frames/s)"
  bool log2 = false;  ///< x only: positions are log2(value), ticks at powers of two
  /// x only: names at positions 0, 1, 2 ... (a categorical axis, e.g. board names)
  std::vector<std::string> categories;
  std::optional<double> min, max;  ///< not given: from the data (y axes start at 0)
};

struct Figure {
  std::string title;
  Axis x, y;
  std::optional<Axis> y2;      ///< right-hand axis for series with right_axis
  std::vector<Series> series;  ///< drawn in order: later series are drawn over earlier ones
  std::vector<Note> notes;
  int width = 900, height = 560;
};

/// Renders the figure (white background, legend at the top right). Returns CV_8UC3 BGR.
/// Throws std::invalid_argument for an empty figure or a log2 axis with a value <= 0.
cv::Mat render(const Figure& f);

/// A horizontal colour bar `width` px wide: the OpenCV colour map (cv::COLORMAP_*) from lo (left)
/// to hi (right), with ticks and the label (give the unit) below. Returns CV_8UC3 BGR; stack it
/// under a picture with cv::vconcat.
cv::Mat colour_bar(int width, double lo, double hi, const std::string& label, int colormap);
/// `picture` (CV_8UC3) with colour_bar() below it: a picture narrower than kMinBarWidth px is
/// padded with white on the right, so that the bar's ticks and label stay legible.
cv::Mat with_colour_bar(const cv::Mat& picture, double lo, double hi, const std::string& label,
                        int colormap);
inline constexpr int kMinBarWidth = 320;

}  // namespace sm::plot
