// SPDX-License-Identifier: MIT
// Ground plane by Hough vote, height above it, obstacle components, free space; seed 003's row
// accumulation; the obstacle picture and JSON.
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

std::string size_of(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

void check_inputs(const Image<float>& disp, const Image<float>& conf) {
  if (disp.empty()) throw std::invalid_argument("disparity is empty (0x0)");
  if (!conf.same_size(disp)) {
    throw std::invalid_argument("confidence is " + size_of(conf.width(), conf.height()) +
                                " but the disparity is " + size_of(disp.width(), disp.height()));
  }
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
void judge_sight(const Geometry& geo, double min_range_m, double max_range_m, double min_seen,
                 Detection& det) {
  const int w = det.processed.width();
  det.road = road_region(w, det.processed.height(), geo, min_range_m, max_range_m);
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

GroundPlane fit_ground(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                       const HoughOptions& opt) {
  check_inputs(disp, conf);
  geo.validate();
  opt.validate();
  struct Sample {
    float u, v, d;  // x - cx, y - cy, disparity
  };
  std::vector<Sample> samples;
  for (int y = opt.step / 2; y < disp.height(); y += opt.step) {
    for (int x = opt.step / 2; x < disp.width(); x += opt.step) {
      const float d = disp.at(x, y);
      if (d < 0 || !(conf.at(x, y) >= opt.min_confidence)) continue;
      samples.push_back(Sample{static_cast<float>(x - geo.cx), static_cast<float>(y - geo.cy), d});
    }
  }
  GroundPlane plane;
  plane.samples = static_cast<std::int64_t>(samples.size());
  if (samples.size() < static_cast<std::size_t>(opt.min_support)) return plane;

  // Stage 1: (b, c), roll ignored. b = B ny / h, c = f B nz / h. Along the b axis the vote of one
  // sample moves by -db v per bin, so the inner loop is an arithmetic progression.
  const double b_lo = geo.baseline_m / opt.max_camera_height_m;
  const double b_hi = geo.baseline_m / opt.min_camera_height_m;
  const double c_max =
      geo.focal_px * geo.baseline_m * std::sin(opt.max_pitch_deg * kDeg) / opt.min_camera_height_m +
      2.0;
  const double db = std::max(0.002, (b_hi - b_lo) / 80.0);
  const int nb = static_cast<int>(std::ceil((b_hi - b_lo) / db)) + 1;
  const double dc = 1.0;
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
  const double b1 = b_lo + best_i * db;
  const double c1 = best_k * dc - c_max;

  // Stage 2: (a, b, c) around the peak, from the samples near it.
  // a / b = nx / ny = tan(roll), so the roll range bounds a once b is known.
  const double a_max = b1 * std::tan(opt.max_roll_deg * kDeg);
  double half_w = 1;
  for (const Sample& s : samples) half_w = std::max(half_w, std::abs(static_cast<double>(s.u)));
  const double c_band = a_max * half_w + 3.0;
  const double da_target = 1.0 / half_w;  // one pixel of disparity across half the image
  const int na = 2 * static_cast<int>(std::ceil(a_max / da_target)) + 1;
  const double da = na > 1 ? 2 * a_max / (na - 1) : 0.0;
  const int nb2 = 5;
  const double db2 = db / 4;
  const double dc2 = 0.5;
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
  best = -1;
  double a2 = 0, b2 = b1, c2 = c1;
  for (int ia = 0; ia < na; ++ia) {
    for (int ib = 0; ib < nb2; ++ib) {
      for (int k = 0; k < nc2; ++k) {
        const std::int32_t v = acc2[static_cast<std::size_t>((ia * nb2 + ib) * nc2 + k)];
        if (v > best) {
          best = v;
          a2 = -a_max + ia * da;
          b2 = b1 + (ib - nb2 / 2) * db2;
          c2 = c1 - c_band + k * dc2;
        }
      }
    }
  }

  // Stage 3: least squares over the inliers of the Hough plane, twice.
  Eigen::Vector3d p(a2, b2, c2);
  std::int64_t support = 0;
  for (int iter = 0; iter < 3; ++iter) {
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
  check_inputs(disp, conf);
  geo.validate();
  opt.validate();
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
  judge_sight(geo, opt.min_range_m, opt.max_range_m, opt.min_road_seen, det);
  return det;
}

Detection detect_rows(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                      const RowOptions& opt) {
  check_inputs(disp, conf);
  geo.validate();
  opt.validate();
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
  judge_sight(geo, opt.min_range_m, opt.max_range_m, opt.min_road_seen, det);
  return det;
}

// ---------------------------------------------------------------- pictures and JSON

std::string to_string(DetectionClass c) {
  switch (c) {
    case DetectionClass::kObstacle:
      return "obstacle";
    case DetectionClass::kDuplicate:
      return "duplicate";
    case DetectionClass::kStructure:
      return "structure";
    case DetectionClass::kFalse:
      return "false";
  }
  return "?";
}

namespace {

constexpr DetectionClass kClasses[] = {DetectionClass::kObstacle, DetectionClass::kStructure,
                                       DetectionClass::kDuplicate, DetectionClass::kFalse};

/// Pixel colour of a class in the overlay (BGR); obstacles keep the seed's red.
cv::Vec3b class_colour(DetectionClass c) {
  switch (c) {
    case DetectionClass::kObstacle:
      return {0, 0, 255};
    case DetectionClass::kStructure:
      return {0, 230, 255};
    case DetectionClass::kDuplicate:
      return {255, 255, 0};
    case DetectionClass::kFalse:
      return {255, 0, 255};
  }
  return {255, 255, 255};
}

/// The legend: one swatch and label per class (with its count when scored) and the tint of the
/// unprocessed pixels, on a dark panel in the top-left corner.
void draw_legend(cv::Mat& out, const std::vector<DetectionClass>& classes, std::size_t detections,
                 const cv::Vec3b& tint) {
  std::vector<std::pair<std::string, std::optional<cv::Vec3b>>> rows;
  for (DetectionClass c : kClasses) {
    if (classes.empty() && c != DetectionClass::kObstacle) continue;  // unscored: one class
    const auto n = classes.empty()
                       ? detections
                       : static_cast<std::size_t>(std::count(classes.begin(), classes.end(), c));
    rows.emplace_back(to_string(c) + (c == DetectionClass::kStructure ? " (roadside)" : "") + ": " +
                          std::to_string(n),
                      class_colour(c));
  }
  if (!classes.empty()) rows.emplace_back("(classes from the ground truth)", std::nullopt);
  rows.emplace_back("not processed", tint);
  const int line = 13, width = 190;
  const int height = line * static_cast<int>(rows.size()) + 6;
  cv::Mat panel = out(cv::Rect(0, 0, std::min(width, out.cols), std::min(height, out.rows)));
  panel *= 0.3;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int y = 4 + line * static_cast<int>(i);
    const bool swatch = rows[i].second.has_value();
    if (swatch) {
      const cv::Vec3b& c = *rows[i].second;
      cv::rectangle(out, cv::Rect(4, y, 10, 9), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
    }
    cv::putText(out, rows[i].first, cv::Point(swatch ? 19 : 4, y + 9), cv::FONT_HERSHEY_SIMPLEX,
                0.35, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat overlay(const GreyImage& base, const Detection& det,
                const std::vector<DetectionClass>& classes) {
  if (!base.same_size(det.labels)) {
    throw std::invalid_argument("overlay: base image is " + size_of(base.width(), base.height()) +
                                " but the detection is " +
                                size_of(det.labels.width(), det.labels.height()));
  }
  if (!classes.empty() && classes.size() != det.obstacles.size()) {
    throw std::invalid_argument("overlay: classes = " + std::to_string(classes.size()) +
                                " but the detection has " + std::to_string(det.obstacles.size()) +
                                " obstacles");
  }
  const auto cls = [&](std::size_t i) {
    return classes.empty() ? DetectionClass::kObstacle : classes[i];
  };
  const cv::Vec3b tint(255, 140, 40);  // blue-ish: not processed
  cv::Mat out(base.height(), base.width(), CV_8UC3);
  for (int y = 0; y < base.height(); ++y) {
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < base.width(); ++x) {
      const int g = base.at(x, y);
      const int l = det.labels.at(x, y);
      if (l > 0) {
        o[x] = class_colour(cls(static_cast<std::size_t>(l - 1)));
      } else if (!det.processed.at(x, y)) {
        o[x] = cv::Vec3b(static_cast<std::uint8_t>((g * 6 + tint[0] * 4) / 10),
                         static_cast<std::uint8_t>((g * 6 + tint[1] * 4) / 10),
                         static_cast<std::uint8_t>((g * 6 + tint[2] * 4) / 10));
      } else {
        o[x] = cv::Vec3b(static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(g),
                         static_cast<std::uint8_t>(g));
      }
    }
  }
  for (std::size_t i = 0; i < det.obstacles.size(); ++i) {
    const Obstacle& ob = det.obstacles[i];
    const cv::Vec3b c =
        cls(i) == DetectionClass::kObstacle ? cv::Vec3b(0, 255, 0) : class_colour(cls(i));
    const cv::Scalar colour(c[0], c[1], c[2]);
    cv::rectangle(out, cv::Point(ob.x0 - 3, ob.y0 - 3), cv::Point(ob.x1 + 3, ob.y1 + 3), colour, 1);
    if (cls(i) != DetectionClass::kObstacle) continue;  // labels only on obstacles: legible
    char text[64];
    std::snprintf(text, sizeof text, "%.0f m %.2f m", ob.range_m, ob.height_m);
    cv::putText(out, text, cv::Point(ob.x0, std::max(10, ob.y0 - 6)), cv::FONT_HERSHEY_SIMPLEX,
                0.35, colour, 1, cv::LINE_AA);
  }
  draw_legend(out, classes, det.obstacles.size(), tint);
  if (det.blind()) {
    const cv::Point at(out.cols / 2 - 60, out.rows / 2);
    cv::putText(out, "BLIND", at, cv::FONT_HERSHEY_SIMPLEX, 1.5, cv::Scalar(0, 0, 255), 3,
                cv::LINE_AA);
    cv::putText(out, det.blind_reason.substr(0, 90), cv::Point(4, out.rows - 8),
                cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  return out;
}

cv::Mat confidence_image(const Image<float>& conf) {
  cv::Mat grey(conf.height(), conf.width(), CV_8U);
  for (int y = 0; y < conf.height(); ++y) {
    std::uint8_t* o = grey.ptr<std::uint8_t>(y);
    for (int x = 0; x < conf.width(); ++x) {
      const float c = conf.at(x, y);
      o[x] = static_cast<std::uint8_t>(
          std::lround(255.0 * std::clamp(std::isnan(c) ? 0.0f : c, 0.0f, 1.0f)));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_INFERNO);
  const cv::Mat bar = plot::colour_bar(colour.cols, 0.0, 1.0, "combined confidence, 0..1 (no unit)",
                                       cv::COLORMAP_INFERNO);
  cv::Mat out;
  cv::vconcat(colour, bar, out);
  return out;
}

cv::Mat free_space_image(const GreyImage& base, const Detection& det) {
  if (!base.same_size(det.free_space)) {
    throw std::invalid_argument("free-space image: base image is " +
                                size_of(base.width(), base.height()) + " but the detection is " +
                                size_of(det.free_space.width(), det.free_space.height()));
  }
  cv::Mat out(base.height(), base.width(), CV_8UC3);
  for (int y = 0; y < base.height(); ++y) {
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < base.width(); ++x) {
      const auto g = static_cast<std::uint8_t>(base.at(x, y));
      if (det.labels.at(x, y) > 0) {
        o[x] = cv::Vec3b(0, 0, 0);
      } else if (det.free_space.at(x, y)) {
        o[x] = cv::Vec3b(static_cast<std::uint8_t>(g / 2), static_cast<std::uint8_t>(g / 2 + 127),
                         static_cast<std::uint8_t>(g / 2));
      } else {
        o[x] = cv::Vec3b(g, g, g);
      }
    }
  }
  return out;
}

nlohmann::json to_json(const Detection& det) {
  using nlohmann::json;
  json obs = json::array();
  for (const Obstacle& o : det.obstacles) {
    obs.push_back({{"bbox", {o.x0, o.y0, o.x1, o.y1}},
                   {"pixels", o.pixels},
                   {"disparity_px", o.disparity_px},
                   {"range_m", o.range_m},
                   {"height_m", o.height_m},
                   {"lateral_m", o.lateral_m},
                   {"width_m", o.width_m},
                   {"confidence", o.confidence}});
  }
  json free = json::array();
  for (const auto& r : det.free_range_m) free.push_back(r ? json(*r) : json(nullptr));
  json out{{"method", det.method},
           {"status", det.status()},
           {"blind_reason", det.blind() ? json(det.blind_reason) : json(nullptr)},
           {"road_seen", det.road_seen},
           {"road_rows", {det.road.first_row, det.road.last_row}},
           {"obstacles", obs},
           {"free_range_m", free}};
  if (det.method == "plane") {
    out["ground_plane"] = {{"a", det.plane.a},
                           {"b", det.plane.b},
                           {"c", det.plane.c},
                           {"camera_height_m", det.plane.camera_height_m},
                           {"samples", det.plane.samples},
                           {"support", det.plane.support},
                           {"found", det.plane.found}};
  }
  return out;
}

}  // namespace sm::obstacle
