// SPDX-License-Identifier: MIT
// Parameter checks shared by the golden units: each throws std::invalid_argument naming the field.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

#include "sm/golden/limits.hpp"

namespace sm::detail {

template <typename T>
void check_range(const char* field, T value, T lo, T hi, const char* extra = "") {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream os;
    os << field << " = " << value << " is out of range [" << lo << ", " << hi << "]" << extra;
    throw std::invalid_argument(os.str());
  }
}

inline void check_odd(const char* field, int value) {
  if (value % 2 == 0) {
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) +
                                " must be odd");
  }
}

/// The size of a geometry-compensation table (full or bounded): width, height, cameras and
/// disparities in their ranges.
inline void check_table_size(int width, int height, int cameras, int disparities) {
  check_range("table width", width, 1, limits::kMaxWidth);
  check_range("table height", height, 1, limits::kMaxHeight);
  check_range("table cameras", cameras, limits::kMinCameras, limits::kMaxCameras);
  check_range("table disparities", disparities, limits::kMinDisparities, limits::kMaxDisparities);
}

}  // namespace sm::detail
