// SPDX-License-Identifier: MIT
// Sweep plot: see plot.hpp.
#include "sm/board/plot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <cstdlib>
#include <limits>

#include "sm/sw/plot.hpp"

namespace sm::board {

SweepAxis sweep_axis(const std::vector<SweepPoint>& pts) {
  SweepAxis a;
  a.numeric = !pts.empty();
  a.log2 = !pts.empty();
  for (const auto& p : pts) {
    const std::string& t = p.x.empty() ? p.label : p.x;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
      a.numeric = a.log2 = false;
      break;
    }
    int e = 0;
    a.log2 = a.log2 && v > 0 && std::frexp(v, &e) == 0.5;
    a.x.push_back(v);
  }
  // two points one power of two apart read as well on a linear axis
  if (a.log2 && pts.size() < 3) a.log2 = false;
  if (!a.numeric) {
    a.x.clear();
    for (std::size_t i = 0; i < pts.size(); ++i) a.x.push_back(double(i));
  }
  return a;
}

namespace {

/// The plot of several series: frame rate per series against the first axis, the bounds after.
cv::Mat series_plot(const std::string& board, const std::string& xlabel,
                    const std::vector<SweepPoint>& pts, const std::vector<std::string>& names) {
  const SweepAxis ax = sweep_axis(pts);
  plot::Figure f;
  f.title = "stereomachine sweep of board '" + board + "': frame rate against " + xlabel;
  f.x.label = xlabel + (ax.log2 ? " (log2 scale)" : "");
  f.x.log2 = ax.log2;
  f.y.label = "frame rate (frames/s)";
  const bool lines = names.size() <= 8;
  static const plot::Rgb palette[8] = {{20, 70, 200}, {0, 150, 0},   {230, 120, 0}, {150, 0, 150},
                                       {0, 150, 160}, {120, 80, 20}, {210, 0, 0},   {90, 90, 90}};
  std::vector<plot::Series> rate, bound;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const plot::Rgb c = lines ? palette[k % 8] : plot::Rgb{20, 70, 200};
    std::vector<std::pair<double, std::size_t>> at;  // x, point: a line runs in order of x
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (pts[i].series == names[k]) at.push_back({ax.x[i], i});
    }
    std::sort(at.begin(), at.end());
    plot::Series r{{},
                   {},
                   lines ? names[k] : (k == 0 ? "frames/s" : ""),
                   c,
                   lines ? plot::Line::solid : plot::Line::none,
                   plot::Marker::circle,
                   2.5,
                   false};
    // the bounds in black over the coloured lines: visible where a line meets its bound
    plot::Series b{{},
                   {},
                   k == 0 ? "bound (lowest limit)" : "",
                   {0, 0, 0},
                   lines ? plot::Line::dashed : plot::Line::none,
                   lines ? plot::Marker::none : plot::Marker::cross,
                   1.2,
                   false};
    for (const auto& [x, i] : at) {
      r.x.push_back(x);
      r.y.push_back(pts[i].fps.value_or(std::numeric_limits<double>::quiet_NaN()));
      b.x.push_back(x);
      b.y.push_back(pts[i].bound_fps.value_or(std::numeric_limits<double>::quiet_NaN()));
      if (!pts[i].fps) f.notes.push_back({x, 0.0, "failed", {210, 0, 0}});
    }
    rate.push_back(r);
    bound.push_back(b);
  }
  f.series = rate;  // the bounds last: dashed over the measured lines, visible where they meet
  f.series.insert(f.series.end(), bound.begin(), bound.end());
  return plot::render(f);
}

}  // namespace

cv::Mat sweep_plot(const std::string& board, const std::string& xlabel,
                   const std::vector<SweepPoint>& pts) {
  std::vector<std::string> names;
  for (const auto& p : pts) {
    if (std::find(names.begin(), names.end(), p.series) == names.end()) names.push_back(p.series);
  }
  if (names.size() > 1) return series_plot(board, xlabel, pts, names);
  const SweepAxis ax = sweep_axis(pts);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  plot::Figure f;
  f.title = "stereomachine sweep of board '" + board + "': frame rate against " + xlabel;
  f.x.label = xlabel + (ax.log2 ? " (log2 scale)" : "");
  f.x.log2 = ax.log2;
  if (!ax.numeric) {
    for (const auto& p : pts) f.x.categories.push_back(p.label);
  }
  f.y.label = "frame rate (frames/s)";
  f.y2 = plot::Axis{"throughput (Mpds/s)", false, {}, {}, {}};
  auto series = [&](const char* label, plot::Rgb c, plot::Line l, plot::Marker m, double w) {
    return plot::Series{ax.x, {}, label, c, l, m, w, false};
  };
  plot::Series mpds =
      series("Mpds/s (right axis)", {0, 150, 0}, plot::Line::dotted, plot::Marker::square, 1.0);
  mpds.right_axis = true;
  plot::Series fps =
      series("simulated frames/s", {20, 70, 200}, plot::Line::solid, plot::Marker::circle, 3.0);
  plot::Series bound = series("bound frames/s (lowest limit)", {210, 0, 0}, plot::Line::dashed,
                              plot::Marker::none, 1.5);
  plot::Series failed =
      series("failed point", {210, 0, 0}, plot::Line::none, plot::Marker::cross, 1.0);
  failed.x.clear();
  std::string last_limit;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const SweepPoint& p = pts[i];
    mpds.y.push_back(p.mpds.value_or(nan));
    fps.y.push_back(p.fps.value_or(nan));
    bound.y.push_back(p.bound_fps.value_or(nan));
    if (!p.fps) {
      failed.x.push_back(ax.x[i]);
      failed.y.push_back(0.0);
      f.notes.push_back({ax.x[i], 0.0, "failed", {210, 0, 0}});
    }
    if (p.bound_fps && p.limit != last_limit) {
      f.notes.push_back({ax.x[i], *p.bound_fps, p.limit, {210, 0, 0}});
      last_limit = p.limit;
    }
  }
  // the bound last: dashed over the measured line, visible where they meet
  f.series = {mpds, fps, bound};
  if (!failed.x.empty()) f.series.push_back(failed);
  return plot::render(f);
}

std::vector<bool> pareto_front(const std::vector<std::vector<double>>& v,
                               const std::vector<bool>& maximise) {
  const auto finite = [](const std::vector<double>& p) {
    for (double x : p) {
      if (!std::isfinite(x)) return false;
    }
    return true;
  };
  // a dominates b: at least as good in every objective, better in one
  const auto dominates = [&maximise](const std::vector<double>& a, const std::vector<double>& b) {
    bool better = false;
    for (std::size_t k = 0; k < maximise.size(); ++k) {
      const double ga = maximise[k] ? a[k] : -a[k], gb = maximise[k] ? b[k] : -b[k];
      if (ga < gb) return false;
      better = better || ga > gb;
    }
    return better;
  };
  std::vector<bool> front(v.size(), false);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!finite(v[i])) continue;
    front[i] = true;
    for (std::size_t j = 0; j < v.size() && front[i]; ++j) {
      if (j != i && finite(v[j]) && dominates(v[j], v[i])) front[i] = false;
    }
  }
  return front;
}

cv::Mat pareto_plot(const std::string& board, const std::string& objectives,
                    const std::string& xlabel, const std::string& ylabel,
                    const std::vector<ScatterPoint>& pts) {
  plot::Figure f;
  f.title = "board '" + board + "': Pareto front of " + objectives;
  f.width = 1100;
  f.height = 680;
  f.x.label = xlabel;
  f.y.label = ylabel;
  plot::Series all{{},  {},   "all points", {120, 120, 120}, plot::Line::none, plot::Marker::circle,
                   1.0, false};
  plot::Series front{{},  {},   "Pareto front", {210, 0, 0}, plot::Line::none, plot::Marker::square,
                     2.0, false};
  std::vector<const ScatterPoint*> on;
  for (const auto& p : pts) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    all.x.push_back(p.x);
    all.y.push_back(p.y);
    if (p.front) on.push_back(&p);
  }
  std::sort(on.begin(), on.end(), [](const ScatterPoint* a, const ScatterPoint* b) {
    return a->x < b->x || (a->x == b->x && a->y < b->y);
  });
  double x0 = 0, x1 = 0, y1 = 0;  // the data's extent: labels closer than a label's size clash
  for (std::size_t i = 0; i < all.x.size(); ++i) {
    x0 = i == 0 ? all.x[i] : std::min(x0, all.x[i]);
    x1 = i == 0 ? all.x[i] : std::max(x1, all.x[i]);
    y1 = std::max(y1, all.y[i]);
  }
  std::vector<const ScatterPoint*> labelled;
  for (const ScatterPoint* p : on) {
    front.x.push_back(p->x);
    front.y.push_back(p->y);
    const bool room = std::all_of(labelled.begin(), labelled.end(), [&](const ScatterPoint* q) {
      return std::abs(p->x - q->x) > 0.25 * (x1 - x0) || std::abs(p->y - q->y) > 0.06 * y1;
    });
    if (!room) continue;
    labelled.push_back(p);
    f.notes.push_back({p->x, p->y, p->label, {210, 0, 0}});
  }
  if (all.x.empty()) throw std::invalid_argument("pareto plot: no point has both objectives");
  f.series = {all, front};
  return plot::render(f);
}

}  // namespace sm::board
