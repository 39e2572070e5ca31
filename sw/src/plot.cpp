// SPDX-License-Identifier: MIT
// Plots with PLplot: see plot.hpp.
#include "sm/sw/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <plplot.h>

namespace sm::plot {

namespace {

/// PLplot keeps a current stream in global state: one figure at a time.
std::mutex g_plplot;

/// PLplot reads '#' as an escape; users' text is printed as written.
std::string escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    out += c;
    if (c == '#') out += '#';
  }
  return out;
}

/// A PLplot stream drawing into an RGB buffer through the cairo memory device (anti-aliased text).
class Canvas {
 public:
  Canvas(int width, int height)
      : w_(width), h_(height), rgb_(static_cast<std::size_t>(w_) * h_ * 3, 255) {
    plmkstrm(&stream_);
    plsdev("memcairo");
    plsmem(w_, h_, rgb_.data());
    plscolbg(255, 255, 255);
    plinit();
    pladv(0);
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  ~Canvas() {
    if (!ended_) plend1();
  }
  /// Ends the stream (flushes the drawing) and returns the picture as BGR.
  cv::Mat finish() {
    plend1();
    ended_ = true;
    cv::Mat rgb(h_, w_, CV_8UC3, rgb_.data()), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    return bgr;
  }

 private:
  int w_, h_;
  std::vector<unsigned char> rgb_;
  PLINT stream_ = 0;
  bool ended_ = false;
};

/// Sets colour index 1 (the drawing colour) to c.
void colour(const Rgb& c) {
  plscol0(1, c.r, c.g, c.b);
  plcol0(1);
}

PLINT line_style(Line l) {
  switch (l) {
    case Line::dashed: return 3;
    case Line::dotted: return 2;
    default: return 1;
  }
}

/// PLplot glyph (Hershey symbol code) for a marker.
const char* glyph(Marker m) {
  switch (m) {
    case Marker::circle: return "#(840)";
    case Marker::square: return "#(841)";
    case Marker::cross: return "\u00d7";  // multiplication sign
    case Marker::triangle: return "#(842)";
    default: return "";
  }
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return lo > hi; }
};

double x_position(const Axis& a, double v) {
  if (!a.log2) return v;
  if (!(v > 0)) {
    throw std::invalid_argument("plot x = " + std::to_string(v) +
                                " cannot be drawn on a log2 axis");
  }
  return std::log2(v);
}

/// Axis range from the data: x exactly (with a margin), y from 0 with 10 % headroom.
std::pair<double, double> limits(const Axis& a, Range r, bool from_zero) {
  if (r.empty()) r = {0, 1};
  double lo = from_zero ? std::min(0.0, r.lo) : r.lo, hi = r.hi;
  if (hi - lo <= 0) hi = lo + 1;
  const double pad = (hi - lo) * (from_zero ? 0.1 : 0.05);
  if (!from_zero) lo -= pad;
  hi += pad;
  return {a.min.value_or(lo), a.max.value_or(hi)};
}

/// Tick labels of a log2 x axis: the value itself (2^k).
void log2_label(PLINT axis, PLFLT value, char* out, PLINT len, PLPointer) {
  std::snprintf(out, static_cast<std::size_t>(len), "%.6g",
                axis == PL_X_AXIS ? std::exp2(value) : value);
}

/// Tick labels of a categorical x axis: the name at each integer position.
void category_label(PLINT axis, PLFLT value, char* out, PLINT len, PLPointer data) {
  const auto& names = *static_cast<const std::vector<std::string>*>(data);
  const long i = std::lround(value);
  std::string text;
  if (axis != PL_X_AXIS) {
    text = std::to_string(value);
  } else if (i >= 0 && i < static_cast<long>(names.size()) && std::abs(value - i) < 1e-6) {
    text = escaped(names[static_cast<std::size_t>(i)]);
  }
  std::snprintf(out, static_cast<std::size_t>(len), "%s", text.c_str());
}

void draw_series(const Series& s, const Axis& xa) {
  colour(s.colour);
  plwidth(s.width);
  pllsty(line_style(s.line));
  std::vector<PLFLT> x, y;
  auto flush = [&] {
    if (s.line != Line::none && x.size() > 1)
      plline(static_cast<PLINT>(x.size()), x.data(), y.data());
    if (s.marker != Marker::none && !x.empty()) {
      plstring(static_cast<PLINT>(x.size()), x.data(), y.data(), glyph(s.marker));
    }
    x.clear();
    y.clear();
  };
  for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    if (!std::isfinite(s.y[i])) {
      flush();
      continue;
    }
    x.push_back(x_position(xa, s.x[i]));
    y.push_back(s.y[i]);
  }
  flush();
  pllsty(1);
  plwidth(1.0);
}

void draw_legend(const std::vector<Series>& all) {
  std::vector<const Series*> shown;
  for (const auto& s : all) {
    if (!s.label.empty()) shown.push_back(&s);
  }
  if (shown.empty()) return;
  const auto n = static_cast<PLINT>(shown.size());
  std::vector<PLINT> opt(shown.size()), lcol(shown.size()), lsty(shown.size()), scol(shown.size()),
      snum(shown.size(), 1), zero(shown.size(), 0), tcol(shown.size(), 15);
  std::vector<PLFLT> lwid(shown.size()), sscale(shown.size(), 1.0), zerof(shown.size(), 0.0);
  std::vector<std::string> text(shown.size()), sym(shown.size());
  std::vector<const char*> ptext(shown.size()), psym(shown.size());
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const Series& s = *shown[i];
    const PLINT idx = static_cast<PLINT>(2 + i);  // colour 0 is the background, 1 the pen
    plscol0(idx, s.colour.r, s.colour.g, s.colour.b);
    opt[i] = (s.line != Line::none ? PL_LEGEND_LINE : 0) |
             (s.marker != Marker::none ? PL_LEGEND_SYMBOL : 0);
    lcol[i] = scol[i] = idx;
    lsty[i] = line_style(s.line);
    lwid[i] = s.width;
    text[i] = escaped(s.label);
    sym[i] = glyph(s.marker);
    ptext[i] = text[i].c_str();
    psym[i] = sym[i].c_str();
  }
  plscol0(15, 0, 0, 0);
  PLFLT lw = 0, lh = 0;
  // Above the plot, under the title, two entries per row: it never hides a curve or a note.
  const PLINT columns = std::min<PLINT>(n, 2), rows = (n + columns - 1) / columns;
  plschr(0, 0.8);
  pllegend(&lw, &lh, 0, PL_POSITION_TOP | PL_POSITION_OUTSIDE, 0.0, 0.01, 0.08, 0, 15, 1, rows,
           columns, n, opt.data(), 1.0, 1.0, 2.0, 0.0, tcol.data(), ptext.data(), zero.data(),
           zero.data(), zerof.data(), zerof.data(), lcol.data(), lsty.data(), lwid.data(),
           scol.data(), sscale.data(), snum.data(), psym.data());
}

}  // namespace

cv::Mat render(const Figure& f) {
  if (f.series.empty()) throw std::invalid_argument("plot: a figure needs at least one series");
  Range xr, yr, y2r;
  for (const auto& s : f.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      xr.add(x_position(f.x, s.x[i]));
      (s.right_axis ? y2r : yr).add(s.y[i]);
    }
  }
  for (const auto& n : f.notes) yr.add(n.y);
  const auto [x0, x1] = limits(f.x, xr, false);
  const auto [y0, y1] = limits(f.y, yr, true);
  const std::lock_guard<std::mutex> lock(g_plplot);
  Canvas canvas(f.width, f.height);
  plschr(0, 0.9);
  plvpor(0.10, f.y2 ? 0.88 : 0.95, 0.13, 0.80);
  colour({0, 0, 0});
  plwind(x0, x1, y0, y1);
  const bool custom = f.x.log2 || !f.x.categories.empty();
  if (f.x.log2) plslabelfunc(log2_label, nullptr);
  if (!f.x.categories.empty()) {
    plslabelfunc(category_label, const_cast<std::vector<std::string>*>(&f.x.categories));
  }
  plbox(custom ? "bcnstog" : "bcnstg", custom ? 1.0 : 0.0, custom ? 1 : 0,
        f.y2 ? "bnstvg" : "bcnstvg", 0, 0);
  plslabelfunc(nullptr, nullptr);
  pllab(escaped(f.x.label).c_str(), escaped(f.y.label).c_str(), "");
  plmtex("t", 6.0, 0.5, 0.5, escaped(f.title).c_str());
  for (const auto& s : f.series) {
    if (!s.right_axis) draw_series(s, f.x);
  }
  for (const auto& n : f.notes) {
    colour(n.colour);
    // Left-aligned near the left edge, right-aligned near the right edge, else centred.
    const double x = x_position(f.x, n.x), t = (x - x0) / (x1 - x0);
    const double just = t < 0.15 ? 0.0 : t > 0.85 ? 1.0 : 0.5;
    plptex(x, n.y + (y1 - y0) * 0.02, 1, 0, just, escaped(n.text).c_str());
  }
  if (f.y2) {
    const auto [z0, z1] = limits(*f.y2, y2r, true);
    colour({0, 0, 0});
    plwind(x0, x1, z0, z1);
    plbox("", 0, 0, "cmstv", 0, 0);
    plmtex("r", 4.0, 0.5, 0.5, escaped(f.y2->label).c_str());
    for (const auto& s : f.series) {
      if (s.right_axis) draw_series(s, f.x);
    }
  }
  draw_legend(f.series);
  return canvas.finish();
}

cv::Mat colour_bar(int width, double lo, double hi, const std::string& label, int colormap) {
  if (width < 100)
    throw std::invalid_argument("colour bar width = " + std::to_string(width) + " is below 100 px");
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) hi = lo + 1;
  // 256 colours of the OpenCV map become PLplot's continuous map 1.
  cv::Mat ramp(1, 256, CV_8UC1), bgr;
  for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
  cv::applyColorMap(ramp, bgr, colormap);
  std::vector<PLINT> r(256), g(256), b(256);
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = bgr.at<cv::Vec3b>(0, i);
    r[i] = c[2];
    g[i] = c[1];
    b[i] = c[0];
  }
  const int height = 80;
  const std::lock_guard<std::mutex> lock(g_plplot);
  Canvas canvas(width, height);
  plscmap1(r.data(), g.data(), b.data(), 256);
  plschr(0, 0.8 * 900.0 / std::max(width, 300));  // text about as large as on a 900 px figure
  plvpor(0.05, 0.95, 0.55, 0.85);
  plwind(lo, hi, 0, 1);
  constexpr int kSteps = 256;
  std::vector<PLFLT> col(kSteps);
  for (int i = 0; i < kSteps; ++i) col[static_cast<std::size_t>(i)] = (i + 0.5) / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    const PLFLT xa = lo + (hi - lo) * i / kSteps, xb = lo + (hi - lo) * (i + 1) / kSteps;
    PLFLT xs[4] = {xa, xb, xb, xa}, ys[4] = {0, 0, 1, 1};
    plcol1(col[static_cast<std::size_t>(i)]);
    plfill(4, xs, ys);
  }
  colour({0, 0, 0});
  plbox("bcnst", 0, 0, "bc", 0, 0);
  plmtex("b", 3.2, 0.5, 0.5, escaped(label).c_str());
  return canvas.finish();
}

cv::Mat with_colour_bar(const cv::Mat& picture, double lo, double hi, const std::string& label,
                        int colormap) {
  const int width = std::max(picture.cols, kMinBarWidth);
  cv::Mat canvas(picture.rows, width, CV_8UC3, cv::Scalar(255, 255, 255));
  picture.copyTo(canvas(cv::Rect(0, 0, picture.cols, picture.rows)));
  cv::Mat out;
  cv::vconcat(canvas, colour_bar(width, lo, hi, label, colormap), out);
  return out;
}

}  // namespace sm::plot
