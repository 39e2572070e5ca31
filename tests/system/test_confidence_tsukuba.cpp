// SPDX-License-Identifier: MIT
// Confidence on Tsukuba (five views, the default pipeline, 16 disparities, integer disparities):
// the bad-pixel rate (bad > 1 px, invalid = bad, 18 px border) of the 50 / 75 / 90 % most
// confident known pixels for each measure. The combined measure must beat every single measure on
// the 50 % most confident pixels; at 100 % every measure keeps every pixel and so must give the
// plain bad>1 rate of sm::eval::score.
#include <catch2/catch.hpp>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <string>

#include "../common/data.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/confidence.hpp"
#include "sm/sw/eval.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/post.hpp"

namespace fs = std::filesystem;
namespace conf = sm::confidence;

TEST_CASE("Tsukuba: the combined confidence beats each single measure at 50 % coverage",
          "[confidence][real][system]") {
  const std::string t = sm::test::shared_data() + "/tsukuba/";
  const std::vector<std::string> files{t + "scene1.row3.col3.ppm", t + "scene1.row3.col4.ppm",
                                       t + "scene1.row3.col5.ppm", t + "scene1.row3.col2.ppm",
                                       t + "scene1.row3.col1.ppm", t + "truedisp.row3.col3.pgm"};
  for (const auto& f : files) {
    if (!fs::exists(f)) {
      std::cout << "SKIPPED: " << f << " not found (the shared data is missing)" << std::endl;
      return;
    }
  }
  const std::vector<sm::lut::Baseline> baselines{{1, 0}, {2, 0}, {-1, 0}, {-2, 0}};
  std::vector<sm::RgbImage> cams;
  for (std::size_t i = 0; i + 1 < files.size(); ++i)
    cams.push_back(sm::io::read_rgb(files[i], "test"));
  sm::PipelineParams p;  // the defaults
  p.num_cameras = 5;
  p.width = cams[0].width();
  p.height = cams[0].height();
  p.disparities = 16;
  const auto cfg = sm::PipelineConfig::make(
      p, sm::lut::rectified_table(p.width, p.height, baselines, p.disparities));
  sm::PipelineTrace trace;
  const auto mf = sm::run_pipeline(cfg, cams, &trace);
  const auto disp = sm::post::to_disparity16(mf, {});
  const auto gt = sm::io::read_gt(files.back());
  conf::Options opt;  // the defaults, with the pipeline's LoG and window
  opt.baselines = baselines;
  opt.sigma = p.log_sigma;
  opt.size = p.log_size;
  opt.window = p.window;
  const conf::Maps maps = conf::compute(trace.grey[0], mf, opt);
  const std::vector<double> coverage{0.5, 0.75, 0.9, 1.0};
  const double plain = sm::eval::score(disp, gt, 16).bad1;

  std::map<conf::Measure, std::vector<conf::CoveragePoint>> curves;
  std::cout << "Tsukuba, 5 views, bad > 1 px of the most confident known pixels\n"
            << std::setw(12) << "measure" << std::setw(9) << "50 %" << std::setw(9) << "75 %"
            << std::setw(9) << "90 %" << std::setw(9) << "100 %\n";
  for (conf::Measure m : conf::kAllMeasures) {
    curves[m] = conf::bad_vs_coverage(maps.get(m), disp, gt, 16, coverage);
    std::cout << std::setw(12) << conf::to_string(m);
    for (const auto& pt : curves[m]) {
      std::cout << std::setw(8) << std::fixed << std::setprecision(2) << 100 * pt.bad_rate << "%";
    }
    std::cout << std::endl;
  }
  for (conf::Measure m : conf::kAllMeasures) {
    INFO(conf::to_string(m));
    CHECK(curves[m][3].bad_rate == Approx(plain));
    if (m != conf::Measure::kCombined) {
      CHECK(curves[conf::Measure::kCombined][0].bad_rate < curves[m][0].bad_rate);
    }
  }
  // The measures carry information: keeping the most confident half lowers the rate.
  CHECK(curves[conf::Measure::kPeakRatio][0].bad_rate < plain);
  CHECK(curves[conf::Measure::kSharpness][0].bad_rate < plain);
}
