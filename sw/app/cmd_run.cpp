// SPDX-License-Identifier: MIT
// stereomachine run: the golden pipeline on N camera images (base first) or, with no images, on the
// built-in synthetic scene; writes the disparity PNGs and a JSON report (docs/formats.md).
#include <malloc.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sm/golden/limits.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/golden/table_source.hpp"
#include "sm/sw/eval.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/output.hpp"
#include "sm/sw/post.hpp"
#include "sm/sw/render.hpp"
#include "sm/sw/sequence.hpp"

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;
using sm::cli::InputError;

json params_json(const sm::PipelineParams& p) {
  return json{{"num_cameras", p.num_cameras}, {"width", p.width},
              {"height", p.height},           {"log_size", p.log_size},
              {"log_sigma", p.log_sigma},     {"compress_scale", p.compress_scale},
              {"disparities", p.disparities}, {"window", p.window}};
}

json scores_json(const sm::eval::Scores& s) {
  return json{{"known_pixels", s.known}, {"bad1", s.bad1},  {"bad2", s.bad2},
              {"density", s.density},    {"mae_px", s.mae}, {"border_px", sm::eval::kBorderPx}};
}

struct RunOptions {
  std::vector<std::string> images;
  std::vector<std::string> baselines;
  sm::PipelineParams params;
  int min_disparity = 0;
  bool subpixel = false;
  int uniqueness = 0;
  int downscale = 1;
  std::string ground_truth;
  double gt_scale = 1.0;
  std::string out_dir = "out";
  std::string prefix = "run";
  std::vector<std::string> sequence;  ///< --sequence values (empty: one frame)
  std::string table = "bounded";      ///< bounded | full
  int threads = 1;
  bool progress = true;
};

/// The geometry-compensation rows of a rectified run: bounded (shifts from the baselines, the
/// default) or the materialised full table (`--table full`, the reference).
std::unique_ptr<sm::GcSource> make_source(const RunOptions& o, const sm::PipelineParams& p,
                                          const std::vector<sm::lut::Baseline>& baselines) {
  if (o.table == "full") {
    return std::make_unique<sm::FullTableSource>(
        sm::lut::rectified_table(p.width, p.height, baselines, p.disparities, o.min_disparity));
  }
  return std::make_unique<sm::ShiftSource>(
      sm::lut::rectified_source(p.width, p.height, baselines, p.disparities, o.min_disparity));
}

/// How the golden model ran (not what it computed).
json execution_json(const RunOptions& o, const sm::GcSource& source) {
  return json{{"table", o.table}, {"table_bytes", source.bytes()}, {"threads", o.threads}};
}

/// \brief The checked inputs of a run: images (base first), baselines, ground truth.
struct RunInputs {
  std::vector<sm::RgbImage> cams;
  std::vector<sm::lut::Baseline> baselines;
  sm::Image<std::uint16_t> gt;  ///< empty: none
  double gt_scale = 1.0;
  json inputs = json::array();
};

/// The built-in scene (no images), or the images, baselines and ground truth given, each read
/// and checked (sizes included).
RunInputs gather_inputs(const RunOptions& o) {
  RunInputs in;
  if (o.images.empty()) {
    if (!o.baselines.empty()) throw InputError("--baseline given without images");
    const sm::render::Rig rig = sm::render::default_rig();
    sm::render::Rendered r = sm::render::render(sm::render::default_scene(), rig);
    in.cams = std::move(r.images);
    in.baselines = rig.cameras;
    in.gt = std::move(r.gt16);
    in.gt_scale = sm::limits::kSubpix;
    in.inputs.push_back({{"file", "built-in scene"}, {"baseline", {0, 0}}});
    for (const auto& b : in.baselines) {
      in.inputs.push_back({{"file", "built-in scene"}, {"baseline", {b.bx, b.by}}});
    }
  } else {
    sm::cli::CameraInputs ci = sm::cli::load_cameras(o.images, o.baselines, o.downscale);
    in.cams = std::move(ci.cams);
    in.baselines = std::move(ci.baselines);
    for (std::size_t i = 0; i < o.images.size(); ++i) {
      json f{{"file", o.images[i]}};
      f["baseline"] = i == 0 ? json{0, 0} : json{in.baselines[i - 1].bx, in.baselines[i - 1].by};
      in.inputs.push_back(f);
    }
    if (!o.ground_truth.empty()) {
      in.gt = sm::io::downscale_gt(sm::io::read_gt(o.ground_truth), o.downscale);
      in.gt_scale = o.gt_scale * o.downscale;
    }
  }
  if (!in.gt.empty() && !in.gt.same_size(in.cams[0])) {
    throw InputError("ground truth is " + std::to_string(in.gt.width()) + "x" +
                     std::to_string(in.gt.height()) + " but the base camera is " +
                     std::to_string(in.cams[0].width()) + "x" +
                     std::to_string(in.cams[0].height()));
  }
  return in;
}

/// The files of one run.
struct RunFiles {
  fs::path disp, col, rep;
};

/// Stages the disparity PNGs (and the base image of the built-in scene) and the report, with the
/// output paths in it, and commits them together.
RunFiles write_outputs(const RunOptions& o, const sm::PipelineParams& p, const sm::RgbImage& base,
                       const sm::Image<std::uint16_t>& disp, json& report) {
  const fs::path dir(o.out_dir);
  const fs::path f_disp = dir / (o.prefix + "_disparity16.png");
  const fs::path f_col = dir / (o.prefix + "_disparity_color.png");
  const fs::path f_rep = dir / (o.prefix + "_report.json");
  report["outputs"] = {
      {"disparity16", f_disp.string()}, {"color", f_col.string()}, {"report", f_rep.string()}};
  sm::io::OutputTransaction out;
  out.add_png(f_disp.string(), sm::io::to_mat(disp));
  out.add_png(f_col.string(),
              sm::io::colorize_disparity(
                  disp, sm::limits::kSubpix * (o.min_disparity + p.disparities - 1)));
  if (o.images.empty()) {
    out.add_png((dir / (o.prefix + "_base.png")).string(), sm::io::to_mat(base));
  }
  out.add(f_rep.string(), report.dump(2) + "\n");
  out.commit();
  return RunFiles{f_disp, f_col, f_rep};
}

sm::post::DisparityOptions disparity_options(const RunOptions& o) {
  sm::post::DisparityOptions dopt;
  dopt.min_disparity = o.min_disparity;
  dopt.subpixel = o.subpixel;
  dopt.uniqueness = o.uniqueness;
  return dopt;
}

int cmd_run(const RunOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  // ---- gather and check every input before anything is written
  RunInputs in = gather_inputs(o);
  std::vector<sm::RgbImage>& cams = in.cams;
  const std::vector<sm::lut::Baseline>& baselines = in.baselines;
  const sm::Image<std::uint16_t>& gt = in.gt;
  const double gt_scale = in.gt_scale;
  const json& inputs = in.inputs;
  sm::PipelineParams p = o.params;
  p.num_cameras = static_cast<int>(cams.size());
  p.width = cams[0].width();
  p.height = cams[0].height();
  p.validate();

  // ---- compute
  const auto t_table = Clock::now();
  const sm::PipelineConfig config = sm::PipelineConfig::make_front(p);
  const std::unique_ptr<sm::GcSource> source = make_source(o, p, baselines);
  const auto t_run = Clock::now();
  sm::PipelineTrace trace;
  const sm::Image<sm::MinFindOut> mf = sm::run_pipeline(config, *source, cams, o.threads, &trace);
  const auto t_post = Clock::now();
  const sm::Image<std::uint16_t> disp = sm::post::to_disparity16(mf, disparity_options(o));
  const auto t_end = Clock::now();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };

  const double pds = double(p.width) * p.height * p.disparities;
  json report{{"tool", "stereomachine run"},
              {"inputs", inputs},
              {"params", params_json(p)},
              {"min_disparity", o.min_disparity},
              {"subpixel", o.subpixel},
              {"uniqueness", o.uniqueness},
              {"downscale", o.downscale},
              {"timings_ms",
               {{"load_and_check", ms(t_start, t_table)},
                {"table", ms(t_table, t_run)},
                {"digitize_log_compress", trace.front_ms},
                {"match", trace.match_ms},
                {"post", ms(t_post, t_end)},
                {"total", ms(t_start, t_end)}}},
              {"golden_mpds_per_s", pds / (ms(t_run, t_post) * 1e3)},
              {"execution", execution_json(o, *source)}};
  sm::eval::Scores scores;
  if (!gt.empty()) {
    scores = sm::eval::score(disp, gt, gt_scale);
    report["ground_truth"] = o.images.empty() ? "built-in scene" : o.ground_truth;
    report["gt_scale"] = gt_scale;
    report["scores"] = scores_json(scores);
  }

  // ---- write: every file staged, all committed together
  const RunFiles files = write_outputs(o, p, cams[0], disp, report);

  std::printf("stereomachine run: %d cameras, %dx%d, %d disparities, window %d\n", p.num_cameras,
              p.width, p.height, p.disparities, p.window);
  std::printf("  golden pipeline  %8.1f ms  (%.1f Mpds/s)\n", ms(t_run, t_post),
              pds / (ms(t_run, t_post) * 1e3));
  if (!gt.empty()) {
    std::printf("  bad > 1 px %6.2f %%   bad > 2 px %6.2f %%   density %6.2f %%   MAE %.3f px\n",
                100 * scores.bad1, 100 * scores.bad2, 100 * scores.density, scores.mae);
  }
  std::printf("  wrote %s, %s, %s\n", files.disp.c_str(), files.col.c_str(), files.rep.c_str());
  return 0;
}

// ---------------------------------------------------------------- sequences

/// \brief A sequence run's set-up, built once: parameters, front-end tables and table source.
struct SequenceSetup {
  sm::PipelineParams params;
  sm::PipelineConfig config;
  std::unique_ptr<sm::GcSource> source;
  std::vector<sm::lut::Baseline> baselines;
};

/// Opens the sequence, checks the camera count and baselines, reads frame 0 (its size fixes the
/// configuration) and builds the set-up. Every failure is an error before anything is written.
SequenceSetup setup_sequence(const RunOptions& o, sm::seq::Sequence& seq,
                             std::optional<sm::seq::Frame>& first) {
  const int n = seq.cameras();
  if (n < 2 || n > 6) {
    throw InputError("cameras = " + std::to_string(n) + " (--sequence) is out of range [2, 6]");
  }
  if (o.baselines.size() != static_cast<std::size_t>(n - 1)) {
    throw InputError("--baseline: expected " + std::to_string(n - 1) +
                     " (one per non-base camera) but got " + std::to_string(o.baselines.size()));
  }
  SequenceSetup s;
  for (std::size_t i = 0; i < o.baselines.size(); ++i) {
    s.baselines.push_back(sm::cli::parse_baseline(o.baselines[i], i));
  }
  first = seq.next();
  if (!first) throw InputError("--sequence has no frame");
  s.params = o.params;
  s.params.num_cameras = n;
  s.params.width = first->images[0].cols / o.downscale;
  s.params.height = first->images[0].rows / o.downscale;
  s.params.validate();
  s.config = sm::PipelineConfig::make_front(s.params);
  s.source = make_source(o, s.params, s.baselines);
  return s;
}

/// \brief One frame as the reader hands it over: its images, its ground truth (empty: none) and
/// the time it took to read them.
struct FrameInput {
  sm::seq::Frame frame;
  cv::Mat truth;
  std::string truth_name;
  double read_ms = 0.0;
};

/// \brief One computed frame: its figures and its disparity, not yet written.
struct FrameResult {
  json record;
  sm::Image<std::uint16_t> disp;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Computes one frame (and scores it against its ground truth).
FrameResult compute_frame(const RunOptions& o, const SequenceSetup& s, const FrameInput& in) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const sm::seq::Frame& f = in.frame;
  sm::Image<std::uint16_t> truth;
  if (!in.truth.empty()) {
    truth = sm::io::downscale_gt(sm::io::gt_from_mat(in.truth), o.downscale);
    const int w = s.params.width, h = s.params.height;
    if (!truth.same_size(w, h)) {
      throw InputError("ground truth frame " + std::to_string(f.index) + " = '" + in.truth_name +
                       "' is " + std::to_string(truth.width()) + "x" +
                       std::to_string(truth.height()) + " but the base camera is " +
                       std::to_string(w) + "x" + std::to_string(h));
    }
  }
  const double prepare_ms = ms_since(t0);
  const auto t1 = Clock::now();
  FrameResult r;
  r.disp = sm::seq::frame_disparity(s.config, *s.source, f.images, o.downscale, o.threads,
                                    disparity_options(o));
  const double compute_ms = ms_since(t1);
  const double pds = double(s.params.width) * s.params.height * s.params.disparities;
  r.record =
      json{{"frame", f.index},
           {"inputs", f.names},
           {"timings_ms",
            {{"read", in.read_ms}, {"prepare", prepare_ms}, {"pipeline_and_post", compute_ms}}},
           {"golden_mpds_per_s", pds / (compute_ms * 1e3)}};
  if (!in.truth.empty()) {
    r.record["ground_truth"] = in.truth_name;
    r.record["scores"] = scores_json(sm::eval::score(r.disp, truth, o.gt_scale * o.downscale));
  }
  return r;
}

/// Writes one frame's two PNGs (staged, committed together) and adds their names to its record.
void write_frame(const RunOptions& o, const SequenceSetup& s, FrameResult& r) {
  char stem[32];
  std::snprintf(stem, sizeof stem, "_%06d", r.record["frame"].get<int>());
  const fs::path disp = fs::path(o.out_dir) / (o.prefix + stem + "_disparity16.png");
  const fs::path col = fs::path(o.out_dir) / (o.prefix + stem + "_disparity_color.png");
  sm::io::OutputTransaction out;
  out.add_png(disp.string(), sm::io::to_mat(r.disp));
  out.add_png(col.string(),
              sm::io::colorize_disparity(
                  r.disp, sm::limits::kSubpix * (o.min_disparity + s.params.disparities - 1)));
  out.commit();
  r.record["outputs"] = {{"disparity16", disp.string()}, {"color", col.string()}};
}

/// \brief The progress bar of a sequence run, shared by its threads. The image decoders capture
/// stderr while they read (sm::io), so the bar is printed only while no image is read: the reader
/// holds `reading` during each read and prints after it, the writer prints if `reading` is free.
class SequenceProgress {
 public:
  SequenceProgress(bool on, std::optional<int> total) : on_(on), total_(total) {}
  std::mutex reading;
  void after_read() {
    std::lock_guard<std::mutex> lock(reading);
    print();
  }
  void frame_written() {
    ++written_;
    std::unique_lock<std::mutex> lock(reading, std::try_to_lock);
    if (lock) print();
  }
  /// The last state (the frames written, also when the run stops at a bad frame) and the end of
  /// the line; the reader has finished.
  void finish() {
    print();
    if (on_) std::fprintf(stderr, "\n");
  }

 private:
  void print() const {
    if (on_) sm::seq::progress(written_.load(), total_);
  }
  bool on_;
  std::optional<int> total_;
  std::atomic<int> written_{0};
};

/// The frames, overlapped (sm::seq::run_overlapped): the next frames are read (and their ground
/// truth) on a reader thread and the previous ones written on a writer thread while a frame is
/// computed on this one (--threads); returns the records of the frames written.
json run_frames(const RunOptions& o, const SequenceSetup& s, sm::seq::Sequence& seq,
                std::optional<sm::seq::Frame> first, sm::seq::GroundTruth* gt) {
  json frames = json::array();
  SequenceProgress progress(o.progress, seq.size());
  auto read = [&]() -> std::optional<FrameInput> {
    std::optional<FrameInput> in;
    {
      std::lock_guard<std::mutex> lock(progress.reading);
      const auto t0 = std::chrono::steady_clock::now();
      std::optional<sm::seq::Frame> f = first ? std::exchange(first, std::nullopt) : seq.next();
      if (!f) return in;
      in = FrameInput{std::move(*f), cv::Mat(), std::string(), 0.0};
      if (gt != nullptr) {
        in->truth = gt->frame(in->frame.index);
        in->truth_name = gt->name();
      }
      in->read_ms = ms_since(t0);
    }
    progress.after_read();
    return in;
  };
  auto compute = [&](FrameInput& in) { return compute_frame(o, s, in); };
  auto write = [&](FrameResult& r) {
    const auto t0 = std::chrono::steady_clock::now();
    write_frame(o, s, r);
    r.record["timings_ms"]["write"] = ms_since(t0);
    frames.push_back(std::move(r.record));
    progress.frame_written();
  };
  try {
    sm::seq::run_overlapped(read, compute, write, 2);
  } catch (...) {
    progress.finish();
    throw;
  }
  progress.finish();
  return frames;
}

/// `run --sequence`: set-up once, then every frame read, computed and written; the report with
/// per-frame and total figures last.
int cmd_run_sequence(const RunOptions& o) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const auto t_start = Clock::now();
  // Frame buffers are the same size every frame: keep freed ones instead of returning them to the
  // system and taking page faults on the next frame (glibc).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  if (!o.images.empty()) {
    throw InputError("--sequence given with camera images: give one or the other");
  }
  std::unique_ptr<sm::seq::Sequence> seq = sm::seq::open(o.sequence);
  std::optional<sm::seq::Frame> frame;
  const SequenceSetup s = setup_sequence(o, *seq, frame);
  std::unique_ptr<sm::seq::GroundTruth> gt;
  if (!o.ground_truth.empty()) gt = std::make_unique<sm::seq::GroundTruth>(o.ground_truth);
  const auto t_setup = Clock::now();
  const json frames = run_frames(o, s, *seq, std::move(frame), gt.get());
  const auto t_end = Clock::now();
  const int n = static_cast<int>(frames.size());
  const double pds = double(s.params.width) * s.params.height * s.params.disparities * n;
  const fs::path f_rep = fs::path(o.out_dir) / (o.prefix + "_report.json");
  json report{{"tool", "stereomachine run --sequence"},
              {"sequence", o.sequence},
              {"params", params_json(s.params)},
              {"min_disparity", o.min_disparity},
              {"subpixel", o.subpixel},
              {"uniqueness", o.uniqueness},
              {"downscale", o.downscale},
              {"execution", execution_json(o, *s.source)},
              {"frames", frames},
              {"total",
               {{"frames", n},
                {"setup_ms", ms(t_start, t_setup)},
                {"total_ms", ms(t_start, t_end)},
                {"ms_per_frame", ms(t_start, t_end) / n},
                {"frames_per_s", n / (ms(t_start, t_end) / 1e3)},
                {"golden_mpds_per_s_overall", pds / (ms(t_start, t_end) * 1e3)}}}};
  sm::io::write_text_atomic(f_rep.string(), report.dump(2) + "\n");
  std::printf(
      "stereomachine run --sequence: %d frames, %d cameras, %dx%d, %d disparities, "
      "window %d, %s table, %d thread%s\n",
      n, s.params.num_cameras, s.params.width, s.params.height, s.params.disparities,
      s.params.window, o.table.c_str(), o.threads, o.threads == 1 ? "" : "s");
  std::printf("  set-up %.1f ms, %.1f ms per frame overall (%.2f frames/s)\n", ms(t_start, t_setup),
              ms(t_start, t_end) / n, n / (ms(t_start, t_end) / 1e3));
  std::printf("  wrote %d x 2 PNGs and %s\n", n, f_rep.c_str());
  return 0;
}

const sm::cli::Registrar kRun(
    "run",
    "Run the golden pipeline on N camera images (base first) or, with no images, on the built-in "
    "synthetic scene; writes PREFIX_disparity16.png (1/16 px, 65535 = invalid), "
    "PREFIX_disparity_color.png and PREFIX_report.json",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<RunOptions>();
      RunOptions& ro = *o;
      ro.params.disparities = 32;
      namespace L = sm::limits;
      using sm::cli::in_range;
      using sm::cli::non_empty;
      sub.add_option("images", ro.images, "camera images, base first (2..6), 8-bit grey or RGB")
          ->check(non_empty());
      sub.add_option(
             "-b,--baseline", ro.baselines,
             "baseline bx,by of each non-base image in order, in unit baselines: a point at "
             "x in the base appears at x - bx*d (repeat the option); bx, by in [-16, 16], "
             "length >= 1/16")
          ->check(non_empty());
      sub.add_option("-d,--disparities", ro.params.disparities, "disparity planes searched, 1..256")
          ->check(in_range(L::kMinDisparities, L::kMaxDisparities))
          ->capture_default_str();
      sub.add_option("--min-disparity", ro.min_disparity, "disparity of plane 0, px, 0..1024")
          ->check(in_range(0, 1024))
          ->capture_default_str();
      sub.add_option("-w,--window", ro.params.window, "odd SSAD window side, 1..13")
          ->check(in_range(L::kMinWindow, L::kMaxWindow))
          ->capture_default_str();
      sub.add_option("--log-size", ro.params.log_size, "odd LoG kernel side, 3..15")
          ->check(in_range(L::kMinLogSize, L::kMaxLogSize))
          ->capture_default_str();
      sub.add_option("--log-sigma", ro.params.log_sigma, "LoG sigma, px, 0.5..4")
          ->check(in_range(L::kMinLogSigma, L::kMaxLogSigma))
          ->capture_default_str();
      sub.add_option("--compress-scale", ro.params.compress_scale,
                     "LoG response per 4-bit code step near zero, 1..32767")
          ->check(in_range(1, L::kMaxCompressScale))
          ->capture_default_str();
      sub.add_flag("--subpixel", ro.subpixel, "parabola sub-pixel interpolation");
      sub.add_option("--uniqueness", ro.uniqueness,
                     "percent, 0..1000; invalid where (C2 - C1) * 100 < uniqueness * C1 (0 = off)")
          ->check(in_range(0, 1000))
          ->capture_default_str();
      sub.add_option("--downscale", ro.downscale, "integer area downscale of the inputs, 1..8")
          ->check(in_range(1, 8))
          ->capture_default_str();
      sub.add_option("--ground-truth", ro.ground_truth,
                     "ground-truth disparity image (one 8- or 16-bit channel), 0 = unknown")
          ->check(non_empty());
      sub.add_option("--gt-scale", ro.gt_scale,
                     "ground-truth value per pixel of disparity, 0.001..1000")
          ->check(in_range(0.001, 1000))
          ->capture_default_str();
      sub.add_option("-o,--out", ro.out_dir, "output directory")
          ->check(non_empty())
          ->capture_default_str();
      sub.add_option("--prefix", ro.prefix, "output file prefix")
          ->check(non_empty())
          ->capture_default_str();
      sub.add_option("--sequence", ro.sequence,
                     "many frames instead of images: one list file (.txt/.lst: a line per frame, "
                     "the images of every camera, base first), or per camera (base first) a "
                     "printf pattern (cam0_%04d.png) or a video file; writes "
                     "PREFIX_NNNNNN_disparity16.png, PREFIX_NNNNNN_disparity_color.png per frame "
                     "and one PREFIX_report.json (docs/formats.md)")
          ->check(non_empty());
      sub.add_option("--table", ro.table,
                     "geometry table form: bounded (entries computed from the baselines, row by "
                     "row) or full (the materialised table, the reference)")
          ->check(CLI::IsMember({"bounded", "full"}))
          ->capture_default_str();
      sub.add_option("--threads", ro.threads, "threads of the golden model (rows), 1..256")
          ->check(in_range(1, sm::kMaxThreads))
          ->capture_default_str();
      sub.add_flag("!--no-progress", ro.progress, "no progress bar on stderr (sequences)");
      return [o] { return o->sequence.empty() ? cmd_run(*o) : cmd_run_sequence(*o); };
    });

}  // namespace
