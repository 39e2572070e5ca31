// SPDX-License-Identifier: MIT
// Rectified-rig geometry-compensation tables.
#include "sm/sw/lut.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sm::lut {

GcTable rectified_table(int width, int height, const std::vector<Baseline>& baselines,
                        int disparities, int min_disparity) {
  const int cameras = static_cast<int>(baselines.size()) + 1;
  if (min_disparity < 0 || min_disparity > 1024) {
    throw std::invalid_argument("min_disparity = " + std::to_string(min_disparity) +
                                " is out of range [0, 1024]");
  }
  GcTable table(width, height, cameras, disparities);  // validates sizes; camera 0 = identity
  const int m = limits::kGcMargin * limits::kSubpix;
  const int xlo = -m;
  const int xhi = std::min(32767, (width - 1) * limits::kSubpix + m);
  const int ylo = -m;
  const int yhi = std::min(32767, (height - 1) * limits::kSubpix + m);
  for (int c = 1; c < cameras; ++c) {
    const Baseline b = baselines[static_cast<std::size_t>(c - 1)];
    for (int k = 0; k < disparities; ++k) {
      const double disp16 = static_cast<double>(limits::kSubpix) * (min_disparity + k);
      const long dx = std::lround(b.bx * disp16);
      const long dy = std::lround(b.by * disp16);
      for (int y = 0; y < height; ++y) {
        GcEntry* e = table.row(c, k, y);
        const long ys = std::clamp<long>(long{y} * limits::kSubpix - dy, ylo, yhi);
        for (int x = 0; x < width; ++x) {
          const long xs = std::clamp<long>(long{x} * limits::kSubpix - dx, xlo, xhi);
          e[x] = GcEntry{static_cast<std::int16_t>(xs), static_cast<std::int16_t>(ys)};
        }
      }
    }
  }
  return table;
}

}  // namespace sm::lut
