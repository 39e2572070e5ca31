// SPDX-License-Identifier: MIT
// Geometry compensation: the full (x, y, disparity, camera) -> (X, Y) table and bilinear sampling.
#include <algorithm>
#include <string>

#include "check.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm {

GcTable::GcTable(int width, int height, int num_cameras, int disparities)
    : width_(width), height_(height), cameras_(num_cameras), disparities_(disparities) {
  detail::check_table_size(width, height, num_cameras, disparities);
  const std::uint64_t planes =
      1 + static_cast<std::uint64_t>(num_cameras - 1) * static_cast<std::uint64_t>(disparities);
  const std::uint64_t entries =
      planes * static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  detail::check_range("table bytes", entries * sizeof(GcEntry), std::uint64_t{0}, kMaxTableBytes,
                      " (use a smaller image, fewer disparities or fewer cameras)");
  entries_.resize(entries);
  for (int c = 0; c < cameras_; ++c) {
    for (int d = 0; d < planes_of(c); ++d) {
      for (int y = 0; y < height_; ++y) {
        GcEntry* e = row(c, d, y);
        for (int x = 0; x < width_; ++x) {
          e[x] = GcEntry{static_cast<std::int16_t>(x * limits::kSubpix),
                         static_cast<std::int16_t>(y * limits::kSubpix)};
        }
      }
    }
  }
}

void GcTable::validate() const {
  const int m = limits::kGcMargin * limits::kSubpix;
  const int xlo = -m;
  const int xhi = (width_ - 1) * limits::kSubpix + m;
  const int ylo = -m;
  const int yhi = (height_ - 1) * limits::kSubpix + m;
  for (int c = 0; c < cameras_; ++c) {
    for (int d = 0; d < planes_of(c); ++d) {
      for (int y = 0; y < height_; ++y) {
        const GcEntry* e = row(c, d, y);
        for (int x = 0; x < width_; ++x) {
          if (e[x].x16 < xlo || e[x].x16 > xhi || e[x].y16 < ylo || e[x].y16 > yhi) {
            throw std::invalid_argument("table entry camera " + std::to_string(c) + " disparity " +
                                        std::to_string(d) + " pixel (" + std::to_string(x) + ", " +
                                        std::to_string(y) + ") = (" + std::to_string(e[x].x16) +
                                        ", " + std::to_string(e[x].y16) +
                                        ")/16 px points outside the image by more than the " +
                                        std::to_string(limits::kGcMargin) + " px margin");
          }
        }
      }
    }
  }
}

std::uint8_t gc_sample(const GreyImage& codes, GcEntry entry) {
  const int w = codes.width();
  const int h = codes.height();
  const int xs = std::clamp<int>(entry.x16, 0, (w - 1) * limits::kSubpix);
  const int ys = std::clamp<int>(entry.y16, 0, (h - 1) * limits::kSubpix);
  const int x0 = xs >> limits::kSubpixBits;
  const int y0 = ys >> limits::kSubpixBits;
  const int fx = xs & (limits::kSubpix - 1);
  const int fy = ys & (limits::kSubpix - 1);
  const int x1 = std::min(x0 + 1, w - 1);
  const int y1 = std::min(y0 + 1, h - 1);
  const int p00 = codes.at(x0, y0);
  const int p10 = codes.at(x1, y0);
  const int p01 = codes.at(x0, y1);
  const int p11 = codes.at(x1, y1);
  const int top = 16 * p00 + fx * (p10 - p00);
  const int bot = 16 * p01 + fx * (p11 - p01);
  const int v = 16 * top + fy * (bot - top);
  return static_cast<std::uint8_t>((v + 8) >> 4);
}

GreyImage gc_remap(const GreyImage& codes, const GcTable& table, int camera, int d) {
  if (!codes.same_size(table.width(), table.height())) {
    throw std::invalid_argument("gc_remap: code image " + std::to_string(codes.width()) + "x" +
                                std::to_string(codes.height()) + " does not match the table " +
                                std::to_string(table.width()) + "x" +
                                std::to_string(table.height()));
  }
  detail::check_range("camera", camera, 0, table.num_cameras() - 1);
  detail::check_range("disparity", d, 0, table.disparities() - 1);
  GreyImage out(codes.width(), codes.height());
  for (int y = 0; y < codes.height(); ++y) {
    const GcEntry* e = table.row(camera, d, y);
    for (int x = 0; x < codes.width(); ++x) out.at(x, y) = gc_sample(codes, e[x]);
  }
  return out;
}

}  // namespace sm
