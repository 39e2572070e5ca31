// SPDX-License-Identifier: MIT
// stereomachine detect: the golden pipeline plus the DSP-side post-processing (sub-pixel
// disparity, confidence, obstacle detection) on N camera images (base first) or on the built-in
// highway scene (a moving vehicle, several frames, scored against the ground truth). Writes the
// obstacle image of the seed's Figure 6, a confidence image, the disparity in colour, a free-space
// image and a JSON list of obstacles (docs/postprocessing.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "sm/sw/highway.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/obstacle.hpp"

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;
using sm::cli::InputError;

struct DetectCliOptions {
  // input: images or a scene
  std::vector<std::string> images;
  std::vector<std::string> baselines;
  std::string scene;
  // geometry of the base camera (images)
  double focal_px = 3500.0;
  double baseline_m = 1.0;
  double camera_height_m = 2.0;
  double cx = std::nan("");
  double cy = std::nan("");
  int downscale = 1;
  int min_disparity = 0;
  // the highway scene
  std::string rig = "line";
  std::string kind = "box";
  double range_m = 100.0;
  double height_m = 0.2;
  double obstacle_width_m = 0.5;
  double lateral_m = 0.0;
  std::vector<std::string> obstacles;
  int frames = 1;
  double speed_mps = 25.0;
  double pitch_jitter_deg = 0.05;
  double noise = 1.5;
  int supersample = 2;
  bool no_rails = false;
  bool no_markings = false;
  unsigned seed = 1;
  // machine
  std::string table = "road";
  int disparities = 48;
  int below_px = 8;
  int window = 7;
  bool no_subpixel = false;
  // detector
  std::string method = "plane";
  double min_height_m = 0.08;
  float min_confidence = 0.05f;
  double max_range_m = 150.0;
  double min_range_m = 5.0;
  int min_pixels = 10;
  double max_lateral_m = 0.0;
  double row_fraction = 0.15;
  // output
  std::string out_dir = "out/detect";
  std::string prefix = "detect";
};


/// "kind,range,height,width,lateral", e.g. "cone,50,0.3,0.3,-1.8".
sm::highway::ObstacleSpec parse_obstacle(const std::string& text, std::size_t index) {
  std::istringstream is(text);
  std::string kind;
  sm::highway::ObstacleSpec o;
  std::getline(is, kind, ',');
  char c1 = 0, c2 = 0, c3 = 0;
  std::string rest;
  if (!(is >> o.range_m >> c1 >> o.height_m >> c2 >> o.width_m >> c3 >> o.lateral_m) || c1 != ',' ||
      c2 != ',' || c3 != ',' || (is >> rest)) {
    throw InputError(
        "--obstacle #" + std::to_string(index + 1) + " = '" + text +
        "' is not of the form kind,range,height,width,lateral (e.g. box,100,0.2,0.5,0)");
  }
  o.kind = sm::highway::parse_obstacle_kind(kind);
  return o;
}

json obstacle_json(const sm::highway::TrueObstacle& t) {
  return json{{"id", t.id},
              {"kind", t.spec.kind == sm::highway::ObstacleKind::kBox ? "box" : "cone"},
              {"range_m", t.range_m},
              {"height_m", t.spec.height_m},
              {"width_m", t.spec.width_m},
              {"lateral_m", t.spec.lateral_m},
              {"pixels", t.pixels},
              {"bbox", {t.x0, t.y0, t.x1, t.y1}}};
}

int cmd_detect(const DetectCliOptions& o) {
  // ---- gather and check every input before anything is written
  const bool use_scene = !o.scene.empty();
  if (use_scene && o.scene != "highway") {
    throw InputError("--scene = '" + o.scene + "' is not one of highway");
  }
  if (use_scene && !o.images.empty()) throw InputError("give either images or --scene, not both");
  if (!use_scene && o.images.empty()) {
    throw InputError(
        "no input: give camera images (base first) with --baseline, or --scene highway");
  }
  sm::highway::MachineSpec ms;
  ms.table = sm::highway::parse_table_kind(o.table);
  ms.disparities = o.disparities;
  ms.below_px = o.below_px;
  ms.window = o.window;
  ms.subpixel = !o.no_subpixel;
  ms.validate();
  if (o.method != "plane" && o.method != "rows") {
    throw InputError("--method = '" + o.method + "' is not one of plane, rows");
  }
  sm::obstacle::DetectOptions dopt;
  dopt.min_height_m = o.min_height_m;
  dopt.min_confidence = o.min_confidence;
  dopt.hough.min_confidence = o.min_confidence;
  dopt.min_range_m = o.min_range_m;
  dopt.max_range_m = o.max_range_m;
  dopt.min_pixels = o.min_pixels;
  dopt.max_lateral_m = o.max_lateral_m;
  dopt.validate();
  sm::obstacle::RowOptions ropt;
  ropt.min_confidence = o.min_confidence;
  ropt.min_range_m = o.min_range_m;
  ropt.max_range_m = o.max_range_m;
  ropt.min_pixels = o.min_pixels;
  ropt.max_lateral_m = o.max_lateral_m;
  ropt.min_fraction = o.row_fraction;
  ropt.validate();

  json input;
  sm::highway::SceneSpec spec;
  std::vector<sm::RgbImage> cams;
  std::vector<sm::lut::Baseline> baselines;
  sm::obstacle::Geometry geo;
  int frames = 1;
  if (use_scene) {
    if (!o.baselines.empty()) throw InputError("--baseline given with --scene (the rig is --rig)");
    spec.rig.shape = sm::highway::parse_rig_shape(o.rig);
    spec.rig.noise_sigma = o.noise;
    spec.rig.supersample = o.supersample;
    spec.rig.camera_height_m = o.camera_height_m;
    spec.rig.baseline_m = o.baseline_m;
    spec.guard_rails = !o.no_rails;
    spec.lane_markings = !o.no_markings;
    spec.speed_mps = o.speed_mps;
    spec.pitch_jitter_deg = o.pitch_jitter_deg;
    spec.seed = o.seed;
    if (o.obstacles.empty()) {
      sm::highway::ObstacleSpec ob;
      ob.kind = sm::highway::parse_obstacle_kind(o.kind);
      ob.range_m = o.range_m;
      ob.height_m = o.height_m;
      ob.width_m = o.obstacle_width_m;
      ob.lateral_m = o.lateral_m;
      spec.obstacles.push_back(ob);
    } else {
      for (std::size_t i = 0; i < o.obstacles.size(); ++i) {
        spec.obstacles.push_back(parse_obstacle(o.obstacles[i], i));
      }
    }
    frames = o.frames;
    spec.validate(frames);
    input = {{"scene", "highway"},
             {"rig", sm::highway::to_string(spec.rig.shape)},
             {"frames", frames},
             {"speed_mps", spec.speed_mps},
             {"pitch_jitter_deg", spec.pitch_jitter_deg},
             {"noise_sigma", spec.rig.noise_sigma},
             {"guard_rails", spec.guard_rails},
             {"lane_markings", spec.lane_markings},
             {"seed", spec.seed},
             {"focal_px", spec.rig.focal_px()},
             {"baseline_m", spec.rig.baseline_m},
             {"camera_height_m", spec.rig.camera_height_m}};
  } else {
    if (o.frames != 1)
      throw InputError("--frames = " + std::to_string(o.frames) + " needs --scene");
    sm::cli::CameraInputs in = sm::cli::load_cameras(o.images, o.baselines, o.downscale);
    cams = std::move(in.cams);
    baselines = std::move(in.baselines);
    geo.focal_px = o.focal_px / o.downscale;
    geo.baseline_m = o.baseline_m;
    geo.camera_height_m = o.camera_height_m;
    geo.cx = std::isnan(o.cx) ? (cams[0].width() - 1) / 2.0 : o.cx / o.downscale;
    geo.cy = std::isnan(o.cy) ? (cams[0].height() - 1) / 2.0 : o.cy / o.downscale;
    geo.validate();
    json files = json::array();
    for (std::size_t i = 0; i < o.images.size(); ++i) {
      files.push_back(
          {{"file", o.images[i]},
           {"baseline", i == 0 ? json{0, 0} : json{baselines[i - 1].bx, baselines[i - 1].by}}});
    }
    input = {{"images", files},
             {"downscale", o.downscale},
             {"focal_px", geo.focal_px},
             {"cx", geo.cx},
             {"cy", geo.cy},
             {"baseline_m", geo.baseline_m},
             {"camera_height_m", geo.camera_height_m}};
  }
  const sm::highway::Machine machine =
      use_scene ? sm::highway::Machine(spec.rig, ms)
                : sm::highway::Machine(cams[0].width(), cams[0].height(), baselines, geo, ms,
                                       o.min_disparity);

  // ---- compute and write, frame by frame (every input was checked above)
  const fs::path dir(o.out_dir);
  fs::create_directories(dir);
  json frames_json = json::array();
  int visible = 0, detected = 0, false_obstacles = 0, structure = 0;
  double abs_range_error = 0.0, max_range_error = 0.0;
  double post_ms = 0.0;
  std::printf("stereomachine detect: %s, %s table, %d disparities, window %d, method %s\n",
              use_scene
                  ? ("highway scene, " + sm::highway::to_string(spec.rig.shape) + " rig").c_str()
                  : (std::to_string(o.images.size()) + " images").c_str(),
              o.table.c_str(), ms.disparities, ms.window, o.method.c_str());
  for (int f = 0; f < frames; ++f) {
    sm::highway::Frame frame;
    if (use_scene) frame = sm::highway::render_frame(spec, f);
    const std::vector<sm::RgbImage>& images = use_scene ? frame.views.images : cams;
    const sm::highway::Processed p = machine.process(images, dopt, ropt, o.method);
    post_ms += p.post_ms;
    const std::string stem =
        frames > 1 ? o.prefix + "_f" + std::to_string(1000 + f).substr(1) : o.prefix;
    const fs::path f_obs = dir / (stem + "_obstacles.png");
    const fs::path f_conf = dir / (stem + "_confidence.png");
    const fs::path f_disp = dir / (stem + "_disparity_color.png");
    const fs::path f_free = dir / (stem + "_free_space.png");
    sm::io::write_png(f_obs.string(), sm::obstacle::overlay(p.base, p.detection));
    sm::io::write_png(f_conf.string(), sm::obstacle::confidence_image(p.confidence.combined));
    const int top16 = machine.row_base16().back() + sm::limits::kSubpix * (ms.disparities - 1);
    sm::io::write_png(f_disp.string(),
                      sm::io::colorize_disparity(sm::obstacle::to_disparity16(p.disparity), top16));
    sm::io::write_png(f_free.string(), sm::obstacle::free_space_image(p.base, p.detection));
    json fj = sm::obstacle::to_json(p.detection);
    fj["frame"] = f;
    fj["timings_ms"] = {{"pipeline", p.pipeline_ms}, {"post", p.post_ms}};
    fj["outputs"] = {{"obstacles", f_obs.string()},
                     {"confidence", f_conf.string()},
                     {"disparity_color", f_disp.string()},
                     {"free_space", f_free.string()}};
    std::printf("  frame %d: %zu obstacles, post-processing %.1f ms\n", f,
                p.detection.obstacles.size(), p.post_ms);
    for (const auto& ob : p.detection.obstacles) {
      std::printf("    range %6.1f m  height %5.2f m  lateral %6.2f m  box (%d,%d)-(%d,%d)\n",
                  ob.range_m, ob.height_m, ob.lateral_m, ob.x0, ob.y0, ob.x1, ob.y1);
    }
    if (use_scene) {
      const sm::highway::FrameScore s = sm::highway::score(frame, p.detection, ms.window / 2 + 1);
      json truth = json::array();
      for (const auto& t : frame.obstacles) truth.push_back(obstacle_json(t));
      fj["truth"] = truth;
      fj["travelled_m"] = frame.travelled_m;
      fj["pitch_deg"] = frame.pitch_deg;
      fj["score"] = {{"visible", s.visible},
                     {"detected", s.detected},
                     {"false_obstacles", s.false_obstacles},
                     {"structure", s.structure},
                     {"range_error", s.range_error},
                     {"height_error_m", s.height_error}};
      visible += s.visible;
      detected += s.detected;
      false_obstacles += s.false_obstacles;
      structure += s.structure;
      for (double e : s.range_error) {
        abs_range_error += std::abs(e);
        max_range_error = std::max(max_range_error, std::abs(e));
      }
    }
    frames_json.push_back(fj);
  }
  json report{{"tool", "stereomachine detect"},
              {"input", input},
              {"machine",
               {{"table", o.table},
                {"disparities", ms.disparities},
                {"below_px", ms.below_px},
                {"window", ms.window},
                {"subpixel", ms.subpixel},
                {"min_disparity", o.min_disparity}}},
              {"detector",
               {{"method", o.method},
                {"min_height_m", o.min_height_m},
                {"min_confidence", o.min_confidence},
                {"min_range_m", o.min_range_m},
                {"max_range_m", o.max_range_m},
                {"min_pixels", o.min_pixels},
                {"max_lateral_m", o.max_lateral_m},
                {"row_fraction", o.row_fraction}}},
              {"frames", frames_json}};
  if (use_scene) {
    const json summary{
        {"frames", frames},
        {"visible", visible},
        {"detection_rate", visible > 0 ? static_cast<double>(detected) / visible : 0.0},
        {"false_per_frame", static_cast<double>(false_obstacles) / frames},
        {"structure_per_frame", static_cast<double>(structure) / frames},
        {"mean_abs_range_error", detected > 0 ? abs_range_error / detected : 0.0},
        {"max_abs_range_error", max_range_error},
        {"mean_post_ms", post_ms / frames}};
    report["summary"] = summary;
    std::printf(
        "  summary: detected %d of %d (%.0f %%), false obstacles %.2f / frame, guard-rail "
        "detections %.2f / frame, mean |range error| %.2f %%\n",
        detected, visible, visible > 0 ? 100.0 * detected / visible : 0.0,
        static_cast<double>(false_obstacles) / frames, static_cast<double>(structure) / frames,
        detected > 0 ? 100 * abs_range_error / detected : 0.0);
    // One line for scripts/detection_table: rig range height frames visible detected false
    // structure mean|range error| (the first obstacle's range and height).
    std::printf("TABLEROW %s %.0f %.2f %d %d %d %d %d %.5f\n",
                sm::highway::to_string(spec.rig.shape).c_str(), spec.obstacles[0].range_m,
                spec.obstacles[0].height_m, frames, visible, detected, false_obstacles, structure,
                detected > 0 ? abs_range_error / detected : 0.0);
  }
  const fs::path f_json = dir / (o.prefix + "_obstacles.json");
  sm::io::write_text_atomic(f_json.string(), report.dump(2) + "\n");
  std::printf("  wrote %s and the PNGs beside it\n", f_json.c_str());
  return 0;
}

const sm::cli::Registrar kDetect(
    "detect",
    "Obstacle detection: the golden pipeline, then sub-pixel disparity, confidence and the "
    "ground-plane (or row-accumulation) detector, on camera images (base first, with --baseline) "
    "or on the built-in highway scene (--scene highway); writes PREFIX_obstacles.png (obstacles "
    "red, unprocessed tinted blue), PREFIX_confidence.png, PREFIX_disparity_color.png, "
    "PREFIX_free_space.png and PREFIX_obstacles.json",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<DetectCliOptions>();
      DetectCliOptions& r = *o;
      sub.footer(
          "Examples:\n"
          "  stereomachine detect --scene highway --range 100 --height 0.2 --rig L --frames 5 "
          "-o out/detect\n"
          "  stereomachine detect --scene highway --obstacle cone,60,0.4,0.3,-1.8 "
          "--obstacle box,100,0.2,0.5,0 --method rows\n"
          "  stereomachine detect base.png c1.png c2.png -b 0.5,0 -b 1,0 --focal-px 3500 "
          "--camera-height 2 -o out/road\n"
          "Scene runs print a summary against the ground truth (detection rate, false obstacles "
          "per frame, range error) and store it in the JSON.");
      sub.add_option("images", r.images, "camera images, base first (2..6)");
      sub.add_option("-b,--baseline", r.baselines,
                     "baseline bx,by of each non-base image in order, in unit baselines: a point "
                     "at x in the base appears at x - bx*d (repeat the option)");
      sub.add_option("--focal-px", r.focal_px, "images: focal length of the base camera, px")
          ->capture_default_str();
      sub.add_option("--cx", r.cx, "images: principal point x, px (default: image centre)");
      sub.add_option("--cy", r.cy, "images: principal point y, px (default: image centre)");
      sub.add_option("--downscale", r.downscale, "images: integer area downscale, 1..8")
          ->capture_default_str();
      sub.add_option("--min-disparity", r.min_disparity,
                     "images, rectified table: disparity of plane 0, px")
          ->capture_default_str();
      sub.add_option("--baseline-m", r.baseline_m, "length of the unit baseline, m")
          ->capture_default_str();
      sub.add_option("--camera-height", r.camera_height_m, "camera height above the road, m")
          ->capture_default_str();
      sub.add_option("--scene", r.scene, "built-in scene instead of images: highway");
      sub.add_option("--rig", r.rig, "scene: three cameras in a 'line' or an 'L'")
          ->capture_default_str();
      sub.add_option("--kind", r.kind, "scene: obstacle kind, box or cone")->capture_default_str();
      sub.add_option("--range", r.range_m, "scene: obstacle range at frame 0, m")
          ->capture_default_str();
      sub.add_option("--height", r.height_m, "scene: obstacle height, m")->capture_default_str();
      sub.add_option("--obstacle-width", r.obstacle_width_m, "scene: obstacle width, m")
          ->capture_default_str();
      sub.add_option("--lateral", r.lateral_m, "scene: obstacle centre, m right of the camera")
          ->capture_default_str();
      sub.add_option("--obstacle", r.obstacles,
                     "scene: kind,range,height,width,lateral of one obstacle (repeat; replaces "
                     "--kind/--range/--height/--obstacle-width/--lateral)");
      sub.add_option("--frames", r.frames, "scene: frames of the moving vehicle")
          ->capture_default_str();
      sub.add_option("--speed", r.speed_mps, "scene: vehicle speed, m/s (30 frames/s)")
          ->capture_default_str();
      sub.add_option("--pitch-jitter", r.pitch_jitter_deg,
                     "scene: s.d. of the random per-frame pitch, degrees")
          ->capture_default_str();
      sub.add_option("--noise", r.noise, "scene: sensor noise, grey levels")->capture_default_str();
      sub.add_option("--supersample", r.supersample, "scene: rays per pixel per axis, 1..8")
          ->capture_default_str();
      sub.add_flag("--no-rails", r.no_rails, "scene: no guard rails");
      sub.add_flag("--no-markings", r.no_markings, "scene: no lane markings");
      sub.add_option("--seed", r.seed, "scene: textures, noise and pitch")->capture_default_str();
      sub.add_option("--table", r.table,
                     "geometry compensation: 'rectified' (disparity 0.. from the horizon) or "
                     "'road' (planes around the road plane, seed 3.3.2)")
          ->capture_default_str();
      sub.add_option("-d,--disparities", r.disparities, "disparity planes searched, 1..256")
          ->capture_default_str();
      sub.add_option("--below", r.below_px, "road table: planes below the road plane")
          ->capture_default_str();
      sub.add_option("-w,--window", r.window, "odd SSAD window side, 1..13")->capture_default_str();
      sub.add_flag("--no-subpixel", r.no_subpixel, "integer disparities");
      sub.add_option("--method", r.method,
                     "detector: 'plane' (Hough ground plane, seed 000) or 'rows' (row "
                     "accumulation, seed 003)")
          ->capture_default_str();
      sub.add_option("--min-height", r.min_height_m, "plane: obstacle pixels above the road, m")
          ->capture_default_str();
      sub.add_option("--min-confidence", r.min_confidence,
                     "combined confidence below which pixels are not processed, 0..1")
          ->capture_default_str();
      sub.add_option("--min-range", r.min_range_m, "nearest processed range, m")
          ->capture_default_str();
      sub.add_option("--max-range", r.max_range_m, "farthest processed range, m")
          ->capture_default_str();
      sub.add_option("--min-pixels", r.min_pixels, "smallest obstacle, px")->capture_default_str();
      sub.add_option("--max-lateral", r.max_lateral_m,
                     "ignore obstacles farther to the side, m (0 = no limit)")
          ->capture_default_str();
      sub.add_option("--row-fraction", r.row_fraction,
                     "rows: share of a row's pixels that makes a disparity ground, 0..1")
          ->capture_default_str();
      sub.add_option("-o,--out", r.out_dir, "output directory")->capture_default_str();
      sub.add_option("--prefix", r.prefix, "output file prefix")->capture_default_str();
      return [o] { return cmd_detect(*o); };
    });

}  // namespace
