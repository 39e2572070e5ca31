// SPDX-License-Identifier: MIT
// Fit, error measurement and choice of compact geometry-compensation tables; report pictures.
#include "sm/sw/compact_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "sm/golden/limits.hpp"
#include "sm/sw/plot.hpp"

namespace sm::compact_report {

namespace {

constexpr double kScale = static_cast<double>(std::int64_t{1} << compact::kFracBits);

std::int32_t quantise(double v, std::int32_t limit) {
  const double s = std::clamp(v * kScale, -static_cast<double>(limit), static_cast<double>(limit));
  return static_cast<std::int32_t>(std::lround(s));
}

/// An exact position no table can hold: more than the margin outside the image (its full-table
/// entry saturates, and both positions would clamp to the same edge: a false error of 0).
bool beyond_margin(const Eigen::Vector2d& p, int w, int h) {
  const double m = limits::kGcMargin;
  return p.x() < -m || p.x() > w - 1 + m || p.y() < -m || p.y() > h - 1 + m;
}

}  // namespace

compact::CompactTable fit(const lut::Mapping& m, int grid_shift, int segment_shift,
                          std::uint64_t* non_finite) {
  compact::CompactTable t(m.width(), m.height(), m.num_cameras(), m.disparities(), grid_shift,
                          segment_shift);
  const int g = 1 << grid_shift;
  const int per_seg = 1 << segment_shift;
  std::uint64_t bad = 0;
  std::vector<Eigen::Vector2d> p;
  for (int c = 0; c < t.num_cameras(); ++c) {
    for (int s = 0; s < t.segments_of(c); ++s) {
      const int k0 = s * per_seg;
      const int k1 = c == 0 ? 0 : std::min(k0 + per_seg, t.disparities()) - 1;
      for (int j = 0; j < t.grid_h(); ++j) {
        for (int i = 0; i < t.grid_w(); ++i) {
          p.clear();
          bool finite = true;
          for (int k = k0; k <= k1; ++k) {
            p.push_back(m.position(c, k, i * g, j * g));
            finite = finite && p.back().allFinite();
          }
          compact::Node& n = t.node(c, s, i, j);
          if (!finite) {
            ++bad;
            n = compact::Node{};
            continue;
          }
          Eigen::Vector2d step = Eigen::Vector2d::Zero();
          Eigen::Vector2d start = p.front();
          if (k1 > k0) {
            step = (p.back() - p.front()) / (k1 - k0);
            Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
            for (int k = k0; k <= k1; ++k) {
              const Eigen::Vector2d dev =
                  p[static_cast<std::size_t>(k - k0)] - (p.front() + (k - k0) * step);
              lo = lo.cwiseMin(dev);
              hi = hi.cwiseMax(dev);
            }
            start += 0.5 * (lo + hi);
          }
          n.x = quantise(start.x(), compact::kPosLimit);
          n.y = quantise(start.y(), compact::kPosLimit);
          n.sx = quantise(step.x(), compact::kStepLimit);
          n.sy = quantise(step.y(), compact::kStepLimit);
        }
      }
    }
  }
  if (non_finite) *non_finite = bad;
  return t;
}

double Evaluation::max16() const {
  double m = 0.0;
  for (const auto& c : cameras) m = std::max(m, c.max16);
  return m;
}

std::vector<Evaluation> evaluate(const lut::Mapping& m,
                                 const std::vector<compact::CompactTable>& tables, int row_step,
                                 int row_offset) {
  if (row_step < 1 || row_offset < 0) throw std::invalid_argument("evaluate: bad row subset");
  const int w = m.width(), h = m.height(), cams = m.num_cameras(), disp = m.disparities();
  std::vector<Evaluation> out(tables.size());
  std::vector<std::vector<double>> sums(tables.size(),
                                        std::vector<double>(static_cast<std::size_t>(cams), 0.0));
  for (auto& e : out) {
    e.cameras.assign(static_cast<std::size_t>(cams), CameraError{});
    e.worst16 = Image<float>(w, h, 0.0f);
  }
  for (const auto& t : tables) {
    if (t.width() != w || t.height() != h || t.num_cameras() != cams || t.disparities() != disp) {
      throw std::invalid_argument("compact table does not match the mapping's size");
    }
  }
  const double wmax = w - 1, hmax = h - 1;
  std::vector<Eigen::Vector2d> exact(static_cast<std::size_t>(disp) * static_cast<std::size_t>(w));
  std::vector<GcEntry> full(exact.size());
  for (int c = 0; c < cams; ++c) {
    const int planes = c == 0 ? 1 : disp;
    for (int y = std::min(row_offset, h - 1); y < h; y += row_step) {
      for (int k = 0; k < planes; ++k) {
        for (int x = 0; x < w; ++x) {
          const std::size_t idx = static_cast<std::size_t>(k) * static_cast<std::size_t>(w) +
                                  static_cast<std::size_t>(x);
          const Eigen::Vector2d p = m.position(c, k, x, y);
          exact[idx] = p;
          full[idx] = GcEntry{lut::to_entry16(p.x(), w), lut::to_entry16(p.y(), h)};
        }
      }
      for (std::size_t ti = 0; ti < tables.size(); ++ti) {
        const compact::CompactTable& t = tables[ti];
        CameraError& ce = out[ti].cameras[static_cast<std::size_t>(c)];
        float* worst = out[ti].worst16.row(y);
        const int per_seg = 1 << t.segment_shift();
        for (int s = 0; s < t.segments_of(c); ++s) {
          const int k0 = s * per_seg;
          const int k1 = c == 0 ? 1 : std::min(k0 + per_seg, disp);
          for (int x = 0; x < w; ++x) {
            const compact::Sample smp = compact::interpolate(t, c, s, x, y);
            std::int64_t px = smp.x, py = smp.y;
            for (int k = k0; k < k1; ++k, px += smp.sx, py += smp.sy) {
              const std::size_t idx = static_cast<std::size_t>(k) * static_cast<std::size_t>(w) +
                                      static_cast<std::size_t>(x);
              const Eigen::Vector2d& ex = exact[idx];
              ++ce.entries;
              const GcEntry e{compact::to_entry(px, w), compact::to_entry(py, h)};
              const int diff =
                  std::max(std::abs(e.x16 - full[idx].x16), std::abs(e.y16 - full[idx].y16));
              if (diff != 0) ++ce.entries_differing;
              ce.max_entry_diff16 = std::max(ce.max_entry_diff16, diff);
              if (!ex.allFinite()) {
                ++ce.non_finite;
                continue;
              }
              if (beyond_margin(ex, w, h)) {
                ++ce.beyond_margin;
                continue;
              }
              const double cx = std::clamp(static_cast<double>(px) / kScale, 0.0, wmax);
              const double cy = std::clamp(static_cast<double>(py) / kScale, 0.0, hmax);
              const double err = 16.0 * std::hypot(cx - std::clamp(ex.x(), 0.0, wmax),
                                                   cy - std::clamp(ex.y(), 0.0, hmax));
              sums[ti][static_cast<std::size_t>(c)] += err;
              if (err > ce.max16) {
                ce.max16 = err;
                ce.worst_x = x;
                ce.worst_y = y;
                ce.worst_plane = k;
              }
              if (err > worst[x]) worst[x] = static_cast<float>(err);
            }
          }
        }
      }
    }
  }
  for (std::size_t ti = 0; ti < tables.size(); ++ti) {
    for (int c = 0; c < cams; ++c) {
      CameraError& ce = out[ti].cameras[static_cast<std::size_t>(c)];
      const std::uint64_t n = ce.measured();
      ce.mean16 = n > 0 ? sums[ti][static_cast<std::size_t>(c)] / static_cast<double>(n) : 0.0;
    }
  }
  return out;
}

Choice choose(const lut::Mapping& m, double tolerance16, std::optional<int> grid_shift,
              std::optional<int> segment_shift) {
  int tmax = 0;
  while ((1 << tmax) < m.disparities()) ++tmax;
  std::vector<compact::CompactTable> tables;
  for (int g = 3; g <= compact::kMaxGridShift; ++g) {
    if (grid_shift && g != *grid_shift) continue;
    for (int t = std::min(2, tmax); t <= tmax; ++t) {
      if (segment_shift && t != *segment_shift) continue;
      tables.push_back(fit(m, g, t));
    }
  }
  if (tables.empty()) {  // explicit values outside the default search
    tables.push_back(fit(m, grid_shift.value_or(4), segment_shift.value_or(tmax)));
  }
  const std::vector<Evaluation> screen = evaluate(m, tables, 8, 4);
  Choice ch;
  std::vector<std::size_t> order(tables.size());
  for (std::size_t i = 0; i < tables.size(); ++i) {
    order[i] = i;
    ch.candidates.push_back(Candidate{tables[i].grid_shift(), tables[i].segment_shift(),
                                      tables[i].bytes(), screen[i].max16(), false});
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return tables[a].bytes() < tables[b].bytes();
  });
  for (std::size_t i : order) {
    if (screen[i].max16() > tolerance16) continue;  // already too large on a subset of rows
    Evaluation full = std::move(evaluate(m, {tables[i]}).front());
    ch.candidates[i].max16 = full.max16();
    ch.candidates[i].measured = true;
    if (full.max16() <= tolerance16) {
      ch.table = tables[i];
      ch.evaluation = std::move(full);
      ch.tolerance_met = true;
      return ch;
    }
  }
  std::size_t best = 0;  // nothing meets the tolerance: the most accurate on the screening rows
  for (std::size_t i = 1; i < tables.size(); ++i) {
    if (screen[i].max16() < screen[best].max16()) best = i;
  }
  ch.table = tables[best];
  ch.evaluation = std::move(evaluate(m, {tables[best]}).front());
  ch.candidates[best].max16 = ch.evaluation.max16();
  ch.candidates[best].measured = true;
  ch.tolerance_met = false;
  return ch;
}

cv::Mat error_picture(const Image<float>& worst16) {
  float top = 0.0f;
  for (float v : worst16.pixels()) top = std::max(top, v);
  const float scale = top > 0 ? 255.0f / top : 0.0f;
  cv::Mat grey(worst16.height(), worst16.width(), CV_8UC1);
  for (int y = 0; y < worst16.height(); ++y) {
    for (int x = 0; x < worst16.width(); ++x) {
      grey.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::lround(worst16.at(x, y) * scale));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  char text[128];
  std::snprintf(text, sizeof text, "max compact error per pixel (1/16 px), 0 .. %.3f", top);
  return plot::with_colour_bar(colour, 0.0, top > 0 ? top : 1.0, text, cv::COLORMAP_TURBO);
}

cv::Mat column_plot(const GcTable& t, int camera, int column) {
  if (camera < 1 || camera >= t.num_cameras()) {
    throw std::invalid_argument("plot camera = " + std::to_string(camera) +
                                " is out of range [1, " + std::to_string(t.num_cameras() - 1) +
                                "]");
  }
  if (column < 0 || column >= t.width()) {
    throw std::invalid_argument("plot column = " + std::to_string(column) +
                                " is out of range [0, " + std::to_string(t.width() - 1) + "]");
  }
  const int d = t.disparities(), h = t.height();
  // The axis that moves most from the first to the last plane along the column.
  double mx = 0.0, my = 0.0;
  for (int y = 0; y < h; ++y) {
    mx += std::abs(t.at(camera, d - 1, column, y).x16 - t.at(camera, 0, column, y).x16);
    my += std::abs(t.at(camera, d - 1, column, y).y16 - t.at(camera, 0, column, y).y16);
  }
  const bool use_x = mx >= my;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < d; ++k) {
    for (int y = 0; y < h; ++y) {
      const GcEntry e = t.at(camera, k, column, y);
      const double v = (use_x ? e.x16 : e.y16) / 16.0;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (hi - lo < 1.0) hi = lo + 1.0;
  plot::Figure f;
  f.title = "camera " + std::to_string(camera) + ": matching " + (use_x ? "x" : "y") +
            " position along base column " + std::to_string(column) + ", one line per disparity";
  f.x.label = "base row (px)";
  f.x.min = 0;
  f.x.max = std::max(h - 1, 1);
  f.y.label = std::string("matching ") + (use_x ? "x" : "y") + " position (px)";
  f.y.min = lo - 0.05 * (hi - lo);
  f.y.max = hi + 0.05 * (hi - lo);
  cv::Mat ramp(1, d, CV_8UC1), turbo;
  for (int k = 0; k < d; ++k) {
    ramp.at<std::uint8_t>(0, k) = static_cast<std::uint8_t>(d > 1 ? k * 255 / (d - 1) : 0);
  }
  cv::applyColorMap(ramp, turbo, cv::COLORMAP_TURBO);
  for (int k = 0; k < d; ++k) {
    const cv::Vec3b c = turbo.at<cv::Vec3b>(0, k);
    plot::Series s;
    s.colour = {c[2], c[1], c[0]};
    if (k == 0 || k == d - 1) s.label = "disparity " + std::to_string(k);
    for (int y = 0; y < h; ++y) {
      const GcEntry e = t.at(camera, k, column, y);
      s.x.push_back(y);
      s.y.push_back((use_x ? e.x16 : e.y16) / 16.0);
    }
    f.series.push_back(std::move(s));
  }
  return plot::render(f);
}

}  // namespace sm::compact_report
