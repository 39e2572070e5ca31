// SPDX-License-Identifier: MIT
// stereomachine: command line of the stereo-machine tools.
//   run     golden pipeline on N camera images (or the built-in scene): disparity PNGs + JSON report
//   render  the built-in synthetic scene: camera images and exact ground-truth disparity
// Exit codes: 0 success, 2 bad input (nothing written), 1 internal error.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "sm/golden/pipeline.hpp"
#include "sm/sw/eval.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/post.hpp"
#include "sm/sw/render.hpp"

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

/// Bad input: reported as "error: ..." with exit code 2 and nothing written.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

constexpr int kExitBadInput = 2;

sm::lut::Baseline parse_baseline(const std::string& text, std::size_t index) {
  std::istringstream is(text);
  sm::lut::Baseline b;
  char comma = 0;
  std::string rest;
  if (!(is >> b.bx >> comma >> b.by) || comma != ',' || (is >> rest)) {
    throw InputError("--baseline #" + std::to_string(index + 1) + " = '" + text +
                     "' is not of the form bx,by (e.g. 1,0)");
  }
  return b;
}

void write_text_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.parent_path() / (path.filename().string() + ".tmp");
  {
    std::ofstream os(tmp);
    os << text;
    if (!os) throw std::runtime_error("cannot write '" + path.string() + "'");
  }
  fs::rename(tmp, path);
}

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
  return json{{"known_pixels", s.known}, {"bad1", s.bad1},       {"bad2", s.bad2},
              {"density", s.density},    {"mae_px", s.mae},      {"border_px", 18}};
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

int cmd_run(const RunOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  // ---- gather and check every input before anything is written
  std::vector<sm::RgbImage> cams;
  std::vector<sm::lut::Baseline> baselines;
  sm::Image<std::uint16_t> gt;
  double gt_scale = o.gt_scale;
  json inputs = json::array();
  if (o.images.empty()) {
    if (!o.baselines.empty()) throw InputError("--baseline given without images");
    const sm::render::Rig rig = sm::render::default_rig();
    sm::render::Rendered r = sm::render::render(sm::render::default_scene(), rig);
    cams = std::move(r.images);
    baselines = rig.cameras;
    gt = std::move(r.gt16);
    gt_scale = sm::limits::kSubpix;
    inputs.push_back({{"file", "built-in scene"}, {"baseline", {0, 0}}});
    for (const auto& b : baselines) inputs.push_back({{"file", "built-in scene"}, {"baseline", {b.bx, b.by}}});
  } else {
    if (o.images.size() < 2 || o.images.size() > 6) {
      throw InputError("cameras = " + std::to_string(o.images.size()) +
                       " is out of range [2, 6] (give the base image first, then 1..5 others)");
    }
    if (o.baselines.size() != o.images.size() - 1) {
      throw InputError("--baseline: expected " + std::to_string(o.images.size() - 1) +
                       " (one per non-base image) but got " + std::to_string(o.baselines.size()));
    }
    for (std::size_t i = 0; i < o.baselines.size(); ++i) {
      baselines.push_back(parse_baseline(o.baselines[i], i));
    }
    for (std::size_t i = 0; i < o.images.size(); ++i) {
      const std::string role = i == 0 ? "camera 0 (base)" : "camera " + std::to_string(i);
      cams.push_back(sm::io::downscale(sm::io::read_rgb(o.images[i], role), o.downscale));
      json in{{"file", o.images[i]}};
      in["baseline"] = i == 0 ? json{0, 0} : json{baselines[i - 1].bx, baselines[i - 1].by};
      inputs.push_back(in);
    }
    if (!o.ground_truth.empty()) {
      gt = downscale_gt(sm::io::read_gt(o.ground_truth), o.downscale);
      gt_scale = o.gt_scale * o.downscale;
    }
  }
  for (std::size_t i = 1; i < cams.size(); ++i) {
    if (!cams[i].same_size(cams[0])) {
      throw InputError("camera " + std::to_string(i) + " is " + std::to_string(cams[i].width()) +
                       "x" + std::to_string(cams[i].height()) + " but the base camera is " +
                       std::to_string(cams[0].width()) + "x" + std::to_string(cams[0].height()));
    }
  }
  if (!gt.empty() && !gt.same_size(cams[0])) {
    throw InputError("ground truth is " + std::to_string(gt.width()) + "x" +
                     std::to_string(gt.height()) + " but the base camera is " +
                     std::to_string(cams[0].width()) + "x" + std::to_string(cams[0].height()));
  }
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

  // ---- write (each file atomically)
  const fs::path dir(o.out_dir);
  fs::create_directories(dir);
  const fs::path f_disp = dir / (o.prefix + "_disparity16.png");
  const fs::path f_col = dir / (o.prefix + "_disparity_color.png");
  const fs::path f_rep = dir / (o.prefix + "_report.json");
  report["outputs"] = {{"disparity16", f_disp.string()}, {"color", f_col.string()},
                       {"report", f_rep.string()}};
  sm::io::write_png(f_disp.string(), sm::io::to_mat(disp));
  sm::io::write_png(f_col.string(),
                    sm::io::colorize_disparity(disp, sm::limits::kSubpix *
                                                         (o.min_disparity + p.disparities - 1)));
  if (o.images.empty()) {
    sm::io::write_png((dir / (o.prefix + "_base.png")).string(), sm::io::to_mat(cams[0]));
  }
  write_text_atomic(f_rep, report.dump(2) + "\n");

  std::printf("stereomachine run: %d cameras, %dx%d, %d disparities, window %d\n", p.num_cameras,
              p.width, p.height, p.disparities, p.window);
  std::printf("  golden pipeline  %8.1f ms  (%.1f Mpds/s)\n", ms(t_run, t_post),
              pds / (ms(t_run, t_post) * 1e3));
  if (!gt.empty()) {
    std::printf("  bad > 1 px %6.2f %%   bad > 2 px %6.2f %%   density %6.2f %%   MAE %.3f px\n",
                100 * scores.bad1, 100 * scores.bad2, 100 * scores.density, scores.mae);
  }
  std::printf("  wrote %s, %s, %s\n", f_disp.c_str(), f_col.c_str(), f_rep.c_str());
  return 0;
}

int cmd_render(const std::string& out_dir, int width, int height) {
  sm::render::Rig rig = sm::render::default_rig();
  rig.width = width;
  rig.height = height;
  const sm::render::Rendered r = sm::render::render(sm::render::default_scene(), rig);
  const fs::path dir(out_dir);
  fs::create_directories(dir);
  json cams = json::array();
  for (std::size_t i = 0; i < r.images.size(); ++i) {
    const fs::path f = dir / ("cam" + std::to_string(i) + ".png");
    sm::io::write_png(f.string(), sm::io::to_mat(r.images[i]));
    const sm::lut::Baseline b = i == 0 ? sm::lut::Baseline{} : rig.cameras[i - 1];
    cams.push_back({{"file", f.string()}, {"baseline", {b.bx, b.by}}});
  }
  sm::io::write_png((dir / "gt_disparity16.png").string(), sm::io::to_mat(r.gt16));
  const json scene{{"tool", "stereomachine render"},
                   {"width", rig.width},
                   {"height", rig.height},
                   {"focal_px", rig.focal_px},
                   {"baseline_m", rig.baseline_m},
                   {"cameras", cams},
                   {"ground_truth", (dir / "gt_disparity16.png").string()},
                   {"gt_scale", sm::limits::kSubpix},
                   {"max_disparity_px", r.max_disparity}};
  write_text_atomic(dir / "scene.json", scene.dump(2) + "\n");
  std::printf("wrote %zu camera images, gt_disparity16.png (1/16 px, 0 = unknown) and scene.json "
              "to %s (max disparity %.1f px)\n",
              r.images.size(), dir.c_str(), r.max_disparity);
  std::printf("try: stereomachine run %s/cam0.png %s/cam1.png %s/cam2.png --baseline 1,0 "
              "--baseline -1,0 --disparities 32 --ground-truth %s/gt_disparity16.png "
              "--gt-scale 16\n",
              dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stereomachine: golden model and host tools of a multi-baseline stereo machine"};
  app.require_subcommand(1);

  RunOptions ro;
  ro.params.disparities = 32;
  CLI::App* run = app.add_subcommand(
      "run", "Run the golden pipeline on N camera images (base first) or, with no images, on the "
             "built-in synthetic scene; writes PREFIX_disparity16.png (1/16 px, 65535 = invalid), "
             "PREFIX_disparity_color.png and PREFIX_report.json");
  run->add_option("images", ro.images, "camera images, base first (2..6)");
  run->add_option("-b,--baseline", ro.baselines,
                  "baseline bx,by of each non-base image in order, in unit baselines: a point at x "
                  "in the base appears at x - bx*d (repeat the option)");
  run->add_option("-d,--disparities", ro.params.disparities, "disparity planes searched, 1..256")
      ->capture_default_str();
  run->add_option("--min-disparity", ro.min_disparity, "disparity of plane 0, px")
      ->capture_default_str();
  run->add_option("-w,--window", ro.params.window, "odd SSAD window side, 1..13")
      ->capture_default_str();
  run->add_option("--log-size", ro.params.log_size, "odd LoG kernel side, 3..15")
      ->capture_default_str();
  run->add_option("--log-sigma", ro.params.log_sigma, "LoG sigma, px, 0.5..4")
      ->capture_default_str();
  run->add_option("--compress-scale", ro.params.compress_scale,
                  "LoG response per 4-bit code step near zero")
      ->capture_default_str();
  run->add_flag("--subpixel", ro.subpixel, "parabola sub-pixel interpolation");
  run->add_option("--uniqueness", ro.uniqueness,
                  "percent; invalid where (C2 - C1) * 100 < uniqueness * C1 (0 = off)")
      ->capture_default_str();
  run->add_option("--downscale", ro.downscale, "integer area downscale of the inputs, 1..8")
      ->capture_default_str();
  run->add_option("--ground-truth", ro.ground_truth, "ground-truth disparity image, 0 = unknown");
  run->add_option("--gt-scale", ro.gt_scale, "ground-truth value per pixel of disparity")
      ->capture_default_str();
  run->add_option("-o,--out", ro.out_dir, "output directory")->capture_default_str();
  run->add_option("--prefix", ro.prefix, "output file prefix")->capture_default_str();

  std::string render_out = "out/scene";
  int rw = 384, rh = 288;
  CLI::App* render = app.add_subcommand(
      "render", "Render the built-in synthetic scene: camN.png, gt_disparity16.png, scene.json");
  render->add_option("-o,--out", render_out, "output directory")->capture_default_str();
  render->add_option("--width", rw, "image width, px")->capture_default_str();
  render->add_option("--height", rh, "image height, px")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  try {
    if (run->parsed()) return cmd_run(ro);
    if (render->parsed()) return cmd_render(render_out, rw, rh);
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
