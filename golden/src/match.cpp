// SPDX-License-Identifier: MIT
// SAD, SSAD and min-finder: the unit functions (by definition) and the fused row-streaming match
// stage that the pipeline runs (running column and row sums, streaming min-finder).
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>

#include "check.hpp"
#include "rows.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/golden/table_source.hpp"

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

/// The "no such value" sentinel of the match stage's value type: 65535 for 16-bit sums (above
/// every real SSAD when ssad_fits_16() holds), kSsadNone for 32-bit sums.
template <typename T>
constexpr T none_of() {
  return sizeof(T) == 2 ? T(0xFFFF) : T(kNone);
}
template <typename T>
std::uint32_t widen(T v) {
  return v == none_of<T>() ? kNone : std::uint32_t{v};
}

/// True when every SSAD of (cameras, window) is below 65535: sums fit 16-bit lanes.
bool ssad_fits_16(int cameras, int window) {
  return (cameras - 1) * 15 * limits::kSubpix * window * window < 0xFFFF;
}

/// Bytes of one vector of the fused window-sum and min-finder kernel (GCC vector extensions): the
/// widest integer vector of the target, 64 with AVX-512, 32 with AVX2, else 16.
#if defined(__AVX512BW__)
constexpr std::size_t kVecBytes = 64;
#elif defined(__AVX2__)
constexpr std::size_t kVecBytes = 32;
#else
constexpr std::size_t kVecBytes = 16;
#endif

/// \brief One vector of lanes of T and its helpers.
template <typename T>
struct Lanes {
  typedef T V __attribute__((vector_size(kVecBytes)));
  static constexpr std::size_t n = kVecBytes / sizeof(T);
  static V splat(T s) {
    V v;
    for (std::size_t i = 0; i < n; ++i) v[i] = s;
    return v;
  }
  static V load(const T* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  /// c[0] + ... + c[K - 1], lane by lane (modular: the true sum fits T).
  template <int K>
  static V box(const T* c) {
    V s = load(c);
    for (int k = 1; k < K; ++k) s += load(c + k);
    return s;
  }
};

/// The fused window sum and min-finder over one row: for every group of Lanes<T>::n pixels, the
/// window sums of plane d = 0..nd-1 (K column sums each, row d of cs at `stride`) enter the
/// streaming min-finder (MinFindStream, lane by lane) held in registers; out[0..w) gets the result.
/// cs rows must be readable up to round_up(w, lanes) + K - 1 values (extra lanes are not stored).
template <int K, typename T>
__attribute__((noinline)) void box_min_row(const T* __restrict cs, std::size_t stride, int nd,
                                           std::size_t w, MinFindOut* __restrict out) {
  using L = Lanes<T>;
  using V = typename L::V;
  const V none = L::splat(none_of<T>());
  for (std::size_t x0 = 0; x0 < w; x0 += L::n) {
    const T* c = cs + x0;
    V b = L::template box<K>(c);
    V pv = b, bd = L::splat(0), l = none, r = none, bf = none, af = none, p2 = none;
    V dv = bd;
    for (int d = 1; d < nd; ++d) {
      const V x = L::template box<K>(c + static_cast<std::size_t>(d) * stride);
      const auto adj = bd == dv;  // dv is d - 1 here
      dv += 1;
      const auto nb = x < b;
      const V af_min = x < af ? x : af;
      l = nb ? pv : l;
      r = nb ? none : (adj ? x : r);
      bf = nb ? p2 : bf;
      af = nb ? none : (adj ? af : af_min);
      bd = nb ? dv : bd;
      b = nb ? x : b;
      p2 = pv < p2 ? pv : p2;
      pv = x;
    }
    const V second = bf < af ? bf : af;
    for (std::size_t i = 0; i < L::n && x0 + i < w; ++i) {
      MinFindOut& o = out[x0 + i];
      o.disp = static_cast<std::uint16_t>(bd[i]);
      o.best = widen<T>(b[i]);
      o.left = widen<T>(l[i]);
      o.right = widen<T>(r[i]);
      o.second = widen<T>(second[i]);
    }
  }
}

/// box_min_row with the window as a template argument (one instantiation per legal window).
template <typename T>
void box_min(int window, const T* cs, std::size_t stride, int nd, std::size_t w, MinFindOut* out) {
  switch (window) {
    case 1: box_min_row<1>(cs, stride, nd, w, out); break;
    case 3: box_min_row<3>(cs, stride, nd, w, out); break;
    case 5: box_min_row<5>(cs, stride, nd, w, out); break;
    case 7: box_min_row<7>(cs, stride, nd, w, out); break;
    case 9: box_min_row<9>(cs, stride, nd, w, out); break;
    case 11: box_min_row<11>(cs, stride, nd, w, out); break;
    case 13: box_min_row<13>(cs, stride, nd, w, out); break;
    default:
      throw std::invalid_argument("window = " + std::to_string(window) + " is not odd 1..13");
  }
}

/// The last camera's absolute differences added to the others' (partial, or none) give the new SAD
/// row; it replaces the row `old` in the column sums cs (drop: old is in them) and in the ring.
template <typename T, bool kPartial, bool kDrop>
__attribute__((noinline)) void add_sad_row(std::size_t n, const std::uint8_t* __restrict t,
                                           const std::uint8_t* __restrict b,
                                           const std::uint16_t* __restrict partial,
                                           std::uint16_t* __restrict old, T* __restrict cs) {
  for (std::size_t x = 0; x < n; ++x) {
    const int diff = int{t[x]} - int{b[x]};
    const auto nv =
        static_cast<std::uint16_t>((kPartial ? partial[x] : 0) + (diff < 0 ? -diff : diff));
    cs[x] = static_cast<T>(cs[x] + nv - (kDrop ? old[x] : 0));  // modular: the sum stays exact
    old[x] = nv;
  }
}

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

/// The source's shape must be the configuration's.
void check_source(const PipelineParams& p, const GcSource& s) {
  if (s.width() != p.width || s.height() != p.height) {
    throw std::invalid_argument("table size " + std::to_string(s.width()) + "x" +
                                std::to_string(s.height()) + " does not match the image size " +
                                std::to_string(p.width) + "x" + std::to_string(p.height));
  }
  detail::check_range("table cameras", s.num_cameras(), p.num_cameras, p.num_cameras);
  detail::check_range("table disparities", s.disparities(), p.disparities, p.disparities);
}

/// \brief What every band of the match stage shares (read only).
struct MatchShared {
  const PipelineParams& p;
  const GcSource& source;
  const std::vector<RowSampler>& samplers;
  const GreyImage& base;  ///< base samples, every row
};

/// \brief The match stage over base rows [y0, y1): a ring of the last `window` SAD rows of every
/// plane, running column sums over them (r zero columns each side, so the horizontal window needs
/// no border test: SAD counts as 0 outside the image), the window sum and the streaming min-finder.
template <typename T>
class MatchBand {
 public:
  MatchBand(const MatchShared& s) : s_(s) {
    const PipelineParams& p = s.p;
    wz_ = static_cast<std::size_t>(p.width);
    r_ = p.window / 2;
    // Column sums: r zero columns left, the row, zero columns up to the last whole vector and r
    // more (box_min_row reads whole vectors).
    const std::size_t lanes = Lanes<T>::n;
    cw_ = (wz_ + lanes - 1) / lanes * lanes + 2 * static_cast<std::size_t>(r_);
    plane_ = static_cast<std::size_t>(p.disparities) * wz_;
    ring_.assign(static_cast<std::size_t>(p.window) * plane_, 0);
    colsum_.assign(static_cast<std::size_t>(p.disparities) * cw_, 0);
    sad_.resize(wz_);
    tmp_.resize(wz_);
    scratch_.resize(static_cast<std::size_t>(p.num_cameras));
  }

  void run(int y0, int y1, Image<MinFindOut>& out) {
    const int h = s_.p.height;
    for (int y = std::max(0, y0 - r_); y <= std::min(h - 1, y0 + r_); ++y) slide(-1, y);
    for (int y = y0; y < y1; ++y) {
      box_min(s_.p.window, colsum_.data(), cw_, s_.p.disparities, wz_, out.row(y));
      if (y + 1 < y1) slide(y - r_ >= 0 ? y - r_ : -1, y + r_ + 1 < h ? y + r_ + 1 : -1);
    }
  }

 private:
  /// The SAD row of plane d at base row y: cameras 1..N-2 summed into sad_, then the last
  /// camera's differences added while the row enters the column sums and the ring slot `slot`
  /// (drop: the slot's row leaves the column sums at the same time).
  void add_row(int d, int y, std::uint16_t* slot, T* cs, bool drop) {
    const std::uint8_t* b = s_.base.row(y);
    const int nc = s_.p.num_cameras;
    std::uint8_t* t = tmp_.data();
    for (int c = 1; c < nc; ++c) {
      GcScratch& sc = scratch_[static_cast<std::size_t>(c)];
      s_.samplers[static_cast<std::size_t>(c)].sample(s_.source.row(c, d, y, sc), t,
                                                      static_cast<int>(wz_));
      if (c + 1 < nc) {
        std::uint16_t* __restrict s = sad_.data();
        for (std::size_t x = 0; x < wz_; ++x) {
          const int diff = int{t[x]} - int{b[x]};
          s[x] = static_cast<std::uint16_t>((c == 1 ? 0 : s[x]) + (diff < 0 ? -diff : diff));
        }
      }
    }
    if (nc > 2) {
      drop ? add_sad_row<T, true, true>(wz_, t, b, sad_.data(), slot, cs)
           : add_sad_row<T, true, false>(wz_, t, b, sad_.data(), slot, cs);
    } else {
      drop ? add_sad_row<T, false, true>(wz_, t, b, nullptr, slot, cs)
           : add_sad_row<T, false, false>(wz_, t, b, nullptr, slot, cs);
    }
  }

  /// Drops SAD row `drop` from the column sums and adds row `add` (either -1: none); the new row
  /// takes the dropped row's ring slot (they are `window` rows apart).
  void slide(int drop, int add) {
    const int nd = s_.p.disparities;
    const int win = s_.p.window;
    for (int d = 0; d < nd; ++d) {
      T* __restrict cs = colsum_.data() + static_cast<std::size_t>(d) * cw_ + r_;
      if (add >= 0) {
        add_row(d, add, slot((drop >= 0 ? drop : add) % win, d), cs, drop >= 0);
      } else if (drop >= 0) {
        const std::uint16_t* __restrict old = slot(drop % win, d);
        for (std::size_t x = 0; x < wz_; ++x) cs[x] = static_cast<T>(cs[x] - old[x]);
      }
    }
  }

  std::uint16_t* slot(int k, int d) {
    return ring_.data() + static_cast<std::size_t>(k) * plane_ + static_cast<std::size_t>(d) * wz_;
  }

  const MatchShared& s_;
  std::size_t wz_ = 0, cw_ = 0, plane_ = 0;
  int r_ = 0;
  std::vector<std::uint16_t> ring_, sad_;
  std::vector<std::uint8_t> tmp_;
  std::vector<T> colsum_;
  std::vector<GcScratch> scratch_;
};

template <typename T>
void match_bands(const MatchShared& s, int threads, Image<MinFindOut>& out) {
  const int h = s.p.height;
  const int n = std::min(threads, h);
  detail::parallel_bands(n, [&](int i) {
    MatchBand<T> band(s);
    band.run(detail::band_start(h, i, n), detail::band_start(h, i + 1, n), out);
  });
}

}  // namespace

Image<MinFindOut> match_sampled(const PipelineParams& p, const GcSource& source,
                                const std::vector<RowSampler>& samplers, int threads) {
  // Base samples (camera 0, one plane for every disparity).
  GreyImage base(p.width, p.height);
  GcScratch scratch;
  for (int y = 0; y < p.height; ++y) {
    samplers[0].sample(source.row(0, 0, y, scratch), base.row(y), p.width);
  }
  const MatchShared shared{p, source, samplers, base};
  Image<MinFindOut> out(p.width, p.height);
  if (ssad_fits_16(p.num_cameras, p.window)) {
    match_bands<std::uint16_t>(shared, threads, out);
  } else {
    match_bands<std::uint32_t>(shared, threads, out);
  }
  return out;
}

Image<MinFindOut> match(const PipelineParams& p, const GcSource& source,
                        const std::vector<GreyImage>& codes, int threads) {
  p.validate();
  check_threads(threads);
  check_codes(p, codes);
  check_source(p, source);
  const std::vector<RowSampler> samplers(codes.begin(), codes.end());
  return match_sampled(p, source, samplers, threads);
}

Image<MinFindOut> compose_match(const GreyImage& base,
                                const std::vector<std::vector<GreyImage>>& others, int window) {
  std::vector<Image<std::uint32_t>> planes;
  for (const std::vector<GreyImage>& o : others) planes.push_back(ssad(sad(base, o), window));
  Image<MinFindOut> out(base.width(), base.height());
  std::vector<std::uint32_t> v(planes.size());
  for (int y = 0; y < base.height(); ++y) {
    for (int x = 0; x < base.width(); ++x) {
      for (std::size_t k = 0; k < planes.size(); ++k) v[k] = planes[k].at(x, y);
      out.at(x, y) = min_find(v.data(), static_cast<int>(v.size()));
    }
  }
  return out;
}

Image<MinFindOut> match(const PipelineConfig& config, const std::vector<GreyImage>& codes) {
  return match(config.params, FullTableSource(&config.table), codes, 1);
}

}  // namespace sm
