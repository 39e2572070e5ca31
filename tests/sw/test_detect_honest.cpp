// SPDX-License-Identifier: MIT
// The detector says what it did not see and is scored strictly: blind frames (no ground plane,
// too little of the road processed) with their reason and an unknown free range, one-to-one
// scoring with roadside structure and duplicates in their own classes, the overlay's classes and
// legend, the confidence picture's colour bar, the false-alarm scene without obstacles, and every
// detect option refusing empty, NaN, infinite and out-of-range values with nothing written.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "sm/sw/highway.hpp"

namespace fs = std::filesystem;
namespace ob = sm::obstacle;
using ob::DetectionClass;

namespace {

/// The level road of Williamson's rig (f = 3500 px, B = 1 m, h = 2 m): disparity 0.5 (y - 239.5)
/// below the horizon, confidence `conf` everywhere.
struct Road {
  sm::Image<float> disp{640, 480, ob::kNoDisparity};
  sm::Image<float> conf{640, 480, 1.0f};
  explicit Road(float c = 1.0f) : conf(640, 480, c) {
    for (int y = 240; y < 480; ++y) {
      for (int x = 0; x < 640; ++x) disp.at(x, y) = static_cast<float>(0.5 * (y - 239.5));
    }
  }
};

using CliResult = sm::test::CliStreams;
using sm::test::slurp;

CliResult run_cli(const std::string& args) { return sm::test::run_cli_streams(args); }

/// Every file below dir (recursively).
std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out.push_back(e.path().filename().string());
  }
  return out;
}

sm::obstacle::Obstacle box(int x0, int y0, int x1, int y1) {
  sm::obstacle::Obstacle o;
  o.x0 = x0;
  o.y0 = y0;
  o.x1 = x1;
  o.y1 = y1;
  o.pixels = (x1 - x0 + 1) * (y1 - y0 + 1);
  o.range_m = 100;
  o.height_m = 0.2;
  return o;
}

sm::highway::TrueObstacle truth(std::uint16_t id, int x0, int x1) {
  sm::highway::TrueObstacle t;
  t.id = id;
  t.spec.height_m = 0.2;
  t.range_m = 100;
  t.pixels = 10;
  t.x0 = x0;
  t.x1 = x1;
  t.y0 = 30;
  t.y1 = 31;
  return t;
}

}  // namespace

TEST_CASE("a frame whose ground plane is not found is blind, its free range unknown",
          "[detect][sw]") {
  const ob::Geometry g;
  const Road dark(0.0f);  // nothing confident
  const ob::Detection det = ob::detect(dark.disp, dark.conf, g, {});
  CHECK(det.blind());
  CHECK(det.status() == "blind");
  CHECK_THAT(det.blind_reason, Catch::Contains("ground plane not found: 0 confident samples"));
  CHECK(det.road_seen == 0.0);
  REQUIRE(det.free_range_m.size() == 640);
  for (const auto& r : det.free_range_m) CHECK_FALSE(r.has_value());  // never the maximum range
  const auto j = ob::to_json(det);
  CHECK(j["status"] == "blind");
  CHECK_THAT(j["blind_reason"].get<std::string>(), Catch::Contains("ground plane not found"));
  CHECK(j["free_range_m"][100].is_null());
  // The row detector: no row has a dominant disparity.
  const ob::Detection rows = ob::detect_rows(dark.disp, dark.conf, g, {});
  CHECK(rows.status() == "blind");
  CHECK_THAT(rows.blind_reason, Catch::Contains("no row has a dominant"));
  // A confident road is seen whole: ok, with a status and no reason in the JSON.
  const Road road;
  const ob::Detection ok = ob::detect(road.disp, road.conf, g, {});
  CHECK(ok.status() == "ok");
  CHECK(ob::to_json(ok)["status"] == "ok");
  CHECK(ob::to_json(ok)["blind_reason"].is_null());
}

TEST_CASE("a frame that processes too little of the road is blind even with a ground plane",
          "[detect][sw]") {
  const ob::Geometry g;
  // The road region between 5 and 150 m: rows ceil(239.5 + 7000 / 150) = 287 .. 479 (193 rows).
  Road road;
  for (int y = 287; y < 400; ++y) {  // rows 400..479 confident: 80 of 193 = 41.5 %
    for (int x = 0; x < 640; ++x) road.conf.at(x, y) = 0.0f;
  }
  const ob::Detection det = ob::detect(road.disp, road.conf, g, {});
  CHECK(det.plane.found);
  CHECK(det.road.first_row == 287);
  CHECK(det.road.last_row == 479);
  CHECK(det.road_seen == Approx(80.0 / 193));
  CHECK(det.blind());
  CHECK_THAT(det.blind_reason, Catch::Contains("road seen = 41.5 % of rows 287..479"));
  for (const auto& r : det.free_range_m) CHECK_FALSE(r.has_value());
  CHECK(std::count(det.free_space.data(), det.free_space.data() + det.free_space.size(), 1) == 0);
  // With the threshold below the share seen, the same frame is ok, free up to the farthest
  // confident road pixel of each column (row 400: 3500 / (0.5 * 160.5) = 43.6 m).
  ob::DetectOptions lenient;
  lenient.min_road_seen = 0.4;
  const ob::Detection ok = ob::detect(road.disp, road.conf, g, lenient);
  CHECK_FALSE(ok.blind());
  REQUIRE(ok.free_range_m[100].has_value());
  CHECK(*ok.free_range_m[100] == Approx(3500 / (0.5 * 160.5)));
  ob::DetectOptions bad;
  bad.min_road_seen = 1.5;
  REQUIRE_THROWS_WITH(bad.validate(), Catch::Contains("min_road_seen = 1.5 is out of range"));
}

TEST_CASE("scoring is strict: one detection per obstacle, duplicates and structure apart",
          "[detect][sw]") {
  sm::highway::Frame f;
  f.views.ids = sm::Image<std::uint16_t>(100, 50, 0);
  for (int x = 0; x < 10; ++x) f.views.ids.at(x, 20) = sm::highway::kRailId;
  f.obstacles = {truth(1, 40, 45), truth(2, 50, 55)};
  sm::obstacle::Detection det;
  det.obstacles = {box(38, 29, 57, 32)};  // one detection covering both obstacles
  auto s = sm::highway::score(f, det, 1);
  CHECK(s.visible == 2);
  CHECK(s.detected == 1);  // one hit, not two
  CHECK(s.duplicates == 0);
  REQUIRE(s.classes.size() == 1);
  CHECK(s.classes[0] == DetectionClass::kObstacle);
  CHECK(s.range_error.size() == 1);

  // Two detections of obstacle 1, one of obstacle 2 inside the first's box: the matching hits
  // both obstacles, the third detection is a duplicate; a rail detection is structure.
  det.obstacles = {box(38, 29, 57, 32), box(50, 30, 55, 31), box(41, 30, 44, 31), box(2, 18, 6, 22),
                   box(80, 40, 85, 45)};
  s = sm::highway::score(f, det, 1);
  CHECK(s.detected == 2);
  CHECK(s.duplicates == 1);
  CHECK(s.structure == 1);
  CHECK(s.false_obstacles == 1);
  REQUIRE(s.classes.size() == 5);
  CHECK(s.classes[3] == DetectionClass::kStructure);
  CHECK(s.classes[4] == DetectionClass::kFalse);
  CHECK(std::count(s.classes.begin(), s.classes.end(), DetectionClass::kDuplicate) == 1);
  CHECK(s.truth_id[3] == 0);
  CHECK(s.truth_id[4] == 0);
}

TEST_CASE("the overlay draws each class in its colour with a legend, and says BLIND",
          "[detect][sw]") {
  const ob::Geometry g;
  Road road;
  for (int y = 359; y <= 373; ++y) {  // a 0.3 m box at 50 m (tests/sw/test_obstacle.cpp)
    for (int x = 355; x <= 424; ++x) road.disp.at(x, y) = 70.0f;
  }
  const ob::Detection det = ob::detect(road.disp, road.conf, g, {});
  REQUIRE(det.obstacles.size() == 1);
  const sm::GreyImage base(640, 480, 100);
  const cv::Mat plain = ob::overlay(base, det);
  CHECK(plain.at<cv::Vec3b>(365, 390) == cv::Vec3b(0, 0, 255));  // obstacle red
  const cv::Mat rail = ob::overlay(base, det, {DetectionClass::kStructure});
  CHECK(rail.at<cv::Vec3b>(365, 390) == cv::Vec3b(0, 230, 255));  // structure yellow, not red
  const cv::Mat fals = ob::overlay(base, det, {DetectionClass::kFalse});
  CHECK(fals.at<cv::Vec3b>(365, 390) == cv::Vec3b(255, 0, 255));
  // The legend: a swatch of each class in the top-left panel (structure's second row).
  CHECK(rail.at<cv::Vec3b>(4 + 13 + 4, 8) == cv::Vec3b(0, 230, 255));
  CHECK(plain.at<cv::Vec3b>(4 + 4, 8) == cv::Vec3b(0, 0, 255));
  REQUIRE_THROWS_WITH(ob::overlay(base, det, {DetectionClass::kFalse, DetectionClass::kFalse}),
                      Catch::Contains("classes = 2 but the detection has 1 obstacles"));
  // A blind frame is written across the picture in red.
  const Road dark(0.0f);
  const ob::Detection blind = ob::detect(dark.disp, dark.conf, g, {});
  const cv::Mat b = ob::overlay(base, blind);
  int red = 0;
  for (int y = 200; y < 260; ++y) {
    for (int x = 250; x < 400; ++x) red += b.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 255);
  }
  CHECK(red > 100);
}

TEST_CASE("the confidence picture carries a colour bar of its colour map", "[detect][sw]") {
  sm::Image<float> conf(320, 200, 0.0f);
  for (int x = 0; x < 320; ++x) {
    for (int y = 0; y < 200; ++y) conf.at(x, y) = static_cast<float>(x) / 319;
  }
  const cv::Mat img = ob::confidence_image(conf);
  REQUIRE(img.cols == 320);
  REQUIRE(img.rows > 200 + 20);  // the bar with its ticks and label below the picture
  cv::Mat grey(1, 256, CV_8U), lut;
  for (int i = 0; i < 256; ++i) grey.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
  cv::applyColorMap(grey, lut, cv::COLORMAP_INFERNO);
  CHECK(img.at<cv::Vec3b>(100, 319) == lut.at<cv::Vec3b>(0, 255));
  // Below the picture: the bar's dark end lies left of its bright end.
  const auto find = [&](const cv::Vec3b& c) {
    for (int y = 200; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        if (cv::norm(cv::Vec3i(img.at<cv::Vec3b>(y, x)) - cv::Vec3i(c)) < 12) return x;
      }
    }
    return -1;
  };
  const int dark = find(lut.at<cv::Vec3b>(0, 40)), bright = find(lut.at<cv::Vec3b>(0, 220));
  CHECK(dark >= 0);
  CHECK(bright > dark);
}

TEST_CASE("detect --no-obstacle: a false-alarm run, every frame with a status",
          "[detect][cli][sw]") {
  const fs::path dir =
      fs::temp_directory_path() / ("sm_detect_empty_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CliResult r =
      run_cli("detect --scene highway --no-obstacle --supersample 1 -o " + dir.string());
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("no obstacle in the scene"));
  CHECK_THAT(r.out, Catch::Contains("TABLEROW line - - 1 0 0"));
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "detect_obstacles.json"));
  CHECK(j["input"]["obstacles"] == 0);
  CHECK(j["summary"]["visible"] == 0);
  CHECK(j["summary"]["detection_rate"].is_null());
  CHECK(j["summary"]["false_per_frame"].is_number());
  CHECK(j["summary"]["blind_frames"] == 0);
  for (const auto& f : j["frames"]) {
    CHECK(f["status"] == "ok");
    CHECK(f["truth"].empty());
    for (const auto& o : f["obstacles"]) CHECK(o["class"] != "obstacle");
  }
  for (const auto& name : files_in(dir)) CHECK(name.find(".part") == std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("detect: a blind frame warns, says why, and never counts as a clear road",
          "[detect][cli][sw]") {
  const fs::path dir =
      fs::temp_directory_path() / ("sm_detect_blind_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  // Combined confidence is below 1 everywhere: nothing is processed.
  const CliResult r =
      run_cli("detect --scene highway --min-confidence 1 --supersample 1 -o " + dir.string());
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("warning: frame 0 is blind (ground plane not found"));
  CHECK_THAT(r.out, Catch::Contains("frame 0: blind"));
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "detect_obstacles.json"));
  const auto& f = j["frames"][0];
  CHECK(f["status"] == "blind");
  CHECK_THAT(f["blind_reason"].get<std::string>(), Catch::Contains("ground plane not found"));
  for (const auto& v : f["free_range_m"]) CHECK(v.is_null());
  CHECK(j["summary"]["blind_frames"] == 1);
  CHECK(j["summary"]["clear_frames"] == 0);
  CHECK(j["summary"]["visible"] == 1);  // the obstacle counts as missed
  CHECK(j["summary"]["detection_rate"] == 0.0);
  fs::remove_all(dir);
}

TEST_CASE("detect: every option refuses empty, NaN, infinite and out-of-range values",
          "[detect][cli][sw]") {
  const fs::path dir = sm::test::fresh_dir("sm_detect_opts_");
  const std::string out = (dir / "out").string();
  struct Opt {
    const char* name;
    const char* beyond;  // a value just outside the documented range
  };
  const Opt numeric[] = {{"--focal-px", "0"},
                         {"--cx", "-1"},
                         {"--cy", "-1"},
                         {"--downscale", "9"},
                         {"--min-disparity", "-1"},
                         {"--baseline-m", "0"},
                         {"--camera-height", "0.1"},
                         {"--range", "4"},
                         {"--height", "6"},
                         {"--obstacle-width", "0"},
                         {"--lateral", "51"},
                         {"--frames", "0"},
                         {"--speed", "101"},
                         {"--pitch-jitter", "3"},
                         {"--noise", "-1"},
                         {"--supersample", "9"},
                         {"--seed", "-1"},
                         {"--disparities", "257"},
                         {"--below", "256"},
                         {"--window", "15"},
                         {"--min-height", "0"},
                         {"--min-confidence", "2"},
                         {"--min-range", "0"},
                         {"--max-range", "2000"},
                         {"--min-pixels", "0"},
                         {"--max-lateral", "0"},
                         {"--row-fraction", "0"},
                         {"--min-road-seen", "1.5"}};
  std::vector<std::pair<std::string, std::string>> cases;  // args, expected message
  for (const Opt& o : numeric) {
    for (const std::string v : {"''", "nan", "inf", "-inf", o.beyond}) {
      const std::string shown = v == "''" ? "''" : v;
      cases.emplace_back(std::string(o.name) + " " + v, std::string(o.name) + " = " + shown);
    }
  }
  for (const char* w :
       {"--scene", "--rig", "--kind", "--table", "--method", "--out", "--prefix", "--obstacle"}) {
    cases.emplace_back(std::string(w) + " ''", w);
  }
  // Two contradictory combinations, and more that make no sense.
  cases.emplace_back("--below 60 -d 48", "--below = 60 must be less than --disparities = 48");
  cases.emplace_back("--no-obstacle --obstacle box,50,0.2,0.5,0", "--obstacle = ");
  cases.emplace_back("--table rectified --below 3", "--below = '3' needs --table road");
  cases.emplace_back("--min-range 200", "--max-range = 150 must exceed --min-range = 200");
  cases.emplace_back("--focal-px 1000", "--focal-px = '1000' needs camera images");
  cases.emplace_back("--obstacle box,nan,0.2,0.5,0", "--obstacle #1");
  for (const auto& [args, message] : cases) {
    const std::string scene = args.rfind("--scene", 0) == 0 ? "" : "--scene highway ";
    const std::string o_opt = args.rfind("--out", 0) == 0 ? "" : " -o " + out;
    const CliResult r = run_cli("detect " + scene + args + o_opt);
    INFO(args << ": " << r.err);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Catch::StartsWith("error: ") && Catch::Contains(message));
    CHECK_FALSE(fs::exists(out));
  }
  fs::remove_all(dir);
}
