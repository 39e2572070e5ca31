// SPDX-License-Identifier: MIT
// LoG convolver: integer kernel from sigma (zero sum) and the convolution with replicated borders.
#include <algorithm>
#include <cmath>
#include <string>

#include "check.hpp"
#include "rows.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm {

int LogKernel::positive_sum() const {
  int sum = 0;
  for (std::int16_t c : coef) sum += c > 0 ? c : 0;
  return sum;
}

LogKernel make_log_kernel(int size, double sigma) {
  detail::check_range("log_size", size, limits::kMinLogSize, limits::kMaxLogSize);
  detail::check_odd("log_size", size);
  detail::check_range("log_sigma", sigma, limits::kMinLogSigma, limits::kMaxLogSigma);
  const int r = size / 2;
  const std::size_t n = static_cast<std::size_t>(size * size);
  std::vector<double> k(n);
  double mean = 0.0;
  for (int y = -r; y <= r; ++y) {
    for (int x = -r; x <= r; ++x) {
      const double q = (x * x + y * y) / (2.0 * sigma * sigma);
      const double v = (1.0 - q) * std::exp(-q);  // -LoG up to a positive factor
      k[static_cast<std::size_t>((y + r) * size + (x + r))] = v;
      mean += v;
    }
  }
  mean /= static_cast<double>(n);
  double pos = 0.0;
  for (double& v : k) {
    v -= mean;
    pos += v > 0 ? v : 0.0;
  }
  LogKernel kernel;
  kernel.size = size;
  kernel.coef.resize(n);
  const std::size_t centre = static_cast<std::size_t>(r * size + r);
  int others = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i == centre) continue;
    const long c = std::lround(k[i] * limits::kLogPosSum / pos);
    kernel.coef[i] = static_cast<std::int16_t>(c);
    others += static_cast<int>(c);
  }
  kernel.coef[centre] = static_cast<std::int16_t>(-others);
  const int lim = (1 << (limits::kLogCoefBits - 1)) - 1;
  for (std::int16_t c : kernel.coef) {
    detail::check_range("LoG coefficient", static_cast<int>(c), -lim - 1, lim);
  }
  detail::check_range("255 * LoG positive sum", 255 * kernel.positive_sum(), 0,
                      (1 << (limits::kLogRespBits - 1)) - 1);
  return kernel;
}

namespace {

/// True when the kernel is mirror-symmetric in x and in y (every make_log_kernel kernel is: its
/// coefficients depend on x^2 + y^2 only).
bool mirror_symmetric(const LogKernel& k) {
  const int n = k.size;
  for (int ky = 0; ky < n; ++ky) {
    for (int kx = 0; kx < n; ++kx) {
      if (k.at(kx, ky) != k.at(n - 1 - kx, ky) || k.at(kx, ky) != k.at(kx, n - 1 - ky)) {
        return false;
      }
    }
  }
  return true;
}

/// acc[x] += sum over kx of c(kx) s[x + kx] for one kernel row whose coefficients are mirrored
/// (c(kx) = c(n - 1 - kx)): c (s[x + kx] + s[x + n - 1 - kx]), the same exact integer sum.
template <typename S>
__attribute__((noinline)) void mirrored_row(const S* __restrict s, const std::int16_t* row, int n,
                                            std::int32_t* __restrict acc, int w) {
  const int r = n / 2;
  for (int kx = 0; kx < r; ++kx) {
    const std::int32_t c = row[kx];
    if (c == 0) continue;
    const S* a = s + kx;
    const S* b = s + (n - 1 - kx);
    for (int x = 0; x < w; ++x) acc[x] += c * (std::int32_t{a[x]} + std::int32_t{b[x]});
  }
  const std::int32_t c = row[r];
  if (c != 0) {
    for (int x = 0; x < w; ++x) acc[x] += c * std::int32_t{s[x + r]};
  }
}

}  // namespace

void detail::log_convolve_rows(const GreyImage& in, const LogKernel& kernel, int y0, int y1,
                               Image<std::int32_t>& out) {
  const int w = in.width();
  const int h = in.height();
  const int r = kernel.size / 2;
  const int n = kernel.size;
  // Replicated border: a padded copy of rows y0 - r .. y1 + r - 1, coordinates clamped into the
  // image; padded row k holds image row clamp(y0 - r + k).
  const int pw = w + 2 * r;
  const int ph = y1 - y0 + 2 * r;
  std::vector<std::uint8_t> padded(static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph));
  for (int py = 0; py < ph; ++py) {
    const std::uint8_t* src = in.row(std::clamp(y0 - r + py, 0, h - 1));
    std::uint8_t* dst = padded.data() + static_cast<std::size_t>(py) * static_cast<std::size_t>(pw);
    for (int px = 0; px < pw; ++px) dst[px] = src[std::clamp(px - r, 0, w - 1)];
  }
  auto prow = [&](int k) {
    return padded.data() + static_cast<std::size_t>(k) * static_cast<std::size_t>(pw);
  };
  const bool mirrored = mirror_symmetric(kernel);
  std::vector<std::uint16_t> pair(static_cast<std::size_t>(pw));
  for (int y = y0; y < y1; ++y) {
    std::int32_t* acc = out.row(y);
    std::fill(acc, acc + w, 0);
    const int k0 = y - y0;  // padded row of kernel row 0
    if (mirrored) {
      // Rows ky and n - 1 - ky share their coefficients: add the two padded rows first (<= 510),
      // then each mirrored row once.
      for (int ky = 0; ky <= r; ++ky) {
        const std::uint8_t* top = prow(k0 + ky);
        const std::int16_t* row = kernel.coef.data() + static_cast<std::size_t>(ky * n);
        if (ky == r) {
          mirrored_row(top, row, n, acc, w);
          continue;
        }
        const std::uint8_t* bot = prow(k0 + n - 1 - ky);
        for (int x = 0; x < pw; ++x)
          pair[static_cast<std::size_t>(x)] = std::uint16_t(top[x] + bot[x]);
        mirrored_row(pair.data(), row, n, acc, w);
      }
      continue;
    }
    for (int ky = 0; ky < n; ++ky) {
      const std::uint8_t* src = prow(k0 + ky);
      for (int kx = 0; kx < n; ++kx) {
        const std::int32_t c = kernel.at(kx, ky);
        if (c == 0) continue;
        const std::uint8_t* s = src + kx;
        for (int x = 0; x < w; ++x) acc[x] += c * static_cast<std::int32_t>(s[x]);
      }
    }
  }
}

Image<std::int32_t> log_convolve(const GreyImage& in, const LogKernel& kernel) {
  Image<std::int32_t> out(in.width(), in.height());
  detail::log_convolve_rows(in, kernel, 0, in.height(), out);
  return out;
}

}  // namespace sm
