// SPDX-License-Identifier: MIT
// Key cells of the obstacle-detection table (scripts/detection_table prints all of it): a box
// obstacle on the highway scene, 8 frames of a vehicle at 25 m/s straddling the range, the line
// and the L rig, the default machine and detector, scored strictly (sm::highway::score). The goal:
// 20 cm at 100 m found in >= 90 % of the frames with <= 0.1 false obstacles per frame, no blind
// frame and range error <= 5 %; 30 cm at 100 m (the seed's result) and 40 cm at 30 m alike; and
// the same road without any obstacle gives <= 0.1 false obstacles per frame. Each cell's figures
// are printed.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "sm/sw/highway.hpp"

namespace {

struct Cell {
  int frames = 0;
  int visible = 0;
  int detected = 0;
  int false_obstacles = 0;
  int structure = 0;
  int duplicates = 0;
  int blind = 0;
  double max_range_error = 0.0;
  double mean_range_error = 0.0;
};

Cell run_cell(sm::highway::RigShape shape, double range, double height, int frames,
              const std::string& method = "plane") {
  sm::highway::SceneSpec spec;
  spec.rig.shape = shape;
  spec.pitch_jitter_deg = 0.05;
  spec.seed = static_cast<std::uint32_t>(range * 13 + height * 100);
  const double start = range + (frames - 1) * spec.speed_mps / spec.frame_rate / 2;
  if (height > 0) spec.obstacles = {{sm::highway::ObstacleKind::kBox, start, height, 0.5, 0.0}};
  const sm::highway::Machine machine(spec.rig, sm::highway::MachineSpec{});
  Cell c;
  c.frames = frames;
  double sum = 0;
  for (int f = 0; f < frames; ++f) {
    const auto frame = sm::highway::render_frame(spec, f);
    const auto p = machine.process(frame.views.images, {}, {}, method);
    const auto s = sm::highway::score(frame, p.detection, machine.spec().window / 2 + 1);
    c.visible += s.visible;
    c.detected += s.detected;
    c.false_obstacles += s.false_obstacles;
    c.structure += s.structure;
    c.duplicates += s.duplicates;
    c.blind += s.blind;
    for (double e : s.range_error) {
      sum += std::abs(e);
      c.max_range_error = std::max(c.max_range_error, std::abs(e));
    }
  }
  c.mean_range_error = c.detected > 0 ? sum / c.detected : 0.0;
  std::printf(
      "%-4s rig %-5s %3.0f m %4.2f m: detected %d/%d, false %.2f/frame, structure %.2f/frame, "
      "duplicates %.2f/frame, blind %d/%d, range error mean %.2f %% max %.2f %%\n",
      sm::highway::to_string(shape).c_str(), method.c_str(), range, height, c.detected, c.visible,
      static_cast<double>(c.false_obstacles) / frames, static_cast<double>(c.structure) / frames,
      static_cast<double>(c.duplicates) / frames, c.blind, frames, 100 * c.mean_range_error,
      100 * c.max_range_error);
  std::fflush(stdout);
  return c;
}

void check_goal(const Cell& c) {
  REQUIRE(c.visible == c.frames);
  CHECK(c.detected >= 0.9 * c.frames);
  CHECK(c.false_obstacles <= 0.1 * c.frames);
  CHECK(c.blind == 0);
  CHECK(c.max_range_error <= 0.05);
}

}  // namespace

TEST_CASE("detection table: 20 cm at 100 m, line and L rig", "[detection][slow]") {
  for (auto shape : {sm::highway::RigShape::kLine, sm::highway::RigShape::kL}) {
    check_goal(run_cell(shape, 100, 0.2, 8));
  }
}

TEST_CASE("detection table: 30 cm at 100 m and 40 cm at 30 m, line and L rig",
          "[detection][slow]") {
  for (auto shape : {sm::highway::RigShape::kLine, sm::highway::RigShape::kL}) {
    check_goal(run_cell(shape, 100, 0.3, 8));
    check_goal(run_cell(shape, 30, 0.4, 8));
  }
}

TEST_CASE("detection table: seed 003's row accumulation on the key cell (figures)",
          "[detection][slow]") {
  // The alternative detector is printed for comparison; it must at least find the obstacle.
  for (auto shape : {sm::highway::RigShape::kLine, sm::highway::RigShape::kL}) {
    const Cell c = run_cell(shape, 100, 0.2, 8, "rows");
    CHECK(c.detected >= 0.5 * c.frames);
  }
}

TEST_CASE("detection table: no obstacle, false alarms and blind frames", "[detection][slow]") {
  // height 0: the road, lane markings and guard rails only (detect --no-obstacle).
  for (auto shape : {sm::highway::RigShape::kLine, sm::highway::RigShape::kL}) {
    const Cell c = run_cell(shape, 100, 0.0, 8);
    CHECK(c.visible == 0);
    CHECK(c.false_obstacles <= 0.1 * c.frames);
    CHECK(c.blind == 0);
  }
}
