// SPDX-License-Identifier: MIT
// Real data with the one default parameter set (no per-dataset tuning), integer disparities:
// Tsukuba five and two views (../shared/data/tsukuba), Aloe at half size (opencv-doc).
// A data set that is not there is reported as SKIPPED (CTest counts the test as skipped).
#include <filesystem>
#include <iostream>
#include <string>

#include <catch2/catch.hpp>

#include "../common/data.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/eval.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/post.hpp"

namespace fs = std::filesystem;
using sm::lut::Baseline;

namespace {

struct Case {
  std::vector<std::string> files;  // base first
  std::vector<Baseline> baselines;
  std::string gt;
  double gt_scale = 1;
  int disparities = 16;
  int downscale = 1;
};

bool have(const std::vector<std::string>& files) {
  for (const auto& f : files) {
    if (!fs::exists(f)) {
      std::cout << "SKIPPED: " << f << " not found (the shared data or the opencv-doc package is "
                << "missing)" << std::endl;
      return false;
    }
  }
  return true;
}

sm::eval::Scores evaluate(const Case& c, bool subpixel) {
  std::vector<sm::RgbImage> cams;
  for (const auto& f : c.files)
    cams.push_back(sm::io::downscale(sm::io::read_rgb(f, "test"), c.downscale));
  sm::PipelineParams p;  // the defaults: one parameter set for every real data set
  p.num_cameras = static_cast<int>(cams.size());
  p.width = cams[0].width();
  p.height = cams[0].height();
  p.disparities = c.disparities;
  const auto cfg = sm::PipelineConfig::make(
      p, sm::lut::rectified_table(p.width, p.height, c.baselines, p.disparities));
  sm::post::DisparityOptions opt;
  opt.subpixel = subpixel;
  const auto disp = sm::post::to_disparity16(sm::run_pipeline(cfg, cams), opt);
  // Ground truth at the reduced size: the sample nearest each block centre, values / factor.
  const auto full = sm::io::read_gt(c.gt);
  sm::Image<std::uint16_t> gt(full.width() / c.downscale, full.height() / c.downscale);
  for (int y = 0; y < gt.height(); ++y) {
    for (int x = 0; x < gt.width(); ++x) {
      gt.at(x, y) = full.at(x * c.downscale + c.downscale / 2, y * c.downscale + c.downscale / 2);
    }
  }
  const auto s = sm::eval::score(disp, gt, c.gt_scale * c.downscale);
  std::cout << c.files.size() << " cameras " << p.width << "x" << p.height << " " << p.disparities
            << " disparities" << (subpixel ? " sub-pixel" : "") << ": bad>1 " << 100 * s.bad1
            << " %, bad>2 " << 100 * s.bad2 << " %, density " << 100 * s.density << " %, MAE "
            << s.mae << " px" << std::endl;
  return s;
}

const std::string kTsukuba = sm::test::shared_data() + "/tsukuba/";
const std::string kOpenCv = std::string(SM_OPENCV_DATA) + "/";

Case tsukuba(int cameras) {
  Case c;
  c.files = {kTsukuba + "scene1.row3.col3.ppm", kTsukuba + "scene1.row3.col4.ppm"};
  c.baselines = {Baseline{1, 0}};
  if (cameras == 5) {
    c.files.push_back(kTsukuba + "scene1.row3.col5.ppm");
    c.files.push_back(kTsukuba + "scene1.row3.col2.ppm");
    c.files.push_back(kTsukuba + "scene1.row3.col1.ppm");
    c.baselines.insert(c.baselines.end(), {Baseline{2, 0}, Baseline{-1, 0}, Baseline{-2, 0}});
  }
  c.gt = kTsukuba + "truedisp.row3.col3.pgm";
  c.gt_scale = 16;
  c.disparities = 16;
  return c;
}

}  // namespace

TEST_CASE("Tsukuba: five cameras bad>1 <= 9 %, two cameras <= 10 %, five better than two",
          "[real][system]") {
  const Case five = tsukuba(5), two = tsukuba(2);
  std::vector<std::string> files = five.files;
  files.push_back(five.gt);
  if (!have(files)) return;
  const auto s5 = evaluate(five, false);
  const auto s2 = evaluate(two, false);
  CHECK(s5.known > 80000);
  CHECK(s5.density == 1.0);
  CHECK(s5.bad1 <= 0.090);
  CHECK(s2.bad1 <= 0.100);
  CHECK(s5.bad1 < s2.bad1);
}

TEST_CASE("Aloe at half size, 112 disparities: bad>1 <= 16 %, sub-pixel lowers the MAE",
          "[real][system]") {
  Case c;
  c.files = {kOpenCv + "aloeL.jpg", kOpenCv + "aloeR.jpg"};
  c.baselines = {Baseline{1, 0}};
  c.gt = kOpenCv + "aloeGT.png";
  c.gt_scale = 1;
  c.disparities = 112;
  c.downscale = 2;
  std::vector<std::string> files = c.files;
  files.push_back(c.gt);
  if (!have(files)) return;
  const auto integer = evaluate(c, false);
  const auto sub = evaluate(c, true);
  CHECK(integer.bad1 <= 0.16);
  CHECK(sub.mae < integer.mae);
}
