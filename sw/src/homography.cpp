// SPDX-License-Identifier: MIT
// Homography estimation (normalised DLT), SSD refinement (Levenberg-Marquardt), parallel-plane
// interpolation and the homography-based table schemes.
#include "sm/sw/homography.hpp"
#include "sm/sw/text.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace sm::homography {

namespace {

using text::num;

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

/// Similarity that moves the centroid to 0 and the mean distance to sqrt(2); throws if collinear.
Matrix3d normaliser(const Points& p, const char* which) {
  Vector2d c = Vector2d::Zero();
  for (const auto& q : p) c += q;
  c /= static_cast<double>(p.size());
  double mean = 0.0;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& q : p) {
    mean += (q - c).norm();
    cov += (q - c) * (q - c).transpose();
  }
  mean /= static_cast<double>(p.size());
  if (!(mean > 0)) {
    throw std::invalid_argument(std::string(which) + " points all coincide at (" + num(c.x()) +
                                ", " + num(c.y()) +
                                "): a homography needs 4 points, no 3 on a line");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  if (es.eigenvalues()(0) <= 1e-12 * es.eigenvalues()(1)) {
    throw std::invalid_argument(
        std::string(which) + " points are collinear: a homography needs 4 points, no 3 on a line");
  }
  const double s = std::sqrt(2.0) / mean;
  Matrix3d t;
  t << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return t;
}

Matrix3d unit(const Matrix3d& h) {
  Matrix3d n = h / h.norm();
  if (n(2, 2) < 0) n = -n;
  return n;
}

void check_finite(const Matrix3d& h, const std::string& name) {
  if (!h.allFinite()) throw std::invalid_argument(name + " has non-finite entries");
}

void check_invertible(const Matrix3d& h, const std::string& name) {
  check_finite(h, name);
  const Eigen::JacobiSVD<Matrix3d> svd(h);
  if (!(svd.singularValues()(2) > 1e-12 * svd.singularValues()(0))) {
    throw std::invalid_argument(name + " is singular (det = " + num(h.determinant()) + ")");
  }
}

Vector2d project(const Vector3d& h) {
  if (std::abs(h.z()) < 1e-300) {
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  }
  return {h.x() / h.z(), h.y() / h.z()};
}

void check_counts(int width, int height, int disparities, int min_disparity, std::size_t cams) {
  if (width < 1 || width > 2048 || height < 1 || height > 2048) {
    throw std::invalid_argument("table size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is out of range [1, 2048]");
  }
  if (cams < 1 || cams > 5) {
    throw std::invalid_argument("cameras = " + std::to_string(cams + 1) +
                                " is out of range [2, 6] (base + 1..5 homography sets)");
  }
  if (disparities < 1 || disparities > 256) {
    throw std::invalid_argument("disparities = " + std::to_string(disparities) +
                                " is out of range [1, 256]");
  }
  if (min_disparity < -1024 || min_disparity > 1024) {
    throw std::invalid_argument("min_disparity = " + std::to_string(min_disparity) +
                                " is out of range [-1024, 1024]");
  }
}

/// Bilinear sample of a CV_64F image; false outside [0, w-1] x [0, h-1].
bool sample(const cv::Mat& img, double x, double y, double& v) {
  if (!(x >= 0 && y >= 0 && x <= img.cols - 1 && y <= img.rows - 1)) return false;
  const int x0 = std::min(static_cast<int>(x), img.cols - 2 < 0 ? 0 : img.cols - 2);
  const int y0 = std::min(static_cast<int>(y), img.rows - 2 < 0 ? 0 : img.rows - 2);
  const double fx = x - x0, fy = y - y0;
  const double* r0 = img.ptr<double>(y0);
  const double* r1 = img.ptr<double>(std::min(y0 + 1, img.rows - 1));
  const int x1 = std::min(x0 + 1, img.cols - 1);
  v = (r0[x0] * (1 - fx) + r0[x1] * fx) * (1 - fy) + (r1[x0] * (1 - fx) + r1[x1] * fx) * fy;
  return true;
}

cv::Mat to_grey64(const cv::Mat& m, double sigma, const char* which) {
  if (m.empty()) throw std::invalid_argument(std::string(which) + " image is empty");
  cv::Mat g;
  if (m.channels() == 3) {
    cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  } else if (m.channels() == 1) {
    g = m;
  } else {
    throw std::invalid_argument(std::string(which) + " image has " + std::to_string(m.channels()) +
                                " channels (1 or 3 expected)");
  }
  cv::Mat f;
  g.convertTo(f, CV_64F);
  cv::GaussianBlur(f, f, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  return f;
}

}  // namespace

Eigen::Matrix3d estimate(const Points& src, const Points& dst) {
  if (src.size() != dst.size()) {
    throw std::invalid_argument("points: " + std::to_string(src.size()) + " source but " +
                                std::to_string(dst.size()) + " destination points");
  }
  if (src.size() < 4) {
    throw std::invalid_argument("points = " + std::to_string(src.size()) +
                                ": a homography needs at least 4 point pairs");
  }
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (!src[i].allFinite() || !dst[i].allFinite()) {
      throw std::invalid_argument("point pair #" + std::to_string(i + 1) + " is not finite");
    }
  }
  const Matrix3d ts = normaliser(src, "source");
  const Matrix3d td = normaliser(dst, "destination");
  if (src.size() == 4) {  // the minimal case: no three points of either set on a line
    for (const auto* set : {&src, &dst}) {
      const Matrix3d& tn = set == &src ? ts : td;
      for (int i = 0; i < 4; ++i) {
        const int a = (i + 1) % 4, b = (i + 2) % 4, c = (i + 3) % 4;
        const Vector2d pa = (tn * (*set)[static_cast<std::size_t>(a)].homogeneous()).head<2>();
        const Vector2d pb = (tn * (*set)[static_cast<std::size_t>(b)].homogeneous()).head<2>();
        const Vector2d pc = (tn * (*set)[static_cast<std::size_t>(c)].homogeneous()).head<2>();
        const Vector2d u = pb - pa, v = pc - pa;
        if (std::abs(u.x() * v.y() - u.y() * v.x()) < 1e-9) {
          throw std::invalid_argument(std::string(set == &src ? "source" : "destination") +
                                      " points #" + std::to_string(std::min({a, b, c}) + 1) +
                                      ".. (all but #" + std::to_string(i + 1) +
                                      ") are collinear: degenerate configuration, the "
                                      "homography is not unique");
        }
      }
    }
  }
  // The 2n x 9 DLT system reduced to its 9 x 9 triangular factor by Givens rotations (as stable as
  // a QR of the whole system, fixed-size), then the SVD of that factor.
  using Row = Eigen::Matrix<double, 1, 9>;
  Eigen::Matrix<double, 9, 9> r = Eigen::Matrix<double, 9, 9>::Zero();
  auto absorb = [&r](Row a) {
    for (int i = 0; i < 9; ++i) {
      if (a(i) == 0.0) continue;
      const double h = std::hypot(r(i, i), a(i));
      const double c = r(i, i) / h, s = a(i) / h;
      const Row ri = r.row(i);
      r.row(i) = c * ri + s * a;
      a = -s * ri + c * a;
    }
  };
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Vector3d p = ts * src[i].homogeneous();
    const Vector3d q = td * dst[i].homogeneous();
    const double x = p.x(), y = p.y(), u = q.x(), v = q.y();
    Row a;
    a << -x, -y, -1, 0, 0, 0, u * x, u * y, u;
    absorb(a);
    a << 0, 0, 0, -x, -y, -1, v * x, v * y, v;
    absorb(a);
  }
  const Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(r, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  const std::size_t n = src.size();
  if (n == 4 ? sv(7) <= 1e-9 * sv(0) : sv(7) <= 1e-12 * sv(0)) {
    throw std::invalid_argument(
        "points: degenerate configuration (three of the points on a line?): the homography is "
        "not unique");
  }
  const Eigen::Matrix<double, 9, 1> h = svd.matrixV().col(8);
  Matrix3d hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  const Eigen::JacobiSVD<Matrix3d> hs(hn);
  if (!(hs.singularValues()(2) > 1e-9 * hs.singularValues()(0))) {
    throw std::invalid_argument(
        "points: degenerate configuration (the best fit is a singular matrix: are most points on "
        "a line?)");
  }
  return unit(td.inverse() * hn * ts);
}

Eigen::Vector2d apply(const Eigen::Matrix3d& h, const Eigen::Vector2d& p) {
  return project(h * p.homogeneous());
}

double reprojection_rms(const Eigen::Matrix3d& h, const Points& src, const Points& dst) {
  if (src.size() != dst.size() || src.empty()) {
    throw std::invalid_argument("reprojection_rms: point sets of different or zero size");
  }
  double s = 0.0;
  for (std::size_t i = 0; i < src.size(); ++i) s += (apply(h, src[i]) - dst[i]).squaredNorm();
  return std::sqrt(s / static_cast<double>(src.size()));
}

namespace {

using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat8 = Eigen::Matrix<double, 8, 8>;

/// The homography of the 8 parameters (H(2,2) = 1).
Matrix3d to_h(const Vec8& p) {
  Matrix3d h;
  h << p(0), p(1), p(2), p(3), p(4), p(5), p(6), p(7), 1.0;
  return h;
}

/// The SSD of `other` warped onto `base` over a region, for the Levenberg-Marquardt refinement.
struct SsdCost {
  const cv::Mat& a;   ///< base, smoothed grey
  const cv::Mat& b;   ///< other, smoothed grey
  const cv::Mat& gx;  ///< d b / dx
  const cv::Mat& gy;  ///< d b / dy
  const Region& region;
  /// Mean squared residual over pixels warping inside; optionally the normal equations.
  double operator()(const Vec8& p, Mat8* jtj, Vec8* jtr, std::size_t* count) const {
    const Matrix3d h = to_h(p);
    double cost = 0.0;
    std::size_t n = 0;
    if (jtj) jtj->setZero();
    if (jtr) jtr->setZero();
    for (int y = region.y0; y < region.y1; ++y) {
      const double* ar = a.ptr<double>(y);
      for (int x = region.x0; x < region.x1; ++x) {
        const double w = h(2, 0) * x + h(2, 1) * y + 1.0;
        if (!(w > 1e-9)) continue;
        const double u = (h(0, 0) * x + h(0, 1) * y + h(0, 2)) / w;
        const double v = (h(1, 0) * x + h(1, 1) * y + h(1, 2)) / w;
        double ib = 0.0;
        if (!sample(b, u, v, ib)) continue;
        const double r = ib - ar[x];
        cost += r * r;
        ++n;
        if (jtj) {
          double dx = 0.0, dy = 0.0;
          sample(gx, u, v, dx);
          sample(gy, u, v, dy);
          Vec8 j;
          j << dx * x / w, dx * y / w, dx / w, dy * x / w, dy * y / w, dy / w,
              -(dx * u + dy * v) * x / w, -(dx * u + dy * v) * y / w;
          jtj->selfadjointView<Eigen::Lower>().rankUpdate(j);
          *jtr += j * r;
        }
      }
    }
    if (jtj) *jtj = jtj->selfadjointView<Eigen::Lower>();
    if (count) *count = n;
    return n > 0 ? cost / static_cast<double>(n) : std::numeric_limits<double>::infinity();
  }
};

/// The region inside the base image and at least 8 x 8 px; h0 invertible, H(2,2) != 0.
void check_refine_inputs(const cv::Mat& a, const Eigen::Matrix3d& h0, const Region& region) {
  if (region.x0 < 0 || region.y0 < 0 || region.x1 > a.cols || region.y1 > a.rows ||
      region.x1 - region.x0 < 8 || region.y1 - region.y0 < 8) {
    throw std::invalid_argument("region = [" + std::to_string(region.x0) + ", " +
                                std::to_string(region.x1) + ") x [" + std::to_string(region.y0) +
                                ", " + std::to_string(region.y1) +
                                ") must lie inside the base image (" + std::to_string(a.cols) +
                                "x" + std::to_string(a.rows) + ") and be at least 8 x 8 px");
  }
  check_invertible(h0, "initial homography");
  if (std::abs(h0(2, 2)) < 1e-12 * h0.norm()) {
    throw std::invalid_argument("initial homography has H(2,2) = 0 (maps the origin to infinity)");
  }
}

}  // namespace

RefineResult refine_ssd(const cv::Mat& base, const cv::Mat& other, const Eigen::Matrix3d& h0,
                        const Region& region, const RefineOptions& opt) {
  if (!(opt.sigma >= kMinSigma && opt.sigma <= kMaxSigma)) {  // also NaN
    throw std::invalid_argument("sigma = " + text::num(opt.sigma) + " is out of range [" +
                                text::num(kMinSigma) + ", " + text::num(kMaxSigma) + "] px");
  }
  const cv::Mat a = to_grey64(base, opt.sigma, "base");
  const cv::Mat b = to_grey64(other, opt.sigma, "other");
  check_refine_inputs(a, h0, region);
  cv::Mat gx, gy;
  cv::Sobel(b, gx, CV_64F, 1, 0, 1, 0.5);
  cv::Sobel(b, gy, CV_64F, 0, 1, 1, 0.5);
  const std::size_t total = static_cast<std::size_t>(region.x1 - region.x0) *
                            static_cast<std::size_t>(region.y1 - region.y0);

  const SsdCost evaluate{a, b, gx, gy, region};
  const Matrix3d hs = h0 / h0(2, 2);
  Vec8 p;
  p << hs(0, 0), hs(0, 1), hs(0, 2), hs(1, 0), hs(1, 1), hs(1, 2), hs(2, 0), hs(2, 1);
  RefineResult res;
  std::size_t n = 0;
  Mat8 jtj;
  Vec8 jtr;
  double cost = evaluate(p, &jtj, &jtr, &n);
  if (n * 2 < total) {
    throw std::invalid_argument("region: only " + std::to_string(n) + " of " +
                                std::to_string(total) +
                                " pixels warp into the other image with the initial homography");
  }
  res.rms_before = std::sqrt(cost);
  double mu = 1e-3;
  for (int it = 0; it < opt.max_iterations; ++it) {
    res.iterations = it + 1;
    bool improved = false;
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      Mat8 lhs = jtj;
      for (int i = 0; i < 8; ++i) lhs(i, i) += mu * std::max(jtj(i, i), 1e-30);
      const Vec8 delta = lhs.partialPivLu().solve(-jtr);
      const Vec8 trial = p + delta;
      std::size_t nt = 0;
      const double c = evaluate(trial, nullptr, nullptr, &nt);
      if (c < cost && nt * 2 >= total) {
        const double rel = (cost - c) / std::max(cost, 1e-300);
        p = trial;
        cost = evaluate(p, &jtj, &jtr, &n);
        mu = std::max(mu / 3.0, 1e-9);
        improved = true;
        if (rel < opt.tolerance) it = opt.max_iterations;  // converged
      } else {
        mu *= 4.0;
      }
    }
    if (!improved) break;
  }
  res.h = unit(to_h(p));
  res.rms_after = std::sqrt(cost);
  res.pixels = n;
  return res;
}

double relative_scale(const Eigen::Matrix3d& h1, const Eigen::Matrix3d& h2) {
  check_finite(h1, "homography 1");
  check_invertible(h2, "homography 2");
  const Eigen::EigenSolver<Matrix3d> es(h2.inverse() * h1);
  std::array<double, 3> re{es.eigenvalues()(0).real(), es.eigenvalues()(1).real(),
                           es.eigenvalues()(2).real()};
  std::sort(re.begin(), re.end());
  if (re[1] == 0.0) throw std::invalid_argument("homography 1 is singular");
  return re[1];
}

Eigen::Matrix3d interpolate_planes(const Eigen::Matrix3d& h1, const Eigen::Matrix3d& h2, double z1,
                                   double z2, double z) {
  if (!(z1 > 0) || !std::isfinite(z1)) {
    throw std::invalid_argument("z1 = " + num(z1) + " must be finite and > 0");
  }
  if (!(z2 > 0)) throw std::invalid_argument("z2 = " + num(z2) + " must be > 0 (or infinity)");
  if (z1 == z2) throw std::invalid_argument("z1 = z2 = " + num(z1) + ": the planes must differ");
  if (!(z > 0)) throw std::invalid_argument("z = " + num(z) + " must be > 0 (or infinity)");
  const double s = relative_scale(h1, h2);
  const double a = std::isinf(z2) ? z1 / z : (1.0 / z - 1.0 / z2) / (1.0 / z1 - 1.0 / z2);
  return unit(a * (h1 / s) + (1.0 - a) * h2);
}

// ---------------------------------------------------------------- planes scheme

PlanesMapping::PlanesMapping(const PlanesScheme& s) : s_(s) {
  check_counts(s.width, s.height, s.disparities, s.min_disparity, s.h1.size());
  if (s.h2.size() != s.h1.size()) {
    throw std::invalid_argument("planes: " + std::to_string(s.h1.size()) + " plane-1 but " +
                                std::to_string(s.h2.size()) + " plane-2 homographies");
  }
  if (!(s.z1 > 0) || !std::isfinite(s.z1)) {
    throw std::invalid_argument("z1 = " + num(s.z1) + " must be finite and > 0");
  }
  if (!(s.z2 > 0) || s.z2 == s.z1) {
    throw std::invalid_argument("z2 = " + num(s.z2) +
                                " must be > 0 (or infinity) and differ from z1");
  }
  for (std::size_t c = 0; c < s.h1.size(); ++c) {
    const std::string cam = "camera " + std::to_string(c + 1);
    check_invertible(s.h1[c], cam + " H1");
    check_invertible(s.h2[c], cam + " H2");
    const double lambda = relative_scale(s.h1[c], s.h2[c]);
    base_.push_back(s.h2[c]);
    diff_.push_back(s.h1[c] / lambda - s.h2[c]);
  }
  const Vector3d c0((s.width - 1) / 2.0, (s.height - 1) / 2.0, 1.0);
  d0_ = (project((base_[0] + diff_[0]) * c0) - project(base_[0] * c0)).norm();
  if (!(d0_ > 1e-6)) {
    throw std::invalid_argument(
        "planes: camera 1's H1 and H2 map the base centre to the same point (displacement " +
        num(d0_) + " px): they are not two distinct planes");
  }
}

double PlanesMapping::weight(int plane) const { return (s_.min_disparity + plane) / d0_; }

double PlanesMapping::depth_of(int plane) const {
  const double inv2 = std::isinf(s_.z2) ? 0.0 : 1.0 / s_.z2;
  const double inv = weight(plane) * (1.0 / s_.z1 - inv2) + inv2;
  return inv == 0.0 ? std::numeric_limits<double>::infinity() : 1.0 / inv;
}

Eigen::Vector2d PlanesMapping::position(int camera, int plane, double x, double y) const {
  if (camera == 0) return {x, y};
  const Vector3d p(x, y, 1.0);
  const auto c = static_cast<std::size_t>(camera - 1);
  return project(base_[c] * p + weight(plane) * (diff_[c] * p));
}

// ---------------------------------------------------------------- ground-plane scheme

GroundMapping::GroundMapping(const GroundScheme& s) : s_(s) {
  check_counts(s.width, s.height, s.disparities, s.min_disparity, s.ground.size());
  if (s.infinity.size() != s.ground.size()) {
    throw std::invalid_argument("ground: " + std::to_string(s.ground.size()) + " ground but " +
                                std::to_string(s.infinity.size()) + " infinity homographies");
  }
  std::vector<Matrix3d> e;
  for (std::size_t c = 0; c < s.ground.size(); ++c) {
    const std::string cam = "camera " + std::to_string(c + 1);
    check_invertible(s.ground[c], cam + " H_ground");
    check_invertible(s.infinity[c], cam + " H_infinity");
    const double lambda = relative_scale(s.ground[c], s.infinity[c]);
    inf_.push_back(s.infinity[c]);
    e.push_back(s.ground[c] / lambda - s.infinity[c]);
  }
  // H_ground = H_inf + e w^T: w (the base horizon, shared by all cameras) from camera 1.
  const Eigen::JacobiSVD<Matrix3d> svd(e[0], Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (!(svd.singularValues()(0) > 1e-9 * s.infinity[0].norm())) {
    throw std::invalid_argument(
        "ground: camera 1's H_ground equals H_infinity: the ground plane must be at a finite "
        "distance");
  }
  w_ = svd.matrixV().col(0);
  Vector3d e1 = svd.singularValues()(0) * svd.matrixU().col(0);
  const Vector3d bottom((s.width - 1) / 2.0, s.height - 1, 1.0);
  if (w_.dot(bottom) < 0) {
    w_ = -w_;
    e1 = -e1;
  }
  epi_.push_back(e1);
  for (std::size_t c = 1; c < e.size(); ++c) epi_.push_back(e[c] * w_);
}

Eigen::Vector2d GroundMapping::position(int camera, int plane, double x, double y) const {
  if (camera == 0) return {x, y};
  const Vector3d p(x, y, 1.0);
  const double d = s_.min_disparity + plane;
  const Vector3d h = inf_[0] * p;
  const Vector3d& e = epi_[0];
  const double wg = w_.dot(p);
  const Vector3d g = h + wg * e;
  const Vector2d qg = project(g);
  Vector2d dir = e.head<2>() * g.z() - g.head<2>() * e.z();
  const double len = dir.norm();
  if (!(len > 0) || !qg.allFinite()) {
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  }
  dir /= len;
  const Vector2d q1 = qg + d * dir;
  if (camera == 1) return q1;
  // The inverse-depth parameter of the base-ray point that camera 1 sees at q1.
  const double s = q1.dot(dir);
  const double den = e.head<2>().dot(dir) - e.z() * s;
  const double omega = (h.z() * s - h.head<2>().dot(dir)) / den;
  const auto c = static_cast<std::size_t>(camera - 1);
  return project(inf_[c] * p + omega * epi_[c]);
}

}  // namespace sm::homography
