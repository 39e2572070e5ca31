// SPDX-License-Identifier: MIT
// SAD, SSAD and min-finder: the unit functions (by definition) and the fused row-streaming match
// stage that the pipeline runs (running column and row sums, streaming min-finder).
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>

#include "check.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm {

namespace {
constexpr std::uint32_t kNone = limits::kSsadNone;
}

Image<std::uint16_t> sad(const GreyImage& base_samples, const std::vector<GreyImage>& samples) {
  Image<std::uint16_t> out(base_samples.width(), base_samples.height());
  for (const GreyImage& s : samples) {
    if (!s.same_size(base_samples)) {
      throw std::invalid_argument("sad: sample images differ in size from the base");
    }
    for (std::size_t i = 0; i < out.size(); ++i) {
      out.data()[i] = static_cast<std::uint16_t>(
          out.data()[i] + std::abs(int{s.data()[i]} - int{base_samples.data()[i]}));
    }
  }
  return out;
}

Image<std::uint32_t> ssad(const Image<std::uint16_t>& sad_plane, int window) {
  detail::check_range("window", window, limits::kMinWindow, limits::kMaxWindow);
  detail::check_odd("window", window);
  const int w = sad_plane.width();
  const int h = sad_plane.height();
  const int r = window / 2;
  Image<std::uint32_t> out(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint32_t s = 0;
      for (int v = std::max(0, y - r); v <= std::min(h - 1, y + r); ++v) {
        for (int u = std::max(0, x - r); u <= std::min(w - 1, x + r); ++u) s += sad_plane.at(u, v);
      }
      out.at(x, y) = s;
    }
  }
  return out;
}

MinFindOut min_find(const std::uint32_t* s, int count) {
  detail::check_range("min_find count", count, 1, limits::kMaxDisparities);
  MinFindOut out;
  int best = 0;
  for (int d = 1; d < count; ++d) {
    if (s[d] < s[best]) best = d;  // strict: ties keep the smallest disparity
  }
  out.disp = static_cast<std::uint16_t>(best);
  out.best = s[best];
  out.left = best > 0 ? s[best - 1] : kNone;
  out.right = best + 1 < count ? s[best + 1] : kNone;
  for (int d = 0; d < count; ++d) {
    if (std::abs(d - best) >= 2) out.second = std::min(out.second, s[d]);
  }
  return out;
}

void MinFindStream::push(std::uint32_t v) {
  const int d = next_d_++;
  if (d == 0 || v < out_.best) {
    out_.disp = static_cast<std::uint16_t>(d);
    out_.best = v;
    out_.left = prev_;
    out_.right = kNone;
    before_ = prefix_min2_;
    after_ = kNone;
  } else if (d == out_.disp + 1) {
    out_.right = v;
  } else {
    after_ = std::min(after_, v);
  }
  prefix_min2_ = std::min(prefix_min2_, prev_);
  prev_ = v;
}

MinFindOut MinFindStream::finish() const {
  MinFindOut out = out_;
  out.second = std::min(before_, after_);
  return out;
}

namespace {

/// Samples one table row of one camera. Rows whose entries are an exact pure shift
/// (x16 = x16[0] + 16 x, y16 constant: every rectified rig) take a vectorisable path; any other row
/// takes the per-pixel path. Both compute gc_sample() exactly (tests compare them).
class RowSampler {
 public:
  RowSampler(const GreyImage& codes) : w_(codes.width()), h_(codes.height()), pw_(w_ + 1) {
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

  void sample(const GcEntry* __restrict e, std::uint8_t* __restrict out) const {
    const int x0 = e[0].x16;
    const int y0 = e[0].y16;
    // Compare the entries, read as packed 32-bit words, with the pure shift (vectorises).
    static_assert(sizeof(GcEntry) == 4, "GcEntry must pack into 32 bits");
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "x16 must be the low half-word");
    const std::uint32_t yword = static_cast<std::uint32_t>(y0 & 0xFFFF) << 16;
    std::uint32_t diff = 0;
    for (int x = 0; x < w_; ++x) {
      std::uint32_t word;
      std::memcpy(&word, &e[x], sizeof word);
      diff |= word ^ (static_cast<std::uint32_t>((x0 + 16 * x) & 0xFFFF) | yword);
    }
    if (diff != 0) {
      for (int x = 0; x < w_; ++x) out[x] = one(e[x].x16, e[x].y16);
      return;
    }
    // In-image span: 0 <= x0 + 16 x <= xmax, i.e. x in [lo, hi).
    const int xmax = (w_ - 1) * limits::kSubpix;
    const int lo = std::clamp(x0 >= 0 ? 0 : (-x0 + 15) / 16, 0, w_);
    const int hi = std::clamp(x0 > xmax ? 0 : (xmax - x0) / 16 + 1, lo, w_);
    for (int x = 0; x < lo; ++x) out[x] = one(x0 + 16 * x, y0);
    for (int x = hi; x < w_; ++x) out[x] = one(x0 + 16 * x, y0);
    if (hi <= lo) return;
    const int ys = std::clamp(y0, 0, (h_ - 1) * limits::kSubpix);
    const int fx = x0 & (limits::kSubpix - 1);
    const int fy = ys & (limits::kSubpix - 1);
    const std::uint8_t* __restrict q0 =
        padded_.data() +
        static_cast<std::size_t>(ys >> limits::kSubpixBits) * static_cast<std::size_t>(pw_) +
        (x0 >> limits::kSubpixBits);
    const std::uint8_t* __restrict q1 = q0 + pw_;
    for (int x = lo; x < hi; ++x) {
      const int top = 16 * q0[x] + fx * (q0[x + 1] - q0[x]);
      const int bot = 16 * q1[x] + fx * (q1[x + 1] - q1[x]);
      out[x] = static_cast<std::uint8_t>((16 * top + fy * (bot - top) + 8) >> 4);
    }
  }

 private:
  std::uint8_t one(int x16, int y16) const {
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

  int w_, h_, pw_;
  std::vector<std::uint8_t> padded_;
};

/// v[x] = cs[x] + ... + cs[x + K - 1], with K a compile-time constant so that the sum stays in
/// registers (one instantiation per legal window).
template <int K>
void box_sum_k(const std::uint32_t* __restrict cs, std::uint32_t* __restrict v, std::size_t n) {
  for (std::size_t x = 0; x < n; ++x) {
    std::uint32_t s = 0;
    for (int k = 0; k < K; ++k) s += cs[x + static_cast<std::size_t>(k)];
    v[x] = s;
  }
}

void box_sum(int window, const std::uint32_t* cs, std::uint32_t* v, std::size_t n) {
  switch (window) {
    case 1: box_sum_k<1>(cs, v, n); break;
    case 3: box_sum_k<3>(cs, v, n); break;
    case 5: box_sum_k<5>(cs, v, n); break;
    case 7: box_sum_k<7>(cs, v, n); break;
    case 9: box_sum_k<9>(cs, v, n); break;
    case 11: box_sum_k<11>(cs, v, n); break;
    case 13: box_sum_k<13>(cs, v, n); break;
    default:
      throw std::invalid_argument("window = " + std::to_string(window) + " is not odd 1..13");
  }
}

/// Streaming min-finder state for one row of pixels (structure of arrays, see MinFindStream).
struct MinFindRow {
  explicit MinFindRow(std::size_t n)
      : best(n), disp(n), left(n), right(n), before(n), after(n), pre2(n), prev(n) {}
  std::vector<std::uint32_t> best, disp, left, right, before, after, pre2, prev;

  void first(const std::uint32_t* __restrict v) {
    const std::size_t n = best.size();
    for (std::size_t i = 0; i < n; ++i) {
      best[i] = v[i];
      prev[i] = v[i];
      disp[i] = 0;
      left[i] = right[i] = before[i] = after[i] = pre2[i] = kNone;
    }
  }

  void push(std::uint32_t d, const std::uint32_t* __restrict v) {
    const std::size_t n = best.size();
    std::uint32_t* __restrict b = best.data();
    std::uint32_t* __restrict bd = disp.data();
    std::uint32_t* __restrict l = left.data();
    std::uint32_t* __restrict r = right.data();
    std::uint32_t* __restrict bf = before.data();
    std::uint32_t* __restrict af = after.data();
    std::uint32_t* __restrict p2 = pre2.data();
    std::uint32_t* __restrict pv = prev.data();
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t x = v[i];
      const bool nb = x < b[i];
      const bool adj = d == bd[i] + 1;
      l[i] = nb ? pv[i] : l[i];
      r[i] = nb ? kNone : (adj ? x : r[i]);
      bf[i] = nb ? p2[i] : bf[i];
      af[i] = nb ? kNone : (adj ? af[i] : std::min(af[i], x));
      bd[i] = nb ? d : bd[i];
      b[i] = nb ? x : b[i];
      p2[i] = std::min(p2[i], pv[i]);
      pv[i] = x;
    }
  }

  void store(MinFindOut* out) const {
    for (std::size_t i = 0; i < best.size(); ++i) {
      out[i].disp = static_cast<std::uint16_t>(disp[i]);
      out[i].best = best[i];
      out[i].left = left[i];
      out[i].right = right[i];
      out[i].second = std::min(before[i], after[i]);
    }
  }
};

}  // namespace

namespace {

/// One code image per configured camera, each of the configured size.
void check_codes(const PipelineParams& p, const std::vector<GreyImage>& codes) {
  detail::check_range("code images", static_cast<int>(codes.size()), p.num_cameras, p.num_cameras);
  for (int c = 0; c < p.num_cameras; ++c) {
    if (!codes[static_cast<std::size_t>(c)].same_size(p.width, p.height)) {
      throw std::invalid_argument("code image of camera " + std::to_string(c) +
                                  " does not match the configured size");
    }
  }
}

}  // namespace

Image<MinFindOut> match(const PipelineConfig& config, const std::vector<GreyImage>& codes) {
  const PipelineParams& p = config.params;
  check_codes(p, codes);
  const int w = p.width;
  const int h = p.height;
  const int nd = p.disparities;
  const int nc = p.num_cameras;
  const int r = p.window / 2;
  const std::size_t wz = static_cast<std::size_t>(w);
  std::vector<RowSampler> samplers(codes.begin(), codes.end());

  // Base samples (camera 0, one plane for every disparity).
  GreyImage base(w, h);
  for (int y = 0; y < h; ++y) samplers[0].sample(config.table.row(0, 0, y), base.row(y));

  // Ring of SAD rows: slot = row % ring_rows, each slot nd x w.
  const int ring_rows = p.window + 1;
  const std::size_t plane = static_cast<std::size_t>(nd) * wz;
  std::vector<std::uint16_t> ring(static_cast<std::size_t>(ring_rows) * plane);
  std::vector<std::uint8_t> tmp(wz);
  auto sad_row = [&](int y) -> const std::uint16_t* {
    std::uint16_t* slot = ring.data() + static_cast<std::size_t>(y % ring_rows) * plane;
    const std::uint8_t* __restrict b = base.row(y);
    for (int d = 0; d < nd; ++d) {
      std::uint16_t* __restrict s = slot + static_cast<std::size_t>(d) * wz;
      std::fill(s, s + w, std::uint16_t{0});
      for (int c = 1; c < nc; ++c) {
        std::uint8_t* __restrict t = tmp.data();
        samplers[static_cast<std::size_t>(c)].sample(config.table.row(c, d, y), t);
        for (std::size_t x = 0; x < wz; ++x) {
          s[x] = static_cast<std::uint16_t>(s[x] + std::abs(int{t[x]} - int{b[x]}));
        }
      }
    }
    return slot;
  };

  // Column sums over the window rows, with r zero columns on each side of every disparity row so
  // that the horizontal window sum needs no border test (SAD counts as 0 outside the image).
  const std::size_t cw = wz + 2 * static_cast<std::size_t>(r);
  std::vector<std::uint32_t> colsum(static_cast<std::size_t>(nd) * cw, 0);
  auto accumulate = [&](const std::uint16_t* s, bool add) {
    for (int d = 0; d < nd; ++d) {
      std::uint32_t* __restrict cs = colsum.data() + static_cast<std::size_t>(d) * cw + r;
      const std::uint16_t* __restrict sr = s + static_cast<std::size_t>(d) * wz;
      if (add) {
        for (std::size_t x = 0; x < wz; ++x) cs[x] += sr[x];
      } else {
        for (std::size_t x = 0; x < wz; ++x) cs[x] -= sr[x];
      }
    }
  };
  for (int y = 0; y <= std::min(r, h - 1); ++y) accumulate(sad_row(y), true);

  std::vector<std::uint32_t> row_ssad(wz);
  MinFindRow state(wz);
  Image<MinFindOut> out(w, h);
  for (int y = 0; y < h; ++y) {
    for (int d = 0; d < nd; ++d) {
      const std::uint32_t* __restrict cs = colsum.data() + static_cast<std::size_t>(d) * cw;
      std::uint32_t* __restrict v = row_ssad.data();
      box_sum(p.window, cs, v, wz);
      if (d == 0) {
        state.first(v);
      } else {
        state.push(static_cast<std::uint32_t>(d), v);
      }
    }
    state.store(out.row(y));
    // Slide the window down one row: drop row y - r, add row y + r + 1.
    if (y - r >= 0) {
      accumulate(ring.data() + static_cast<std::size_t>((y - r) % ring_rows) * plane, false);
    }
    if (y + r + 1 < h) accumulate(sad_row(y + r + 1), true);
  }
  return out;
}

}  // namespace sm
