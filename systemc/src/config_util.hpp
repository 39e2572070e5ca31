// SPDX-License-Identifier: MIT
// What the board file's reading (config_parse.cpp) and checking (config_check.cpp) share: the
// error, numbers in messages, and the documented ranges of the fields (docs/board.md).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "sm/golden/pipeline.hpp"

namespace sm::board::cfg {

[[noreturn]] inline void fail(const std::string& msg) { throw std::invalid_argument(msg); }

/// A number in a message: integers in full ("1048576"), others with up to 10 significant digits.
inline std::string num(double v) {
  char buf[40];
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e18) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.10g", v);
  }
  return buf;
}

/// A documented integer range: values outside it are refused, printed as integers.
struct Range {
  std::int64_t lo, hi;
};
constexpr Range kFrames{1, 1000};
constexpr Range kWatchdog{1, 1'000'000'000'000};
constexpr Range kWidth{1, limits::kMaxWidth}, kHeight{1, limits::kMaxHeight};
constexpr Range kBlank{0, 100000};
constexpr Range kDepth{1, 1 << 20};
constexpr Range kLinkWidth{1, 1 << 16};
constexpr Range kLatency{0, 1000};
constexpr Range kLanes{1, 16};
constexpr Range kChains{1, 16};
constexpr Range kTablePorts{1, 1 + 16 * (limits::kMaxCameras - 1)};  // a beat's reads at most
constexpr Range kStallAfter{0, std::int64_t{1} << 50};
constexpr Range kMinDisparity{-1000, 1000};
constexpr double kMinLink = 0.001, kMaxLink = 1e6;  // link_mbytes_s

inline std::int64_t in_range(const std::string& field, std::int64_t v, Range r) {
  if (v < r.lo || v > r.hi) {
    fail(field + " = " + std::to_string(v) + " is out of range [" + std::to_string(r.lo) + ", " +
         std::to_string(r.hi) + "]");
  }
  return v;
}

/// A documented range of a real-valued field.
inline void in_range(const std::string& field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    fail(field + " = " + num(v) + " is out of range [" + num(lo) + ", " + num(hi) + "]");
  }
}

}  // namespace sm::board::cfg
