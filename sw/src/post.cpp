// SPDX-License-Identifier: MIT
// Sub-pixel interpolation and uniqueness rejection of the min-finder output.
#include "sm/sw/post.hpp"

#include <cstdint>

namespace sm::post {

namespace {
std::int64_t floor_div(std::int64_t a, std::int64_t b) {  // b > 0
  std::int64_t q = a / b;
  if ((a % b != 0) && (a < 0)) --q;
  return q;
}
}  // namespace

int subpixel_offset16(const MinFindOut& m) {
  if (m.left == limits::kSsadNone || m.right == limits::kSsadNone) return 0;
  const std::int64_t l = m.left;
  const std::int64_t r = m.right;
  const std::int64_t c = m.best;
  const std::int64_t den = l + r - 2 * c;
  if (den <= 0) return 0;
  return static_cast<int>(floor_div(16 * (l - r) + den, 2 * den));
}

Image<std::uint16_t> to_disparity16(const Image<MinFindOut>& mf, const DisparityOptions& opt) {
  Image<std::uint16_t> out(mf.width(), mf.height());
  for (std::size_t i = 0; i < mf.size(); ++i) {
    const MinFindOut& m = mf.data()[i];
    bool valid = true;
    if (opt.uniqueness > 0 && m.second != limits::kSsadNone) {
      valid = (std::int64_t{m.second} - m.best) * 100 >= std::int64_t{opt.uniqueness} * m.best;
    }
    int d16 = limits::kSubpix * (opt.min_disparity + m.disp);
    if (opt.subpixel) d16 += subpixel_offset16(m);
    if (d16 < 0) d16 = 0;
    out.data()[i] = valid && d16 < limits::kDispInvalid ? static_cast<std::uint16_t>(d16)
                                                        : limits::kDispInvalid;
  }
  return out;
}

}  // namespace sm::post
