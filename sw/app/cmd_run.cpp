// SPDX-License-Identifier: MIT
// stereomachine run: the golden pipeline on N camera images (base first) or, with no images, on the
// built-in synthetic scene; writes the disparity PNGs and a JSON report (docs/formats.md).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sm/golden/limits.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/eval.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/output.hpp"
#include "sm/sw/post.hpp"
#include "sm/sw/render.hpp"

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;
using sm::cli::InputError;

/// Ground truth downscaled by an integer factor: the sample nearest the block centre, value / f.
sm::Image<std::uint16_t> downscale_gt(const sm::Image<std::uint16_t>& gt, int f) {
  if (f == 1) return gt;
  sm::Image<std::uint16_t> out(gt.width() / f, gt.height() / f);
  for (int y = 0; y < out.height(); ++y) {
    for (int x = 0; x < out.width(); ++x) out.at(x, y) = gt.at(x * f + f / 2, y * f + f / 2);
  }
  return out;
}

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
};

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
      in.gt = downscale_gt(sm::io::read_gt(o.ground_truth), o.downscale);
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
  if (o.uniqueness < 0 || o.uniqueness > 1000) {
    throw InputError("uniqueness = " + std::to_string(o.uniqueness) + " is out of range [0, 1000]");
  }

  // ---- compute
  const auto t_table = Clock::now();
  sm::PipelineConfig config = sm::PipelineConfig::make(
      p, sm::lut::rectified_table(p.width, p.height, baselines, p.disparities, o.min_disparity));
  const auto t_run = Clock::now();
  sm::PipelineTrace trace;
  const sm::Image<sm::MinFindOut> mf = sm::run_pipeline(config, cams, &trace);
  sm::post::DisparityOptions dopt;
  dopt.min_disparity = o.min_disparity;
  dopt.subpixel = o.subpixel;
  dopt.uniqueness = o.uniqueness;
  const auto t_post = Clock::now();
  const sm::Image<std::uint16_t> disp = sm::post::to_disparity16(mf, dopt);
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
              {"golden_mpds_per_s", pds / (ms(t_run, t_post) * 1e3)}};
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
      return [o] { return cmd_run(*o); };
    });

}  // namespace
