// SPDX-License-Identifier: MIT
// stereomachine detect: the golden pipeline plus the DSP-side post-processing (sub-pixel
// disparity, confidence, obstacle detection) on N camera images (base first) or on the built-in
// highway scene (a moving vehicle, several frames, scored against the ground truth). Writes the
// obstacle image of Williamson's Figure 6, a confidence image, the disparity in colour, a
// free-space image and a JSON list of obstacles (docs/postprocessing.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "frame_rate_hook.hpp"
#include "sm/sw/highway.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/obstacle.hpp"
#include "sm/sw/output.hpp"
#include "sm/sw/road_profile.hpp"
#include "sm/sw/track.hpp"
#include "sm/sw/text.hpp"

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;
using sm::cli::InputError;
using sm::text::num;

/// \brief Which options were given (CLI11's count(): "not given" is never a value).
class Given {
 public:
  explicit Given(const CLI::App& sub) : sub_(sub) {}
  bool operator()(const std::string& name) const { return sub_.count(name) > 0; }
  /// Throws when any of `names` was given: "<name> = '<value>' <why>".
  void refuse(const std::vector<std::string>& names, const std::string& why) const {
    for (const auto& n : names) {
      if (!(*this)(n)) continue;
      const CLI::Option* opt = sub_.get_option(n);
      const bool flag = opt->get_type_size_max() == 0 || opt->results().empty();
      throw InputError(n + (flag ? "" : " = '" + opt->results().back() + "'") + " " + why);
    }
  }

 private:
  const CLI::App& sub_;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

/// A word option's value must be one of its choices (CLI11's IsMember words its own message).
void check_word(const std::string& name, const std::string& value,
                const std::vector<std::string>& choices) {
  for (const auto& c : choices) {
    if (c == value) return;
  }
  throw InputError(name + " = '" + value + "' is not one of " + join(choices));
}

struct DetectCliOptions {
  // input: images or a scene
  std::vector<std::string> images;
  std::vector<std::string> baselines;
  std::string scene;
  // geometry of the base camera (images)
  double focal_px = 3500.0;
  double baseline_m = 1.0;
  double camera_height_m = 2.0;
  double cx = 0.0;  // used only when given (else the image centre)
  double cy = 0.0;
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
  bool no_obstacle = false;
  int frames = 1;
  double speed_mps = 25.0;
  double pitch_jitter_deg = 0.05;
  double pitch_amplitude_deg = 0.0;
  double pitch_hz = 1.0;
  std::vector<double> grades, grades_at;
  double grade_transition_m = 100.0;
  double curve_radius_m = 0.0;  // used only when given (else a straight road)
  double noise = 1.5;
  int supersample = 2;
  bool no_rails = false;
  bool no_markings = false;
  std::uint32_t seed = 1;
  // machine
  std::string table = "road";
  int disparities = 48;
  int below_px = 8;  // --adaptive: 16 unless given
  bool adaptive = false;
  // tracking mode (sm::track) and the board behind the machine
  bool track = false;
  int track_margin = 24;
  double track_grow = 0.5;
  int track_planes_margin = 2;
  int track_full_every = 10;
  double track_lateral_m = 1.8;
  std::string board;  // used only when given
  int window = 7;
  bool no_subpixel = false;
  // detector
  std::string method = "plane";
  double min_height_m = 0.08;
  float min_confidence = 0.05f;
  double max_range_m = 150.0;
  double min_range_m = 5.0;
  int min_pixels = 10;
  double max_lateral_m = 0.0;  // used only when given (else no limit)
  double row_fraction = 0.15;
  double min_road_seen = 0.5;
  // output
  std::string out_dir = "out/detect";
  std::string prefix = "detect";
};

/// \brief A closed range [lo, hi] of an option (the scene's are sm::highway::SceneSpec's).
struct Range {
  double lo, hi;
};
constexpr Range kObstacleRange{5, 1000}, kObstacleHeight{0.01, 5}, kObstacleWidth{0.05, 10},
    kLateral{-50, 50};

/// "kind,range,height,width,lateral", e.g. "cone,50,0.3,0.3,-1.8".
sm::highway::ObstacleSpec parse_obstacle(const std::string& text, std::size_t index) {
  std::istringstream is(text);
  std::string kind;
  sm::highway::ObstacleSpec o;
  std::getline(is, kind, ',');
  char c1 = 0, c2 = 0, c3 = 0;
  std::string rest;
  const std::string name = "--obstacle #" + std::to_string(index + 1);
  if (!(is >> o.range_m >> c1 >> o.height_m >> c2 >> o.width_m >> c3 >> o.lateral_m) || c1 != ',' ||
      c2 != ',' || c3 != ',' || (is >> rest)) {
    throw InputError(
        name + " = '" + text +
        "' is not of the form kind,range,height,width,lateral (e.g. box,100,0.2,0.5,0)");
  }
  if (kind != "box" && kind != "cone") {
    throw InputError(name + " kind = '" + kind + "' is not one of box, cone");
  }
  o.kind = sm::highway::parse_obstacle_kind(kind);
  sm::cli::check_range(name + " range", o.range_m, kObstacleRange.lo, kObstacleRange.hi);
  sm::cli::check_range(name + " height", o.height_m, kObstacleHeight.lo, kObstacleHeight.hi);
  sm::cli::check_range(name + " width", o.width_m, kObstacleWidth.lo, kObstacleWidth.hi);
  sm::cli::check_range(name + " lateral", o.lateral_m, kLateral.lo, kLateral.hi);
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

const std::vector<std::string> kSceneOnly{"--rig",
                                          "--kind",
                                          "--range",
                                          "--height",
                                          "--obstacle-width",
                                          "--lateral",
                                          "--obstacle",
                                          "--no-obstacle",
                                          "--frames",
                                          "--speed",
                                          "--pitch-jitter",
                                          "--noise",
                                          "--supersample",
                                          "--no-rails",
                                          "--no-markings",
                                          "--seed",
                                          "--pitch-amplitude",
                                          "--pitch-hz",
                                          "--grade",
                                          "--grade-at",
                                          "--curve-radius"};
const std::vector<std::string> kImagesOnly{"--baseline", "--focal-px",  "--cx",
                                           "--cy",       "--downscale", "--min-disparity"};

/// Planes below the road: --below, or its default (8; 16 with --adaptive, which must also absorb
/// the error of its one-frame prediction).
int below_of(const DetectCliOptions& o, const Given& given) {
  return o.adaptive && !given("--below") ? 16 : o.below_px;
}

/// The words and the checks between options (each number's own range is checked by CLI11).
void check_combinations(const DetectCliOptions& o, const Given& given) {
  const bool use_scene = given("--scene");
  if (use_scene) check_word("--scene", o.scene, {"highway"});
  check_word("--rig", o.rig, {"line", "L"});
  check_word("--kind", o.kind, {"box", "cone"});
  check_word("--table", o.table, {"rectified", "road"});
  check_word("--method", o.method, {"plane", "rows", "profile"});
  if (use_scene && !o.images.empty()) throw InputError("give either images or --scene, not both");
  if (!use_scene && o.images.empty()) {
    throw InputError(
        "no input: give camera images (base first) with --baseline, or --scene highway");
  }
  given.refuse(
      use_scene ? kImagesOnly : kSceneOnly,
      use_scene ? "needs camera images (the scene's rig is --rig)" : "needs --scene highway");
  if (o.no_obstacle) {
    given.refuse({"--obstacle", "--kind", "--range", "--height", "--obstacle-width", "--lateral"},
                 "contradicts --no-obstacle");
  } else if (!o.obstacles.empty()) {
    given.refuse({"--kind", "--range", "--height", "--obstacle-width", "--lateral"},
                 "is replaced by --obstacle (which gives every field)");
  }
  if (o.grades.size() != o.grades_at.size()) {
    throw InputError("--grade is given " + std::to_string(o.grades.size()) + " times and " +
                     "--grade-at " + std::to_string(o.grades_at.size()) +
                     " times: give one --grade-at per --grade");
  }
  for (std::size_t i = 1; i < o.grades_at.size(); ++i) {
    if (!(o.grades_at[i] - o.grades_at[i - 1] >= std::max(o.grade_transition_m, 1e-9))) {
      throw InputError("--grade-at #" + std::to_string(i + 1) + " = " + num(o.grades_at[i]) +
                       " must exceed --grade-at #" + std::to_string(i) + " = " +
                       num(o.grades_at[i - 1]) +
                       " by at least --grade-transition = " + num(o.grade_transition_m) +
                       " m (changes in road order, vertical curves " + "apart)");
    }
  }
  if (given("--curve-radius") && std::abs(o.curve_radius_m) < 50) {
    throw InputError("--curve-radius = " + num(o.curve_radius_m) +
                     " is out of range: |radius| must be at least 50 m");
  }
  if (o.adaptive) {
    given.refuse({"--table", "--min-disparity"},
                 "contradicts --adaptive (a row-offset table the DSP programs every frame)");
  }
  if (o.table == "road" || o.adaptive) {
    given.refuse({"--min-disparity"},
                 "needs --table rectified (the road table starts at the road)");
    if (below_of(o, given) >= o.disparities) {
      throw InputError("--below = " + std::to_string(below_of(o, given)) +
                       (given("--below") ? "" : " (the default)") + " must be less than " +
                       "--disparities = " + std::to_string(o.disparities) +
                       " (the road plane must be one of the planes searched)");
    }
  } else {
    given.refuse({"--below"}, "needs --table road");
  }
  if (!o.track) {
    given.refuse({"--track-margin", "--track-grow", "--track-planes-margin", "--track-full-every",
                  "--track-lateral"},
                 "needs --track");
  }
  if (o.window % 2 == 0) {
    throw InputError("--window = " + std::to_string(o.window) +
                     " is not odd (the SSAD window "
                     "has a centre pixel)");
  }
  if (!(o.max_range_m > o.min_range_m)) {
    throw InputError("--max-range = " + num(o.max_range_m) +
                     " must exceed --min-range = " + num(o.min_range_m));
  }
  if (o.method == "rows") {
    given.refuse({"--min-height"}, "needs --method plane or profile");
  } else {
    given.refuse({"--row-fraction"}, "needs --method rows");
  }
  if (o.prefix.find('/') != std::string::npos) {
    throw InputError("--prefix = '" + o.prefix + "' holds a '/' (give the directory with -o)");
  }
  if (fs::exists(o.out_dir) && !fs::is_directory(o.out_dir)) {
    throw InputError("--out = '" + o.out_dir + "' exists and is not a directory");
  }
  sm::io::OutputTransaction::check_target(
      (fs::path(o.out_dir) / (o.prefix + "_obstacles.json")).string());
}

/// \brief Everything checked and built before the first frame is computed.
struct Setup {
  bool use_scene = false;
  sm::highway::SceneSpec spec;
  std::vector<sm::RgbImage> cams;
  sm::highway::MachineSpec ms;
  sm::obstacle::DetectOptions dopt;
  sm::obstacle::RowOptions ropt;
  json input;
  int frames = 1;
  bool adaptive = false;
  sm::track::Options topt;
};

void detector_options(const DetectCliOptions& o, const Given& given, Setup& s) {
  s.dopt.min_height_m = o.min_height_m;
  s.dopt.min_confidence = o.min_confidence;
  s.dopt.hough.min_confidence = o.min_confidence;
  s.dopt.min_range_m = o.min_range_m;
  s.dopt.max_range_m = o.max_range_m;
  s.dopt.min_pixels = o.min_pixels;
  if (given("--max-lateral")) s.dopt.max_lateral_m = o.max_lateral_m;
  s.dopt.min_road_seen = o.min_road_seen;
  s.dopt.validate();
  s.ropt.min_confidence = o.min_confidence;
  s.ropt.min_range_m = o.min_range_m;
  s.ropt.max_range_m = o.max_range_m;
  s.ropt.min_pixels = o.min_pixels;
  s.ropt.max_lateral_m = s.dopt.max_lateral_m;
  s.ropt.min_fraction = o.row_fraction;
  s.ropt.min_road_seen = o.min_road_seen;
  s.ropt.validate();
  s.ms.table = sm::highway::parse_table_kind(o.table);
  s.ms.disparities = o.disparities;
  s.ms.below_px = below_of(o, given);
  s.ms.window = o.window;
  s.ms.subpixel = !o.no_subpixel;
  s.ms.validate();
  s.topt.margin_px = o.track_margin;
  s.topt.grow = o.track_grow;
  s.topt.plane_margin = o.track_planes_margin;
  s.topt.full_every = o.track_full_every;
  s.topt.max_lateral_m = o.track_lateral_m;
  s.topt.validate();
}

json grades_json(const std::vector<sm::highway::GradeChange>& grades) {
  json j = json::array();
  for (const auto& g : grades) j.push_back({{"at_m", g.at_m}, {"pct", g.pct}});
  return j;
}

void scene_setup(const DetectCliOptions& o, Setup& s) {
  sm::highway::SceneSpec& spec = s.spec;
  spec.rig.shape = sm::highway::parse_rig_shape(o.rig);
  spec.rig.noise_sigma = o.noise;
  spec.rig.supersample = o.supersample;
  spec.rig.camera_height_m = o.camera_height_m;
  spec.rig.baseline_m = o.baseline_m;
  spec.guard_rails = !o.no_rails;
  spec.lane_markings = !o.no_markings;
  spec.speed_mps = o.speed_mps;
  spec.pitch_jitter_deg = o.pitch_jitter_deg;
  spec.pitch_amplitude_deg = o.pitch_amplitude_deg;
  spec.pitch_hz = o.pitch_hz;
  spec.grade_transition_m = o.grade_transition_m;
  for (std::size_t i = 0; i < o.grades.size(); ++i) {
    spec.grades.push_back({o.grades_at[i], o.grades[i]});
  }
  if (o.curve_radius_m != 0.0) spec.curve_radius_m = o.curve_radius_m;
  spec.seed = o.seed;
  if (!o.no_obstacle && o.obstacles.empty()) {
    sm::highway::ObstacleSpec ob;
    ob.kind = sm::highway::parse_obstacle_kind(o.kind);
    ob.range_m = o.range_m;
    ob.height_m = o.height_m;
    ob.width_m = o.obstacle_width_m;
    ob.lateral_m = o.lateral_m;
    spec.obstacles.push_back(ob);
  }
  for (std::size_t i = 0; i < o.obstacles.size(); ++i) {
    spec.obstacles.push_back(parse_obstacle(o.obstacles[i], i));
  }
  s.frames = o.frames;
  spec.validate(s.frames);
  s.input = {{"scene", "highway"},
             {"rig", sm::highway::to_string(spec.rig.shape)},
             {"obstacles", spec.obstacles.size()},
             {"frames", s.frames},
             {"speed_mps", spec.speed_mps},
             {"pitch_jitter_deg", spec.pitch_jitter_deg},
             {"pitch_amplitude_deg", spec.pitch_amplitude_deg},
             {"pitch_hz", spec.pitch_hz},
             {"grades", grades_json(spec.grades)},
             {"grade_transition_m", spec.grade_transition_m},
             {"curve_radius_m", spec.curve_radius_m ? json(*spec.curve_radius_m) : json(nullptr)},
             {"noise_sigma", spec.rig.noise_sigma},
             {"guard_rails", spec.guard_rails},
             {"lane_markings", spec.lane_markings},
             {"seed", spec.seed},
             {"focal_px", spec.rig.focal_px()},
             {"baseline_m", spec.rig.baseline_m},
             {"camera_height_m", spec.rig.camera_height_m}};
}

sm::obstacle::Geometry image_setup(const DetectCliOptions& o, const Given& given, Setup& s,
                                   std::vector<sm::lut::Baseline>& baselines) {
  sm::cli::CameraInputs in = sm::cli::load_cameras(o.images, o.baselines, o.downscale);
  s.cams = std::move(in.cams);
  baselines = std::move(in.baselines);
  const int w = s.cams[0].width(), h = s.cams[0].height();
  if (given("--cx")) {
    sm::cli::check_range("--cx (inside the image)", o.cx, 0, w * o.downscale - 1.0);
  }
  if (given("--cy")) {
    sm::cli::check_range("--cy (inside the image)", o.cy, 0, h * o.downscale - 1.0);
  }
  sm::obstacle::Geometry geo;
  geo.focal_px = o.focal_px / o.downscale;
  geo.baseline_m = o.baseline_m;
  geo.camera_height_m = o.camera_height_m;
  geo.cx = given("--cx") ? o.cx / o.downscale : (w - 1) / 2.0;
  geo.cy = given("--cy") ? o.cy / o.downscale : (h - 1) / 2.0;
  geo.validate();
  json files = json::array();
  for (std::size_t i = 0; i < o.images.size(); ++i) {
    files.push_back(
        {{"file", o.images[i]},
         {"baseline", i == 0 ? json{0, 0} : json{baselines[i - 1].bx, baselines[i - 1].by}}});
  }
  s.input = {{"images", files},
             {"downscale", o.downscale},
             {"focal_px", geo.focal_px},
             {"cx", geo.cx},
             {"cy", geo.cy},
             {"baseline_m", geo.baseline_m},
             {"camera_height_m", geo.camera_height_m}};
  return geo;
}

/// \brief Totals over the frames of a run.
struct Totals {
  int blind = 0, visible = 0, detected = 0, false_obstacles = 0, structure = 0, duplicates = 0;
  int clear = 0;         ///< frames not blind and without a false obstacle
  int profile_lost = 0;  ///< --adaptive: frames whose road profile was not found
  int tracking = 0;      ///< --track: frames matched in a region around the tracked obstacle
  double abs_range_error = 0.0, max_range_error = 0.0, post_ms = 0.0;
};

/// The frame's score into its JSON (with each detection's class) and the totals.
void add_score(const sm::highway::Frame& frame, const sm::highway::FrameScore& s, json& fj,
               Totals& t, bool whole) {
  json truth = json::array();
  for (const auto& o : frame.obstacles) truth.push_back(obstacle_json(o));
  fj["truth"] = truth;
  fj["travelled_m"] = frame.travelled_m;
  fj["pitch_deg"] = frame.pitch_deg;
  for (std::size_t i = 0; i < s.classes.size(); ++i) {
    fj["obstacles"][i]["class"] = sm::obstacle::to_string(s.classes[i]);
    fj["obstacles"][i]["truth_id"] = s.truth_id[i] > 0 ? json(s.truth_id[i]) : json(nullptr);
  }
  fj["score"] = {{"visible", s.visible},
                 {"detected", s.detected},
                 {"duplicates", s.duplicates},
                 {"false_obstacles", s.false_obstacles},
                 {"structure", s.structure},
                 {"range_error", s.range_error},
                 {"height_error_m", s.height_error}};
  t.visible += s.visible;
  t.detected += s.detected;
  t.false_obstacles += s.false_obstacles;
  t.structure += s.structure;
  t.duplicates += s.duplicates;
  t.clear += whole && !s.blind && s.false_obstacles == 0;  // a tracking frame saw a region only
  for (double e : s.range_error) {
    t.abs_range_error += std::abs(e);
    t.max_range_error = std::max(t.max_range_error, std::abs(e));
  }
}

/// The DSP's loop after a frame: the road profile read from it and the offsets programmed for the
/// next one, into the frame's JSON (`adaptive`) and the totals.
void adaptive_update(sm::road::RoadTracker& tracker, const sm::highway::Processed& p,
                     const sm::obstacle::Geometry& nominal, json& adaptive, Totals& t) {
  // The profile detector has read the frame's profile already (same offsets, planes, options).
  const sm::road::Profile& prof =
      p.profile ? tracker.update(*p.profile) : tracker.update(p.disparity, p.confidence.combined);
  constexpr double kDeg = 180 / 3.14159265358979323846;
  adaptive["profile_found"] = prof.found;
  adaptive["rows_measured"] = prof.rows_measured;
  adaptive["rows_on_lowest_plane"] = prof.rows_clipped;
  adaptive["horizon_row"] = prof.found ? json(prof.horizon_row) : json(nullptr);
  adaptive["pitch_deg"] =
      prof.found ? json(std::atan((prof.horizon_row - nominal.cy) / nominal.focal_px) * kDeg)
                 : json(nullptr);
  if (!prof.found) adaptive["reason"] = prof.reason;
  adaptive["next_offsets"] = sm::road::to_string(tracker.state());
  t.profile_lost += !prof.found;
}

/// One frame: process, score (scene), print, stage its pictures; returns its JSON.
/// \brief The DSP's loops of a run: the road profile (--adaptive), the tracked obstacle
/// (--track) with the road of the last whole frame, and every frame's configuration.
struct Loops {
  sm::road::RoadTracker* road = nullptr;
  sm::track::Tracker* track = nullptr;
  std::vector<double> last_road;         ///< road disparity per row of the last whole frame
  sm::road::Profile last_profile;        ///< its profile
  std::vector<sm::FrameConfig> configs;  ///< what the gc matched, frame by frame
};

/// The last whole frame's road profile moved by `shift` px of disparity (a pitch change):
/// d = s (y - horizon) + residual moves the horizon by -shift / s.
sm::road::Profile moved_profile(sm::road::Profile p, double shift) {
  for (double& d : p.disp) {
    if (std::isfinite(d)) d += shift;
  }
  p.horizon_row -= shift / p.slope;
  return p;
}

/// --track: the frame's configuration, its JSON, and the next one from its detection.
void track_update(const sm::highway::Processed& p, const sm::highway::Machine& machine,
                  const Setup& s, Loops& loops, json& fj) {
  const sm::FrameConfig& fc = machine.frame();
  fj["tracking"] = {{"mode", sm::track::to_string(loops.track->mode())},
                    {"region", {fc.x0, fc.y0, fc.width, fc.height}},
                    {"planes", {fc.first, fc.planes}}};
  if (loops.track->mode() == sm::track::Mode::kFull) {  // the road for the tracking frames
    sm::road::ProfileOptions po;
    po.min_confidence = s.dopt.min_confidence;
    loops.last_profile = p.profile ? *p.profile
                                   : sm::road::estimate(p.disparity, p.confidence.combined,
                                                        machine.row_base16(), fc.planes, po);
    loops.last_road = loops.last_profile.road_disparity();
  }
  loops.track->update(p.detection, p.disparity, machine.row_base16());
  fj["tracking"]["next"] = {{"mode", sm::track::to_string(loops.track->mode())},
                            {"reason", loops.track->reason()}};
}

json run_frame(const DetectCliOptions& o, const Setup& s, sm::highway::Machine& machine,
               Loops& loops, int f, sm::io::OutputTransaction& out, Totals& t) {
  sm::highway::Frame frame;
  if (s.use_scene) frame = sm::highway::render_frame(s.spec, f);
  json adaptive;
  sm::obstacle::Geometry geo;
  sm::road::RoadTracker* tracker = loops.road;
  const bool tracking = loops.track != nullptr && loops.track->mode() == sm::track::Mode::kTracking;
  if (loops.track != nullptr) machine.program_frame(loops.track->next());
  if (tracker != nullptr) {
    machine.program_rows(tracker->offsets());
    geo = tracker->geometry();
    adaptive = {{"offsets", sm::road::to_string(tracker->state())}};
  }
  loops.configs.push_back(machine.frame());
  const sm::highway::Processed p =
      machine.process(s.use_scene ? frame.views.images : s.cams, s.dopt, s.ropt, o.method,
                      tracker != nullptr ? &geo : nullptr, tracking ? &loops.last_road : nullptr);
  // the road profile is read from whole frames; a tracking frame gives the last one moved by
  // the pitch change it measured
  if (tracker != nullptr && !tracking) {
    adaptive_update(*tracker, p, machine.geometry(), adaptive, t);
  } else if (tracker != nullptr && p.road_shift_px && loops.last_profile.found) {
    tracker->update(moved_profile(loops.last_profile, *p.road_shift_px));
    adaptive["road_moved_px"] = *p.road_shift_px;
    adaptive["next_offsets"] = sm::road::to_string(tracker->state());
  } else if (tracker != nullptr) {
    adaptive["next_offsets"] = "held (tracking frame without a road measure)";
  }
  json track_json;
  if (loops.track != nullptr) track_update(p, machine, s, loops, track_json);
  t.tracking += tracking;
  const sm::obstacle::Detection& det = p.detection;
  t.post_ms += p.post_ms;
  sm::highway::FrameScore sc;
  if (s.use_scene) sc = sm::highway::score(frame, det, s.ms.window / 2 + 1);
  const std::string stem =
      (fs::path(o.out_dir) /
       (s.frames > 1 ? o.prefix + "_f" + std::to_string(1000 + f).substr(1) : o.prefix))
          .string();
  const int top16 = machine.row_base16().back() + sm::limits::kSubpix * (s.ms.disparities - 1);
  out.add_png(stem + "_obstacles.png", sm::obstacle::overlay(p.base, det, sc.classes));
  out.add_png(stem + "_confidence.png", sm::obstacle::confidence_image(p.confidence.combined));
  out.add_png(stem + "_disparity_color.png",
              sm::io::colorize_disparity(sm::obstacle::to_disparity16(p.disparity), top16));
  out.add_png(stem + "_free_space.png", sm::obstacle::free_space_image(p.base, det));
  json fj = sm::obstacle::to_json(det);
  fj["frame"] = f;
  if (tracker != nullptr) fj["adaptive"] = adaptive;
  if (loops.track != nullptr) fj["tracking"] = track_json["tracking"];
  fj["timings_ms"] = {{"pipeline", p.pipeline_ms}, {"post", p.post_ms}};
  fj["outputs"] = {{"obstacles", stem + "_obstacles.png"},
                   {"confidence", stem + "_confidence.png"},
                   {"disparity_color", stem + "_disparity_color.png"},
                   {"free_space", stem + "_free_space.png"}};
  if (s.use_scene) add_score(frame, sc, fj, t, !tracking);
  t.blind += det.blind();
  std::printf("  frame %d: %s, road seen %.0f %%, %zu detections", f, det.status().c_str(),
              100 * det.road_seen, det.obstacles.size());
  if (s.use_scene) {
    std::printf(" (%d obstacle, %d structure, %d duplicate, %d false)", sc.detected, sc.structure,
                sc.duplicates, sc.false_obstacles);
  }
  std::printf(", post-processing %.1f ms\n", p.post_ms);
  if (det.blind()) {
    std::fflush(stdout);  // the warning after the frame's line, also in a merged log
    std::fprintf(stderr, "warning: frame %d is blind (%s): free range unknown\n", f,
                 det.blind_reason.c_str());
  }
  for (std::size_t i = 0; i < det.obstacles.size(); ++i) {
    const auto& ob = det.obstacles[i];
    std::printf("    %-9s range %6.1f m  height %5.2f m  lateral %6.2f m  box (%d,%d)-(%d,%d)\n",
                s.use_scene ? sm::obstacle::to_string(sc.classes[i]).c_str() : "obstacle",
                ob.range_m, ob.height_m, ob.lateral_m, ob.x0, ob.y0, ob.x1, ob.y1);
  }
  return fj;
}

/// The summary over the frames read (blind ones included: their obstacles count as missed and
/// none of them as a clear road); printed and returned as JSON.
json summary(const Setup& s, const Totals& t) {
  const double frames = s.frames;
  json j{{"frames", s.frames}, {"blind_frames", t.blind}, {"mean_post_ms", t.post_ms / frames}};
  if (s.adaptive) j["profile_lost_frames"] = t.profile_lost;
  j["tracking_frames"] = t.tracking;
  if (!s.use_scene) return j;
  j["visible"] = t.visible;
  j["detected"] = t.detected;
  j["detection_rate"] =
      t.visible > 0 ? json(static_cast<double>(t.detected) / t.visible) : json(nullptr);
  j["false_per_frame"] = t.false_obstacles / frames;
  j["structure_per_frame"] = t.structure / frames;
  j["duplicates_per_frame"] = t.duplicates / frames;
  j["clear_frames"] = t.clear;
  j["mean_abs_range_error"] = t.detected > 0 ? json(t.abs_range_error / t.detected) : json(nullptr);
  j["max_abs_range_error"] = t.detected > 0 ? json(t.max_range_error) : json(nullptr);
  std::printf("  summary over %d frames (%d blind): ", s.frames, t.blind);
  if (t.visible > 0) {
    std::printf("detected %d of %d (%.0f %%), ", t.detected, t.visible,
                100.0 * t.detected / t.visible);
  } else {
    std::printf("no obstacle in the scene, ");
  }
  std::printf(
      "false obstacles %.2f / frame, roadside structure %.2f / frame, duplicates %.2f / frame, "
      "%d of %d frames clear of false obstacles (blind and tracking frames are not)",
      t.false_obstacles / frames, t.structure / frames, t.duplicates / frames, t.clear, s.frames);
  if (t.detected > 0) {
    std::printf(", mean |range error| %.2f %%", 100 * t.abs_range_error / t.detected);
  }
  std::printf("\n");
  // One line for scripts/detection_table: rig range height frames visible detected false
  // structure duplicates blind mean|range error| (the first obstacle's range and height; - -
  // without an obstacle).
  const auto& obs = s.spec.obstacles;
  std::printf("TABLEROW %s %s %s %d %d %d %d %d %d %d %.5f\n",
              sm::highway::to_string(s.spec.rig.shape).c_str(),
              obs.empty() ? "-" : num(obs[0].range_m).c_str(),
              obs.empty() ? "-" : num(obs[0].height_m).c_str(), s.frames, t.visible, t.detected,
              t.false_obstacles, t.structure, t.duplicates, t.blind,
              t.detected > 0 ? t.abs_range_error / t.detected : 0.0);
  return j;
}

/// The machine a --board must match.
sm::cli::BoardMachine board_machine(const sm::highway::Machine& m) {
  const sm::PipelineParams& p = m.config().params;
  return {p.num_cameras, p.width, p.height, p.disparities, p.window};
}

int cmd_detect(const DetectCliOptions& o, const Given& given) {
  // ---- gather and check every input before anything is written
  check_combinations(o, given);
  Setup s;
  s.use_scene = given("--scene");
  s.adaptive = o.adaptive;
  detector_options(o, given, s);
  std::vector<sm::lut::Baseline> baselines;
  sm::obstacle::Geometry geo;
  if (s.use_scene) {
    scene_setup(o, s);
  } else {
    geo = image_setup(o, given, s, baselines);
  }
  sm::highway::Machine machine = s.use_scene
                                     ? sm::highway::Machine(s.spec.rig, s.ms)
                                     : sm::highway::Machine(s.cams[0].width(), s.cams[0].height(),
                                                            baselines, geo, s.ms, o.min_disparity);

  if (given("--board")) {
    if (!sm::cli::frame_rate_hook().check) {
      throw InputError("--board = '" + o.board +
                       "': this build has no board models (configure with SystemC)");
    }
    sm::cli::frame_rate_hook().check(o.board, board_machine(machine));
  }

  // ---- compute every frame, staging each file; all are renamed only when all are written (an
  // error or exception rolls back: the staged files and the directories made are removed)
  sm::io::OutputTransaction out;
  std::printf("stereomachine detect: %s, %s table, %d disparities, window %d, method %s\n",
              s.use_scene ? ("highway scene, " + sm::highway::to_string(s.spec.rig.shape) +
                             " rig, " + std::to_string(s.spec.obstacles.size()) + " obstacles")
                                .c_str()
                          : (std::to_string(o.images.size()) + " images").c_str(),
              o.table.c_str(), s.ms.disparities, s.ms.window, o.method.c_str());
  json frames_json = json::array();
  Totals t;
  std::unique_ptr<sm::road::RoadTracker> tracker;
  if (o.adaptive) {
    sm::road::TrackerOptions to;
    to.planes = s.ms.disparities;
    to.below_px = s.ms.below_px;
    to.profile.min_confidence = o.min_confidence;
    tracker = std::make_unique<sm::road::RoadTracker>(machine.geometry(),
                                                      machine.config().params.height, to);
  }
  const sm::PipelineParams& mp = machine.config().params;
  std::unique_ptr<sm::track::Tracker> track;
  if (o.track)
    track = std::make_unique<sm::track::Tracker>(mp.width, mp.height, mp.disparities, s.topt);
  Loops loops{tracker.get(), track.get(), {}, {}};
  for (int f = 0; f < s.frames; ++f) {
    frames_json.push_back(run_frame(o, s, machine, loops, f, out, t));
  }
  json simulated = nullptr;
  if (given("--board")) {
    std::printf("  simulating the %d frames' configurations on board %s\n", s.frames,
                o.board.c_str());
    simulated = sm::cli::frame_rate_hook().run(o.board, board_machine(machine), loops.configs);
    const json& per = simulated["fps_per_frame"];
    for (std::size_t f = 0; f < per.size(); ++f) frames_json[f]["simulated_fps"] = per[f];
    if (simulated["mean_fps"].is_number()) {
      std::printf("  simulated frame rate %.1f frames/s (mean over frames 1..%d; limit %s)\n",
                  simulated["mean_fps"].get<double>(), s.frames - 1,
                  simulated["limit"].get<std::string>().c_str());
    }
  }
  json report{
      {"tool", "stereomachine detect"},
      {"input", s.input},
      {"machine",
       {{"table", o.adaptive ? "row offsets (adaptive)" : o.table},
        {"adaptive", o.adaptive},
        {"disparities", s.ms.disparities},
        {"below_px", s.ms.table == sm::highway::TableKind::kRoadPlane || o.adaptive
                         ? json(s.ms.below_px)
                         : json(nullptr)},
        {"window", s.ms.window},
        {"subpixel", s.ms.subpixel},
        {"min_disparity", o.min_disparity}}},
      {"detector",
       {{"method", o.method},
        {"min_height_m", o.method != "rows" ? json(o.min_height_m) : json(nullptr)},
        {"min_confidence", o.min_confidence},
        {"min_range_m", o.min_range_m},
        {"max_range_m", o.max_range_m},
        {"min_pixels", o.min_pixels},
        {"max_lateral_m", s.dopt.max_lateral_m ? json(*s.dopt.max_lateral_m) : json(nullptr)},
        {"row_fraction", o.method == "rows" ? json(o.row_fraction) : json(nullptr)},
        {"min_road_seen", o.min_road_seen}}},
      {"frames", frames_json}};
  report["summary"] = summary(s, t);
  report["summary"]["mean_simulated_fps"] =
      simulated.is_null() ? json(nullptr) : simulated["mean_fps"];
  report["simulated"] = simulated.is_null() ? json("not simulated: no --board given") : simulated;
  const std::string f_json = (fs::path(o.out_dir) / (o.prefix + "_obstacles.json")).string();
  out.add(f_json, report.dump(2) + "\n");
  out.commit();
  std::printf("  wrote %s and the PNGs beside it\n", f_json.c_str());
  return 0;
}

constexpr double kBig = 1e6;

/// A number option checked by CLI11 (empty, NaN, +/-inf and values outside [lo, hi] refused; the
/// range shows in --help), its unit after the help text; with its default shown.
template <typename T>
CLI::Option* number(CLI::App& sub, const std::string& names, T& var, const std::string& help,
                    Range r, const std::string& unit = "") {
  return sub.add_option(names, var, help + (unit.empty() ? "" : ", " + unit))
      ->check(sm::cli::in_range(r.lo, r.hi))
      ->capture_default_str();
}

CLI::Option* word(CLI::App& sub, const std::string& names, std::string& var,
                  const std::string& help) {
  return sub.add_option(names, var, help)->check(sm::cli::non_empty())->capture_default_str();
}

/// The built-in scene's options (refused with camera images).
void scene_options(CLI::App& sub, DetectCliOptions& r) {
  word(sub, "--scene", r.scene, "built-in scene instead of images: highway");
  word(sub, "--rig", r.rig, "scene: three cameras in a 'line' or an 'L'");
  word(sub, "--kind", r.kind, "scene: obstacle kind, box or cone");
  number(sub, "--range", r.range_m, "scene: obstacle range at frame 0", kObstacleRange, "m");
  number(sub, "--height", r.height_m, "scene: obstacle height", kObstacleHeight, "m");
  number(sub, "--obstacle-width", r.obstacle_width_m, "scene: obstacle width", kObstacleWidth, "m");
  number(sub, "--lateral", r.lateral_m, "scene: obstacle centre right of the camera", kLateral,
         "m");
  sub.add_option("--obstacle", r.obstacles,
                 "scene: kind,range,height,width,lateral of one obstacle, in the ranges of "
                 "--kind, --range, --height, --obstacle-width, --lateral (repeat; replaces them)");
  sub.add_flag("--no-obstacle", r.no_obstacle,
               "scene: no obstacle at all (false-alarm runs: every detection is structure or "
               "false)");
  number(sub, "--frames", r.frames, "scene: frames of the moving vehicle", {1, 100000});
  number(sub, "--speed", r.speed_mps, "scene: vehicle speed (30 frames/s)", {0, 100}, "m/s");
  number(sub, "--pitch-jitter", r.pitch_jitter_deg, "scene: s.d. of the random per-frame pitch",
         {0, 2}, "degrees");
  number(sub, "--pitch-amplitude", r.pitch_amplitude_deg,
         "scene: amplitude of a sinusoidal pitch motion (nose up > 0), on top of the jitter",
         {0, 5}, "degrees");
  number(sub, "--pitch-hz", r.pitch_hz, "scene: frequency of the pitch motion", {0.01, 10}, "Hz");
  sub.add_option("--grade", r.grades,
                 "scene: the road climbs PCT % (negative: descends) from the matching --grade-at "
                 "on (repeat: a crest is a rise then a fall), -10..10")
      ->check(sm::cli::in_range(-10, 10));
  sub.add_option("--grade-at", r.grades_at,
                 "scene: where the matching --grade starts, m along the road from the vehicle's "
                 "start (increasing), 0..10000")
      ->check(sm::cli::in_range(0, 10000));
  number(sub, "--grade-transition", r.grade_transition_m,
         "scene: length of the vertical curve joining two grades, centred on --grade-at (0: a "
         "kink)",
         {0, 1000}, "m");
  sub.add_option("--curve-radius", r.curve_radius_m,
                 "scene: radius of a curve the road follows, m (> 0 right, < 0 left, |R| >= 50; "
                 "default: straight)")
      ->check(sm::cli::in_range(-1e6, 1e6));
  number(sub, "--noise", r.noise, "scene: sensor noise", {0, 50}, "grey levels");
  number(sub, "--supersample", r.supersample, "scene: rays per pixel per axis", {1, 8});
  sub.add_flag("--no-rails", r.no_rails, "scene: no guard rails");
  sub.add_flag("--no-markings", r.no_markings, "scene: no lane markings");
  number(sub, "--seed", r.seed, "scene: textures, noise and pitch", {0, 4294967295.0});
}

void add_options(CLI::App& sub, DetectCliOptions& r) {
  sub.add_option("images", r.images, "camera images, base first (2..6)")
      ->check(sm::cli::non_empty());
  sub.add_option("-b,--baseline", r.baselines,
                 "images: baseline bx,by of each non-base image in order, in unit baselines: a "
                 "point at x in the base appears at x - bx*d (repeat the option)");
  number(sub, "--focal-px", r.focal_px, "images: focal length of the base camera", {1, kBig}, "px");
  sub.add_option("--cx", r.cx, "images: principal point x, px (default: the image centre)")
      ->check(sm::cli::in_range(0, kBig));
  sub.add_option("--cy", r.cy, "images: principal point y, px (default: the image centre)")
      ->check(sm::cli::in_range(0, kBig));
  number(sub, "--downscale", r.downscale, "images: integer area downscale", {1, 8});
  number(sub, "--min-disparity", r.min_disparity, "images, rectified table: disparity of plane 0",
         {0, 1024}, "px");
  number(sub, "--baseline-m", r.baseline_m, "length of the unit baseline", {0.01, 10}, "m");
  number(sub, "--camera-height", r.camera_height_m, "camera height above the road", {0.2, 20}, "m");
  scene_options(sub, r);
  word(sub, "--table", r.table,
       "geometry compensation: 'rectified' (disparity 0.. from the horizon) or 'road' (planes "
       "around the road plane, Williamson (1997) 3.3.2)");
  number(sub, "-d,--disparities", r.disparities, "disparity planes searched", {1, 256});
  number(sub, "--below", r.below_px, "road table: planes below the road plane, < --disparities",
         {0, 255});
  number(sub, "-w,--window", r.window, "odd SSAD window side", {1, 13});
  sub.add_flag("--adaptive", r.adaptive,
               "the DSP reads the road profile (v-disparity) of every frame and programs the next "
               "frame's row offsets (plane k at row y searches offset(y) + k) from it, the pitch "
               "predicted one frame ahead; --below planes stay under the predicted road (default "
               "16)");
  sub.add_flag("--track", r.track,
               "tracking mode: after a frame with an obstacle the machine matches only a region "
               "around the nearest one and the planes it spans (docs/postprocessing.md "
               "\"Tracking\"); the whole frame again when it is lost and every "
               "--track-full-every frames");
  number(sub, "--track-margin", r.track_margin,
         "tracking: px the region extends the obstacle's box", {0, 2048}, "px");
  number(sub, "--track-grow", r.track_grow,
         "tracking: and this share of the box's size on every side", {0, 10});
  number(sub, "--track-planes-margin", r.track_planes_margin,
         "tracking: disparity searched beyond the obstacle's on both sides, at every row of the "
         "region",
         {1, 256}, "px");
  number(sub, "--track-full-every", r.track_full_every,
         "tracking: every Nth frame is whole (new obstacles, the road); 0: only after a loss",
         {0, 100000});
  number(sub, "--track-lateral", r.track_lateral_m,
         "tracking: the tracked obstacle is the nearest within this distance of the vehicle's "
         "axis",
         {0.01, 100}, "m");
  word(sub, "--board", r.board,
       "board file (configs/*.yaml) of the machine: every frame's configuration runs on its "
       "cycle models and the simulated frame rate per frame and its mean are reported");
  sub.add_flag("--no-subpixel", r.no_subpixel, "integer disparities");
  word(sub, "--method", r.method,
       "detector: 'plane' (Hough ground plane, Williamson (1997)), 'rows' (row accumulation, "
       "docs/references.md) or 'profile' (heights over the frame's v-disparity road profile: "
       "grades)");
  number(sub, "--min-height", r.min_height_m,
         "plane, profile: obstacle pixels above the road (below 4 m, the highest obstacle)",
         {0.01, 3.9}, "m");
  number(sub, "--min-confidence", r.min_confidence,
         "combined confidence below which pixels are not processed", {0, 1});
  number(sub, "--min-range", r.min_range_m, "nearest processed range, < --max-range", {0.1, 1000},
         "m");
  number(sub, "--max-range", r.max_range_m, "farthest processed range", {0.1, 1000}, "m");
  number(sub, "--min-pixels", r.min_pixels, "smallest obstacle", {1, kBig}, "px");
  sub.add_option("--max-lateral", r.max_lateral_m,
                 "ignore obstacles farther to the side, m (default: no limit)")
      ->check(sm::cli::in_range(0.1, 100));
  number(sub, "--row-fraction", r.row_fraction,
         "rows: share of a row's pixels that makes a disparity ground", {0.01, 1});
  number(sub, "--min-road-seen", r.min_road_seen,
         "share of the road region (rows of the level road between --min-range and --max-range) "
         "that must be processed, else the frame is blind",
         {0, 1});
  word(sub, "-o,--out", r.out_dir, "output directory");
  word(sub, "--prefix", r.prefix, "output file prefix (no '/')");
}

const sm::cli::Registrar kDetect(
    "detect",
    "Obstacle detection: the golden pipeline, then sub-pixel disparity, confidence and the "
    "ground-plane (or row-accumulation) detector, on camera images (base first, with --baseline) "
    "or on the built-in highway scene (--scene highway); writes PREFIX_obstacles.png (obstacles "
    "red, roadside structure yellow, unprocessed tinted blue, with a legend), "
    "PREFIX_confidence.png (with a colour bar), PREFIX_disparity_color.png, "
    "PREFIX_free_space.png and PREFIX_obstacles.json, all or none",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<DetectCliOptions>();
      auto given = std::make_shared<Given>(sub);
      sub.footer(
          "Examples:\n"
          "  stereomachine detect --scene highway --range 100 --height 0.2 --rig L --frames 5 "
          "-o out/detect\n"
          "  stereomachine detect --scene highway --obstacle cone,60,0.4,0.3,-1.8 "
          "--obstacle box,100,0.2,0.5,0 --method rows\n"
          "  stereomachine detect --scene highway --no-obstacle --frames 30   (false alarms)\n"
          "  stereomachine detect --scene highway --frames 30 --method rows --pitch-amplitude 2 "
          "--adaptive   (the DSP follows the pitch)\n"
          "  stereomachine detect base.png c1.png c2.png -b 0.5,0 -b 1,0 --focal-px 3500 "
          "--camera-height 2 -o out/road\n"
          "Every frame has a status: ok, or blind (the ground plane not found, or less than "
          "--min-road-seen of the road processed; its free range is unknown). Scene runs score "
          "each detection against the ground truth (obstacle, roadside structure, duplicate, "
          "false) and print a summary (detection rate, false obstacles, structure and duplicates "
          "per frame, blind frames, range error) also stored in the JSON.");
      add_options(sub, *o);
      return [o, given] { return cmd_detect(*o, *given); };
    });

}  // namespace
