// SPDX-License-Identifier: MIT
// Highway scenes: Williamson's rig, ground truth worked out from the camera geometry by hand, the
// road-plane table by hand, scoring, the detect command, and the key detection cell (20 cm at
// 100 m) end to end with both rigs.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "small_scene.hpp"
#include "sm/sw/highway.hpp"

namespace fs = std::filesystem;
using sm::highway::ObstacleKind;
using sm::highway::ObstacleSpec;
using sm::highway::RigShape;

using sm::test::CliResult;
using sm::test::run_cli;

namespace {

using sm::test::small_scene;

}  // namespace

TEST_CASE("Williamson's rig: 35 mm on a 1/2-inch CCD at 640 px is f = 3500 px", "[highway][sw]") {
  sm::highway::RigSpec rig;
  CHECK(rig.focal_px() == Approx(3500.0));
  CHECK(rig.cx() == 319.5);
  CHECK(rig.cy() == 239.5);
  const auto line = rig.baselines();
  REQUIRE(line.size() == 2);
  CHECK((line[0].bx == 0.5 && line[0].by == 0 && line[1].bx == 1 && line[1].by == 0));
  rig.shape = RigShape::kL;
  const auto el = rig.baselines();
  CHECK((el[0].bx == 1 && el[0].by == 0 && el[1].bx == 0 && el[1].by == 0.5));
  CHECK(sm::highway::parse_rig_shape("L") == RigShape::kL);
  CHECK(sm::highway::parse_rig_shape("line") == RigShape::kLine);
  REQUIRE_THROWS_WITH(sm::highway::parse_rig_shape("triangle"),
                      Catch::Contains("rig = 'triangle'"));
}

TEST_CASE("an impossible rig or scene is rejected naming the field", "[highway][sw]") {
  struct Case {
    const char* name;
    void (*edit)(sm::highway::SceneSpec&);
    const char* message;
  };
  const Case cases[] = {
      {"camera on the road", [](sm::highway::SceneSpec& s) { s.rig.camera_height_m = 0; },
       "rig camera_height_m = 0"},
      {"no lens", [](sm::highway::SceneSpec& s) { s.rig.focal_mm = 0; }, "rig focal_mm = 0"},
      {"tiny image", [](sm::highway::SceneSpec& s) { s.rig.width = 5; }, "rig width = 5"},
      {"negative baseline", [](sm::highway::SceneSpec& s) { s.rig.baseline_m = -1; },
       "rig baseline_m = -1"},
      {"obstacle behind",
       [](sm::highway::SceneSpec& s) {
         s.obstacles = {{ObstacleKind::kBox, -3, 0.2, 0.5, 0}};
       },
       "obstacle 0 range_m = -3"},
      {"flat obstacle",
       [](sm::highway::SceneSpec& s) {
         s.obstacles = {{ObstacleKind::kBox, 50, 0, 0.5, 0}};
       },
       "obstacle 0 height_m = 0"},
      {"huge pitch", [](sm::highway::SceneSpec& s) { s.pitch_jitter_deg = 5; },
       "pitch_jitter_deg = 5"},
  };
  for (const Case& c : cases) {
    sm::highway::SceneSpec s = small_scene();
    c.edit(s);
    INFO(c.name);
    REQUIRE_THROWS_AS(s.validate(), std::invalid_argument);
    REQUIRE_THROWS_WITH(s.validate(), Catch::Contains(c.message));
  }
  // The vehicle would drive through the obstacle: 30 frames at 25 m/s and 30 frames/s is 24.2 m.
  sm::highway::SceneSpec s = small_scene();
  s.obstacles = {{ObstacleKind::kBox, 20, 0.2, 0.5, 0}};
  CHECK_NOTHROW(s.validate(1));
  REQUIRE_THROWS_WITH(s.validate(30), Catch::Contains("comes within"));
  REQUIRE_THROWS_WITH(sm::highway::render_frame(s, 29), Catch::Contains("obstacle 0 range_m = 20"));
}

TEST_CASE("highway ground truth follows the camera geometry", "[highway][sw]") {
  sm::highway::SceneSpec s = small_scene();
  s.obstacles = {{ObstacleKind::kBox, 30.0, 0.5, 1.0, 0.0}};
  const sm::highway::Frame f = sm::highway::render_frame(s, 0);
  const auto& gt = f.views.gt16;
  const auto& ids = f.views.ids;
  REQUIRE(gt.same_size(160, 120));
  // Road at row y: Z = f h / (y - cy), so d = f B / Z = B (y - cy) / h = (119 - 59.5) / 2 px.
  CHECK(gt.at(40, 119) == std::lround(16 * 59.5 / 2));
  CHECK(gt.at(40, 90) == std::lround(16 * 30.5 / 2));
  CHECK(ids.at(40, 119) == 0);
  // Sky above the horizon: unknown.
  CHECK(gt.at(40, 30) == 0);
  // The box front at 30 m: d = 875 / 30 px. Its pixels: |x - 79.5| <= 875 * 0.5 / 30 = 14.6 and
  // rows 59.5 + 875 * 1.5 / 30 = 103.25 .. 59.5 + 875 * 2 / 30 = 117.8; row 103 sees the top face
  // (at z = 875 * 1.5 / 43.5 = 30.17 m, inside the 0.5 m deep box).
  CHECK(gt.at(79, 110) == std::lround(16 * 875.0 / 30));
  CHECK(ids.at(79, 110) == 1);
  REQUIRE(f.obstacles.size() == 1);
  const auto& t = f.obstacles[0];
  CHECK(t.x0 == 65);
  CHECK(t.x1 == 94);
  CHECK(t.y0 == 103);
  CHECK(t.y1 == 117);
  // 15 rows of 30; row 103 meets the top face's side edges exactly at |x - 79.5| = 14.5.
  CHECK(t.pixels >= 28 + 14 * 30);
  CHECK(t.pixels <= 15 * 30);
  CHECK(t.range_m == 30.0);
}

TEST_CASE("lane markings, guard rails and cones appear where the geometry puts them",
          "[highway][sw]") {
  sm::highway::SceneSpec s = small_scene();
  s.obstacles = {{ObstacleKind::kCone, 40.0, 0.6, 0.4, -1.0}};
  const sm::highway::Frame f = sm::highway::render_frame(s, 0);
  const auto grey = [&](int x, int y) { return f.views.images[0].at(x, y).g; };
  // Dashed line at x = +1.8 m, 3 m of paint every 12 m from z = -100: z = 33.3 m (row 112) is
  // paint (32..35), z = 43.2 m (row 100) is a gap (35..44).
  CHECK(grey(127, 112) > 180);  // X = 47.5 * 33.33 / 875 = 1.81 m
  CHECK(grey(116, 100) < 180);  // X = 36.5 * 43.21 / 875 = 1.80 m
  // Guard rail: W-beam 0.5..0.8 m high, inner face at x = -(1.5 * 3.6 + 1) = -6.4 m. Column 20
  // meets that face at z = 6.4 * 875 / 59.5 = 94.1 m, where the beam spans rows
  // 59.5 + 875 * 1.2 / 94.1 = 70.7 .. 59.5 + 875 * 1.5 / 94.1 = 73.4.
  CHECK(f.views.ids.at(20, 72) == sm::highway::kRailId);
  CHECK(f.views.ids.at(20, 68) == 0);  // above the beam: the ray goes on to the far road
  // The cone: base 0.4 m wide at 40 m, 0.6 m tall -> 13 px tall, centred 1 m left (22 px).
  const auto& t = f.obstacles[0];
  CHECK(t.pixels > 30);
  CHECK(t.y1 - t.y0 + 1 == Approx(875 * 0.6 / 40).margin(1.5));
  CHECK((t.x0 + t.x1) / 2.0 == Approx(79.5 - 875 * 1.0 / 40.2).margin(1.0));
}

TEST_CASE("frames of a moving vehicle bring the obstacle nearer", "[highway][sw]") {
  sm::highway::SceneSpec s = small_scene();
  s.speed_mps = 30.0;  // 1 m per frame at 30 frames/s
  s.obstacles = {{ObstacleKind::kBox, 30.0, 0.5, 1.0, 0.0}};
  const sm::highway::Frame f = sm::highway::render_frame(s, 3);
  CHECK(f.travelled_m == Approx(3.0));
  CHECK(f.obstacles[0].range_m == Approx(27.0));
  // Bottom row of the box front: 59.5 + 875 * 2 / 27 = 124.3: below the image, so row 119.
  CHECK(f.obstacles[0].y1 == 119);
  CHECK(f.views.gt16.at(79, 110) == std::lround(16 * 875.0 / 27));
  // The road texture is fixed to the world: it moves between frames.
  const sm::highway::Frame f0 = sm::highway::render_frame(s, 0);
  int changed = 0;
  for (int x = 0; x < 60; ++x)
    changed += f.views.images[0].at(x, 115).g != f0.views.images[0].at(x, 115).g;
  CHECK(changed > 30);
}

TEST_CASE("a pitched rig sees the road as the plane the geometry predicts", "[highway][sw]") {
  // The rig turned about x by theta sees the road plane with normal (0, cos theta, +-sin theta):
  // in disparity space b = B cos(theta) / h and |c| = f B |sin(theta)| / h (sm::obstacle).
  sm::highway::SceneSpec s = small_scene();
  s.pitch_jitter_deg = 1.0;
  s.guard_rails = false;
  const sm::highway::Frame f = sm::highway::render_frame(s, 2);
  const double theta = f.pitch_deg * 3.14159265358979323846 / 180;
  REQUIRE(std::abs(f.pitch_deg) > 0.2);
  sm::Image<float> disp(160, 120, sm::obstacle::kNoDisparity);
  const sm::Image<float> conf(160, 120, 1.0f);
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) {
      if (f.views.gt16.at(x, y) != 0) disp.at(x, y) = f.views.gt16.at(x, y) / 16.0f;
    }
  }
  sm::obstacle::Geometry g;
  g.focal_px = 875;
  g.cx = 79.5;
  g.cy = 59.5;
  sm::obstacle::HoughOptions h;
  h.step = 1;
  const auto plane = sm::obstacle::fit_ground(disp, conf, g, h);
  REQUIRE(plane.found);
  CHECK(plane.a == Approx(0.0).margin(1e-3));
  CHECK(plane.b == Approx(std::cos(theta) / 2).margin(1e-3));
  CHECK(std::abs(plane.c) == Approx(875 * std::abs(std::sin(theta)) / 2).margin(0.05));
  CHECK(plane.camera_height_m == Approx(2.0).margin(0.01));
}

TEST_CASE("road-plane table entries worked out by hand", "[highway][sw]") {
  sm::highway::RigSpec rig;  // 640 x 480, B = 1 m, h = 2 m, line: (0.5, 0), (1, 0)
  const auto t = sm::highway::road_plane_table(rig, 4, 8);
  REQUIRE(t.row_base16.size() == 480);
  // Row 479: road at (479 - 239.5) / 2 = 119.75 px; 8 below: 111.75 px = 1788 / 16.
  CHECK(t.row_base16[479] == 1788);
  CHECK(t.row_base16[300] == std::lround(16 * ((300 - 239.5) / 2 - 8)));  // 22.25 px
  CHECK(t.row_base16[100] == 0);  // above the horizon: from 0
  // Camera 2 (bx = 1) at plane 2 of row 479: X = 16 x - (1788 + 32).
  CHECK(t.table.at(2, 2, 300, 479).x16 == 16 * 300 - 1820);
  CHECK(t.table.at(2, 2, 300, 479).y16 == 16 * 479);
  CHECK(t.table.at(1, 2, 300, 479).x16 == 16 * 300 - 910);  // bx = 0.5
  rig.shape = RigShape::kL;                                 // (1, 0), (0, 0.5)
  const auto l = sm::highway::road_plane_table(rig, 4, 8);
  CHECK(l.table.at(2, 1, 300, 479).x16 == 16 * 300);
  CHECK(l.table.at(2, 1, 300, 479).y16 == 16 * 479 - (1788 + 16) / 2);
  REQUIRE_THROWS_WITH(sm::highway::road_plane_table(rig, 0, 8), Catch::Contains("disparities = 0"));
}

TEST_CASE("scoring: hits, guard rails and false obstacles", "[highway][sw]") {
  sm::highway::Frame f;
  f.views.ids = sm::Image<std::uint16_t>(100, 50, 0);
  for (int x = 0; x < 10; ++x) f.views.ids.at(x, 20) = sm::highway::kRailId;
  sm::highway::TrueObstacle t;
  t.id = 1;
  t.spec.height_m = 0.2;
  t.range_m = 100;
  t.pixels = 12;
  t.x0 = 40;
  t.x1 = 45;
  t.y0 = 30;
  t.y1 = 31;
  f.obstacles = {t};
  sm::obstacle::Detection det;
  auto ob = [](int x0, int y0, int x1, int y1, double range, double height) {
    sm::obstacle::Obstacle o;
    o.x0 = x0;
    o.y0 = y0;
    o.x1 = x1;
    o.y1 = y1;
    o.pixels = (x1 - x0 + 1) * (y1 - y0 + 1);
    o.range_m = range;
    o.height_m = height;
    return o;
  };
  det.obstacles = {ob(44, 26, 50, 29, 102, 0.25),  // meets the obstacle's box grown by 1
                   ob(2, 18, 6, 22, 60, 0.7),      // contains rail pixels
                   ob(80, 40, 85, 45, 70, 0.3),    // nothing there
                   ob(10, 21, 14, 24, 65, 0.4)};   // beside the rail: within 1 px grown
  const auto s = sm::highway::score(f, det, 1);
  CHECK(s.visible == 1);
  CHECK(s.detected == 1);
  CHECK(s.structure == 2);
  CHECK(s.false_obstacles == 1);
  REQUIRE(s.range_error.size() == 1);
  CHECK(s.range_error[0] == Approx(0.02));
  CHECK(s.height_error[0] == Approx(0.05));
  const auto strict = sm::highway::score(f, det, 0);  // not grown: the first box misses
  CHECK(strict.detected == 0);
  CHECK(strict.false_obstacles == 3);  // the first box and the one beside the rail
  CHECK(strict.structure == 1);
}

TEST_CASE("20 cm at 100 m is found in every frame by both rigs, no false obstacles",
          "[highway][detect][sw]") {
  // The key cell of the detection table (tests/slow has more frames and cells).
  for (RigShape shape : {RigShape::kLine, RigShape::kL}) {
    sm::highway::SceneSpec s;
    s.rig.shape = shape;
    s.obstacles = {{ObstacleKind::kBox, 100.0, 0.2, 0.5, 0.0}};
    s.pitch_jitter_deg = 0.05;
    const sm::highway::Machine m(s.rig, sm::highway::MachineSpec{});
    for (int frame = 0; frame < 2; ++frame) {
      const auto f = sm::highway::render_frame(s, frame);
      const auto p = m.process(f.views.images, {}, {}, "plane");
      const auto sc = sm::highway::score(f, p.detection, m.spec().window / 2 + 1);
      INFO(sm::highway::to_string(shape)
           << " rig, frame " << frame << ": plane h " << p.detection.plane.camera_height_m << ", "
           << p.detection.obstacles.size() << " detections");
      CHECK(p.detection.plane.found);
      CHECK(p.detection.plane.camera_height_m == Approx(2.0).margin(0.05));
      CHECK(sc.detected == 1);
      CHECK(sc.false_obstacles == 0);
      if (!sc.range_error.empty()) CHECK(std::abs(sc.range_error[0]) <= 0.05);
    }
  }
}

TEST_CASE("detect on the highway scene writes its pictures and a JSON list of obstacles",
          "[highway][cli][sw]") {
  const fs::path dir = fs::temp_directory_path() / ("sm_detect_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CliResult r = run_cli(
      "detect --scene highway --range 60 --height 0.3 --kind cone "
      "--obstacle-width 0.3 --supersample 1 -o " +
      dir.string());
  INFO(r.output);
  REQUIRE(r.code == 0);
  for (const char* f :
       {"detect_obstacles.png", "detect_confidence.png", "detect_disparity_color.png",
        "detect_free_space.png", "detect_obstacles.json"}) {
    CHECK(fs::exists(dir / f));
  }
  std::ifstream is(dir / "detect_obstacles.json");
  const nlohmann::json j = nlohmann::json::parse(is);
  REQUIRE(j["frames"].size() == 1);
  const auto& fr = j["frames"][0];
  CHECK(fr["ground_plane"]["found"] == true);
  CHECK(fr["truth"][0]["range_m"] == 60.0);
  bool near_truth = false;
  for (const auto& o : fr["obstacles"]) {
    near_truth = near_truth || std::abs(o["range_m"].get<double>() - 60.0) < 3.0;
  }
  CHECK(near_truth);
  CHECK(j["summary"]["detection_rate"] == 1.0);
  fs::remove_all(dir);
}

TEST_CASE("detect: bad input exits with 2, names the field and writes nothing",
          "[highway][cli][sw]") {
  const fs::path dir = sm::test::fresh_dir("sm_detect_bad_");
  const std::string out = (dir / "out").string();
  const std::string base = (dir / "a.png").string();
  {  // two images of different sizes
    std::ofstream(dir / "x.txt") << "not an image";
  }
  const std::vector<sm::test::Refusal> cases{
      {"no input", "detect", "no input"},
      {"unknown scene", "detect --scene city", "--scene = 'city'"},
      {"unknown rig", "detect --scene highway --rig triangle", "rig = 'triangle'"},
      {"impossible rig", "detect --scene highway --camera-height 0",
       "--camera-height = 0 is out of range [0.2, 20]"},
      {"obstacle too near for the frames", "detect --scene highway --range 10 --frames 30",
       "comes within"},
      {"window 14", "detect --scene highway -w 14", "window = 14"},
      {"unknown table", "detect --scene highway --table skewed", "table = 'skewed'"},
      {"unknown method", "detect --scene highway --method magic", "--method = 'magic'"},
      {"bad height threshold", "detect --scene highway --min-height 0",
       "--min-height = 0 is out of range [0.01, 3.9]"},
      {"malformed obstacle", "detect --scene highway --obstacle box,100", "--obstacle #1"},
      {"unreadable image", "detect " + (dir / "x.txt").string() + " " + base + " -b 1,0",
       "cannot read image"},
      {"missing baseline", "detect " + base + " " + base + " " + base + " -b 1,0",
       "--baseline: expected 2"},
      {"impossible camera", "detect --scene highway --baseline-m 0",
       "--baseline-m = 0 is out of range [0.01, 10]"},
      // roads that are not level, and the adaptive loop
      {"grade without its place", "detect --scene highway --grade 2", "--grade is given 1 times"},
      {"grades out of order",
       "detect --scene highway --grade 2 --grade-at 100 --grade -2 --grade-at 50",
       "--grade-at #2 = 50 must exceed --grade-at #1 = 100"},
      {"vertical curves that overlap",
       "detect --scene highway --grade 2 --grade-at 100 --grade -2 --grade-at 150",
       "by at least --grade-transition = 100 m"},
      {"a tight curve", "detect --scene highway --curve-radius 20", "--curve-radius = 20"},
      {"a steep grade", "detect --scene highway --grade 11 --grade-at 10",
       "--grade = 11 is out of range [-10, 10]"},
      {"adaptive with a table", "detect --scene highway --adaptive --table rectified",
       "--table = 'rectified' contradicts --adaptive"},
      {"grades on images", "detect a.png b.png -b 1,0 --grade 1 --grade-at 5",
       "--grade = '1' needs --scene highway"},
      {"pitch amplitude", "detect --scene highway --pitch-amplitude 6", "--pitch-amplitude = 6"},
  };
  sm::test::check_refused(cases, out);
  fs::remove_all(dir);
}
