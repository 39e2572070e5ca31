// SPDX-License-Identifier: MIT
// Evaluation against ground truth: bad-pixel rates, density, mean absolute error.
#pragma once

#include <cstdint>

#include "sm/golden/image.hpp"

namespace sm::eval {

/// Pixels skipped at each image edge by every score, px: the Tsukuba ground truth is unknown (0)
/// in its outer 18 px, and the same border on every data set keeps the scores comparable.
inline constexpr int kBorderPx = 18;

/// \brief Scores of a disparity image over the known ground-truth pixels inside the border.
struct Scores {
  std::int64_t known = 0;  ///< pixels with known ground truth inside the border
  double bad1 = 0.0;       ///< fraction with |error| > 1 px, invalid counted as bad
  double bad2 = 0.0;       ///< fraction with |error| > 2 px, invalid counted as bad
  double density = 0.0;    ///< fraction of known pixels with a valid estimate
  double mae = 0.0;        ///< mean |error| in px over known and valid pixels
};

/// disp16 in 1/16 px (kDispInvalid = invalid); gt raw values / gt_scale = px, 0 = unknown.
Scores score(const Image<std::uint16_t>& disp16, const Image<std::uint16_t>& gt, double gt_scale,
             int border = kBorderPx);

}  // namespace sm::eval
