// SPDX-License-Identifier: MIT
// Calibration and table generation on real and rendered data: the opencv-doc chessboard pair
// (stereoCalibrate; the table's first plane against OpenCV's initUndistortRectifyMap), the compact
// form of the shipped rigs (configs/rigs: error <= 1/32 px, >= 50x smaller at 640x480 x 64), and
// the ground-plane scheme on a rendered road (the road at disparity 0 within half a pixel).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>

#include <catch2/catch.hpp>
#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "sm/golden/compact.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/calib.hpp"
#include "sm/sw/compact_report.hpp"
#include "sm/sw/homography.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/post.hpp"
#include "sm/sw/render.hpp"
#include "sm/sw/rig.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kRigs = fs::path(SM_CONFIGS) / "rigs";

bool have(const fs::path& f) {
  if (fs::exists(f)) return true;
  std::cout << "SKIPPED: " << f << " not found (the opencv-doc package is missing)" << std::endl;
  return false;
}

}  // namespace

TEST_CASE("chessboard pair: the first table plane is initUndistortRectifyMap", "[calib][system]") {
  const fs::path list = fs::path(SM_OPENCV_DATA) / "stereo_calib.xml";
  if (!have(list)) return;
  const auto views = sm::calib::read_image_list(list.string(), 2);
  REQUIRE(views.size() == 13);
  const sm::calib::Calibration cal =
      sm::calib::calibrate_chessboard(views, {"left", "right"}, {9, 6, 1.0});
  const auto& rep = cal.report;
  std::cout << "chessboard pair: calibrateCamera RMS " << rep.camera_rms[0] << " / "
            << rep.camera_rms[1] << " px, stereoCalibrate RMS " << rep.stereo_rms[0] << " px over "
            << rep.stereo_views[0] << " views, rectified epipolar RMS " << rep.rectified_y_rms[0]
            << " px" << std::endl;
  CHECK(rep.camera_views[0] == 13);
  CHECK(rep.stereo_rms[0] < 1.0);
  CHECK(rep.rectified_y_rms[0] < 0.5);
  // The baseline is about 3.3 squares to the right; the rectified baseline is along x.
  const sm::rig::Rectification rect = sm::rig::rectify(cal.rig);
  CHECK(rect.baseline[1].x() == Approx(1.0));
  CHECK(std::abs(rect.baseline[1].y()) < 1e-12);
  CHECK(std::abs(rect.baseline[1].z()) < 1e-12);
  // The same rectification in OpenCV: R = R_rect R_c^T and the rectified K for each camera.
  cv::Mat kr;
  cv::eigen2cv(rect.K, kr);
  for (int d0 : {0, 12}) {
    const sm::rig::RigMapping m(cal.rig, 1, d0);
    const sm::GcTable t = sm::lut::table_from_mapping(m);
    for (int c = 0; c < 2; ++c) {
      const auto& cam = cal.rig.cameras[static_cast<std::size_t>(c)];
      cv::Mat k, dist(1, 5, CV_64F), r, mx, my;
      cv::eigen2cv(cam.K, k);
      for (int i = 0; i < 5; ++i) dist.at<double>(i) = cam.distortion[static_cast<std::size_t>(i)];
      cv::eigen2cv(rect.camera_rotation(cal.rig, c), r);
      cv::initUndistortRectifyMap(k, dist, r, kr, cv::Size(t.width(), t.height()), CV_32FC1, mx,
                                  my);
      const int shift = c == 0 ? 0 : d0;  // camera 1 sees plane d0 at (x - d0, y)
      double worst = 0.0;
      long compared = 0;
      for (int y = 0; y < t.height(); ++y) {
        for (int x = shift; x < t.width(); ++x) {
          const double u = mx.at<float>(y, x - shift), v = my.at<float>(y, x - shift);
          if (u < 0 || v < 0 || u > cam.width - 1 || v > cam.height - 1) continue;  // clamped
          const sm::GcEntry e = t.at(c, 0, x, y);
          worst = std::max({worst, std::abs(e.x16 / 16.0 - u), std::abs(e.y16 / 16.0 - v)});
          ++compared;
        }
      }
      std::cout << "  first plane d = " << d0 << ", camera " << c << ": " << compared
                << " pixels inside the image, worst |table - initUndistortRectifyMap| = "
                << worst * 16 << "/16 px" << std::endl;
      CHECK(compared > t.width() * t.height() * 8 / 10);
      CHECK(worst <= 1.0 / 16);
    }
  }
}

TEST_CASE("the compact form of the shipped rigs: <= 1/32 px and >= 50x smaller",
          "[compact][system]") {
  int rigs = 0;
  for (const auto& f : fs::directory_iterator(kRigs)) {
    if (f.path().extension() != ".yaml") continue;
    ++rigs;
    const sm::rig::Rig rig = sm::rig::load(f.path().string());
    REQUIRE(rig.cameras[0].width == 640);
    REQUIRE(rig.cameras[0].height == 480);
    const sm::rig::RigMapping m(rig, 64);
    const sm::compact_report::Choice ch = sm::compact_report::choose(m, 0.5);
    const double full = 4.0 * 640 * 480 * (1 + 64.0 * (rig.cameras.size() - 1));
    const double ratio = full / static_cast<double>(ch.table.bytes());
    std::cout << f.path().filename().string() << ": compact " << ch.table.bytes() << " bytes (grid "
              << (1 << ch.table.grid_shift()) << " px, segments of "
              << (1 << ch.table.segment_shift()) << "), full " << full << " bytes, ratio " << ratio
              << "x;";
    for (std::size_t c = 0; c < ch.evaluation.cameras.size(); ++c) {
      const auto& e = ch.evaluation.cameras[c];
      std::cout << " camera " << c << " worst " << e.max16 << " mean " << e.mean16 << "/16 px;";
      CHECK(e.max16 <= 0.5);
      CHECK(e.max_entry_diff16 <= 1);  // expanded entries within 1/16 px of the full table
    }
    std::cout << std::endl;
    CHECK(ch.tolerance_met);
    CHECK(ratio >= 50.0);
  }
  CHECK(rigs >= 3);
}

TEST_CASE("ground-plane scheme: the rendered road lands on disparity 0", "[ground][system]") {
  // A flat textured road seen by a rectified pair 1.2 m above it (horizon at row cy), the ground
  // homography estimated from eight points clicked with 1 px noise and refined by SSD.
  sm::render::Scene scene;
  sm::render::Plane road;
  road.point = Eigen::Vector3d(0, 1.2, 0);
  road.normal = Eigen::Vector3d(0, -1, 0);
  road.texture = sm::render::Texture{23, 0.04, 4, 110, 60, sm::Rgb{255, 255, 255}};
  scene.planes = {road};
  sm::render::Rig rig;
  rig.width = 384;
  rig.height = 288;
  rig.focal_px = 400;
  rig.baseline_m = 0.3;
  rig.cameras = {sm::lut::Baseline{1, 0}};
  const sm::render::Rendered r = sm::render::render(scene, rig);
  const double f = rig.focal_px, cx = (rig.width - 1) / 2.0, cy = (rig.height - 1) / 2.0;
  const double bh = rig.baseline_m / 1.2;  // ground disparity per row below the horizon

  std::mt19937 g(5);
  std::normal_distribution<double> click(0.0, 1.0);
  sm::homography::Points src, dst;
  for (double x : {-3.0, -1.0, 1.5, 3.5}) {
    for (double z : {5.0, 14.0}) {
      src.emplace_back(f * x / z + cx, f * 1.2 / z + cy);
      dst.emplace_back(f * (x - rig.baseline_m) / z + cx + click(g), f * 1.2 / z + cy + click(g));
    }
  }
  const Eigen::Matrix3d h0 = sm::homography::estimate(src, dst);
  const cv::Mat a = sm::io::to_mat(r.images[0]), b = sm::io::to_mat(r.images[1]);
  const auto ref = sm::homography::refine_ssd(a, b, h0, sm::homography::Region{40, 160, 344, 280});
  sm::homography::GroundScheme s;
  s.width = rig.width;
  s.height = rig.height;
  s.ground = {ref.h};
  s.infinity = {Eigen::Matrix3d::Identity()};
  s.disparities = 9;
  s.min_disparity = -4;
  const sm::homography::GroundMapping gm(s);
  const sm::GcTable table = sm::lut::table_from_mapping(gm);
  // Geometry first: level 0 (plane 4) against the exact ground position x - B (y - cy) / h.
  double geo_dlt = 0.0, geo = 0.0;
  const int y0 = static_cast<int>(std::ceil(cy)) + 8;
  for (int y = y0; y < rig.height; ++y) {
    for (int x = 0; x < rig.width; ++x) {
      const double want = x - bh * (y - cy);
      geo = std::max(geo, (gm.position(1, 4, x, y) - Eigen::Vector2d(want, y)).norm());
      geo_dlt = std::max(geo_dlt, std::abs(sm::homography::apply(h0, {x, y}).x() - want));
    }
  }
  // The pipeline with the ground table, sub-pixel: disparity relative to the road.
  sm::PipelineParams p;
  p.width = rig.width;
  p.height = rig.height;
  p.disparities = 9;
  const auto cfg = sm::PipelineConfig::make(p, table);
  const auto mf = sm::run_pipeline(cfg, r.images);
  long total = 0, within = 0;
  double sum = 0.0;
  for (int y = y0; y < rig.height - 18; ++y) {
    for (int x = 18; x < rig.width - 18; ++x) {
      const sm::MinFindOut& o = mf.at(x, y);
      const double d = s.min_disparity + o.disp + sm::post::subpixel_offset16(o) / 16.0;
      ++total;
      within += std::abs(d) <= 0.5;
      sum += std::abs(d);
    }
  }
  const double frac = static_cast<double>(within) / static_cast<double>(total);
  std::cout << "ground-plane scheme: ground homography worst error DLT " << geo_dlt
            << " px -> refined " << geo << " px (SSD RMS " << ref.rms_before << " -> "
            << ref.rms_after
            << "); road pixels below the horizon within 0.5 px of disparity 0: " << 100.0 * frac
            << " % of " << total << ", mean |d| " << sum / static_cast<double>(total) << " px"
            << std::endl;
  CHECK(geo < 0.1);
  CHECK(geo < geo_dlt);
  CHECK(frac >= 0.99);
}
