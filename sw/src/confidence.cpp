// SPDX-License-Identifier: MIT
// Confidence measures of the stereo output and their bad-pixel-against-coverage evaluation.
#include "sm/sw/confidence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "sm/golden/limits.hpp"
#include "sm/sw/text.hpp"

namespace sm::confidence {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

using text::size_of;

cv::Mat as_mat(Image<float>& img) { return cv::Mat(img.height(), img.width(), CV_32F, img.data()); }

}  // namespace

std::string to_string(Measure m) {
  switch (m) {
    case Measure::kTexture: return "texture";
    case Measure::kSharpness: return "sharpness";
    case Measure::kPeakRatio: return "peak_ratio";
    case Measure::kCombined: return "combined";
  }
  return "?";
}

void Options::validate() const {
  if (!(sigma >= limits::kMinLogSigma && sigma <= limits::kMaxLogSigma)) {
    throw std::invalid_argument("confidence sigma = " + std::to_string(sigma) +
                                " is out of range [0.5, 4]");
  }
  if (size < limits::kMinLogSize || size > limits::kMaxLogSize || size % 2 == 0) {
    throw std::invalid_argument("confidence size = " + std::to_string(size) +
                                " is not an odd value in [3, 15]");
  }
  if (window < limits::kMinWindow || window > limits::kMaxWindow || window % 2 == 0) {
    throw std::invalid_argument("confidence window = " + std::to_string(window) +
                                " is not an odd value in [1, 13]");
  }
  if (baselines.empty() || baselines.size() > static_cast<std::size_t>(limits::kMaxCameras - 1)) {
    throw std::invalid_argument("confidence baselines = " + std::to_string(baselines.size()) +
                                " is out of range [1, 5]");
  }
  for (std::size_t i = 0; i < baselines.size(); ++i) {
    if (!(std::hypot(baselines[i].bx, baselines[i].by) > 0)) {
      throw std::invalid_argument("confidence baseline #" + std::to_string(i + 1) +
                                  " is (0, 0): no epipolar direction");
    }
  }
  if (!(ssad_floor >= 0)) {
    throw std::invalid_argument("confidence ssad_floor = " + std::to_string(ssad_floor) +
                                " must be >= 0");
  }
  if (edge_jump < 1 || edge_jump > 255) {
    throw std::invalid_argument("confidence edge_jump = " + std::to_string(edge_jump) +
                                " is out of range [1, 255]");
  }
  if (!(edge_factor > 0 && edge_factor <= 1)) {
    throw std::invalid_argument("confidence edge_factor = " + std::to_string(edge_factor) +
                                " is out of range (0, 1]");
  }
  if (!(texture_half > 0)) {
    throw std::invalid_argument("confidence texture_half = " + std::to_string(texture_half) +
                                " must be > 0");
  }
}

Image<float> texture(const GreyImage& base, const Options& opt) {
  opt.validate();
  if (base.empty()) throw std::invalid_argument("confidence: the base image is empty");
  // 1-D Gaussian g and derivative-of-Gaussian kernel k' normalised so that a unit ramp gives 1.
  const int r = opt.size / 2;
  cv::Mat g(1, opt.size, CV_32F), dg(1, opt.size, CV_32F);
  double gsum = 0, ramp = 0;
  for (int u = -r; u <= r; ++u) gsum += std::exp(-u * u / (2 * opt.sigma * opt.sigma));
  for (int u = -r; u <= r; ++u) {
    const double gu = std::exp(-u * u / (2 * opt.sigma * opt.sigma)) / gsum;
    g.at<float>(0, u + r) = static_cast<float>(gu);
    ramp += u * u * gu;
  }
  // correlation with k'(u) = u g(u) / sum(u^2 g) gives the slope of a ramp: sum k'(u) (a u) = a
  for (int u = -r; u <= r; ++u)
    dg.at<float>(0, u + r) = static_cast<float>(u * g.at<float>(0, u + r) / ramp);

  const cv::Mat src(base.height(), base.width(), CV_8U, const_cast<std::uint8_t*>(base.data()));
  bool need_x = false, need_y = false;
  for (const lut::Baseline& b : opt.baselines) {
    need_x = need_x || b.bx != 0;
    need_y = need_y || b.by != 0;
  }
  cv::Mat gx, gy;
  if (need_x) cv::sepFilter2D(src, gx, CV_32F, dg, g, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  if (need_y) cv::sepFilter2D(src, gy, CV_32F, g, dg, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);

  Image<float> out(base.width(), base.height(), 0.0f);
  for (const lut::Baseline& b : opt.baselines) {
    const double n = std::hypot(b.bx, b.by);
    const auto ux = static_cast<float>(b.bx / n), uy = static_cast<float>(b.by / n);
    for (int y = 0; y < base.height(); ++y) {
      float* o = out.row(y);
      const float* px = need_x ? gx.ptr<float>(y) : nullptr;
      const float* py = need_y ? gy.ptr<float>(y) : nullptr;
      for (int x = 0; x < base.width(); ++x) {
        float v = 0;
        if (ux != 0) v += ux * px[x];
        if (uy != 0) v += uy * py[x];
        o[x] = std::max(o[x], std::abs(v));
      }
    }
  }
  return out;
}

Image<float> sharpness(const Image<MinFindOut>& mf) {
  Image<float> out(mf.width(), mf.height());
  const std::uint32_t none = limits::kSsadNone;
  for (std::size_t i = 0; i < mf.size(); ++i) {
    const MinFindOut& m = mf.data()[i];
    const double c = m.best;
    double s = 0;
    if (m.left != none && m.right != none) {
      s = static_cast<double>(m.left) + m.right - 2 * c;
    } else if (m.left != none) {
      s = 2 * (m.left - c);
    } else if (m.right != none) {
      s = 2 * (m.right - c);
    }
    out.data()[i] = static_cast<float>(s);
  }
  return out;
}

Image<float> peak_ratio(const Image<MinFindOut>& mf) {
  Image<float> out(mf.width(), mf.height());
  for (std::size_t i = 0; i < mf.size(); ++i) {
    const MinFindOut& m = mf.data()[i];
    out.data()[i] =
        m.second == limits::kSsadNone
            ? kInf
            : static_cast<float>((static_cast<double>(m.second) - m.best) / std::max(1u, m.best));
  }
  return out;
}

Image<float> combined(const Image<MinFindOut>& mf, const Image<float>& texture_map,
                      const Options& opt) {
  opt.validate();
  if (!mf.same_size(texture_map)) {
    throw std::invalid_argument(
        "confidence: texture map is " + size_of(texture_map.width(), texture_map.height()) +
        " but the min-finder output is " + size_of(mf.width(), mf.height()));
  }
  Image<float> tw(texture_map.width(), texture_map.height());
  Image<float> tex = texture_map;  // cv::blur needs a non-const view
  cv::Mat dst = as_mat(tw);
  cv::blur(as_mat(tex), dst, cv::Size(opt.window, opt.window), cv::Point(-1, -1),
           cv::BORDER_REPLICATE);
  // Near sides of depth jumps, grown by half a window.
  const int w = mf.width(), h = mf.height();
  cv::Mat near(h, w, CV_8U, cv::Scalar(0));
  for (int y = 0; y < h; ++y) {
    const MinFindOut* row = mf.row(y);
    const MinFindOut* up = y > 0 ? mf.row(y - 1) : nullptr;
    const MinFindOut* down = y + 1 < h ? mf.row(y + 1) : nullptr;
    std::uint8_t* o = near.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const int d = row[x].disp - opt.edge_jump;
      o[x] = static_cast<std::uint8_t>(
          ((x > 0 && row[x - 1].disp <= d) || (x + 1 < w && row[x + 1].disp <= d) ||
           (up != nullptr && up[x].disp <= d) || (down != nullptr && down[x].disp <= d))
              ? 1
              : 0);
    }
  }
  cv::dilate(near, near,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(opt.window, opt.window)));
  const double floor_ssad =
      opt.ssad_floor * opt.window * opt.window * static_cast<double>(opt.baselines.size());
  const auto t2 = static_cast<float>(opt.texture_half * opt.texture_half);
  const auto fl = static_cast<float>(floor_ssad);
  const auto ef = static_cast<float>(opt.edge_factor);
  Image<float> out(mf.width(), mf.height());
  for (std::size_t i = 0; i < mf.size(); ++i) {
    const MinFindOut& m = mf.data()[i];
    // m / (1 + m) with m = (C2 - C1) / (C1 + F) is (C2 - C1) / (C2 + F).
    float margin_term = 1.0f;
    if (m.second != limits::kSsadNone) {
      const auto diff = static_cast<float>(static_cast<std::int64_t>(m.second) - m.best);
      const float den = static_cast<float>(m.second) + fl;
      margin_term = den > 0 ? diff / den : 0.0f;
    }
    const float t = tw.data()[i];
    const float tt = t * t;
    const float edge = near.data[i] != 0 ? ef : 1.0f;
    out.data()[i] = margin_term * (tt / (tt + t2)) * edge;
  }
  return out;
}

const Image<float>& Maps::get(Measure m) const {
  switch (m) {
    case Measure::kTexture: return texture;
    case Measure::kSharpness: return sharpness;
    case Measure::kPeakRatio: return peak_ratio;
    case Measure::kCombined: return combined;
  }
  return combined;
}

Maps compute(const GreyImage& base, const Image<MinFindOut>& mf, const Options& opt) {
  if (mf.empty()) throw std::invalid_argument("confidence: the min-finder output is empty");
  if (!base.same_size(mf)) {
    throw std::invalid_argument(
        "confidence: base image is " + size_of(base.width(), base.height()) +
        " but the min-finder output is " + size_of(mf.width(), mf.height()));
  }
  Maps maps;
  maps.texture = texture(base, opt);
  maps.sharpness = sharpness(mf);
  maps.peak_ratio = peak_ratio(mf);
  maps.combined = combined(mf, maps.texture, opt);
  return maps;
}

std::vector<CoveragePoint> bad_vs_coverage(const Image<float>& conf,
                                           const Image<std::uint16_t>& disp16,
                                           const Image<std::uint16_t>& gt, double gt_scale,
                                           const std::vector<double>& coverages, int border,
                                           double bad_px) {
  if (conf.empty()) throw std::invalid_argument("coverage: the confidence image is empty");
  if (!conf.same_size(disp16)) {
    throw std::invalid_argument("coverage: confidence is " + size_of(conf.width(), conf.height()) +
                                " but the disparity is " +
                                size_of(disp16.width(), disp16.height()));
  }
  if (!gt.same_size(disp16)) {
    throw std::invalid_argument("coverage: ground truth is " + size_of(gt.width(), gt.height()) +
                                " but the disparity is " +
                                size_of(disp16.width(), disp16.height()));
  }
  if (!(gt_scale > 0)) {
    throw std::invalid_argument("coverage: gt_scale = " + std::to_string(gt_scale) +
                                " must be > 0");
  }
  for (double c : coverages) {
    if (!(c > 0 && c <= 1)) {
      throw std::invalid_argument("coverage = " + std::to_string(c) + " is out of range (0, 1]");
    }
  }
  struct Px {
    float conf;
    bool bad;
  };
  std::vector<Px> px;
  for (int y = border; y < gt.height() - border; ++y) {
    for (int x = border; x < gt.width() - border; ++x) {
      const int g = gt.at(x, y);
      if (g == 0) continue;
      const int d = disp16.at(x, y);
      const bool bad = d == limits::kDispInvalid ||
                       std::abs(d / double{limits::kSubpix} - g / gt_scale) > bad_px;
      float c = conf.at(x, y);
      if (std::isnan(c)) c = -kInf;
      px.push_back(Px{c, bad});
    }
  }
  if (px.empty()) throw std::invalid_argument("coverage: no known ground-truth pixel");
  std::sort(px.begin(), px.end(), [](const Px& a, const Px& b) { return a.conf > b.conf; });
  // Prefix counts of bad pixels.
  std::vector<std::int64_t> bad_before(px.size() + 1, 0);
  for (std::size_t i = 0; i < px.size(); ++i) bad_before[i + 1] = bad_before[i] + px[i].bad;
  std::vector<CoveragePoint> out;
  const auto n = static_cast<std::int64_t>(px.size());
  for (double c : coverages) {
    const std::int64_t keep = std::max<std::int64_t>(1, std::llround(c * static_cast<double>(n)));
    const std::size_t cut = static_cast<std::size_t>(keep - 1);
    const float tv = px[cut].conf;
    // The tie group at the cut: [lo, hi) all equal to tv.
    const auto lo =
        static_cast<std::size_t>(std::lower_bound(px.begin(), px.end(), tv,
                                                  [](const Px& p, float v) { return p.conf > v; }) -
                                 px.begin());
    const auto hi =
        static_cast<std::size_t>(std::upper_bound(px.begin(), px.end(), tv,
                                                  [](float v, const Px& p) { return v > p.conf; }) -
                                 px.begin());
    const double group_bad = static_cast<double>(bad_before[hi] - bad_before[lo]);
    const double taken = static_cast<double>(keep) - static_cast<double>(lo);
    const double bad =
        static_cast<double>(bad_before[lo]) + group_bad * taken / static_cast<double>(hi - lo);
    CoveragePoint p;
    p.coverage = c;
    p.kept = keep;
    p.bad_rate = bad / static_cast<double>(keep);
    p.threshold = tv;
    out.push_back(p);
  }
  return out;
}

}  // namespace sm::confidence
