// SPDX-License-Identifier: MIT
// Compressor: LoG response to a 4-bit code through 15 programmable ascending thresholds.
#include <algorithm>
#include <cmath>
#include <string>

#include "check.hpp"
#include "rows.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm {

void CompressTable::validate() const {
  for (int k = 1; k < limits::kNumThresholds; ++k) {
    if (threshold[static_cast<std::size_t>(k)] <= threshold[static_cast<std::size_t>(k - 1)]) {
      throw std::invalid_argument("compress threshold[" + std::to_string(k) +
                                  "] = " + std::to_string(threshold[static_cast<std::size_t>(k)]) +
                                  " must exceed threshold[" + std::to_string(k - 1) + "] = " +
                                  std::to_string(threshold[static_cast<std::size_t>(k - 1)]));
    }
  }
}

CompressTable make_compress_table(int scale) {
  detail::check_range("compress_scale", scale, 1, limits::kMaxCompressScale);
  CompressTable t;
  const int mid = limits::kCodeZero - 1;  // index 7 holds the zero threshold
  t.threshold[static_cast<std::size_t>(mid)] = 0;
  std::int32_t last = 1;  // t[8] >= 2 keeps t[6] = 1 - t[8] below t[7] = 0
  for (int k = 1; k <= mid; ++k) {
    const double r = 8.0 * scale * std::atanh(k / 8.0);
    std::int32_t v = static_cast<std::int32_t>(std::lround(r));
    if (v <= last) v = last + 1;  // keep strictly ascending for tiny scales
    last = v;
    t.threshold[static_cast<std::size_t>(mid + k)] = v;
    t.threshold[static_cast<std::size_t>(mid - k)] = 1 - v;
  }
  t.validate();
  return t;
}

std::uint8_t compress_one(std::int32_t response, const CompressTable& table) {
  std::uint8_t code = 0;
  for (std::int32_t t : table.threshold) code = static_cast<std::uint8_t>(code + (response >= t));
  return code;
}

void detail::compress_rows(const Image<std::int32_t>& response, const CompressTable& table, int y0,
                           int y1, GreyImage& out) {
  // compress_one() per pixel: the count of thresholds <= the response, the 15 thresholds held in
  // registers (a constant trip count: the inner loop unrolls, the pixel loop vectorises).
  const std::int32_t* __restrict r = response.row(y0);
  std::uint8_t* __restrict o = out.row(y0);
  const std::size_t n =
      static_cast<std::size_t>(y1 - y0) * static_cast<std::size_t>(response.width());
  const auto t = table.threshold;
  for (std::size_t i = 0; i < n; ++i) {
    int code = 0;
    for (std::size_t k = 0; k < t.size(); ++k) code += r[i] >= t[k];
    o[i] = static_cast<std::uint8_t>(code);
  }
}

GreyImage compress(const Image<std::int32_t>& response, const CompressTable& table) {
  GreyImage out(response.width(), response.height());
  detail::compress_rows(response, table, 0, response.height(), out);
  return out;
}

}  // namespace sm
