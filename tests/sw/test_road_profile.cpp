// SPDX-License-Identifier: MIT
// Roads that are not level and a vehicle that pitches: the scene's grades and curves against the
// geometry worked out by hand, the v-disparity road profile on synthetic disparity maps, the
// DSP's row-offset loop, and the loop end to end on a pitching vehicle where the fixed road table
// goes blind.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "../common/random.hpp"
#include "small_scene.hpp"
#include "sm/sw/highway.hpp"
#include "sm/sw/road_profile.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

/// The small exact scene without guard rails.
sm::highway::SceneSpec small_scene() {
  sm::highway::SceneSpec s = sm::test::small_scene();
  s.guard_rails = false;
  return s;
}

/// A level road seen with its horizon at row `horizon`: d = 0.5 (y - horizon) below it, with
/// uniform noise of +-noise px; confidence 1 where there is road.
struct Road {
  sm::Image<float> disp, conf;
  Road(int w, int h, double horizon, double noise, std::mt19937& g)
      : disp(w, h, sm::obstacle::kNoDisparity), conf(w, h, 0.0f) {
    std::uniform_real_distribution<double> n(-noise, noise);
    for (int y = 0; y < h; ++y) {
      const double d = 0.5 * (y - horizon);
      if (d <= 0.5) continue;
      for (int x = 0; x < w; ++x) {
        disp.at(x, y) = static_cast<float>(d + n(g));
        conf.at(x, y) = 1.0f;
      }
    }
  }
};

sm::obstacle::Geometry geometry(int w, int h, double focal) {
  sm::obstacle::Geometry g;
  g.focal_px = focal;
  g.cx = (w - 1) / 2.0;
  g.cy = (h - 1) / 2.0;
  return g;
}

}  // namespace

TEST_CASE("grades: the road's height and grade along it", "[road][sw]") {
  sm::highway::SceneSpec s = small_scene();
  s.grades = {{100, 3}, {200, -2}};
  s.grade_transition_m = 0;  // kinks
  CHECK(sm::highway::road_rise_m(s, 50) == 0.0);
  CHECK(sm::highway::road_rise_m(s, 150) == Approx(1.5));
  CHECK(sm::highway::road_rise_m(s, 250) == Approx(3.0 - 1.0));
  CHECK(sm::highway::road_grade_pct(s, 99.9) == 0.0);
  CHECK(sm::highway::road_grade_pct(s, 100) == 3.0);
  CHECK(sm::highway::road_grade_pct(s, 300) == -2.0);
  // Vertical curves of 40 m: the grade changes linearly from 80 to 120 m, so the rise at 120 m is
  // the integral 0.03 * 40 / 2 = 0.6 m and at 150 m 0.6 + 0.03 * 30 = 1.5 m (as with the kink).
  s.grade_transition_m = 40;
  CHECK(sm::highway::road_grade_pct(s, 100) == Approx(1.5));
  CHECK(sm::highway::road_rise_m(s, 120) == Approx(0.6));
  CHECK(sm::highway::road_rise_m(s, 150) == Approx(1.5));
  CHECK(sm::highway::road_rise_m(s, -10) == 0.0);
  s.grade_transition_m = 150;
  REQUIRE_THROWS_WITH(s.validate(), Catch::Contains("grade 1 at_m = 200 must exceed") &&
                                        Catch::Contains("by at least grade_transition_m = 150"));
  s.grade_transition_m = 0;
  s.grades = {{100, 3}, {100, 1}};
  REQUIRE_THROWS_WITH(s.validate(), Catch::Contains("grade 1 at_m = 100 must exceed"));
  s.grades = {{100, 12}};
  REQUIRE_THROWS_WITH(s.validate(), Catch::Contains("grade 0 pct = 12 is out of range"));
  s.grades.clear();
  s.curve_radius_m = 20.0;
  REQUIRE_THROWS_WITH(s.validate(), Catch::Contains("curve_radius_m = 20"));
}

TEST_CASE("a climb ahead: the road beyond the change is where the geometry puts it", "[road][sw]") {
  // The road climbs 4 % from z0 = 40 m: at depth z > z0 it is r = 0.04 (z - z0) higher, so the row
  // that sees it is y = cy + f (h - r) / z. Row 80: z solves 875 (2 - 0.04 (z - 40)) = 20.5 z.
  sm::highway::SceneSpec s = small_scene();
  s.grades = {{40, 4}};
  s.grade_transition_m = 0;
  const sm::highway::Frame f = sm::highway::render_frame(s, 0);
  const double z = 875 * (2 + 0.04 * 40) / (20.5 + 875 * 0.04);
  REQUIRE(z > 40);
  CHECK(f.views.gt16.at(80, 80) == std::lround(16 * 875.0 / z));
  // Before the change the road is level: row 110 sees z = 875 * 2 / 50.5 = 34.7 m.
  CHECK(f.views.gt16.at(80, 110) == std::lround(16 * 50.5 / 2));
  // On the climb itself the vehicle pitches up by atan(0.04) and sees a level road again.
  s.speed_mps = 25.0;  // frame 60 at z = 50 m
  const sm::highway::Frame g = sm::highway::render_frame(s, 60);
  CHECK(g.grade_pct == 4.0);
  CHECK(g.views.gt16.at(80, 110) == f.views.gt16.at(80, 110));
}

TEST_CASE("a curve: lane lines and obstacles bend by z^2 / 2R", "[road][sw]") {
  sm::highway::SceneSpec s = small_scene();
  s.obstacles = {{sm::highway::ObstacleKind::kBox, 40.0, 1.0, 1.0, 0.0}};
  s.lane_markings = false;
  const sm::highway::Frame straight = sm::highway::render_frame(s, 0);
  s.curve_radius_m = 400.0;  // the box's centre moves 40^2 / 800 = 2 m to the right
  const sm::highway::Frame bent = sm::highway::render_frame(s, 0);
  const auto& a = straight.obstacles[0];
  const auto& b = bent.obstacles[0];
  REQUIRE(a.pixels > 0);
  REQUIRE(b.pixels > 0);
  // 2 m at 40 m is 875 * 2 / 40 = 43.75 px.
  CHECK((b.x0 + b.x1) / 2.0 - (a.x0 + a.x1) / 2.0 == Approx(43.75).margin(1.5));
}

TEST_CASE(
    "render: a bent marking is painted at x = bend z^2 / 2, a plane piece only in its z range",
    "[road][render][sw]") {
  // Ground plane 2 m below the camera, plain grey 100; a 0.2 m line bent with radius 400 m. The
  // pixel that sees (x, z) = (2, 40) is (79.5 + 875 * 2 / 40, 59.5 + 875 * 2 / 40) = (123.25,
  // 103.25); the one that sees (0, 40) is (79.5, 103.25).
  sm::render::Scene sc;
  sm::render::Plane ground;
  ground.point = Eigen::Vector3d(0, 2, 0);
  ground.normal = Eigen::Vector3d(0, -1, 0);
  ground.texture.mean = 100;
  ground.texture.contrast = 0;
  sm::render::Marking m;
  m.x0 = -0.1;
  m.x1 = 0.1;
  m.grey = 220;
  m.bend = 1.0 / 400;
  ground.markings.push_back(m);
  sc.planes.push_back(ground);
  sm::render::Rig rig;
  rig.width = 160;
  rig.height = 120;
  rig.focal_px = 875;
  rig.supersample = 1;
  rig.noise_sigma = 0;
  rig.cameras = {{1, 0}};
  sm::render::Rendered r = sm::render::render(sc, rig);
  CHECK(r.images[0].at(123, 103).r == 220);
  CHECK(r.images[0].at(79, 103).r == 100);
  sc.planes[0].markings[0].bend = 0;
  r = sm::render::render(sc, rig);
  CHECK(r.images[0].at(123, 103).r == 100);
  CHECK(r.images[0].at(79, 103).r == 220);
  // The piece ends at z = 30 m: rows that see the plane farther see the sky.
  sc.planes[0].z_max = 30.0;
  r = sm::render::render(sc, rig);
  CHECK(r.gt16.at(79, 103) == 0);  // z = 40 m: gone
  CHECK(r.gt16.at(79, 118) != 0);  // z = 875 * 2 / 58.5 = 29.9 m: still there
  sc.planes[0].z_max = -1.0;
  sc.planes[0].z_min = 0.0;
  REQUIRE_THROWS_WITH(sm::render::render(sc, rig), Catch::Contains("z_min = 0"));
}

TEST_CASE("road profile: the level road's line and horizon, obstacles and noise rejected",
          "[road][sw]") {
  auto g = sm::test::rng(11);
  const int w = 160, h = 120;
  const double horizon = GENERATE(50.0, 59.5, 71.25);
  Road r(w, h, horizon, 0.2, g);
  // An obstacle: a 20 x 12 px block nearer than the road (it must not move the profile).
  for (int y = 90; y < 102; ++y) {
    for (int x = 70; x < 90; ++x) r.disp.at(x, y) = 40.0f;
  }
  const std::vector<std::int32_t> base(h, 0);
  const sm::road::Profile p = sm::road::estimate(r.disp, r.conf, base, 64, {});
  INFO("horizon " << horizon << " " << p.reason);
  REQUIRE(p.found);
  CHECK(p.slope == Approx(0.5).margin(0.01));
  CHECK(p.horizon_row == Approx(horizon).margin(0.5));
  CHECK(p.rows_measured >= 40);
  CHECK(std::abs(p.residual[95]) < 0.3);
}

TEST_CASE("road profile: no confident road, or a road below the planes, is not found",
          "[road][sw]") {
  auto g = sm::test::rng(12);
  Road r(160, 120, 59.5, 0.1, g);
  const std::vector<std::int32_t> zero(120, 0);
  SECTION("nothing confident") {
    const sm::Image<float> none(160, 120, 0.0f);
    const auto p = sm::road::estimate(r.disp, none, zero, 64, {});
    CHECK_FALSE(p.found);
    CHECK_THAT(p.reason, Catch::Contains("road profile not found: 0 rows measured"));
  }
  SECTION("every row's peak on its lowest plane") {
    std::vector<std::int32_t> base(120, 0);
    for (int y = 0; y < 120; ++y) {
      base[static_cast<std::size_t>(y)] =
          static_cast<std::int32_t>(16 * std::max(0.0, 0.5 * (y - 59.5)));
    }
    const auto p = sm::road::estimate(r.disp, r.conf, base, 64, {});
    CHECK_FALSE(p.found);
    CHECK(p.rows_clipped >= 50);
  }
  SECTION("bad sizes") {
    REQUIRE_THROWS_WITH(sm::road::estimate(r.disp, r.conf, std::vector<std::int32_t>(7, 0), 64, {}),
                        Catch::Contains("7 row offsets for 120 rows"));
    REQUIRE_THROWS_WITH(sm::road::estimate(r.disp, sm::Image<float>(10, 10, 1.0f), zero, 64, {}),
                        Catch::Contains("confidence is 10x10"));
  }
}

TEST_CASE("road tracker: a steady pitch rate is predicted one frame ahead", "[road][sw]") {
  auto g = sm::test::rng(13);
  const int w = 160, h = 120;
  sm::road::TrackerOptions opt;
  opt.planes = 32;
  opt.below_px = 6;
  sm::road::RoadTracker tr(geometry(w, h, 875), h, opt);
  CHECK(tr.state() == sm::road::TrackState::kNominal);
  // The horizon moves down 4 rows per frame (the nose comes up): after two frames the tracker
  // expects the next one 4 rows lower, and programs the road below_px planes above plane 0.
  for (int f = 0; f < 4; ++f) {
    const double horizon = 50.0 + 4 * f;
    Road r(w, h, horizon, 0.1, g);
    tr.update(r.disp, r.conf);
    REQUIRE(tr.state() == sm::road::TrackState::kTracking);
    if (f == 0) continue;
    const double next = horizon + 4;
    CHECK(tr.geometry().cy == Approx(next).margin(0.3));
    for (int y : {80, 100, 119}) {
      const double road = 0.5 * (y - next);
      CHECK(tr.offsets()[static_cast<std::size_t>(y)] / 16.0 ==
            Approx(road - opt.below_px).margin(0.25));
    }
  }
  // A frame without road: lost, the level road at the middle plane.
  const sm::Image<float> none(w, h, 0.0f);
  Road r(w, h, 59.5, 0.1, g);
  tr.update(r.disp, none);
  CHECK(tr.state() == sm::road::TrackState::kLost);
  CHECK(tr.offsets()[119] / 16.0 == Approx(0.5 * (119 - 59.5) - 16).margin(0.07));
  CHECK(tr.geometry().cy == 59.5);
}

TEST_CASE("a pitching vehicle: the fixed road table goes blind, the adaptive loop does not",
          "[road][sw]") {
  // 320 x 240 px (f = 1750 px), pitch 2 degrees at 1 Hz: the nose is 0.8 degrees up by frame 3,
  // moving the level road 1750 tan(0.8 deg) / 2 = 12 px of disparity, beyond the 8 planes kept
  // below it by the fixed table.
  sm::highway::SceneSpec s;
  s.rig.width = 320;
  s.rig.height = 240;
  s.rig.supersample = 1;
  s.pitch_amplitude_deg = 2.0;
  s.obstacles.clear();
  const sm::highway::MachineSpec fixed;
  sm::highway::MachineSpec adaptive;
  adaptive.below_px = 16;
  sm::highway::Machine m_fixed(s.rig, fixed), m_adapt(s.rig, adaptive);
  sm::road::TrackerOptions to;
  to.planes = adaptive.disparities;
  to.below_px = adaptive.below_px;
  sm::road::RoadTracker tracker(m_adapt.geometry(), s.rig.height, to);
  int blind_fixed = 0, blind_adaptive = 0;
  for (int f = 0; f < 5; ++f) {
    const sm::highway::Frame fr = sm::highway::render_frame(s, f);
    const auto pf = m_fixed.process(fr.views.images, {}, {}, "rows");
    m_adapt.program_rows(tracker.offsets());
    const sm::obstacle::Geometry geo = tracker.geometry();
    const auto pa = m_adapt.process(fr.views.images, {}, {}, "rows", &geo);
    tracker.update(pa.disparity, pa.confidence.combined);
    INFO("frame " << f << " pitch " << fr.pitch_deg << " adaptive: " << pa.detection.blind_reason
                  << " profile: " << tracker.last().reason);
    blind_fixed += pf.detection.blind();
    blind_adaptive += pa.detection.blind();
    CHECK(tracker.last().found);
  }
  CHECK(blind_fixed >= 2);
  CHECK(blind_adaptive == 0);
}

TEST_CASE("profile detector: the true height of an obstacle on a climb", "[road][obstacle][sw]") {
  // A 0.3 m box at 40 m on a road that climbs 4 % from 10 m (no vertical curve), ground-truth
  // disparities: the profile detector measures 0.3 m; the level-road formula h (1 - dp / d) of the
  // row's road disparity gives less, the road behind the box being only a little farther.
  sm::highway::SceneSpec s = small_scene();
  s.grades = {{10, 4}};
  s.grade_transition_m = 0;
  s.lane_markings = false;
  s.obstacles = {{sm::highway::ObstacleKind::kBox, 40.0, 0.3, 1.0, 0.0}};
  const sm::highway::Frame f = sm::highway::render_frame(s, 0);
  sm::Image<float> disp(160, 120, sm::obstacle::kNoDisparity);
  const sm::Image<float> conf(160, 120, 1.0f);
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) {
      if (f.views.gt16.at(x, y) != 0) disp.at(x, y) = f.views.gt16.at(x, y) / 16.0f;
    }
  }
  const sm::road::Profile p =
      sm::road::estimate(disp, conf, std::vector<std::int32_t>(120, 0), 64, {});
  REQUIRE(p.found);
  sm::obstacle::Geometry g = geometry(160, 120, 875);
  sm::obstacle::DetectOptions opt;
  opt.min_road_seen = 0;
  const sm::obstacle::Detection det =
      sm::obstacle::detect_profile(disp, conf, g, p.road_disparity(), opt);
  REQUIRE_FALSE(det.blind());
  REQUIRE(det.obstacles.size() == 1);
  CHECK(det.obstacles[0].range_m == Approx(40.0).margin(1.0));
  CHECK(det.obstacles[0].height_m == Approx(0.3).margin(0.04));
  // The box's top row against the road disparity of that row, as on a level road.
  const auto& t = f.obstacles[0];
  const double d = disp.at(80, t.y0 + 1), dp = p.road_disparity()[static_cast<std::size_t>(t.y0)];
  CHECK(2.0 * (1 - dp / d) < 0.25);  // 0.23 m measured
  // A profile that falls down the image is refused.
  std::vector<double> bad = p.road_disparity();
  bad[100] = bad[99] - 1;
  REQUIRE_THROWS_WITH(sm::obstacle::detect_profile(disp, conf, g, bad, opt),
                      Catch::Contains("row 100 =") && Catch::Contains("must not decrease"));
}

TEST_CASE("row offsets on the rectified table equal the table built for them", "[road][sw]") {
  // The hardware's row-offset memory (each camera moved along its baseline's Q4.12 step) gives
  // the min-finder output of a table whose row y has plane k at offset(y) / 16 + k px, for the
  // line and the L rig (integer baselines), and a region and plane range cut from it.
  auto g = sm::test::rng(1512);
  for (const auto shape : {sm::highway::RigShape::kLine, sm::highway::RigShape::kL}) {
    sm::highway::SceneSpec s = small_scene();
    s.rig.shape = shape;
    const sm::highway::Frame fr = sm::highway::render_frame(s, 0);
    sm::highway::MachineSpec ms;
    ms.disparities = 24;
    sm::highway::Machine m(s.rig, ms);
    std::vector<std::int32_t> off;
    std::uniform_int_distribution<int> pick(0, 16 * 30);
    for (int y = 0; y < s.rig.height; ++y) off.push_back(pick(g));
    m.program_rows(off);
    const sm::highway::Processed p = m.process(fr.views.images, {}, {}, "rows");
    const sm::highway::RoadTable t =
        sm::highway::row_offset_table(s.rig.width, s.rig.height, s.rig.baselines(), 24, off);
    const sm::PipelineConfig cfg = sm::PipelineConfig::make(m.config().params, t.table);
    const sm::Image<sm::MinFindOut> expect = sm::run_pipeline(cfg, fr.views.images);
    REQUIRE(p.mf.same_size(expect));
    CHECK(p.mf.pixels() == expect.pixels());
    CHECK(m.row_base16() == off);
    // a region and a plane range: the region's pixels of the frame matched on those planes
    sm::FrameConfig fc = m.frame();
    fc.x0 = 30, fc.y0 = 50, fc.width = 70, fc.height = 40, fc.first = 5, fc.planes = 11;
    m.program_frame(fc);
    const sm::highway::Processed q = m.process(fr.views.images, {}, {}, "rows");
    REQUIRE(q.mf.same_size(70, 40));
    REQUIRE(q.disparity.same_size(s.rig.width, s.rig.height));
    CHECK(q.disparity.at(0, 0) == sm::obstacle::kNoDisparity);
    CHECK(m.row_base16()[60] == off[60] + 16 * 5);
    std::vector<std::int32_t> off5(off);
    for (auto& v : off5) v += 16 * 5;
    const sm::highway::RoadTable t5 =
        sm::highway::row_offset_table(s.rig.width, s.rig.height, s.rig.baselines(), 11, off5);
    sm::PipelineParams p11 = m.config().params;
    p11.disparities = 11;
    const sm::Image<sm::MinFindOut> whole5 = sm::match_frame(
        p11, sm::FullTableSource(&t5.table),
        [&] {
          sm::PipelineTrace tr;
          (void)sm::run_pipeline(sm::PipelineConfig::make(p11, t5.table), fr.views.images, &tr);
          return tr.codes;
        }(),
        [&] {
          sm::FrameConfig r = sm::FrameConfig::whole(s.rig.width, s.rig.height, 11);
          r.x0 = 30, r.y0 = 50, r.width = 70, r.height = 40;
          return r;
        }());
    CHECK(q.mf.pixels() == whole5.pixels());
  }
}

namespace {

/// The ground-truth disparity of a rendered frame (kNoDisparity where the sky is seen).
sm::Image<float> true_disparity(const sm::highway::Frame& f) {
  sm::Image<float> disp(f.views.gt16.width(), f.views.gt16.height(), sm::obstacle::kNoDisparity);
  for (int y = 0; y < disp.height(); ++y) {
    for (int x = 0; x < disp.width(); ++x) {
      if (f.views.gt16.at(x, y) != 0) disp.at(x, y) = f.views.gt16.at(x, y) / 16.0f;
    }
  }
  return disp;
}

}  // namespace

TEST_CASE("road profile: a sag on vertical curves is followed up from the bottom",
          "[road][obstacle][sw]") {
  // -4 % from 40 m and +4 % from 120 m, vertical curves of 40 m: the whole road from 20 m on is
  // bent, so no one line holds many rows; the far climb lies farther than the level road at the
  // same rows (up to 16 px of disparity at row 80). The profile follows it, the road region of
  // the sight test is the rows of the profile's road between 5 and 150 m, and a 0.3 m box at 70 m
  // on the descent stands 0.3 m above it.
  sm::highway::SceneSpec s = small_scene();
  s.grades = {{40, -4}, {120, 4}};
  s.grade_transition_m = 40;
  s.lane_markings = false;
  s.obstacles = {{sm::highway::ObstacleKind::kBox, 70.0, 0.3, 1.0, 0.0}};
  const sm::highway::Frame f = sm::highway::render_frame(s, 0);
  const sm::Image<float> disp = true_disparity(f);
  const sm::Image<float> conf(160, 120, 1.0f);
  sm::road::ProfileOptions po;
  po.min_rows = 12;  // a quarter of the 480-row default: 120 rows, and the curve starts at 20 m
  const sm::road::Profile p =
      sm::road::estimate(disp, conf, std::vector<std::int32_t>(120, 0), 64, po);
  INFO(p.reason);
  REQUIRE(p.found);
  const std::vector<double> road = p.road_disparity();
  int checked = 0, far = 0;
  for (int y = 0; y < 120; ++y) {
    const double gt = f.views.gt16.at(20, y) / 16.0;  // column 20: road, no box
    if (!(gt >= 875.0 / 150)) continue;
    INFO("row " << y << " true road " << gt);
    CHECK(road[static_cast<std::size_t>(y)] == Approx(gt).margin(0.5));
    ++checked;
    far += 0.5 * (y - 59.5) - gt > 4;  // rows the sag takes far beyond the level road
  }
  CHECK(checked >= 30);
  CHECK(far >= 10);
  sm::obstacle::Geometry g = geometry(160, 120, 875);
  const sm::obstacle::RoadRegion region = sm::obstacle::profile_region(road, 160, g, 5, 150);
  CHECK(region.last_row == 119);
  // the first row: the highest whose true road is nearer than 150 m
  int first = 0;
  while (!(f.views.gt16.at(20, first) / 16.0 >= 875.0 / 150)) ++first;
  CHECK(region.first_row == Approx(first).margin(1));
  CHECK(sm::obstacle::road_region(160, 120, g, 5, 150).first_row < first - 5);
  sm::obstacle::DetectOptions opt;
  const sm::obstacle::Detection det = sm::obstacle::detect_profile(disp, conf, g, road, opt);
  INFO(det.blind_reason);
  REQUIRE_FALSE(det.blind());
  REQUIRE(det.obstacles.size() == 1);
  CHECK(det.obstacles[0].range_m == Approx(70.0).margin(2.0));
  CHECK(det.obstacles[0].height_m == Approx(0.3).margin(0.06));
}

TEST_CASE("road profile: a row nearer than the road below it is not road", "[road][sw]") {
  // Rows 70..79 are filled by something 3 px nearer than the road (a truck's back across the
  // image): the profile steps over them and joins the road above and below linearly.
  auto g = sm::test::rng(14);
  Road r(160, 120, 50.0, 0.1, g);
  for (int y = 70; y < 80; ++y) {
    for (int x = 0; x < 160; ++x) r.disp.at(x, y) = static_cast<float>(0.5 * (80 - 50) + 3);
  }
  const sm::road::Profile p =
      sm::road::estimate(r.disp, r.conf, std::vector<std::int32_t>(120, 0), 64, {});
  REQUIRE(p.found);
  const std::vector<double> road = p.road_disparity();
  for (int y : {60, 65, 72, 75, 78, 85, 110}) {
    INFO("row " << y);
    CHECK(road[static_cast<std::size_t>(y)] == Approx(0.5 * (y - 50)).margin(0.3));
  }
}
