// SPDX-License-Identifier: MIT
// Bad-pixel rates and density against ground truth.
#include "sm/sw/eval.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "sm/golden/limits.hpp"

namespace sm::eval {

Scores score(const Image<std::uint16_t>& disp16, const Image<std::uint16_t>& gt, double gt_scale,
             int border) {
  if (!disp16.same_size(gt)) {
    throw std::invalid_argument("ground truth is " + std::to_string(gt.width()) + "x" +
                                std::to_string(gt.height()) + " but the disparity is " +
                                std::to_string(disp16.width()) + "x" +
                                std::to_string(disp16.height()));
  }
  if (!(gt_scale > 0)) {
    throw std::invalid_argument("gt_scale = " + std::to_string(gt_scale) + " must be > 0");
  }
  Scores s;
  std::int64_t bad1 = 0, bad2 = 0, valid = 0;
  double abs_err = 0.0;
  for (int y = border; y < gt.height() - border; ++y) {
    for (int x = border; x < gt.width() - border; ++x) {
      const int g = gt.at(x, y);
      if (g == 0) continue;
      ++s.known;
      const int d = disp16.at(x, y);
      if (d == limits::kDispInvalid) {
        ++bad1;
        ++bad2;
        continue;
      }
      ++valid;
      const double err = std::abs(d / 16.0 - g / gt_scale);
      abs_err += err;
      bad1 += err > 1.0;
      bad2 += err > 2.0;
    }
  }
  if (s.known > 0) {
    s.bad1 = static_cast<double>(bad1) / static_cast<double>(s.known);
    s.bad2 = static_cast<double>(bad2) / static_cast<double>(s.known);
    s.density = static_cast<double>(valid) / static_cast<double>(s.known);
  }
  if (valid > 0) s.mae = abs_err / static_cast<double>(valid);
  return s;
}

}  // namespace sm::eval
