// SPDX-License-Identifier: MIT
// The quality axis: data sets read once (a data-set file of `run` inputs, the Tsukuba set), the
// scores of a point equal to the golden model composed by hand, memoised per point, and the
// refusals (unknown set, missing files, bad keys, too many cameras).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <catch2/catch.hpp>

#include "cli_run.hpp"
#include "../common/data.hpp"
#include "../common/quality_set.hpp"
#include "sm/golden/table_source.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/post.hpp"
#include "sm/sw/quality.hpp"
#include "sm/sw/render.hpp"

namespace fs = std::filesystem;
using sm::quality::Point;

using sm::test::quality_scene;
using sm::test::write_quality_set;

TEST_CASE("quality: a point's scores are the golden model's, memoised per point", "[sw][quality]") {
  const fs::path dir = sm::test::fresh_dir("sm_quality");
  const sm::render::Rendered r = quality_scene();
  sm::quality::Evaluator ev(sm::quality::load(write_quality_set(dir, r)));
  REQUIRE(ev.set().frames.size() == 2);
  REQUIRE(ev.set().cameras() == 3);
  Point p;
  p.params.num_cameras = 3;
  p.params.disparities = static_cast<int>(std::ceil(r.max_disparity)) + 2;
  p.params.window = 7;
  const sm::quality::Result q = ev.evaluate(p);
  REQUIRE(q.ok);
  CHECK(q.frames == 2);
  // by hand: one frame through the pipeline, its scores, counted twice
  sm::PipelineParams pp;
  pp.num_cameras = 3;
  pp.width = 128;
  pp.height = 96;
  pp.disparities = p.params.disparities;
  pp.window = 7;
  const auto mf = sm::run_pipeline(
      sm::PipelineConfig::make(
          pp, sm::lut::rectified_table(128, 96, {{1, 0}, {-1, 0}}, p.params.disparities)),
      r.images);
  const auto s = sm::eval::score(sm::post::to_disparity16(mf, {}), r.gt16, 16);
  CHECK(q.scores.known == 2 * s.known);
  CHECK(q.scores.bad1 == Approx(s.bad1).margin(1e-12));
  CHECK(q.scores.bad2 == Approx(s.bad2).margin(1e-12));
  CHECK(q.scores.density == Approx(s.density).margin(1e-12));
  CHECK(q.scores.mae == Approx(s.mae).margin(1e-9));
  // memo: the same point again is not computed again; another window is
  CHECK(ev.evaluate(p).scores.bad1 == q.scores.bad1);
  CHECK(ev.computed() == 1);
  p.params.window = 5;
  ev.evaluate(p);
  CHECK(ev.computed() == 2);
  // fewer cameras: the first ones of the set
  p.params.num_cameras = 2;
  CHECK(ev.evaluate(p).ok);
  // more cameras than the set has: not scored, and why
  p.params.num_cameras = 4;
  const sm::quality::Result four = ev.evaluate(p);
  CHECK_FALSE(four.ok);
  CHECK(four.reason == "scene has 3 cameras, the point 4");
}

TEST_CASE("quality: bad data sets are refused naming what is wrong", "[sw][quality]") {
  const fs::path dir = sm::test::fresh_dir("sm_quality_bad");
  const auto refused = [](const std::string& spec, const std::string& what) {
    INFO(spec);
    CHECK_THROWS_WITH(sm::quality::load(spec),
                      Catch::StartsWith("quality = '" + spec + "': ") && Catch::Contains(what));
  };
  refused("middlebury", "not tsukuba=DIR, aloe[=DIR] or a data-set file");
  refused("tsukuba", "give the directory");
  refused("tsukuba=" + (dir / "none").string(), "scene1.row3.col3.ppm not found");
  refused("aloe=" + (dir / "none").string(), "aloeL.jpg not found");
  refused((dir / "missing.yaml").string(), "no such data-set file");
  const std::string set = write_quality_set(dir, quality_scene());
  std::ofstream(dir / "typo.yaml") << "sequence: frames.txt\nground_truth: gt.txt\n"
                                      "baselines: [[1, 0], [-1, 0]]\ngt_scal: 16\n";
  refused((dir / "typo.yaml").string(), "gt_scal is not a known key");
  std::ofstream(dir / "two.yaml") << "sequence: frames.txt\nground_truth: gt.txt\n"
                                     "baselines: [[1, 0]]\n";
  refused((dir / "two.yaml").string(), "baselines: 1 given for 3 cameras");
  std::ofstream(dir / "scale.yaml") << "sequence: frames.txt\nground_truth: gt.txt\n"
                                       "baselines: [[1, 0], [-1, 0]]\ngt_scale: 0\n";
  refused((dir / "scale.yaml").string(), "gt_scale = 0 is not in [0.001, 1000]");
  std::ofstream(dir / "nogt.yaml") << "sequence: frames.txt\nbaselines: [[1, 0], [-1, 0]]\n";
  refused((dir / "nogt.yaml").string(), "ground_truth is missing");
  fs::remove(dir / "gt1.png");
  refused(set, "gt1.png");
}

TEST_CASE("quality: Tsukuba, five cameras score better than two", "[sw][quality][real]") {
  const std::string dir = sm::test::shared_data() + "/tsukuba";
  if (!fs::exists(dir + "/scene1.row3.col3.ppm")) {
    SUCCEED("SKIPPED: " + dir + " not found (the shared Tsukuba data is missing)");
    std::cout << "SKIPPED: " << dir << " not found (the shared Tsukuba data is missing)\n";
    return;
  }
  sm::quality::Evaluator ev(sm::quality::load("tsukuba=" + dir));
  CHECK(ev.set().cameras() == 5);
  Point p;
  p.params.disparities = 16;
  p.params.num_cameras = 5;
  const auto five = ev.evaluate(p);
  p.params.num_cameras = 2;
  const auto two = ev.evaluate(p);
  REQUIRE(five.ok);
  REQUIRE(two.ok);
  CHECK(five.scores.known > 80000);
  CHECK(five.scores.bad1 < two.scores.bad1);
}

TEST_CASE("quality: the Aloe pair of opencv-doc at half size", "[sw][quality][real]") {
  if (!fs::exists("/usr/share/doc/opencv-doc/examples/data/aloeGT.png")) {
    SUCCEED("SKIPPED: the opencv-doc package's Aloe pair is missing");
    std::cout << "SKIPPED: the opencv-doc package's Aloe pair is missing\n";
    return;
  }
  const sm::quality::DataSet set = sm::quality::load("aloe");
  CHECK(set.cameras() == 2);
  CHECK(set.downscale == 2);
  CHECK(set.gt_scale == 2);
  const cv::Mat full =
      sm::io::read_image8("/usr/share/doc/opencv-doc/examples/data/aloeL.jpg", "t");
  CHECK(set.width() == full.cols / 2);
  CHECK(set.frames.front().gt.same_size(set.width(), set.height()));
}
