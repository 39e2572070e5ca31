// SPDX-License-Identifier: MIT
// Rectified-rig geometry-compensation tables.
#include "sm/sw/lut.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sm::lut {

ShiftSource rectified_source(int width, int height, const std::vector<Baseline>& baselines,
                             int disparities, int min_disparity) {
  const int cameras = static_cast<int>(baselines.size()) + 1;
  if (min_disparity < 0 || min_disparity > 1024) {
    throw std::invalid_argument("min_disparity = " + std::to_string(min_disparity) +
                                " is out of range [0, 1024]");
  }
  GcTable probe(1, 1, cameras, disparities);  // validates the counts as the full table does
  (void)probe;
  std::vector<std::int32_t> dx16, dy16;
  for (int c = 1; c < cameras; ++c) {
    const Baseline b = baselines[static_cast<std::size_t>(c - 1)];
    for (int k = 0; k < disparities; ++k) {
      const double disp16 = static_cast<double>(limits::kSubpix) * (min_disparity + k);
      // Offsets beyond 2^20 / 16 px leave every sample on the same image edge: bounded there.
      const double lim = double{std::int32_t{1} << 20};
      dx16.push_back(static_cast<std::int32_t>(std::lround(std::clamp(b.bx * disp16, -lim, lim))));
      dy16.push_back(static_cast<std::int32_t>(std::lround(std::clamp(b.by * disp16, -lim, lim))));
    }
  }
  return ShiftSource(width, height, cameras, disparities, std::move(dx16), std::move(dy16));
}

GcTable rectified_table(int width, int height, const std::vector<Baseline>& baselines,
                        int disparities, int min_disparity) {
  return rectified_source(width, height, baselines, disparities, min_disparity).materialise();
}

std::int16_t to_entry16(double v, int size, bool* saturated) {
  const double m = static_cast<double>(limits::kGcMargin) * limits::kSubpix;
  const double hi = std::min(32767.0, static_cast<double>(size - 1) * limits::kSubpix + m);
  const double s = static_cast<double>(limits::kSubpix) * v;
  bool sat = false;
  long r = 0;
  if (!(s > -m)) {  // also NaN
    r = static_cast<long>(-m);
    sat = s < -m - 0.5 || std::isnan(s);
  } else if (s > hi) {
    r = static_cast<long>(hi);
    sat = s >= hi + 0.5;
  } else {
    r = std::clamp(std::lround(s), static_cast<long>(-m), static_cast<long>(hi));
  }
  if (saturated) *saturated = sat;
  return static_cast<std::int16_t>(r);
}

GcTable table_from_mapping(const Mapping& m, TableStats* stats) {
  GcTable table(m.width(), m.height(), m.num_cameras(), m.disparities());
  TableStats st;
  const int w = m.width(), h = m.height();
  for (int c = 0; c < m.num_cameras(); ++c) {
    for (int k = 0; k < table.planes_of(c); ++k) {
      for (int y = 0; y < h; ++y) {
        GcEntry* e = table.row(c, k, y);
        for (int x = 0; x < w; ++x) {
          const Eigen::Vector2d p = m.position(c, k, x, y);
          ++st.entries;
          if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
            if (st.non_finite++ == 0) st.first_non_finite = TableStats::At{c, k, x, y};
            const auto lo = static_cast<std::int16_t>(-limits::kGcMargin * limits::kSubpix);
            e[x] = GcEntry{lo, lo};
            continue;
          }
          bool sx = false, sy = false;
          e[x] = GcEntry{to_entry16(p.x(), w, &sx), to_entry16(p.y(), h, &sy)};
          if ((sx || sy) && st.saturated++ == 0) st.first_saturated = TableStats::At{c, k, x, y};
          if (p.x() < 0 || p.x() > w - 1 || p.y() < 0 || p.y() > h - 1) ++st.outside;
        }
      }
    }
  }
  if (stats) *stats = st;
  return table;
}

RectifiedMapping::RectifiedMapping(int width, int height, std::vector<Baseline> baselines,
                                   int disparities, int min_disparity)
    : width_(width),
      height_(height),
      disparities_(disparities),
      min_disparity_(min_disparity),
      baselines_(std::move(baselines)) {
  GcTable probe(1, 1, num_cameras(), disparities);  // validates counts
  (void)probe;
  if (width < 1 || width > limits::kMaxWidth || height < 1 || height > limits::kMaxHeight) {
    throw std::invalid_argument("table size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is out of range [1, 2048]");
  }
}

Eigen::Vector2d RectifiedMapping::position(int camera, int plane, double x, double y) const {
  if (camera == 0) return {x, y};
  const Baseline& b = baselines_[static_cast<std::size_t>(camera - 1)];
  const double d = min_disparity_ + plane;
  return {x - b.bx * d, y - b.by * d};
}

Eigen::Vector2d TableMapping::position(int camera, int plane, double x, double y) const {
  const int w = table_.width(), h = table_.height();
  const double xc = std::clamp(x, 0.0, static_cast<double>(w - 1));
  const double yc = std::clamp(y, 0.0, static_cast<double>(h - 1));
  const int x0 = std::min(static_cast<int>(xc), std::max(w - 2, 0));
  const int y0 = std::min(static_cast<int>(yc), std::max(h - 2, 0));
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  // Linear extrapolation beyond the edge from the last two pixels, bilinear inside.
  const double fx = w > 1 ? x - x0 : 0.0, fy = h > 1 ? y - y0 : 0.0;
  auto get = [&](int xx, int yy) -> Eigen::Vector2d {
    const GcEntry e = table_.at(camera, plane, xx, yy);
    return Eigen::Vector2d(e.x16, e.y16) / limits::kSubpix;
  };
  const Eigen::Vector2d top = get(x0, y0) * (1 - fx) + get(x1, y0) * fx;
  const Eigen::Vector2d bot = get(x0, y1) * (1 - fx) + get(x1, y1) * fx;
  return top * (1 - fy) + bot * fy;
}

}  // namespace sm::lut
