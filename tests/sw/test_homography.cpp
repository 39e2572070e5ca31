// SPDX-License-Identifier: MIT
// Homographies: exact recovery by the normalised DLT, noise behaviour, bad point sets, SSD
// refinement of a perturbed estimate, parallel-plane interpolation in 1/z and the two
// homography table schemes against geometry worked out by hand.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "../common/random.hpp"
#include "sm/sw/homography.hpp"
#include "sm/sw/lut.hpp"

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
namespace hg = sm::homography;

namespace {

Matrix3d unit(const Matrix3d& h) {
  Matrix3d n = h / h.norm();
  return n(2, 2) < 0 ? Matrix3d(-n) : n;
}

double rel_error(const Matrix3d& a, const Matrix3d& b) { return (unit(a) - unit(b)).norm(); }

/// A strongly projective homography of a 640 x 480 view.
Matrix3d test_h() {
  Matrix3d h;
  h << 0.92, 0.07, 23.5, -0.05, 1.04, -11.2, 2.1e-4, -1.3e-4, 1.0;
  return h;
}

/// Plane n^T X = z seen from the base (K0, identity pose) and camera (K1, R, t): K1 (R + t n^T / z) K0^-1.
Matrix3d plane_h(const Matrix3d& k0, const Matrix3d& k1, const Matrix3d& r, const Vector3d& t,
                 const Vector3d& n, double z) {
  return k1 * (r + t * n.transpose() / z) * k0.inverse();
}

}  // namespace

TEST_CASE("the DLT recovers a homography from exact correspondences", "[homography][sw]") {
  auto g = sm::test::rng(11);
  std::uniform_real_distribution<double> ux(0, 639), uy(0, 479);
  const Matrix3d h = test_h();
  const int n = GENERATE(4, 5, 20, 500);
  hg::Points src, dst;
  if (n == 4) {
    src = {{10, 12}, {620, 30}, {600, 470}, {25, 440}};
  } else {
    for (int i = 0; i < n; ++i) src.emplace_back(ux(g), uy(g));
  }
  for (const auto& p : src) dst.push_back(hg::apply(h, p));
  const Matrix3d est = hg::estimate(src, dst);
  INFO(n << " points, relative error " << rel_error(est, h));
  CHECK(rel_error(est, h) < 1e-9);
  CHECK(hg::reprojection_rms(est, src, dst) < 1e-7);
}

TEST_CASE("with 1 px noise the reprojection RMS is close to the noise", "[homography][sw]") {
  auto g = sm::test::rng(12);
  std::uniform_real_distribution<double> ux(0, 639), uy(0, 479);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Matrix3d h = test_h();
  const int n = 400;
  hg::Points src, dst, clean;
  for (int i = 0; i < n; ++i) {
    src.emplace_back(ux(g), uy(g));
    clean.push_back(hg::apply(h, src.back()));
    dst.push_back(clean.back() + Vector2d(noise(g), noise(g)));
  }
  const Matrix3d est = hg::estimate(src, dst);
  // Residual of a least-squares fit of 8 parameters to 2n noisy coordinates of sigma 1:
  // RMS |r| = sqrt(2 (2n - 8) / (2n)) = 1.404 px.
  const double rms = hg::reprojection_rms(est, src, dst);
  const double truth = hg::reprojection_rms(est, src, clean);
  INFO("reprojection RMS " << rms << " px, RMS error against the noise-free points " << truth);
  CHECK(rms == Approx(std::sqrt(2.0 * (2 * n - 8) / (2 * n))).margin(0.12));
  CHECK(truth < 0.25);
}

TEST_CASE("bad point sets are rejected with a clear error", "[homography][sw]") {
  const hg::Points four{{0, 0}, {100, 0}, {100, 80}, {0, 80}};
  REQUIRE_THROWS_WITH(hg::estimate({{0, 0}, {1, 0}, {0, 1}}, {{0, 0}, {1, 0}, {0, 1}}),
                      Catch::Contains("points = 3: a homography needs at least 4 point pairs"));
  REQUIRE_THROWS_WITH(hg::estimate(four, {{0, 0}, {1, 0}, {0, 1}}),
                      Catch::Contains("4 source but 3 destination"));
  REQUIRE_THROWS_WITH(hg::estimate({{0, 0}, {10, 10}, {20, 20}, {35, 35}}, four),
                      Catch::Contains("source points are collinear"));
  REQUIRE_THROWS_WITH(hg::estimate(four, {{0, 0}, {10, 1}, {20, 2}, {30, 3}}),
                      Catch::Contains("destination points are collinear"));
  // Three of four on a line: the homography is not unique.
  REQUIRE_THROWS_WITH(hg::estimate({{0, 0}, {50, 0}, {100, 0}, {30, 80}}, four),
                      Catch::Contains("degenerate configuration"));
  REQUIRE_THROWS_WITH(hg::estimate({{0, 0}, {0, 0}, {0, 0}, {0, 0}}, four),
                      Catch::Contains("source points all coincide"));
  REQUIRE_THROWS_WITH(hg::estimate({{0, 0}, {100, 0}, {100, NAN}, {0, 80}}, four),
                      Catch::Contains("point pair #3 is not finite"));
}

TEST_CASE("SSD refinement improves a deliberately perturbed homography", "[homography][sw]") {
  auto g = sm::test::rng(13);
  cv::Mat noise(480, 640, CV_32F);
  cv::randn(noise, 0, 1);
  cv::Mat tex;
  cv::GaussianBlur(noise, tex, cv::Size(0, 0), 2.0);
  cv::normalize(tex, tex, 0, 255, cv::NORM_MINMAX);
  cv::Mat a;
  tex.convertTo(a, CV_8U);
  const Matrix3d h = test_h();
  cv::Mat hm(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) hm.at<double>(r, c) = h(r, c);
  }
  cv::Mat b;
  cv::warpPerspective(a, b, hm, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);  // b(H p) = a(p)
  // The estimate from four corners clicked 2 px off.
  const hg::Points corners{{100, 80}, {540, 90}, {530, 400}, {110, 390}};
  std::uniform_real_distribution<double> off(-2.0, 2.0);
  hg::Points clicked;
  for (const auto& p : corners) clicked.push_back(hg::apply(h, p) + Vector2d(off(g), off(g)));
  const Matrix3d h0 = hg::estimate(corners, clicked);
  auto corner_error = [&](const Matrix3d& m) {
    double worst = 0;
    for (const auto& p : corners)
      worst = std::max(worst, (hg::apply(m, p) - hg::apply(h, p)).norm());
    return worst;
  };
  const hg::RefineResult r = hg::refine_ssd(a, b, h0, hg::Region{100, 80, 540, 400});
  INFO("corner error " << corner_error(h0) << " -> " << corner_error(r.h) << " px, SSD RMS "
                       << r.rms_before << " -> " << r.rms_after << " in " << r.iterations
                       << " iterations");
  CHECK(corner_error(h0) > 0.5);
  CHECK(corner_error(r.h) < 0.05);
  CHECK(r.rms_after < 0.25 * r.rms_before);
  REQUIRE_THROWS_WITH(hg::refine_ssd(a, b, h0, hg::Region{600, 80, 700, 400}),
                      Catch::Contains("region = [600, 700) x [80, 400)"));
  Matrix3d far = Matrix3d::Identity();
  far(0, 2) = 5000;
  REQUIRE_THROWS_WITH(hg::refine_ssd(a, b, far, hg::Region{100, 80, 540, 400}),
                      Catch::Contains("warp into the other image"));
}

TEST_CASE("parallel-plane homographies interpolate in 1/z, infinity included", "[homography][sw]") {
  Matrix3d k0, k1, r;
  k0 << 520, 0, 320, 0, 515, 240, 0, 0, 1;
  k1 << 530, 0, 310, 0, 528, 250, 0, 0, 1;
  r = Eigen::AngleAxisd(0.03, Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  const Vector3d t(-0.3, 0.01, 0.02);
  const Vector3d n = Vector3d(0.05, -0.1, 1).normalized();
  const Matrix3d h10 = plane_h(k0, k1, r, t, n, 10), h100 = plane_h(k0, k1, r, t, n, 100);
  const Matrix3d hinf = k1 * r * k0.inverse();
  // Arbitrary scales (and a sign flip) as a DLT would return them.
  for (double z : {4.0, 25.0, 60.0, 400.0}) {
    CHECK(rel_error(hg::interpolate_planes(-3.7 * h10, 0.2 * h100, 10, 100, z),
                    plane_h(k0, k1, r, t, n, z)) < 1e-9);
    CHECK(rel_error(hg::interpolate_planes(2.5 * h10, -0.4 * hinf, 10, INFINITY, z),
                    plane_h(k0, k1, r, t, n, z)) < 1e-9);
  }
  CHECK(rel_error(hg::interpolate_planes(h10, hinf, 10, INFINITY, INFINITY), hinf) < 1e-12);
  REQUIRE_THROWS_WITH(hg::interpolate_planes(h10, h100, 10, 10, 20),
                      Catch::Contains("z1 = z2 = 10"));
  REQUIRE_THROWS_WITH(hg::interpolate_planes(h10, h100, -1, 10, 20), Catch::Contains("z1 = -1"));
}

TEST_CASE("planes of constant disparity of a rectified pair are the rectified table",
          "[homography][sw]") {
  // Rectified pair, f = 400 px, B = 0.1 m: the wall at z1 = 8 m is shifted by f B / z1 = 5 px,
  // infinity not at all; planes are then 1 px apart and plane k sits at x - k.
  hg::PlanesScheme s;
  s.width = 64;
  s.height = 40;
  s.z1 = 8;
  s.z2 = INFINITY;
  Matrix3d wall = Matrix3d::Identity();
  wall(0, 2) = -5.0;
  s.h1 = {7.0 * wall};
  s.h2 = {Matrix3d::Identity()};
  s.disparities = 12;
  const hg::PlanesMapping m(s);
  CHECK(m.centre_displacement() == Approx(5.0));
  CHECK(m.depth_of(5) == Approx(8.0));  // disparity 5 is the wall
  CHECK(std::isinf(m.depth_of(0)));
  for (int k = 0; k < 12; ++k) {
    CHECK((m.position(1, k, 17.25, 9.0) - Vector2d(17.25 - k, 9.0)).norm() < 1e-9);
  }
  CHECK(sm::lut::table_from_mapping(m) == sm::lut::rectified_table(64, 40, {{1, 0}}, 12));
  s.h2 = {wall};
  REQUIRE_THROWS_WITH(hg::PlanesMapping(s), Catch::Contains("not two distinct planes"));
}

TEST_CASE("the ground-plane scheme steps 1 px along the epipolar line from the ground",
          "[homography][sw]") {
  // Rectified rig, cameras 1 and 2 at baselines 1 and 2 (B = 0.2 m), height 1.2 m, horizon at
  // cy = 20: the ground at row y has disparity B (y - cy) / h per unit baseline, so camera c sees
  // base pixel (x, y) at level d at x - b_c (B (y - cy) / h + d).
  const double bh = 0.2 / 1.2, cy = 20.0;
  Matrix3d g1 = Matrix3d::Identity(), g2 = Matrix3d::Identity();
  g1(0, 1) = -bh;
  g1(0, 2) = bh * cy;
  g2(0, 1) = -2 * bh;
  g2(0, 2) = 2 * bh * cy;
  hg::GroundScheme s;
  s.width = 64;
  s.height = 48;
  s.ground = {0.3 * g1, -2.0 * g2};
  s.infinity = {Matrix3d::Identity(), 5.0 * Matrix3d::Identity()};
  s.disparities = 8;
  s.min_disparity = -3;
  const hg::GroundMapping m(s);
  for (int k = 0; k < 8; ++k) {
    const double d = k - 3;
    for (double y : {25.0, 31.0, 47.0}) {
      const double ground = bh * (y - cy);
      INFO("level " << d << " row " << y);
      CHECK((m.position(1, k, 30, y) - Vector2d(30 - ground - d, y)).norm() < 1e-9);
      CHECK((m.position(2, k, 30, y) - Vector2d(30 - 2 * (ground + d), y)).norm() < 1e-9);
    }
  }
  const Vector3d hz = m.horizon();
  CHECK(hz.dot(Vector3d(10, 30, 1)) > 0);  // below the horizon: ground in front
  CHECK(hz.dot(Vector3d(10, 10, 1)) < 0);
  CHECK(std::abs(hz.dot(Vector3d(10, cy, 1))) < 1e-9 * hz.norm() * 30);
  s.ground = {Matrix3d::Identity(), g2};
  REQUIRE_THROWS_WITH(hg::GroundMapping(s), Catch::Contains("H_ground equals H_infinity"));
}
