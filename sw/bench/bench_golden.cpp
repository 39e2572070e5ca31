// SPDX-License-Identifier: MIT
// Benchmark (not a test): golden-pipeline throughput in million pixel-disparities per second, single
// thread, beside OpenCV StereoBM on the same pair, image size and disparity count, and the ratio.
// Usage: bench_golden [width height disparities repeats]   (default 640 480 64 5)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "sm/golden/pipeline.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/render.hpp"

int main(int argc, char** argv) {
  const int w = argc > 1 ? std::atoi(argv[1]) : 640;
  const int h = argc > 2 ? std::atoi(argv[2]) : 480;
  const int nd = argc > 3 ? std::atoi(argv[3]) : 64;
  const int reps = argc > 4 ? std::atoi(argv[4]) : 5;
  cv::setNumThreads(1);

  sm::render::Rig rig = sm::render::default_rig();
  rig.width = w;
  rig.height = h;
  rig.focal_px = 400.0 * w / 384.0;
  rig.cameras = {sm::lut::Baseline{1, 0}};
  rig.supersample = 1;
  const sm::render::Rendered scene = sm::render::render(sm::render::default_scene(), rig);

  sm::PipelineParams p;
  p.num_cameras = 2;
  p.width = w;
  p.height = h;
  p.disparities = nd;
  const sm::PipelineConfig config =
      sm::PipelineConfig::make(p, sm::lut::rectified_table(w, h, rig.cameras, nd));

  using Clock = std::chrono::steady_clock;
  auto best_of = [&](auto&& fn) {
    double best = 1e30;
    for (int i = 0; i < reps; ++i) {
      const auto t0 = Clock::now();
      fn();
      best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
    }
    return best;
  };
  const double t_golden = best_of([&] { (void)sm::run_pipeline(config, scene.images); });

  cv::Mat left, right, disp;
  cv::cvtColor(sm::io::to_mat(scene.images[0]), left, cv::COLOR_BGR2GRAY);
  cv::cvtColor(sm::io::to_mat(scene.images[1]), right, cv::COLOR_BGR2GRAY);
  const int nd16 = (nd + 15) / 16 * 16;  // StereoBM needs a multiple of 16
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(nd16, 13);
  const double t_bm = best_of([&] { bm->compute(left, right, disp); });

  const double pd = double(w) * h * nd;
  const double golden = pd / t_golden / 1e6;
  const double opencv = double(w) * h * nd16 / t_bm / 1e6;
  std::printf("golden pipeline vs OpenCV StereoBM, single thread, %dx%d, 2 cameras, best of %d\n",
              w, h, reps);
  std::printf("%-22s %10s %12s %12s\n", "", "disparities", "ms/frame", "Mpds/s");
  std::printf("%-22s %10d %12.2f %12.1f\n", "golden (full table)", nd, t_golden * 1e3, golden);
  std::printf("%-22s %10d %12.2f %12.1f\n", "OpenCV StereoBM 13x13", nd16, t_bm * 1e3, opencv);
  std::printf("ratio golden / StereoBM: %.2f   target golden >= 200 Mpds/s: %s\n", golden / opencv,
              golden >= 200 ? "met" : "NOT met");
  return 0;
}
