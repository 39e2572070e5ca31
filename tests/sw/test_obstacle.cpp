// SPDX-License-Identifier: MIT
// Obstacle detection on synthetic disparity images whose answers follow from the geometry by hand:
// sub-pixel disparity, the Hough ground plane (with outliers, roll and pitch), the plane detector
// (box, range, height, lateral offset, thresholds, free space), row accumulation
// (docs/references.md), pictures, JSON, and every rejected input.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "../common/min_find_out.hpp"
#include "../common/random.hpp"
#include "sm/sw/obstacle.hpp"

using sm::limits::kSsadNone;
namespace ob = sm::obstacle;

namespace {

// Williamson's rig: f = 3500 px, 640 x 480, B = 1 m, camera 2 m above a level road, so the road has
// disparity 0.5 (y - 239.5) px below the horizon.
ob::Geometry seed_geometry() { return ob::Geometry{}; }

struct Synthetic {
  sm::Image<float> disp;
  sm::Image<float> conf;
};

/// The level road, plus a box of height `h` m, 1 m wide, centred 1 m right, at 50 m (disparity
/// 70 px): it covers rows 239.5 + 3500 (2 - h) / 50 .. 239.5 + 3500 * 2 / 50 = 379.5 and columns
/// 319.5 + 70 * (0.5 .. 1.5) = 354.5 .. 424.5.
Synthetic road_with_box(double h) {
  Synthetic s{sm::Image<float>(640, 480, ob::kNoDisparity), sm::Image<float>(640, 480, 1.0f)};
  for (int y = 240; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) s.disp.at(x, y) = static_cast<float>(0.5 * (y - 239.5));
  }
  const int top = static_cast<int>(std::ceil(239.5 + 3500 * (2 - h) / 50));
  for (int y = top; y <= 379; ++y) {
    for (int x = 355; x <= 424; ++x) s.disp.at(x, y) = 70.0f;
  }
  return s;
}

using sm::test::min_find_out;

}  // namespace

TEST_CASE("disparity in px: row base + index + parabola offset", "[obstacle][sw]") {
  sm::Image<sm::MinFindOut> m(2, 2,
                              min_find_out(3, 10, 0, 30));  // offset -4/16 (tests/sw/test_post.cpp)
  m.at(1, 1) = min_find_out(3, kSsadNone, 0, 30);           // range end: no offset
  const auto d = ob::disparity_px(m, {0, 32}, true);
  CHECK(d.at(0, 0) == 2.75f);
  CHECK(d.at(0, 1) == 4.75f);  // 32 / 16 = 2 px of row base
  CHECK(d.at(1, 1) == 5.0f);
  CHECK(ob::disparity_px(m, {0, 32}, false).at(0, 1) == 5.0f);
  const auto d16 = ob::to_disparity16(d);
  CHECK(d16.at(0, 0) == 44);
  sm::Image<float> inv(1, 1, ob::kNoDisparity);
  CHECK(ob::to_disparity16(inv).at(0, 0) == sm::limits::kDispInvalid);
  REQUIRE_THROWS_WITH(ob::disparity_px(m, {0}, true), Catch::Contains("row_base16 has 1 rows"));
  REQUIRE_THROWS_WITH(ob::disparity_px(sm::Image<sm::MinFindOut>(), {}, true),
                      Catch::Contains("min-finder output is empty"));
}

TEST_CASE("Hough ground plane: exact plane, camera height, outliers, roll and pitch",
          "[obstacle][sw]") {
  const ob::Geometry g = seed_geometry();
  const Synthetic level = road_with_box(0.3);
  const ob::GroundPlane p = ob::fit_ground(level.disp, level.conf, g, {});
  REQUIRE(p.found);
  CHECK(p.a == Approx(0.0).margin(1e-6));
  CHECK(p.b == Approx(0.5).margin(1e-6));
  CHECK(p.c == Approx(0.0).margin(1e-4));
  CHECK(p.camera_height_m == Approx(2.0).margin(1e-5));  // B / sqrt(a^2 + b^2 + (c / f)^2)

  // A tilted, rolled road seen from 2.08 m, with noise and 30 % confident outliers.
  const double a = 0.012, b = 0.48, c = 15.0;
  std::mt19937 rng = sm::test::rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::uniform_real_distribution<double> junk(0.0, 120.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  sm::Image<float> disp(640, 480, ob::kNoDisparity);
  const sm::Image<float> conf(640, 480, 1.0f);
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      const double d = a * (x - 319.5) + b * (y - 239.5) + c;
      if (d <= 1) continue;
      disp.at(x, y) = static_cast<float>(u01(rng) < 0.3 ? junk(rng) : d + noise(rng));
    }
  }
  const ob::GroundPlane q = ob::fit_ground(disp, conf, g, {});
  REQUIRE(q.found);
  CHECK(q.a == Approx(a).margin(2e-4));
  CHECK(q.b == Approx(b).margin(2e-4));
  CHECK(q.c == Approx(c).margin(0.05));
  CHECK(q.camera_height_m ==
        Approx(1.0 / std::sqrt(a * a + b * b + (c / 3500) * (c / 3500))).epsilon(1e-3));
  // Nothing confident: no plane.
  const ob::GroundPlane none = ob::fit_ground(disp, sm::Image<float>(640, 480, 0.0f), g, {});
  CHECK_FALSE(none.found);
  CHECK(none.samples == 0);
}

TEST_CASE("plane detector: box, range, height and lateral offset from the geometry",
          "[obstacle][sw]") {
  const ob::Geometry g = seed_geometry();
  const Synthetic s = road_with_box(0.3);  // rows 359..379, columns 355..424, 70 px
  ob::DetectOptions opt;
  opt.min_height_m = 0.08;
  const ob::Detection det = ob::detect(s.disp, s.conf, g, opt);
  REQUIRE(det.obstacles.size() == 1);
  const ob::Obstacle& o = det.obstacles[0];
  // A pixel of disparity 70 at row y is 2 (1 - 0.5 (y - 239.5) / 70) m above the road: >= 0.08 m
  // up to row 373 (y - 239.5 <= 134.4).
  CHECK(o.x0 == 355);
  CHECK(o.x1 == 424);
  CHECK(o.y0 == 359);
  CHECK(o.y1 == 373);
  CHECK(o.pixels == 70 * 15);
  CHECK(o.range_m == Approx(50.0));
  CHECK(o.lateral_m == Approx(1.0));                               // (389.5 - 319.5) * 50 / 3500
  CHECK(o.width_m == Approx(1.0));                                 // 70 px at 50 m
  CHECK(o.height_m <= 2 * (1 - 0.5 * (359 - 239.5) / 70) + 1e-6);  // top row: 0.293 m
  CHECK(o.height_m >= 2 * (1 - 0.5 * (361 - 239.5) / 70) - 1e-6);  // 90th percentile of rows
  CHECK(o.confidence == Approx(1.0));
  CHECK(det.labels.at(390, 365) == 1);
  CHECK(det.labels.at(390, 376) == 0);                           // below 8 cm
  CHECK(det.height_m.at(100, 400) == Approx(0.0).margin(1e-5));  // road
  // Free space: the box's columns are blocked at 50 m, the others free up to their farthest
  // processed road pixel: row 287, disparity 0.5 (287 - 239.5) = 23.75 px (row 286 is beyond
  // 150 m), 3500 / 23.75 = 147.4 m.
  REQUIRE(det.free_range_m[390].has_value());
  CHECK(*det.free_range_m[390] == Approx(50.0));
  REQUIRE(det.free_range_m[100].has_value());
  CHECK(*det.free_range_m[100] == Approx(3500 / 23.75));
  CHECK(det.status() == "ok");
  CHECK(det.road_seen == Approx(1.0));
  CHECK(det.free_space.at(390, 420) == 1);  // road in front of the box
  CHECK(det.free_space.at(390, 355) == 0);  // road behind it
  CHECK(det.processed.at(100, 250) == 0);   // beyond 150 m (disparity 5.25 px)
  CHECK(det.processed.at(100, 300) == 1);

  // Thresholds: too low an obstacle, too little confidence, too few pixels, too far aside.
  CHECK(ob::detect(road_with_box(0.06).disp, s.conf, g, opt).obstacles.empty());
  Synthetic unsure = road_with_box(0.3);
  for (int y = 300; y < 400; ++y) {
    for (int x = 340; x < 440; ++x) unsure.conf.at(x, y) = 0.01f;
  }
  CHECK(ob::detect(unsure.disp, unsure.conf, g, opt).obstacles.empty());
  ob::DetectOptions big = opt;
  big.min_pixels = 70 * 15 + 1;
  CHECK(ob::detect(s.disp, s.conf, g, big).obstacles.empty());
  ob::DetectOptions narrow = opt;
  narrow.max_lateral_m = 0.9;
  CHECK(ob::detect(s.disp, s.conf, g, narrow).obstacles.empty());
}

TEST_CASE("row accumulation (row-accumulation paper) finds the same box", "[obstacle][sw]") {
  const Synthetic s = road_with_box(0.3);
  const ob::Detection det = ob::detect_rows(s.disp, s.conf, seed_geometry(), {});
  REQUIRE(det.obstacles.size() == 1);
  const ob::Obstacle& o = det.obstacles[0];
  // Ground of row y: bins floor(0.5 (y - 239.5)) +- 1; the box (bin 70) is an obstacle while the
  // road bin is <= 68, i.e. y <= 377.
  CHECK(o.x0 == 355);
  CHECK(o.x1 == 424);
  CHECK(o.y0 == 359);
  CHECK(o.y1 == 377);
  CHECK(o.range_m == Approx(50.0));
  CHECK(det.method == "rows");
  CHECK_FALSE(det.plane.found);
}

TEST_CASE("obstacle pictures and JSON", "[obstacle][sw]") {
  const Synthetic s = road_with_box(0.3);
  const ob::Detection det = ob::detect(s.disp, s.conf, seed_geometry(), {});
  const sm::GreyImage base(640, 480, 100);
  const cv::Mat img = ob::overlay(base, det);
  CHECK(img.at<cv::Vec3b>(365, 390) == cv::Vec3b(0, 0, 255));      // obstacle: red
  CHECK(img.at<cv::Vec3b>(400, 100) == cv::Vec3b(100, 100, 100));  // processed road: grey
  const cv::Vec3b sky = img.at<cv::Vec3b>(100, 100);               // not processed: blue tint
  CHECK(sky[0] > sky[2]);
  const cv::Mat free = ob::free_space_image(base, det);
  CHECK(free.at<cv::Vec3b>(420, 390)[1] > free.at<cv::Vec3b>(420, 390)[2]);  // green
  const cv::Mat conf_img = ob::confidence_image(s.conf);
  CHECK(conf_img.type() == CV_8UC3);
  const auto j = ob::to_json(det);
  REQUIRE(j["obstacles"].size() == 1);
  CHECK(j["obstacles"][0]["range_m"].get<double>() == Approx(50.0));
  CHECK(j["obstacles"][0]["bbox"][0] == 355);
  CHECK(j["ground_plane"]["found"] == true);
  CHECK(j["free_range_m"].size() == 640);
  REQUIRE_THROWS_WITH(ob::overlay(sm::GreyImage(10, 10), det),
                      Catch::Contains("base image is 10x10"));
}

TEST_CASE("bad detector input is rejected naming the field", "[obstacle][sw]") {
  const ob::Geometry g = seed_geometry();
  const Synthetic s = road_with_box(0.3);
  REQUIRE_THROWS_WITH(ob::detect(sm::Image<float>(), sm::Image<float>(), g, {}),
                      Catch::Contains("disparity is empty"));
  REQUIRE_THROWS_WITH(ob::detect(s.disp, sm::Image<float>(320, 240), g, {}),
                      Catch::Contains("confidence is 320x240 but the disparity is 640x480"));
  REQUIRE_THROWS_WITH(ob::detect_rows(s.disp, sm::Image<float>(320, 240), g, {}),
                      Catch::Contains("confidence is 320x240"));
  REQUIRE_THROWS_WITH(ob::fit_ground(sm::Image<float>(), sm::Image<float>(), g, {}),
                      Catch::Contains("disparity is empty"));
  ob::Geometry bad = g;
  bad.focal_px = 0;
  REQUIRE_THROWS_WITH(ob::detect(s.disp, s.conf, bad, {}),
                      Catch::Contains("geometry focal_px = 0"));
  bad = g;
  bad.camera_height_m = -2;
  REQUIRE_THROWS_WITH(ob::detect(s.disp, s.conf, bad, {}),
                      Catch::Contains("geometry camera_height_m = -2"));
  ob::DetectOptions o;
  o.min_height_m = 0;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("min_height_m = 0"));
  o = {};
  o.max_range_m = 4;
  REQUIRE_THROWS_WITH(o.validate(),
                      Catch::Contains("max_range_m = 4 must be finite and exceed min_range_m = 5"));
  o = {};
  o.hough.step = 0;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("hough step = 0"));
  o = {};
  o.hough.max_camera_height_m = 0.5;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("hough max_camera_height_m = 0.5"));
  ob::RowOptions r;
  r.min_fraction = 0;
  REQUIRE_THROWS_WITH(r.validate(), Catch::Contains("min_fraction = 0"));
  r = {};
  r.min_pixels = 0;
  REQUIRE_THROWS_WITH(r.validate(), Catch::Contains("min_pixels = 0"));
}
