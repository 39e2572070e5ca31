// SPDX-License-Identifier: MIT
// Benchmark (not a test): the DSP-side post-processing of one 640x480 highway frame on one core:
// sub-pixel interpolation, confidence (texture measure + combined measure), obstacle detection
// (Hough ground plane, heights, components, free space), each stage and the chain, best of N
// runs, as frames/s against the 30 frames/s target; beside the golden pipeline that produced the
// input (the machine's part), for the ratio. Each figure is the best of N in wall time and in the
// thread's CPU time (on a shared machine the CPU time is what one core spends; both are printed).
// Usage: bench_post [repeats] [line|L]   (default 20 line)
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core/utility.hpp>
#include <string>
#include <utility>

#include "sm/sw/confidence.hpp"
#include "sm/sw/highway.hpp"
#include "sm/sw/obstacle.hpp"

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  const std::string shape = argc > 2 ? argv[2] : "line";
  cv::setNumThreads(1);
  using Clock = std::chrono::steady_clock;
  auto cpu_ms = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
  };
  // {best wall ms, best thread-CPU ms}
  auto best_of = [&](int n, auto&& fn) {
    double wall = 1e30, cpu = 1e30;
    for (int i = 0; i < n; ++i) {
      const auto t0 = Clock::now();
      const double c0 = cpu_ms();
      fn();
      cpu = std::min(cpu, cpu_ms() - c0);
      wall = std::min(wall, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    return std::make_pair(wall, cpu);
  };

  sm::highway::SceneSpec spec;
  spec.rig.shape = sm::highway::parse_rig_shape(shape);
  spec.obstacles.push_back({sm::highway::ObstacleKind::kBox, 100.0, 0.2, 0.5, 0.0});
  spec.obstacles.push_back({sm::highway::ObstacleKind::kCone, 50.0, 0.3, 0.3, -1.8});
  const sm::highway::Frame frame = sm::highway::render_frame(spec, 0);
  const sm::highway::Machine machine(spec.rig, sm::highway::MachineSpec{});
  const sm::obstacle::DetectOptions dopt;
  const sm::obstacle::RowOptions ropt;
  const sm::highway::Processed p = machine.process(frame.views.images, dopt, ropt, "plane");
  const sm::confidence::Options co = machine.confidence_options();
  const sm::obstacle::Geometry geo = machine.geometry();

  const auto t_pipe = best_of(
      std::min(reps, 3), [&] { (void)sm::run_pipeline(machine.config(), frame.views.images); });
  const auto t_sub =
      best_of(reps, [&] { (void)sm::obstacle::disparity_px(p.mf, machine.row_base16(), true); });
  const auto t_tex = best_of(reps, [&] { (void)sm::confidence::texture(p.base, co); });
  const auto t_comb =
      best_of(reps, [&] { (void)sm::confidence::combined(p.mf, p.confidence.texture, co); });
  const auto t_plane = best_of(reps, [&] {
    (void)sm::obstacle::fit_ground(p.disparity, p.confidence.combined, geo, dopt.hough);
  });
  const auto t_det = best_of(
      reps, [&] { (void)sm::obstacle::detect(p.disparity, p.confidence.combined, geo, dopt); });
  const auto t_rows = best_of(reps, [&] {
    (void)sm::obstacle::detect_rows(p.disparity, p.confidence.combined, geo, ropt);
  });
  const auto t_chain = best_of(reps, [&] {
    const auto d = sm::obstacle::disparity_px(p.mf, machine.row_base16(), true);
    const auto t = sm::confidence::texture(p.base, co);
    const auto c = sm::confidence::combined(p.mf, t, co);
    (void)sm::obstacle::detect(d, c, geo, dopt);
  });

  std::printf(
      "DSP post-processing, one core, %dx%d, %s rig, %s table, %d disparities, window %d, "
      "best of %d\n",
      spec.rig.width, spec.rig.height, shape.c_str(),
      sm::highway::to_string(machine.spec().table).c_str(), machine.spec().disparities,
      machine.spec().window, reps);
  std::printf("  %-44s %9s %9s\n", "stage", "wall ms", "cpu ms");
  auto row = [](const char* name, std::pair<double, double> t) {
    std::printf("  %-44s %9.2f %9.2f\n", name, t.first, t.second);
  };
  row("sub-pixel disparity", t_sub);
  row("confidence: texture (derivative of Gaussian)", t_tex);
  row("confidence: combined measure", t_comb);
  row("ground plane (Hough + least squares)", t_plane);
  row("obstacle detection incl. ground plane", t_det);
  row("row-accumulation detector (alternative)", t_rows);
  row("chain: sub-pixel + confidence + detection", t_chain);
  row("golden pipeline of the same frame", t_pipe);
  std::printf("  chain: %.1f frames/s wall, %.1f frames/s cpu (target 30: %s wall, %s cpu)\n",
              1e3 / t_chain.first, 1e3 / t_chain.second,
              1e3 / t_chain.first >= 30 ? "met" : "NOT met",
              1e3 / t_chain.second >= 30 ? "met" : "NOT met");
  std::printf("  chain / golden pipeline: %.3f (cpu)\n", t_chain.second / t_pipe.second);
  std::printf(
      "  frame %s, road seen %.0f %%, %zu detections with guard-rail pieces (seed: 20 s/frame)\n",
      p.detection.status().c_str(), 100 * p.detection.road_seen, p.detection.obstacles.size());
  return 0;
}
