// SPDX-License-Identifier: MIT
// Compact geometry-compensation tables: node storage, fixed-point bilinear interpolation and the
// bit-exact expansion into the full table (docs/lut.md, "Compact form").
#include "sm/golden/compact.hpp"

#include <algorithm>
#include <string>

#include "check.hpp"

namespace sm::compact {

CompactTable::CompactTable(int width, int height, int num_cameras, int disparities, int grid_shift,
                           int segment_shift)
    : width_(width),
      height_(height),
      cameras_(num_cameras),
      disparities_(disparities),
      grid_shift_(grid_shift),
      segment_shift_(segment_shift) {
  detail::check_range("compact width", width, 1, limits::kMaxWidth);
  detail::check_range("compact height", height, 1, limits::kMaxHeight);
  detail::check_range("compact cameras", num_cameras, limits::kMinCameras, limits::kMaxCameras);
  detail::check_range("compact disparities", disparities, limits::kMinDisparities,
                      limits::kMaxDisparities);
  detail::check_range("grid_shift", grid_shift, kMinGridShift, kMaxGridShift);
  detail::check_range("segment_shift", segment_shift, 0, kMaxSegmentShift);
  std::size_t total = 0;
  for (int c = 0; c < cameras_; ++c) total += nodes_of(c);
  nodes_.assign(total, Node{});
}

std::size_t CompactTable::index(int camera, int segment, int i, int j) const {
  const std::size_t plane = static_cast<std::size_t>(grid_w()) * static_cast<std::size_t>(grid_h());
  std::size_t base = 0;
  if (camera > 0) {
    base = plane +
           static_cast<std::size_t>(camera - 1) * static_cast<std::size_t>(segments_of(1)) * plane;
  }
  return base + static_cast<std::size_t>(segment) * plane +
         static_cast<std::size_t>(j) * static_cast<std::size_t>(grid_w()) +
         static_cast<std::size_t>(i);
}

std::uint64_t CompactTable::bytes() const {
  std::uint64_t b = 0;
  for (int c = 0; c < cameras_; ++c) b += nodes_of(c) * (c == 0 ? 8u : 16u);
  return b;
}

void CompactTable::validate() const {
  for (int c = 0; c < cameras_; ++c) {
    for (int s = 0; s < segments_of(c); ++s) {
      for (int j = 0; j < grid_h(); ++j) {
        for (int i = 0; i < grid_w(); ++i) {
          const Node& n = node(c, s, i, j);
          const std::string where = "compact node camera " + std::to_string(c) + " segment " +
                                    std::to_string(s) + " node (" + std::to_string(i) + ", " +
                                    std::to_string(j) + ")";
          if (n.x < -kPosLimit || n.x > kPosLimit || n.y < -kPosLimit || n.y > kPosLimit) {
            throw std::invalid_argument(where + " position = (" + std::to_string(n.x) + ", " +
                                        std::to_string(n.y) + ")/2^16 px is out of range [" +
                                        std::to_string(-kPosLimit) + ", " +
                                        std::to_string(kPosLimit) + "]");
          }
          if (n.sx < -kStepLimit || n.sx > kStepLimit || n.sy < -kStepLimit || n.sy > kStepLimit) {
            throw std::invalid_argument(where + " step = (" + std::to_string(n.sx) + ", " +
                                        std::to_string(n.sy) + ")/2^16 px is out of range [" +
                                        std::to_string(-kStepLimit) + ", " +
                                        std::to_string(kStepLimit) + "]");
          }
          if (c == 0 && (n.sx != 0 || n.sy != 0)) {
            throw std::invalid_argument(where + " step = (" + std::to_string(n.sx) + ", " +
                                        std::to_string(n.sy) +
                                        ") must be 0: the base camera has a single plane");
          }
        }
      }
    }
  }
}

namespace {

/// Exact bilinear interpolation with one final rounding (round half up, arithmetic shift).
std::int64_t bilerp(std::int64_t a, std::int64_t b, std::int64_t c, std::int64_t d, int u, int v,
                    int g) {
  const std::int64_t step = std::int64_t{1} << g;
  const std::int64_t top = a * (step - u) + b * u;
  const std::int64_t bot = c * (step - u) + d * u;
  const std::int64_t val = top * (step - v) + bot * v;
  return (val + (std::int64_t{1} << (2 * g - 1))) >> (2 * g);
}

}  // namespace

Sample interpolate(const CompactTable& t, int camera, int segment, int x, int y) {
  const int g = t.grid_shift();
  const int mask = (1 << g) - 1;
  const int i = x >> g, u = x & mask, j = y >> g, v = y & mask;
  const Node& a = t.node(camera, segment, i, j);
  const Node& b = t.node(camera, segment, i + 1, j);
  const Node& c = t.node(camera, segment, i, j + 1);
  const Node& d = t.node(camera, segment, i + 1, j + 1);
  Sample s;
  s.x = bilerp(a.x, b.x, c.x, d.x, u, v, g);
  s.y = bilerp(a.y, b.y, c.y, d.y, u, v, g);
  s.sx = bilerp(a.sx, b.sx, c.sx, d.sx, u, v, g);
  s.sy = bilerp(a.sy, b.sy, c.sy, d.sy, u, v, g);
  return s;
}

void position(const CompactTable& t, int camera, int plane, int x, int y, std::int64_t& px,
              std::int64_t& py) {
  const int seg = camera == 0 ? 0 : plane >> t.segment_shift();
  const int k = camera == 0 ? 0 : plane & ((1 << t.segment_shift()) - 1);
  const Sample s = interpolate(t, camera, seg, x, y);
  px = s.x + k * s.sx;
  py = s.y + k * s.sy;
}

std::int16_t to_entry(std::int64_t p, int size) {
  constexpr int shift = kFracBits - limits::kSubpixBits;
  const std::int64_t r = (p + (std::int64_t{1} << (shift - 1))) >> shift;
  const std::int64_t m = std::int64_t{limits::kGcMargin} * limits::kSubpix;
  const std::int64_t hi =
      std::min<std::int64_t>(32767, std::int64_t{size - 1} * limits::kSubpix + m);
  return static_cast<std::int16_t>(std::clamp<std::int64_t>(r, -m, hi));
}

GcEntry entry(const CompactTable& t, int camera, int plane, int x, int y) {
  std::int64_t px = 0, py = 0;
  position(t, camera, plane, x, y, px, py);
  return GcEntry{to_entry(px, t.width()), to_entry(py, t.height())};
}

GcTable expand(const CompactTable& t) {
  t.validate();
  GcTable table(t.width(), t.height(), t.num_cameras(), t.disparities());
  const int per_seg = 1 << t.segment_shift();
  for (int c = 0; c < t.num_cameras(); ++c) {
    for (int s = 0; s < t.segments_of(c); ++s) {
      const int k0 = s * per_seg;
      const int k1 = c == 0 ? 1 : std::min(t.disparities(), k0 + per_seg);
      for (int y = 0; y < t.height(); ++y) {
        for (int x = 0; x < t.width(); ++x) {
          const Sample smp = interpolate(t, c, s, x, y);
          std::int64_t px = smp.x, py = smp.y;  // accumulated once per disparity, as hardware does
          for (int k = k0; k < k1; ++k) {
            table.at(c, k, x, y) = GcEntry{to_entry(px, t.width()), to_entry(py, t.height())};
            px += smp.sx;
            py += smp.sy;
          }
        }
      }
    }
  }
  return table;
}

}  // namespace sm::compact
