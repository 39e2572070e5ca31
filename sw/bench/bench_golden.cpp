// SPDX-License-Identifier: MIT
// Benchmark (not a test): the golden pipeline's speed and memory as a user runs it, beside OpenCV's
// StereoBM and StereoSGBM on the same images and disparities, single thread:
//   1. 2 cameras 640x480, 64 disparities, window 13: golden (bounded and full table) / BM, / SGBM
//   2. 5 cameras 640x480, 64 disparities: Mpds/s on 1 and 2 threads (threads 2 / 1)
//   3. `stereomachine run --sequence` of 30 frames (3 cameras, 640x480, 64 disparities), start,
//      set-up and files included, against the warm per-frame computation (sequence / warm): the
//      same call the command makes per frame (sm::seq::frame_disparity), with its parts
//   4. peak memory (ru_maxrss of a child process) of 1280x960, 128 disparities, 5 cameras.
// Usage: bench_golden [repeats]   (default 10; the CLI is looked up beside this executable)
//        bench_golden --peak      (the large case alone: the child of step 4)
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sm/golden/pipeline.hpp"
#include "sm/golden/table_source.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/render.hpp"
#include "sm/sw/sequence.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// The built-in scene seen by `cameras` (base first) at w x h, one ray per pixel.
sm::render::Rendered scene(int w, int h, const std::vector<sm::lut::Baseline>& cameras) {
  sm::render::Rig rig = sm::render::default_rig();
  rig.width = w;
  rig.height = h;
  rig.focal_px = 400.0 * w / 384.0;
  rig.cameras = cameras;
  rig.supersample = 1;
  return sm::render::render(sm::render::default_scene(), rig);
}

const std::vector<sm::lut::Baseline> kFive = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

sm::PipelineParams params(int w, int h, int cameras, int nd) {
  sm::PipelineParams p;
  p.num_cameras = cameras;
  p.width = w;
  p.height = h;
  p.disparities = nd;
  p.window = 13;
  return p;
}

/// Best wall time of `reps` calls of fn, s.
template <typename Fn>
double best_of(int reps, Fn&& fn) {
  double best = 1e30;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    fn();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

/// Best wall times of `reps` rounds of fa() then fb(), s: the two take turns, so that a neighbour's
/// load on the shared machine weighs on both figures of a ratio alike.
template <typename Fa, typename Fb>
std::pair<double, double> best_of_turns(int reps, Fa&& fa, Fb&& fb) {
  double a = 1e30, b = 1e30;
  for (int i = 0; i < reps; ++i) {
    a = std::min(a, best_of(1, fa));
    b = std::min(b, best_of(1, fb));
  }
  return {a, b};
}

/// Step 1: golden against BM and SGBM, 2 cameras.
void versus_opencv(int reps) {
  const int w = 640, h = 480, nd = 64;
  const sm::render::Rendered s = scene(w, h, {{1, 0}});
  const sm::PipelineParams p = params(w, h, 2, nd);
  const sm::PipelineConfig front = sm::PipelineConfig::make_front(p);
  const sm::ShiftSource bounded = sm::lut::rectified_source(w, h, {{1, 0}}, nd);
  const sm::FullTableSource full(sm::lut::rectified_table(w, h, {{1, 0}}, nd));
  const double t_full = best_of(reps, [&] { (void)sm::run_pipeline(front, full, s.images, 1); });

  cv::Mat left, right, disp;
  cv::cvtColor(sm::io::to_mat(s.images[0]), left, cv::COLOR_BGR2GRAY);
  cv::cvtColor(sm::io::to_mat(s.images[1]), right, cv::COLOR_BGR2GRAY);
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(nd, 13);
  const auto [t_bounded, t_bm] = best_of_turns(
      reps, [&] { (void)sm::run_pipeline(front, bounded, s.images, 1); },
      [&] { bm->compute(left, right, disp); });
  // SGBM in its default (5-direction, single pass) mode, block 13 as ours, same disparities.
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, nd, 13);
  const double t_sgbm = best_of(std::min(reps, 3), [&] { sgbm->compute(left, right, disp); });

  const double pd = double(w) * h * nd / 1e6;
  std::printf(
      "1. 2 cameras %dx%d, %d disparities, window 13, single thread, best of %d (golden\n"
      "   and StereoBM in turns)\n",
      w, h, nd, reps);
  std::printf("   %-30s %10s %10s\n", "", "ms/frame", "Mpds/s");
  std::printf("   %-30s %10.2f %10.1f\n", "golden, bounded table", t_bounded * 1e3, pd / t_bounded);
  std::printf("   %-30s %10.2f %10.1f\n", "golden, full table", t_full * 1e3, pd / t_full);
  std::printf("   %-30s %10.2f %10.1f\n", "OpenCV StereoBM 13x13", t_bm * 1e3, pd / t_bm);
  std::printf("   %-30s %10.2f %10.1f\n", "OpenCV StereoSGBM 13x13", t_sgbm * 1e3, pd / t_sgbm);
  std::printf("   golden / StereoBM   %.2f  (target >= 1.0: %s)\n", t_bm / t_bounded,
              t_bm / t_bounded >= 1.0 ? "met" : "NOT met");
  std::printf("   golden / StereoSGBM %.2f\n", t_sgbm / t_bounded);
}

/// Step 2: 5 cameras, 1 and 2 threads. Returns the single-thread per-frame time.
void five_cameras(int reps) {
  const int w = 640, h = 480, nd = 64;
  const sm::render::Rendered s = scene(w, h, kFive);
  const sm::PipelineConfig front = sm::PipelineConfig::make_front(params(w, h, 5, nd));
  const sm::ShiftSource src = sm::lut::rectified_source(w, h, kFive, nd);
  const auto [t1, t2] = best_of_turns(
      reps, [&] { (void)sm::run_pipeline(front, src, s.images, 1); },
      [&] { (void)sm::run_pipeline(front, src, s.images, 2); });
  const double pd = double(w) * h * nd / 1e6;
  std::printf(
      "2. 5 cameras %dx%d, %d disparities, window 13, bounded table, best of %d (1 and 2\n"
      "   threads in turns)\n",
      w, h, nd, reps);
  std::printf("   1 thread  %8.2f ms  %8.1f Mpds/s  (target >= 400: %s)\n", t1 * 1e3, pd / t1,
              pd / t1 >= 400 ? "met" : "NOT met");
  std::printf("   2 threads %8.2f ms  %8.1f Mpds/s\n", t2 * 1e3, pd / t2);
  std::printf("   threads 2 / 1       %.2f  (target >= 1.7: %s; %ld cores online)\n", t1 / t2,
              t1 / t2 >= 1.7 ? "met" : "NOT met", sysconf(_SC_NPROCESSORS_ONLN));
}

/// Runs a shell command, returns its wall time in s (exits on failure).
double timed_system(const std::string& cmd) {
  const auto t0 = Clock::now();
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "bench_golden: command failed: %s\n", cmd.c_str());
    std::exit(1);
  }
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Mean of timings_ms[key] over the frames of a `run --sequence` report, ms.
double mean_frame_ms(const nlohmann::json& rep, const char* key) {
  double sum = 0.0;
  for (const auto& f : rep["frames"]) sum += f["timings_ms"][key].get<double>();
  return sum / static_cast<double>(rep["frames"].size());
}

/// Step 3: a 30-frame sequence through the CLI against the warm in-process frame computation.
void sequence(const fs::path& cli, int reps) {
  const int w = 640, h = 480, nd = 64, frames = 30;
  const std::vector<sm::lut::Baseline> three = {{1, 0}, {-1, 0}};
  const sm::render::Rendered s = scene(w, h, three);
  const fs::path dir = fs::temp_directory_path() / ("bench_golden_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::vector<cv::Mat> images;
  for (int c = 0; c < 3; ++c) {
    const std::string f = (dir / ("cam" + std::to_string(c) + ".png")).string();
    cv::imwrite(f, sm::io::to_mat(s.images[static_cast<std::size_t>(c)]));
    images.push_back(sm::io::read_image8(f, "camera " + std::to_string(c)));
  }
  {
    std::ofstream list(dir / "frames.txt");
    for (int f = 0; f < frames; ++f) list << "cam0.png cam1.png cam2.png\n";
  }
  // The warm frame: what `run --sequence` computes per frame, the same call, in process.
  const sm::PipelineConfig front = sm::PipelineConfig::make_front(params(w, h, 3, nd));
  const sm::ShiftSource src = sm::lut::rectified_source(w, h, three, nd);
  const double warm = best_of(reps, [&] {
    (void)sm::seq::frame_disparity(front, src, images, 1, 1, sm::post::DisparityOptions{});
  });
  const double start =
      best_of(3, [&] { timed_system("'" + cli.string() + "' --help > /dev/null"); });
  const std::string cmd = "'" + cli.string() + "' run --sequence '" +
                          (dir / "frames.txt").string() +
                          "' -b 1,0 -b -1,0 -d 64 -w 13 --threads 1 -o '" + (dir / "out").string() +
                          "' > /dev/null 2>&1";
  const double seq = timed_system(cmd) / frames;
  std::ifstream is(dir / "out" / "run_report.json");
  const nlohmann::json rep = nlohmann::json::parse(is);
  const double setup = rep["total"]["setup_ms"].get<double>() / 1e3;
  const double inside = rep["total"]["total_ms"].get<double>() / 1e3 / frames;
  const double compute = mean_frame_ms(rep, "pipeline_and_post") / 1e3;
  std::printf("3. sequence of %d frames, 3 cameras %dx%d, %d disparities, 1 computing thread\n",
              frames, w, h, nd);
  std::printf(
      "   warm frame          %8.2f ms (in process, best of %d: images to pipeline input,\n"
      "                                    pipeline, post -- run --sequence's per-frame call)\n",
      warm * 1e3, reps);
  std::printf(
      "   run --sequence      %8.2f ms/frame (the whole command / %d: start, set-up, reading,\n"
      "                                    computing, PNG writing, report)\n",
      seq * 1e3, frames);
  std::printf(
      "     start and exit    %8.2f ms once (`stereomachine --help`: loading the libraries)\n",
      start * 1e3);
  std::printf("     set-up            %8.2f ms once (report: opening, reading frame 0, tables)\n",
              setup * 1e3);
  std::printf("     inside, per frame %8.2f ms (report: total_ms / %d)\n", inside * 1e3, frames);
  std::printf("     computing         %8.2f ms/frame (report: pipeline_and_post)\n", compute * 1e3);
  std::printf(
      "     reading           %8.2f ms/frame (report: read, 3 PNGs, on the reader thread)\n",
      mean_frame_ms(rep, "read"));
  std::printf(
      "     writing           %8.2f ms/frame (report: write, 2 PNGs, on the writer thread)\n",
      mean_frame_ms(rep, "write"));
  std::printf(
      "   sequence / warm     %.2f whole command (target >= 0.9: %s), %.2f inside the command,\n"
      "                       %.2f computing only\n",
      warm / seq, warm / seq >= 0.9 ? "met" : "NOT met", warm / inside, warm / compute);
  fs::remove_all(dir);
}

/// The large case alone (the child of step 4): 1280x960, 128 disparities, 5 cameras, 2 threads.
int peak_child() {
  const int w = 1280, h = 960, nd = 128;
  const sm::render::Rendered s = scene(w, h, kFive);
  const sm::PipelineConfig front = sm::PipelineConfig::make_front(params(w, h, 5, nd));
  const sm::ShiftSource src = sm::lut::rectified_source(w, h, kFive, nd);
  const auto t0 = Clock::now();
  (void)sm::run_pipeline(front, src, s.images, 2);
  std::printf("%.3f\n", std::chrono::duration<double>(Clock::now() - t0).count());
  return 0;
}

/// Step 4: peak resident memory of the large case in a child process.
void peak_memory(const char* self) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    execl(self, self, "--peak", static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  rusage ru{};
  getrusage(RUSAGE_CHILDREN, &ru);
  const double mb = ru.ru_maxrss / 1024.0;  // KiB on Linux
  const std::uint64_t full = (1 + 4ull * 128) * 1280 * 960 * sizeof(sm::GcEntry);
  std::printf("4. peak memory, 1280x960, 128 disparities, 5 cameras, bounded table, 2 threads\n");
  std::printf(
      "   ru_maxrss %8.1f MiB  (target <= 300 MB: %s)   the full table alone: %.0f MiB\n", mb,
      WIFEXITED(status) && WEXITSTATUS(status) == 0 && mb * 1.048576 <= 300 ? "met" : "NOT met",
      full / 1048576.0);
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  // Keep freed frame buffers for the next frame, as `run --sequence` does (glibc): otherwise every
  // frame pays page faults for memory the previous one returned to the system.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  if (argc > 1 && std::string(argv[1]) == "--peak") return peak_child();
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  const fs::path self = fs::canonical("/proc/self/exe");
  versus_opencv(reps);
  five_cameras(reps);
  sequence(self.parent_path() / "stereomachine", reps);
  peak_memory(self.c_str());
  return 0;
}
