// SPDX-License-Identifier: MIT
// Geometry-compensation tables for rectified rigs whose cameras sit at 2-D baseline vectors.
#pragma once

#include <vector>

#include "sm/golden/pipeline.hpp"

namespace sm::lut {

/// \brief Baseline of one camera relative to the base, in units of the rig's unit baseline.
/// A point at (x, y) in the base with disparity d appears at (x - bx d, y - by d) in the camera.
struct Baseline {
  double bx = 0.0;
  double by = 0.0;
};

/// Table for a rectified rig: camera 0 is the identity, camera c (1..N-1, baselines[c-1]) at
/// plane k points at X16 = 16 x - round(bx * 16 (min_disparity + k)), likewise Y. Entries beyond the
/// kGcMargin band (or int16) are saturated into it: the golden model clamps coordinates into the
/// image before sampling, so saturation never changes a sample (a test proves it).
GcTable rectified_table(int width, int height, const std::vector<Baseline>& baselines,
                        int disparities, int min_disparity = 0);

}  // namespace sm::lut
