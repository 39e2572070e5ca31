// SPDX-License-Identifier: MIT
// Host-side post-processing of the min-finder output: sub-pixel disparity and validity.
#pragma once

#include <cstdint>

#include "sm/golden/pipeline.hpp"

namespace sm::post {

/// Parabola through (d-1, left), (d, best), (d+1, right): offset in 1/16 px, in -8..8, rounded half
/// up: floor((16 (left - right) + den) / (2 den)) with den = left + right - 2 best. 0 at the ends
/// of the range or when den == 0.
int subpixel_offset16(const MinFindOut& m);

/// \brief How the host turns min-finder outputs into a disparity image.
struct DisparityOptions {
  int min_disparity = 0;  ///< px of plane 0
  bool subpixel = false;  ///< parabola interpolation
  int uniqueness = 0;     ///< percent: invalid when (C2 - C1) * 100 < uniqueness * C1; 0 = off
};

/// Disparity in 1/16 px (16 (min_disparity + d) + offset), kDispInvalid where rejected.
Image<std::uint16_t> to_disparity16(const Image<MinFindOut>& mf, const DisparityOptions& opt);

}  // namespace sm::post
