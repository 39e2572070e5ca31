// SPDX-License-Identifier: MIT
// Bounded table sources (full, rectified shifts, compact expanded row by row) and the row sampler
// of the match stage.
#include "sm/golden/table_source.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "check.hpp"

namespace sm {

void check_threads(int threads) { detail::check_range("threads", threads, 1, kMaxThreads); }

// ---------------------------------------------------------------- full table
GcRow FullTableSource::row(int camera, int d, int y, GcScratch& /*scratch*/) const {
  GcRow r;
  r.entries = table_->row(camera, d, y);
  return r;
}

std::uint64_t FullTableSource::bytes() const {
  const std::uint64_t planes =
      1 + std::uint64_t(table_->num_cameras() - 1) * std::uint64_t(table_->disparities());
  return planes * std::uint64_t(table_->width()) * std::uint64_t(table_->height()) *
         sizeof(GcEntry);
}

// ---------------------------------------------------------------- rectified shifts
ShiftSource::ShiftSource(int width, int height, int cameras, int disparities,
                         std::vector<std::int32_t> dx16, std::vector<std::int32_t> dy16)
    : width_(width),
      height_(height),
      cameras_(cameras),
      disparities_(disparities),
      dx16_(std::move(dx16)),
      dy16_(std::move(dy16)) {
  detail::check_table_size(width, height, cameras, disparities);
  const std::size_t n =
      static_cast<std::size_t>(cameras - 1) * static_cast<std::size_t>(disparities);
  detail::check_range("shift offsets", dx16_.size(), n, n);
  detail::check_range("shift offsets", dy16_.size(), n, n);
  constexpr std::int32_t lim = std::int32_t{1} << 20;
  for (std::size_t i = 0; i < n; ++i) {
    detail::check_range("shift dx16", dx16_[i], -lim, lim);
    detail::check_range("shift dy16", dy16_[i], -lim, lim);
  }
}

GcRow ShiftSource::row(int camera, int d, int y, GcScratch& /*scratch*/) const {
  GcRow r;
  r.shift = true;
  r.y16 = y * limits::kSubpix;
  if (camera > 0) {
    const std::size_t i = static_cast<std::size_t>(camera - 1) * disparities_ + d;
    r.x16 = -dx16_[i];
    r.y16 -= dy16_[i];
  }
  return r;
}

GcTable ShiftSource::materialise() const {
  GcTable table(width_, height_, cameras_, disparities_);
  const int m = limits::kGcMargin * limits::kSubpix;
  const int xhi = std::min(32767, (width_ - 1) * limits::kSubpix + m);
  const int yhi = std::min(32767, (height_ - 1) * limits::kSubpix + m);
  GcScratch none;
  for (int c = 1; c < cameras_; ++c) {
    for (int k = 0; k < disparities_; ++k) {
      for (int y = 0; y < height_; ++y) {
        const GcRow r = row(c, k, y, none);
        GcEntry* e = table.row(c, k, y);
        const auto ys = static_cast<std::int16_t>(std::clamp(r.y16, -m, yhi));
        for (int x = 0; x < width_; ++x) {
          e[x] = GcEntry{static_cast<std::int16_t>(std::clamp(r.x16 + 16 * x, -m, xhi)), ys};
        }
      }
    }
  }
  return table;
}

// ---------------------------------------------------------------- compact, row by row
CompactSource::CompactSource(compact::CompactTable table) : table_(std::move(table)) {
  table_.validate();
}

GcRow CompactSource::row(int camera, int d, int y, GcScratch& s) const {
  const int w = table_.width();
  const int seg = camera == 0 ? 0 : d >> table_.segment_shift();
  const std::int64_t k = camera == 0 ? 0 : d & ((1 << table_.segment_shift()) - 1);
  if (s.segment != seg || s.y != y || s.samples.size() != static_cast<std::size_t>(w)) {
    s.samples.resize(static_cast<std::size_t>(w));
    for (int x = 0; x < w; ++x) s.samples[x] = compact::interpolate(table_, camera, seg, x, y);
    s.segment = seg;
    s.y = y;
  }
  s.entries.resize(static_cast<std::size_t>(w));
  const int h = table_.height();
  for (int x = 0; x < w; ++x) {
    const compact::Sample& p = s.samples[static_cast<std::size_t>(x)];
    // expand() adds the step once per plane of the segment: the same integer as k * step.
    s.entries[static_cast<std::size_t>(x)] =
        GcEntry{compact::to_entry(p.x + k * p.sx, w), compact::to_entry(p.y + k * p.sy, h)};
  }
  GcRow r;
  r.entries = s.entries.data();
  return r;
}

// ---------------------------------------------------------------- row sampler
RowSampler::RowSampler(const GreyImage& codes)
    : w_(codes.width()), h_(codes.height()), pw_(w_ + 1) {
  // One replicated column and row, so the right/lower neighbour needs no clamp.
  padded_.resize(static_cast<std::size_t>(pw_) * static_cast<std::size_t>(h_ + 1));
  for (int y = 0; y <= h_; ++y) {
    const std::uint8_t* src = codes.row(std::min(y, h_ - 1));
    std::uint8_t* dst =
        padded_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(pw_);
    std::copy(src, src + w_, dst);
    dst[w_] = src[w_ - 1];
  }
}

void RowSampler::sample(const GcRow& row, std::uint8_t* __restrict out) const {
  sample(row, out, w_);
}

void RowSampler::sample(const GcRow& row, std::uint8_t* __restrict out, int n) const {
  if (row.shift) {
    sample_shift(row.x16, row.y16, out, n);
    return;
  }
  const GcEntry* __restrict e = row.entries;
  const int x0 = e[0].x16;
  const int y0 = e[0].y16;
  // Compare the entries, read as packed 32-bit words, with the pure shift (vectorises).
  static_assert(sizeof(GcEntry) == 4, "GcEntry must pack into 32 bits");
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "x16 must be the low half-word");
  const std::uint32_t yword = static_cast<std::uint32_t>(y0 & 0xFFFF) << 16;
  std::uint32_t diff = 0;
  for (int x = 0; x < n; ++x) {
    std::uint32_t word;
    std::memcpy(&word, &e[x], sizeof word);
    diff |= word ^ (static_cast<std::uint32_t>((x0 + 16 * x) & 0xFFFF) | yword);
  }
  if (diff == 0) {
    sample_shift(x0, y0, out, n);
  } else {
    for (int x = 0; x < n; ++x) out[x] = one(e[x].x16, e[x].y16);
  }
}

void RowSampler::sample_shift(int x0, int y0, std::uint8_t* __restrict out, int n_out) const {
  // In-image span: 0 <= x0 + 16 x <= xmax, i.e. x in [lo, hi), x < n_out.
  const int xmax = (w_ - 1) * limits::kSubpix;
  const int lo = std::clamp(x0 >= 0 ? 0 : (-x0 + 15) / 16, 0, n_out);
  const int hi = std::clamp(x0 > xmax ? 0 : (xmax - x0) / 16 + 1, lo, n_out);
  // Left of the span every coordinate clamps to column 0, right of it to column w - 1: one sample.
  if (lo > 0) std::fill(out, out + lo, one(x0, y0));
  if (hi < n_out) std::fill(out + hi, out + n_out, one(x0 + 16 * (n_out - 1), y0));
  if (hi <= lo) return;
  const int ys = std::clamp(y0, 0, (h_ - 1) * limits::kSubpix);
  const int fx = x0 & (limits::kSubpix - 1);
  const int fy = ys & (limits::kSubpix - 1);
  // Pixel x reads columns x + off and x + off + 1 (off = floor(x0 / 16)), inside for x in [lo, hi).
  const int off = x0 >> limits::kSubpixBits;
  const std::uint8_t* __restrict q0 =
      padded_.data() +
      static_cast<std::size_t>(ys >> limits::kSubpixBits) * static_cast<std::size_t>(pw_) +
      (lo + off);
  const std::uint8_t* __restrict q1 = q0 + pw_;
  std::uint8_t* __restrict o = out + lo;
  const int n = hi - lo;
  if (fx == 0 && fy == 0) {  // a whole pixel: (16 (16 p00) + 8) >> 4 = 16 p00
    for (int x = 0; x < n; ++x) o[x] = static_cast<std::uint8_t>(q0[x] << limits::kSubpixBits);
    return;
  }
  if (fy == 0) {  // one row: the lower neighbour has weight 0
    for (int x = 0; x < n; ++x) {
      o[x] = static_cast<std::uint8_t>((16 * (16 * q0[x] + fx * (q0[x + 1] - q0[x])) + 8) >> 4);
    }
    return;
  }
  for (int x = 0; x < n; ++x) {
    const int top = 16 * q0[x] + fx * (q0[x + 1] - q0[x]);
    const int bot = 16 * q1[x] + fx * (q1[x + 1] - q1[x]);
    o[x] = static_cast<std::uint8_t>((16 * top + fy * (bot - top) + 8) >> 4);
  }
}

std::uint8_t RowSampler::one(int x16, int y16) const {
  const int xs = std::clamp(x16, 0, (w_ - 1) * limits::kSubpix);
  const int ys = std::clamp(y16, 0, (h_ - 1) * limits::kSubpix);
  const int fx = xs & (limits::kSubpix - 1);
  const int fy = ys & (limits::kSubpix - 1);
  const std::uint8_t* q =
      padded_.data() + (ys >> limits::kSubpixBits) * pw_ + (xs >> limits::kSubpixBits);
  const int top = 16 * q[0] + fx * (q[1] - q[0]);
  const int bot = 16 * q[pw_] + fx * (q[pw_ + 1] - q[pw_]);
  return static_cast<std::uint8_t>((16 * top + fy * (bot - top) + 8) >> 4);
}

}  // namespace sm
