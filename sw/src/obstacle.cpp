// SPDX-License-Identifier: MIT
// Ground plane by Hough vote, height above it, obstacle components, free space; the row
// accumulation detector. The pictures are in obstacle_draw.cpp, the JSON in obstacle_json.cpp.
#include "sm/sw/obstacle.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "sm/golden/limits.hpp"
#include "sm/sw/plot.hpp"
#include "sm/sw/post.hpp"
#include "sm/sw/text.hpp"

namespace sm::obstacle {

namespace {

using text::num;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void require(bool ok, const std::string& field, double v, const std::string& rule) {
  if (!ok) throw std::invalid_argument(field + " = " + num(v) + " " + rule);
}

using text::size_of;

void check_inputs(const Image<float>& disp, const Image<float>& conf) {
  if (disp.empty()) throw std::invalid_argument("disparity is empty (0x0)");
  if (!conf.same_size(disp)) {
    throw std::invalid_argument("confidence is " + size_of(conf.width(), conf.height()) +
                                " but the disparity is " + size_of(disp.width(), disp.height()));
  }
}

/// The inputs and options of a detector, each throwing std::invalid_argument naming the field.
template <typename Options>
void check_detector(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                    const Options& opt) {
  check_inputs(disp, conf);
  geo.validate();
  opt.validate();
}

/// Connected components of `mask` into obstacles; fills det.labels and det.obstacles.
void components(const cv::Mat& mask, const Image<float>& disp, const Image<float>& conf,
                const Image<float>& height, const Geometry& geo, int min_pixels,
                std::optional<double> max_lateral_m, Detection& det) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<std::vector<float>> d_of(static_cast<std::size_t>(n)),
      h_of(static_cast<std::size_t>(n));
  std::vector<double> c_sum(static_cast<std::size_t>(n), 0.0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] == 0 || stats.at<int>(l[x], cv::CC_STAT_AREA) < min_pixels) continue;
      const auto k = static_cast<std::size_t>(l[x]);
      d_of[k].push_back(disp.at(x, y));
      h_of[k].push_back(height.at(x, y));
      c_sum[k] += conf.at(x, y);
    }
  }
  std::vector<int> new_id(static_cast<std::size_t>(n), 0);
  std::vector<std::pair<Obstacle, int>> found;
  for (int k = 1; k < n; ++k) {
    auto& ds = d_of[static_cast<std::size_t>(k)];
    auto& hs = h_of[static_cast<std::size_t>(k)];
    if (ds.empty()) continue;
    Obstacle o;
    o.x0 = stats.at<int>(k, cv::CC_STAT_LEFT);
    o.y0 = stats.at<int>(k, cv::CC_STAT_TOP);
    o.x1 = o.x0 + stats.at<int>(k, cv::CC_STAT_WIDTH) - 1;
    o.y1 = o.y0 + stats.at<int>(k, cv::CC_STAT_HEIGHT) - 1;
    o.pixels = static_cast<int>(ds.size());
    std::nth_element(ds.begin(), ds.begin() + static_cast<std::ptrdiff_t>(ds.size() / 2), ds.end());
    o.disparity_px = ds[ds.size() / 2];
    const std::size_t q = std::min(hs.size() - 1, (hs.size() * 9) / 10);
    std::nth_element(hs.begin(), hs.begin() + static_cast<std::ptrdiff_t>(q), hs.end());
    o.height_m = hs[q];
    o.range_m = geo.range_m(o.disparity_px);
    o.lateral_m = ((o.x0 + o.x1) / 2.0 - geo.cx) * o.range_m / geo.focal_px;
    o.width_m = (o.x1 - o.x0 + 1) * o.range_m / geo.focal_px;
    o.confidence = c_sum[static_cast<std::size_t>(k)] / static_cast<double>(o.pixels);
    if (max_lateral_m && std::abs(o.lateral_m) > *max_lateral_m) continue;
    found.emplace_back(o, k);
  }
  std::sort(found.begin(), found.end(),
            [](const auto& p, const auto& q) { return p.first.range_m < q.first.range_m; });
  for (std::size_t i = 0; i < found.size(); ++i) {
    new_id[static_cast<std::size_t>(found[i].second)] = static_cast<int>(i + 1);
    det.obstacles.push_back(found[i].first);
  }
  det.labels = Image<std::int32_t>(disp.width(), disp.height(), 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::int32_t* o = det.labels.row(y);
    for (int x = 0; x < labels.cols; ++x) o[x] = new_id[static_cast<std::size_t>(l[x])];
  }
}

/// Free range per column and the free-space mask (processed, near the ground, below the nearest
/// obstacle pixel of the column). Row by row, bottom up, for the cache. A column without an
/// obstacle is free up to its farthest free road pixel (the smallest disparity among them).
void free_space(const Image<float>& disp, const Geometry& geo, double ground_band_m,
                Detection& det) {
  const int w = disp.width(), h = disp.height();
  det.free_range_m.assign(static_cast<std::size_t>(w), std::nullopt);
  det.free_space = Image<std::uint8_t>(w, h, 0);
  std::vector<char> blocked(static_cast<std::size_t>(w), 0);
  std::vector<float> farthest(static_cast<std::size_t>(w), kNaN);  // smallest free disparity
  const auto band = static_cast<float>(ground_band_m);
  for (int y = h - 1; y >= 0; --y) {
    const std::int32_t* l = det.labels.row(y);
    const float* hm = det.height_m.row(y);
    const std::uint8_t* pr = det.processed.row(y);
    const float* dr = disp.row(y);
    std::uint8_t* fr = det.free_space.row(y);
    for (int x = 0; x < w; ++x) {
      const auto c = static_cast<std::size_t>(x);
      if (blocked[c]) continue;
      if (l[x] > 0) {
        blocked[c] = 1;
        det.free_range_m[c] = static_cast<float>(geo.range_m(dr[x]));
      } else if (pr[x] && std::abs(hm[x]) < band) {
        fr[x] = 1;
        if (!(farthest[c] <= dr[x])) farthest[c] = dr[x];  // NaN: none yet
      }
    }
  }
  for (int x = 0; x < w; ++x) {
    const auto c = static_cast<std::size_t>(x);
    if (!blocked[c] && !std::isnan(farthest[c])) {
      det.free_range_m[c] = static_cast<float>(geo.range_m(farthest[c]));
    }
  }
}

/// Measures the processed share of the road region and adds the reason to det.blind_reason when
/// it is below min_seen; a blind frame's free range is unknown in every column and its free-space
/// mask empty.
void judge_sight(const RoadRegion& region, const Geometry& geo, double min_range_m,
                 double max_range_m, double min_seen, Detection& det) {
  const int w = det.processed.width();
  det.road = region;
  std::int64_t seen = 0;
  for (int y = det.road.first_row; y <= det.road.last_row; ++y) {
    const std::uint8_t* pr = det.processed.row(y);
    for (int x = 0; x < w; ++x) seen += pr[x];
  }
  det.road_seen =
      det.road.pixels > 0 ? static_cast<double>(seen) / static_cast<double>(det.road.pixels) : 0.0;
  std::string reason;
  if (det.road.pixels == 0) {
    reason = "the road between " + num(min_range_m) + " and " + num(max_range_m) +
             " m is not in the image (camera height " + num(geo.camera_height_m) + " m)";
  } else if (det.road_seen < min_seen) {
    reason = "road seen = " + num(std::round(det.road_seen * 1000) / 10) + " % of rows " +
             std::to_string(det.road.first_row) + ".." + std::to_string(det.road.last_row) +
             " processed, below min_road_seen = " + num(100 * min_seen) + " %";
  }
  if (!reason.empty()) {
    det.blind_reason += (det.blind_reason.empty() ? "" : "; ") + reason;
  }
  if (det.blind()) {  // vouches for no free space: no free range, no free-space pixel
    det.free_range_m.assign(det.free_range_m.size(), std::nullopt);
    std::fill(det.free_space.data(), det.free_space.data() + det.free_space.size(), 0);
  }
}

}  // namespace

// ---------------------------------------------------------------- disparity

Image<float> disparity_px(const Image<MinFindOut>& mf, const std::vector<std::int32_t>& row_base16,
                          bool subpixel) {
  if (mf.empty()) throw std::invalid_argument("min-finder output is empty (0x0)");
  if (row_base16.size() != static_cast<std::size_t>(mf.height())) {
    throw std::invalid_argument("row_base16 has " + std::to_string(row_base16.size()) +
                                " rows but the min-finder output has " +
                                std::to_string(mf.height()));
  }
  Image<float> out(mf.width(), mf.height());
  for (int y = 0; y < mf.height(); ++y) {
    const MinFindOut* m = mf.row(y);
    float* o = out.row(y);
    const std::int32_t base = row_base16[static_cast<std::size_t>(y)];
    for (int x = 0; x < mf.width(); ++x) {
      std::int32_t v = base + limits::kSubpix * m[x].disp;
      if (subpixel) v += post::subpixel_offset16(m[x]);
      o[x] = static_cast<float>(v) / limits::kSubpix;
    }
  }
  return out;
}

Image<std::uint16_t> to_disparity16(const Image<float>& disp_px) {
  Image<std::uint16_t> out(disp_px.width(), disp_px.height());
  for (std::size_t i = 0; i < disp_px.size(); ++i) {
    const float d = disp_px.data()[i];
    const long v = std::lround(d * limits::kSubpix);
    out.data()[i] =
        d < 0 || v >= limits::kDispInvalid ? limits::kDispInvalid : static_cast<std::uint16_t>(v);
  }
  return out;
}

// ---------------------------------------------------------------- options

void Geometry::validate() const {
  require(focal_px > 0 && std::isfinite(focal_px), "geometry focal_px", focal_px, "must be > 0");
  require(baseline_m > 0 && std::isfinite(baseline_m), "geometry baseline_m", baseline_m,
          "must be > 0");
  require(camera_height_m > 0 && std::isfinite(camera_height_m), "geometry camera_height_m",
          camera_height_m, "must be > 0");
  require(std::isfinite(cx), "geometry cx", cx, "must be finite");
  require(std::isfinite(cy), "geometry cy", cy, "must be finite");
}

void HoughOptions::validate() const {
  require(step >= 1 && step <= 32, "hough step", step, "is out of range [1, 32]");
  require(min_confidence >= 0 && min_confidence <= 1, "hough min_confidence", min_confidence,
          "is out of range [0, 1]");
  require(min_camera_height_m > 0, "hough min_camera_height_m", min_camera_height_m, "must be > 0");
  require(max_camera_height_m > min_camera_height_m, "hough max_camera_height_m",
          max_camera_height_m, "must exceed min_camera_height_m = " + num(min_camera_height_m));
  require(max_roll_deg >= 0 && max_roll_deg <= 30, "hough max_roll_deg", max_roll_deg,
          "is out of range [0, 30]");
  require(max_pitch_deg >= 0 && max_pitch_deg <= 30, "hough max_pitch_deg", max_pitch_deg,
          "is out of range [0, 30]");
  require(tolerance_px > 0, "hough tolerance_px", tolerance_px, "must be > 0");
  require(min_support >= 3, "hough min_support", min_support, "must be >= 3");
}

namespace {

/// The fields both detectors have (their min_height_m rules differ and are checked by each).
template <typename Options>
void validate_common(const Options& o) {
  require(o.min_confidence >= 0 && o.min_confidence <= 1, "min_confidence", o.min_confidence,
          "is out of range [0, 1]");
  require(o.max_height_m > o.min_height_m && std::isfinite(o.max_height_m), "max_height_m",
          o.max_height_m, "must exceed min_height_m = " + num(o.min_height_m));
  require(o.min_range_m > 0 && std::isfinite(o.min_range_m), "min_range_m", o.min_range_m,
          "must be > 0");
  require(o.max_range_m > o.min_range_m && std::isfinite(o.max_range_m), "max_range_m",
          o.max_range_m, "must be finite and exceed min_range_m = " + num(o.min_range_m));
  require(o.min_pixels >= 1, "min_pixels", o.min_pixels, "must be >= 1");
  if (o.max_lateral_m) {
    require(*o.max_lateral_m > 0 && std::isfinite(*o.max_lateral_m), "max_lateral_m",
            *o.max_lateral_m, "must be finite and > 0 (not set: no limit)");
  }
  require(o.min_road_seen >= 0 && o.min_road_seen <= 1, "min_road_seen", o.min_road_seen,
          "is out of range [0, 1]");
}

}  // namespace

void DetectOptions::validate() const {
  hough.validate();
  require(min_height_m > 0, "min_height_m", min_height_m, "must be > 0");
  validate_common(*this);
}

void RowOptions::validate() const {
  require(min_fraction > 0 && min_fraction <= 1, "min_fraction", min_fraction,
          "is out of range (0, 1]");
  require(min_height_m >= 0, "min_height_m", min_height_m, "must be >= 0");
  validate_common(*this);
}

RoadRegion profile_region(const std::vector<double>& road_disp, int width, const Geometry& geo,
                          double min_range_m, double max_range_m) {
  geo.validate();
  const double d_far = geo.focal_px * geo.baseline_m / max_range_m;
  const double d_near = geo.focal_px * geo.baseline_m / min_range_m;
  RoadRegion r;
  const int h = static_cast<int>(road_disp.size());
  r.first_row = h;
  r.last_row = -1;
  for (int y = 0; y < h; ++y) {
    const double d = road_disp[static_cast<std::size_t>(y)];
    if (!(d >= d_far && d <= d_near)) continue;
    r.first_row = std::min(r.first_row, y);
    r.last_row = y;
  }
  if (r.last_row < r.first_row) r.first_row = r.last_row + 1;
  r.pixels = static_cast<std::int64_t>(r.last_row - r.first_row + 1) * width;
  return r;
}

RoadRegion road_region(int width, int height, const Geometry& geo, double min_range_m,
                       double max_range_m) {
  geo.validate();
  RoadRegion r;
  const double fh = geo.focal_px * geo.camera_height_m;
  // Clamped before the conversion: a far-off principal point must not overflow an int.
  const double first = std::clamp(std::ceil(geo.cy + fh / max_range_m), 0.0, height + 1.0);
  const double last = std::clamp(std::floor(geo.cy + fh / min_range_m), -1.0, height - 1.0);
  r.first_row = static_cast<int>(first);
  r.last_row = static_cast<int>(last);
  if (r.last_row < r.first_row) r.last_row = r.first_row - 1;
  r.pixels = static_cast<std::int64_t>(r.last_row - r.first_row + 1) * width;
  return r;
}

// ---------------------------------------------------------------- ground plane

namespace {

/// One confident sample of the plane search, centred on the principal point.
struct Sample {
  float u, v, d;  // x - cx, y - cy, disparity
};

/// The stage-1 peak: the plane d = b v + c (roll ignored) and the b bin width it was found with.
struct CoarsePeak {
  double b = 0.0, c = 0.0, db = 0.0;
};

// Bins of the Hough votes. A coarse vote over (b, c) finds the pitch and height, then a fine vote
// over (a, b, c) near that peak adds the roll; least squares over the inliers finishes the plane.
/// The coarse b axis has this many bins over the searched camera heights: with the default 1..4 m,
/// a bin near h = 2 m is about 4 cm of camera height (dh = h^2 db / B)...
constexpr double kCoarseBBins = 80.0;
/// ...but is no finer than this (b = B ny / h, px of disparity per row). One b bin moves a
/// sample's vote by db |v| px: at 0.002 that is half a c bin 250 rows from the centre, so finer
/// bins would not separate planes the c axis can tell apart.
constexpr double kMinCoarseDb = 0.002;
/// Coarse c bin, px of disparity.
constexpr double kCoarseDc = 1.0;
/// Margin of the c axis beyond the largest pitch, px: the peak search sums 3 c bins and skips the
/// edge bins, so the axis reaches a bin further than the largest c on each side, and one more.
constexpr double kCoarseCMargin = 2.0;
/// Margin of the fine c band beyond what the roll range can move c, px: the coarse peak sums 3
/// bins of 1 px, so the plane's c may lie up to that far from the coarse c.
constexpr double kFineCMargin = 3.0;
/// Fine b bins around the coarse peak, a quarter of a coarse b bin apart: the peak +-half a bin.
constexpr int kFineBBins = 5;
constexpr double kFineDbShare = 1.0 / 4;
/// Fine c bin, px of disparity: half the coarse one, below the default inlier band (0.75 px).
constexpr double kFineDc = 0.5;
/// Least-squares rounds: the fit to the Hough plane's inliers, then two fits to the inliers of the
/// plane before (the inliers move with the plane).
constexpr int kRefineRounds = 3;

/// Every step-th valid, confident pixel of disp, centred on (cx, cy).
std::vector<Sample> plane_samples(const Image<float>& disp, const Image<float>& conf,
                                  const Geometry& geo, const HoughOptions& opt) {
  std::vector<Sample> samples;
  for (int y = opt.step / 2; y < disp.height(); y += opt.step) {
    for (int x = opt.step / 2; x < disp.width(); x += opt.step) {
      const float d = disp.at(x, y);
      if (d < 0 || !(conf.at(x, y) >= opt.min_confidence)) continue;
      samples.push_back(Sample{static_cast<float>(x - geo.cx), static_cast<float>(y - geo.cy), d});
    }
  }
  return samples;
}

/// Stage 1: (b, c), roll ignored. b = B ny / h, c = f B nz / h. Along the b axis the vote of one
/// sample moves by -db v per bin, so the inner loop is an arithmetic progression.
CoarsePeak coarse_vote(const std::vector<Sample>& samples, const Geometry& geo,
                       const HoughOptions& opt) {
  const double b_lo = geo.baseline_m / opt.max_camera_height_m;
  const double b_hi = geo.baseline_m / opt.min_camera_height_m;
  const double c_max =
      geo.focal_px * geo.baseline_m * std::sin(opt.max_pitch_deg * kDeg) / opt.min_camera_height_m +
      kCoarseCMargin;
  const double db = std::max(kMinCoarseDb, (b_hi - b_lo) / kCoarseBBins);
  const int nb = static_cast<int>(std::ceil((b_hi - b_lo) / db)) + 1;
  const double dc = kCoarseDc;
  const int nc = static_cast<int>(std::ceil(2 * c_max / dc)) + 1;
  std::vector<std::int32_t> acc(static_cast<std::size_t>(nb) * static_cast<std::size_t>(nc), 0);
  for (const Sample& s : samples) {
    float k = static_cast<float>((s.d - b_lo * s.v + c_max) / dc) + 0.5f;  // +0.5: round
    const auto step = static_cast<float>(-db * s.v / dc);
    std::int32_t* row = acc.data();
    for (int i = 0; i < nb; ++i, k += step, row += nc) {
      if (k >= 0 && k < static_cast<float>(nc)) ++row[static_cast<int>(k)];
    }
  }
  int best_i = 0, best_k = 0;
  std::int32_t best = -1;
  for (int i = 0; i < nb; ++i) {
    const std::int32_t* row =
        acc.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(nc);
    for (int k = 1; k + 1 < nc; ++k) {  // votes of 3 neighbouring c bins (roll spreads c)
      const std::int32_t v = row[k - 1] + row[k] + row[k + 1];
      if (v > best) {
        best = v;
        best_i = i;
        best_k = k;
      }
    }
  }
  return CoarsePeak{b_lo + best_i * db, best_k * dc - c_max, db};
}

/// Stage 2: (a, b, c) around the coarse peak, from the samples near it.
/// a / b = nx / ny = tan(roll), so the roll range bounds a once b is known.
Eigen::Vector3d fine_vote(const std::vector<Sample>& samples, const CoarsePeak& pk,
                          const HoughOptions& opt) {
  const double b1 = pk.b, c1 = pk.c, db = pk.db;
  const double a_max = b1 * std::tan(opt.max_roll_deg * kDeg);
  double half_w = 1;
  for (const Sample& s : samples) half_w = std::max(half_w, std::abs(static_cast<double>(s.u)));
  const double c_band = a_max * half_w + kFineCMargin;
  const double da_target = 1.0 / half_w;  // one pixel of disparity across half the image
  const int na = 2 * static_cast<int>(std::ceil(a_max / da_target)) + 1;
  const double da = na > 1 ? 2 * a_max / (na - 1) : 0.0;
  const int nb2 = kFineBBins;
  const double db2 = db * kFineDbShare;
  const double dc2 = kFineDc;
  const int nc2 = static_cast<int>(std::ceil(2 * c_band / dc2)) + 1;
  std::vector<std::int32_t> acc2(static_cast<std::size_t>(na * nb2 * nc2), 0);
  for (const Sample& s : samples) {
    if (std::abs(s.d - (b1 * s.v + c1)) > c_band + 2 * db * std::abs(s.v)) continue;
    for (int ib = 0; ib < nb2; ++ib) {
      const double b = b1 + (ib - nb2 / 2) * db2;
      float k = static_cast<float>((s.d + a_max * s.u - b * s.v - c1 + c_band) / dc2) + 0.5f;
      const auto step = static_cast<float>(-da * s.u / dc2);
      std::int32_t* cell = acc2.data() + static_cast<std::size_t>(ib * nc2);
      for (int ia = 0; ia < na; ++ia, k += step, cell += nb2 * nc2) {
        if (k >= 0 && k < static_cast<float>(nc2)) ++cell[static_cast<int>(k)];
      }
    }
  }
  std::int32_t best = -1;
  Eigen::Vector3d p(0, b1, c1);
  for (int ia = 0; ia < na; ++ia) {
    for (int ib = 0; ib < nb2; ++ib) {
      for (int k = 0; k < nc2; ++k) {
        const std::int32_t v = acc2[static_cast<std::size_t>((ia * nb2 + ib) * nc2 + k)];
        if (v > best) {
          best = v;
          p = Eigen::Vector3d(-a_max + ia * da, b1 + (ib - nb2 / 2) * db2, c1 - c_band + k * dc2);
        }
      }
    }
  }
  return p;
}

/// Stage 3: least squares over the inliers of the plane p, kRefineRounds times; sets the plane.
void refine(const std::vector<Sample>& samples, Eigen::Vector3d p, const Geometry& geo,
            const HoughOptions& opt, GroundPlane& plane) {
  std::int64_t support = 0;
  for (int iter = 0; iter < kRefineRounds; ++iter) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    support = 0;
    for (const Sample& s : samples) {
      const double r = s.d - (p[0] * s.u + p[1] * s.v + p[2]);
      if (std::abs(r) > opt.tolerance_px) continue;
      const Eigen::Vector3d row(s.u, s.v, 1.0);
      ata += row * row.transpose();
      atb += row * s.d;
      ++support;
    }
    if (support < opt.min_support) break;
    const Eigen::Vector3d q = ata.ldlt().solve(atb);
    if (!q.allFinite()) break;
    p = q;
  }
  plane.a = p[0];
  plane.b = p[1];
  plane.c = p[2];
  plane.support = support;
  const double n =
      std::sqrt(p[0] * p[0] + p[1] * p[1] + (p[2] / geo.focal_px) * (p[2] / geo.focal_px));
  plane.camera_height_m = n > 0 ? geo.baseline_m / n : 0.0;
  plane.found = support >= opt.min_support && p[1] > 0;
}

}  // namespace

GroundPlane fit_ground(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                       const HoughOptions& opt) {
  check_detector(disp, conf, geo, opt);
  const std::vector<Sample> samples = plane_samples(disp, conf, geo, opt);
  GroundPlane plane;
  plane.samples = static_cast<std::int64_t>(samples.size());
  if (samples.size() < static_cast<std::size_t>(opt.min_support)) return plane;
  const CoarsePeak peak = coarse_vote(samples, geo, opt);
  refine(samples, fine_vote(samples, peak, opt), geo, opt, plane);
  return plane;
}

// ---------------------------------------------------------------- detectors

namespace {

/// An empty detection of the disparity map's size: nothing processed, heights NaN.
Detection empty_detection(const Image<float>& disp, const char* method) {
  Detection det;
  det.method = method;
  det.processed = Image<std::uint8_t>(disp.width(), disp.height(), 0);
  det.height_m = Image<float>(disp.width(), disp.height(), kNaN);
  return det;
}

}  // namespace

namespace {

/// Why fit_ground found no plane, in its own figures.
std::string plane_failure(const GroundPlane& p, const HoughOptions& opt) {
  const std::string need = ", hough min_support = " + std::to_string(opt.min_support) + " needed";
  if (p.samples < opt.min_support) {
    return "ground plane not found: " + std::to_string(p.samples) + " confident samples" + need;
  }
  if (p.support < opt.min_support) {
    return "ground plane not found: " + std::to_string(p.support) + " of " +
           std::to_string(p.samples) + " confident samples fit the best plane" + need;
  }
  return "ground plane not found: the best plane (b = " + num(p.b) +
         ") does not face the camera from above";
}

}  // namespace

Detection detect(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                 const DetectOptions& opt) {
  check_detector(disp, conf, geo, opt);
  Detection det = empty_detection(disp, "plane");
  det.plane = fit_ground(disp, conf, geo, opt.hough);
  const int w = disp.width(), h = disp.height();
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  if (det.plane.found) {
    const double d_far = geo.focal_px * geo.baseline_m / opt.max_range_m;
    const double d_near = geo.focal_px * geo.baseline_m / opt.min_range_m;
    const auto hc = static_cast<float>(det.plane.camera_height_m);
    const auto lo = static_cast<float>(d_far), hi = static_cast<float>(d_near);
    const auto h_lo = static_cast<float>(opt.min_height_m),
               h_hi = static_cast<float>(opt.max_height_m);
    const auto da = static_cast<float>(det.plane.a);
    for (int y = 0; y < h; ++y) {
      const float* dr = disp.row(y);
      const float* cr = conf.row(y);
      std::uint8_t* pr = det.processed.row(y);
      float* hr = det.height_m.row(y);
      std::uint8_t* mr = mask.ptr<std::uint8_t>(y);
      auto dp = static_cast<float>(det.plane.disparity(0, y, geo));  // plane disparity, + a per x
      for (int x = 0; x < w; ++x, dp += da) {
        const float d = dr[x];
        if (d < lo || d > hi || !(cr[x] >= opt.min_confidence)) continue;
        pr[x] = 1;
        const float hm = hc * (1.0f - dp / d);
        hr[x] = hm;
        mr[x] = hm >= h_lo && hm <= h_hi ? 255 : 0;
      }
    }
  } else {
    det.blind_reason = plane_failure(det.plane, opt.hough);
  }
  components(mask, disp, conf, det.height_m, geo, opt.min_pixels, opt.max_lateral_m, det);
  free_space(disp, geo, opt.min_height_m, det);
  judge_sight(road_region(w, h, geo, opt.min_range_m, opt.max_range_m), geo, opt.min_range_m,
              opt.max_range_m, opt.min_road_seen, det);
  return det;
}

Detection detect_rows(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                      const RowOptions& opt) {
  check_detector(disp, conf, geo, opt);
  Detection det = empty_detection(disp, "rows");
  const int w = disp.width(), h = disp.height();
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  const double d_far = geo.focal_px * geo.baseline_m / opt.max_range_m;
  const double d_near = geo.focal_px * geo.baseline_m / opt.min_range_m;
  // processed: in the range band and confident (NaN disparities fail both comparisons)
  const auto usable = [&](double d, float c) {
    return d >= d_far && d <= d_near && c >= opt.min_confidence;
  };
  const int nbins = static_cast<int>(std::ceil(d_near)) + 2;
  std::vector<int> hist(static_cast<std::size_t>(nbins));
  int ground_rows = 0;
  for (int y = 0; y < h; ++y) {
    const float* dr = disp.row(y);
    const float* cr = conf.row(y);
    std::fill(hist.begin(), hist.end(), 0);
    int count = 0;
    for (int x = 0; x < w; ++x) {
      const double d = dr[x];
      if (!usable(d, cr[x])) continue;
      ++hist[static_cast<std::size_t>(d)];
      ++count;
    }
    if (count == 0) continue;
    const int s = std::max(1, static_cast<int>(std::ceil(opt.min_fraction * count)));
    // Ground bins: the dominant ones and their neighbours; the row's ground disparity is the
    // mean of the strongest bin and its neighbours.
    std::vector<char> ground(static_cast<std::size_t>(nbins), 0);
    int strongest = -1;
    for (int b = 0; b < nbins; ++b) {
      if (hist[static_cast<std::size_t>(b)] < s) continue;
      for (int n = std::max(0, b - 1); n <= std::min(nbins - 1, b + 1); ++n)
        ground[static_cast<std::size_t>(n)] = 1;
      if (strongest < 0 ||
          hist[static_cast<std::size_t>(b)] > hist[static_cast<std::size_t>(strongest)])
        strongest = b;
    }
    if (strongest < 0) continue;  // no dominant disparity: no ground in this row
    ++ground_rows;
    int top_ground = 0;
    for (int b = 0; b < nbins; ++b) {
      if (ground[static_cast<std::size_t>(b)]) top_ground = b;
    }
    double sum = 0, n = 0;
    for (int x = 0; x < w; ++x) {
      const double d = dr[x];
      if (!usable(d, cr[x])) continue;
      if (std::abs(static_cast<int>(d) - strongest) <= 1) {
        sum += d;
        ++n;
      }
    }
    const double g = sum / n;
    std::uint8_t* pr = det.processed.row(y);
    float* hr = det.height_m.row(y);
    std::uint8_t* mr = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const double d = dr[x];
      if (!usable(d, cr[x])) continue;
      pr[x] = 1;
      const double hm = geo.camera_height_m * (1.0 - g / d);
      hr[x] = static_cast<float>(hm);
      const auto bin = static_cast<int>(d);
      const bool obstacle = !ground[static_cast<std::size_t>(bin)] && bin > top_ground &&
                            hm >= opt.min_height_m && hm <= opt.max_height_m;
      mr[x] = obstacle ? 255 : 0;
    }
  }
  if (ground_rows == 0) det.blind_reason = "no row has a dominant (ground) disparity";
  components(mask, disp, conf, det.height_m, geo, opt.min_pixels, opt.max_lateral_m, det);
  free_space(disp, geo, std::max(opt.min_height_m, 0.05), det);
  judge_sight(road_region(w, h, geo, opt.min_range_m, opt.max_range_m), geo, opt.min_range_m,
              opt.max_range_m, opt.min_road_seen, det);
  return det;
}

namespace {

/// An obstacle pixel of the profile detector is also this much nearer than the road at its row:
/// the road's own sub-pixel noise (a few tenths of a px) stays below it, where the profile is
/// flat (near a crest) and a small disparity error is a large height.
constexpr double kProfileStepPx = 1.0;

/// The row y_b (fractional) where the non-decreasing road profile reaches disparity d; beyond the
/// last road row along the profile's last slope; NaN when the profile has fewer than 2 road rows.
double base_row(const std::vector<double>& road, int first, double d) {
  const int h = static_cast<int>(road.size());
  if (h - first < 2) return std::numeric_limits<double>::quiet_NaN();
  const auto it = std::lower_bound(road.begin() + first, road.end(), d);
  if (it == road.end()) {
    const double slope = std::max(road[h - 1] - road[h - 2], 1e-6);
    return (h - 1) + (d - road[h - 1]) / slope;
  }
  const int y = static_cast<int>(it - road.begin());
  if (y == first) return y;
  const double d0 = road[static_cast<std::size_t>(y - 1)], d1 = *it;
  return (y - 1) + (d1 > d0 ? (d - d0) / (d1 - d0) : 1.0);
}

}  // namespace

Detection detect_profile(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                         const std::vector<double>& road_disp, const DetectOptions& opt) {
  check_detector(disp, conf, geo, opt);
  const int w = disp.width(), h = disp.height();
  if (road_disp.size() != static_cast<std::size_t>(h)) {
    throw std::invalid_argument("road profile: " + std::to_string(road_disp.size()) +
                                " rows for a disparity image of " + std::to_string(h));
  }
  Detection det = empty_detection(disp, "profile");
  int first = 0;  // the first road row
  while (first < h && !(road_disp[static_cast<std::size_t>(first)] > 0)) ++first;
  for (int y = first + 1; y < h; ++y) {
    if (!(road_disp[static_cast<std::size_t>(y)] >= road_disp[static_cast<std::size_t>(y - 1)])) {
      throw std::invalid_argument("road profile: row " + std::to_string(y) + " = " +
                                  num(road_disp[static_cast<std::size_t>(y)]) +
                                  " px is below row " + std::to_string(y - 1) +
                                  " (the profile must not decrease down the image)");
    }
  }
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  if (h - first >= 2) {
    const double d_far = geo.focal_px * geo.baseline_m / opt.max_range_m;
    const double d_near = geo.focal_px * geo.baseline_m / opt.min_range_m;
    for (int y = 0; y < h; ++y) {
      const double road = road_disp[static_cast<std::size_t>(y)];
      for (int x = 0; x < w; ++x) {
        const double d = disp.at(x, y);
        if (!(d >= d_far && d <= d_near) || !(conf.at(x, y) >= opt.min_confidence)) continue;
        det.processed.at(x, y) = 1;
        // (y_b - y) B / d: the pixel's height over the road under it
        const double hm = (base_row(road_disp, first, d) - y) * geo.baseline_m / d;
        det.height_m.at(x, y) = static_cast<float>(hm);
        const bool nearer = !(road > 0) || d >= road + kProfileStepPx;
        const bool tall = hm >= opt.min_height_m && hm <= opt.max_height_m;
        mask.at<std::uint8_t>(y, x) = nearer && tall ? 255 : 0;
      }
    }
  } else {
    det.blind_reason = "road profile not found: no road row";
  }
  components(mask, disp, conf, det.height_m, geo, opt.min_pixels, opt.max_lateral_m, det);
  free_space(disp, geo, opt.min_height_m, det);
  judge_sight(profile_region(road_disp, w, geo, opt.min_range_m, opt.max_range_m), geo,
              opt.min_range_m, opt.max_range_m, opt.min_road_seen, det);
  return det;
}

}  // namespace sm::obstacle
