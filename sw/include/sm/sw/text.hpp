// SPDX-License-Identifier: MIT
// Numbers in messages: the one formatting rule of every "field = value ..." error of sw/.
#pragma once

#include <cstdio>
#include <string>

namespace sm::text {

/// v with up to 10 significant digits and no trailing zeros ("0.15", "4", "1.5e-07").
inline std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// An image size in messages: "384x288" (width x height, px).
inline std::string size_of(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace sm::text
