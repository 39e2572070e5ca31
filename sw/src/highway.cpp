// SPDX-License-Identifier: MIT
// Synthetic highway scenes (road, lane markings, guard rails, boxes, cones, sky), Williamson's rig,
// moving-vehicle frames with obstacle ground truth, and the road-plane table.
#include "sm/sw/highway.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "sm/golden/limits.hpp"
#include "sm/sw/road_profile.hpp"
#include "sm/sw/text.hpp"

namespace sm::highway {

namespace {

using text::num;

using Eigen::Vector3d;

void check_range(const std::string& field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    throw std::invalid_argument(field + " = " + num(v) + " is out of range [" + num(lo) + ", " +
                                num(hi) + "]");
  }
}

}  // namespace

RigShape parse_rig_shape(const std::string& text) {
  if (text == "line") return RigShape::kLine;
  if (text == "L" || text == "l") return RigShape::kL;
  throw std::invalid_argument("rig = '" + text + "' is not one of line, L");
}

std::string to_string(RigShape shape) { return shape == RigShape::kLine ? "line" : "L"; }

ObstacleKind parse_obstacle_kind(const std::string& text) {
  if (text == "box") return ObstacleKind::kBox;
  if (text == "cone") return ObstacleKind::kCone;
  throw std::invalid_argument("obstacle kind = '" + text + "' is not one of box, cone");
}

namespace {

/// A field, its value and its range, for a table of checks.
struct RangeCheck {
  const char* field;
  double value, lo, hi;
};

void check_all(std::initializer_list<RangeCheck> checks) {
  for (const RangeCheck& c : checks) check_range(c.field, c.value, c.lo, c.hi);
}

}  // namespace

void RigSpec::validate() const {
  check_all({{"rig width", double(width), 16, limits::kMaxWidth},
             {"rig height", double(height), 16, limits::kMaxHeight},
             {"rig focal_mm", focal_mm, 1, 1000},
             {"rig sensor_width_mm", sensor_width_mm, 0.5, 100},
             {"rig baseline_m", baseline_m, 0.01, 10},
             {"rig camera_height_m", camera_height_m, 0.2, 20},
             {"rig noise_sigma", noise_sigma, 0, 50},
             {"rig supersample", double(supersample), 1, 8},
             {"rig focal_px", focal_px(), 10, 1e6}});
}

std::vector<lut::Baseline> RigSpec::baselines() const {
  if (shape == RigShape::kLine) return {lut::Baseline{0.5, 0}, lut::Baseline{1, 0}};
  return {lut::Baseline{1, 0}, lut::Baseline{0, 0.5}};
}

void SceneSpec::validate(int frames) const {
  rig.validate();
  check_all({{"lane_width_m", lane_width_m, 2, 6},
             {"speed_mps", speed_mps, 0, 100},
             {"frame_rate", frame_rate, 1, 1000},
             {"pitch_jitter_deg", pitch_jitter_deg, 0, 2},
             {"pitch_amplitude_deg", pitch_amplitude_deg, 0, 5},
             {"pitch_hz", pitch_hz, 0.01, 10},
             {"grade_transition_m", grade_transition_m, 0, 1000}});
  for (std::size_t i = 0; i < grades.size(); ++i) {
    const std::string g = "grade " + std::to_string(i) + " ";
    check_range(g + "at_m", grades[i].at_m, 0, 10000);
    check_range(g + "pct", grades[i].pct, -10, 10);
    if (i > 0 && !(grades[i].at_m > grades[i - 1].at_m &&
                   grades[i].at_m - grades[i - 1].at_m >= grade_transition_m)) {
      throw std::invalid_argument(
          g + "at_m = " + num(grades[i].at_m) + " must exceed the previous change's at_m = " +
          num(grades[i - 1].at_m) + " by at least grade_transition_m = " + num(grade_transition_m) +
          " (vertical curves do not overlap)");
    }
  }
  if (curve_radius_m) {
    const double r = *curve_radius_m;
    if (!(std::abs(r) >= 50 && std::abs(r) <= 1e6)) {
      throw std::invalid_argument("curve_radius_m = " + num(r) +
                                  " is out of range: |radius| must be in [50, 1e6] m");
    }
  }
  check_range("frames", frames, 1, 100000);
  const double travelled = (frames - 1) * speed_mps / frame_rate;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const ObstacleSpec& o = obstacles[i];
    const std::string p = "obstacle " + std::to_string(i) + " ";
    check_range(p + "range_m", o.range_m, 5, 1000);
    check_range(p + "height_m", o.height_m, 0.01, 5);
    check_range(p + "width_m", o.width_m, 0.05, 10);
    check_range(p + "lateral_m", o.lateral_m, -50, 50);
    if (o.range_m - travelled < 5) {
      throw std::invalid_argument(p + "range_m = " + num(o.range_m) +
                                  ": the vehicle comes within " + num(o.range_m - travelled) +
                                  " m of it by frame " + std::to_string(frames - 1) +
                                  " (at least 5 m needed)");
    }
  }
  if (obstacles.size() >= kRailId) {
    throw std::invalid_argument("obstacles = " + std::to_string(obstacles.size()) +
                                " is out of range [0, " + std::to_string(kRailId - 1) + "]");
  }
}

namespace {

/// The grade profile as knots (z, grade %) joined linearly, constant beyond the ends: every
/// change gives the knots (at - T/2, previous grade) and (at + T/2, its grade).
std::vector<std::pair<double, double>> grade_knots(const SceneSpec& spec) {
  std::vector<std::pair<double, double>> k;
  double prev = 0.0;
  const double half = spec.grade_transition_m / 2;
  for (const GradeChange& g : spec.grades) {
    k.emplace_back(g.at_m - half, prev);
    k.emplace_back(g.at_m + half, g.pct);
    prev = g.pct;
  }
  return k;
}

double grade_at(const std::vector<std::pair<double, double>>& k, double z) {
  if (k.empty() || z < k.front().first) return 0.0;
  for (std::size_t i = 0; i + 1 < k.size(); ++i) {
    const auto [z0, g0] = k[i];
    const auto [z1, g1] = k[i + 1];
    if (z >= z0 && z < z1) return z1 > z0 ? g0 + (g1 - g0) * (z - z0) / (z1 - z0) : g1;
  }
  return k.back().second;
}

/// The integral of the grade (as a fraction) from 0 to z: exact trapezoids between the knots.
double rise_at(const std::vector<std::pair<double, double>>& k, double z) {
  const double lo = std::min(0.0, z), hi = std::max(0.0, z);
  std::vector<double> pts{lo, hi};
  for (const auto& p : k) {
    if (p.first > lo && p.first < hi) pts.push_back(p.first);
  }
  std::sort(pts.begin(), pts.end());
  double area = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double a = pts[i], b = pts[i + 1];
    if (!(b > a)) continue;
    area += (b - a) * (grade_at(k, a) + grade_at(k, std::nextafter(b, a))) / 2;
  }
  return (z >= 0 ? area : -area) / 100;
}

}  // namespace

double road_grade_pct(const SceneSpec& spec, double z) { return grade_at(grade_knots(spec), z); }

double road_rise_m(const SceneSpec& spec, double z) { return rise_at(grade_knots(spec), z); }

namespace {

/// The road's geometry seen from the vehicle at travelled_m: height (y, down) and lateral bend of
/// the lane centre at z.
struct RoadShape {
  const SceneSpec& spec;
  double z_v;
  double bend;  ///< 1 / radius, 0 on a straight road
  double y(double z) const { return spec.rig.camera_height_m - road_rise_m(spec, z); }
  double x(double z) const { return bend * (z - z_v) * (z - z_v) / 2; }
  bool straight_level() const { return bend == 0 && spec.grades.empty(); }
};

/// The road: one plane piece per grade, every piece with the lane lines.
void add_road(const RoadShape& road, render::Scene& s) {
  const SceneSpec& spec = road.spec;
  // Asphalt: fine grain (2 cm) to patches (2.5 m), coarser octaves weigh 0.65 of the finer one.
  render::Plane piece;
  piece.texture =
      render::Texture{spec.seed * 7u + 1u, 0.02, 8, 100.0, 45.0, Rgb{255, 255, 255}, 0.65};
  if (spec.lane_markings) {
    const double half = spec.lane_width_m / 2;
    for (double x : {-half, half, -3 * half, 3 * half}) {
      const bool edge = std::abs(x) > half;  // solid edge lines, dashed lane lines (3 m, 9 m gap)
      render::Marking m;
      m.x0 = x - (edge ? 0.1 : 0.075);
      m.x1 = x + (edge ? 0.1 : 0.075);
      m.z0 = -100;
      m.z1 = 1e5;
      m.dash = edge ? 0.0 : 3.0;
      m.gap = edge ? 0.0 : 9.0;
      m.bend = road.bend;
      m.bend_z0 = road.z_v;
      piece.markings.push_back(m);
    }
  }
  // Piece boundaries: the knots of the profile, and every 4 m along the vertical curves.
  const auto knots = grade_knots(spec);
  std::vector<double> bounds;
  for (std::size_t i = 0; i < knots.size(); ++i) {
    bounds.push_back(knots[i].first);
    if (i % 2 == 1) continue;  // a vertical curve runs from knot i to knot i + 1
    const double len = knots[i + 1].first - knots[i].first;
    const int n = static_cast<int>(std::ceil(len / 4.0));
    for (int j = 1; j < n; ++j) bounds.push_back(knots[i].first + len * j / n);
  }
  bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i <= bounds.size(); ++i) {
    const double z0 = i == 0 ? -kInf : bounds[i - 1];
    const double z1 = i == bounds.size() ? kInf : bounds[i];
    // The chord of the exact profile (the constant grade on the unbounded end pieces).
    const double anchor = std::isfinite(z0) ? z0 : (std::isfinite(z1) ? z1 : 0.0);
    const double slope = std::isfinite(z0) && std::isfinite(z1)
                             ? (road_rise_m(spec, z1) - road_rise_m(spec, z0)) / (z1 - z0)
                             : road_grade_pct(spec, std::isfinite(z0) ? z0 : z1 - 1.0) / 100;
    piece.point = Vector3d(0, road.y(anchor), anchor);
    piece.normal = Vector3d(0, -1, -slope).normalized();
    piece.z_min = z0;
    piece.z_max = z1;
    s.planes.push_back(piece);
  }
}

/// Guard rails: a W-beam 0.5..0.8 m above the road with posts every 2 m on each side; on a
/// curved or graded road beams of straight pieces (0.5 m near the vehicle, growing to 10 m)
/// following the road, without posts.
void add_rails(const RoadShape& road, render::Scene& s) {
  const SceneSpec& spec = road.spec;
  const double h = spec.rig.camera_height_m;
  const double x_in = 1.5 * spec.lane_width_m + 1.0;
  const render::Texture steel{spec.seed * 7u + 3u, 0.05, 4, 150.0, 35.0, Rgb{255, 255, 255}, 0.5};
  for (int side = -1; side <= 1; side += 2) {
    const double xa = side * x_in, xb = side * (x_in + 0.1);
    if (road.straight_level()) {
      render::Box beam;
      beam.lo = Vector3d(std::min(xa, xb), h - 0.8, -50);
      beam.hi = Vector3d(std::max(xa, xb), h - 0.5, 5000);
      beam.texture = steel;
      beam.id = kRailId;
      s.boxes.push_back(beam);
      render::Box post;  // posts behind the beam every 2 m
      const double pa = side * (x_in + 0.1), pb = side * (x_in + 0.25);
      post.lo = Vector3d(std::min(pa, pb), h - 0.75, -50);
      post.hi = Vector3d(std::max(pa, pb), h, -49.85);
      post.texture = steel;
      post.texture.mean = 110;
      post.id = kRailId;
      post.repeat_count = 2000;
      post.repeat_z = 2.0;
      s.boxes.push_back(post);
      continue;
    }
    for (double z = road.z_v - 20; z < road.z_v + 1000;) {
      const double len = std::clamp(0.5 + 0.02 * std::abs(z - road.z_v), 0.5, 10.0);
      const double zc = z + len / 2, dx = road.x(zc);
      render::Box beam;
      beam.lo = Vector3d(std::min(xa, xb) + dx, road.y(zc) - 0.8, z);
      beam.hi = Vector3d(std::max(xa, xb) + dx, road.y(zc) - 0.5, z + len);
      beam.texture = steel;
      beam.id = kRailId;
      s.boxes.push_back(beam);
      z += len;
    }
  }
}

}  // namespace

render::Scene make_scene(const SceneSpec& spec, double travelled_m) {
  const RoadShape road{spec, travelled_m, spec.curve_radius_m ? 1.0 / *spec.curve_radius_m : 0.0};
  render::Scene s;
  s.sky = 200.0;
  add_road(road, s);
  if (spec.guard_rails) add_rails(road, s);
  for (std::size_t i = 0; i < spec.obstacles.size(); ++i) {
    const ObstacleSpec& o = spec.obstacles[i];
    const auto id = static_cast<std::uint16_t>(i + 1);
    const std::uint32_t tseed = spec.seed * 7u + 101u * static_cast<std::uint32_t>(i + 1);
    const double lateral = o.lateral_m + road.x(o.range_m), ground = road.y(o.range_m);
    if (o.kind == ObstacleKind::kBox) {  // debris: a textured crate
      render::Box b;
      const double depth = std::clamp(o.width_m, 0.1, 0.5);
      b.lo = Vector3d(lateral - o.width_m / 2, ground - o.height_m, o.range_m);
      b.hi = Vector3d(lateral + o.width_m / 2, ground, o.range_m + depth);
      b.texture = render::Texture{tseed, 0.02, 4, 130.0, 60.0, Rgb{235, 200, 160}, 0.5};
      b.id = id;
      s.boxes.push_back(b);
    } else {  // traffic cone: orange, smooth, with a white collar
      render::Cone c;
      c.base = Vector3d(lateral, ground, o.range_m + o.width_m / 2);
      c.base_radius = o.width_m / 2;
      c.top_radius = 0.15 * o.width_m / 2;
      c.height = o.height_m;
      c.texture = render::Texture{tseed, 0.01, 3, 150.0, 25.0, Rgb{255, 120, 30}, 0.5};
      c.id = id;
      s.cones.push_back(c);
    }
  }
  return s;
}

Frame render_frame(const SceneSpec& spec, int frame) {
  spec.validate(frame + 1);
  if (frame < 0) throw std::invalid_argument("frame = " + std::to_string(frame) + " must be >= 0");
  Frame f;
  f.travelled_m = frame * spec.speed_mps / spec.frame_rate;
  if (spec.pitch_jitter_deg > 0) {
    std::mt19937 rng(spec.seed * 1000003u + static_cast<std::uint32_t>(frame) * 7919u + 17u);
    std::normal_distribution<double> pitch(0.0, spec.pitch_jitter_deg);
    f.pitch_deg = pitch(rng);
  }
  constexpr double kPi = 3.14159265358979323846;
  f.pitch_deg +=
      spec.pitch_amplitude_deg * std::sin(2 * kPi * spec.pitch_hz * frame / spec.frame_rate);
  f.grade_pct = road_grade_pct(spec, f.travelled_m);
  render::Rig& rig = f.rig;
  rig.width = spec.rig.width;
  rig.height = spec.rig.height;
  rig.focal_px = spec.rig.focal_px();
  rig.baseline_m = spec.rig.baseline_m;
  rig.cameras = spec.rig.baselines();
  rig.supersample = spec.rig.supersample;
  rig.noise_sigma = spec.rig.noise_sigma;
  rig.noise_seed = spec.seed * 2654435761u + static_cast<std::uint32_t>(frame) * 40503u + 5u;
  rig.position = Vector3d(0, -road_rise_m(spec, f.travelled_m), f.travelled_m);
  // The vehicle stands on the road under it: nose up on a climb, plus its own pitch motion.
  const double pitch = f.pitch_deg * kPi / 180 + std::atan(f.grade_pct / 100);
  rig.orientation = Eigen::AngleAxisd(pitch, Vector3d::UnitX()).toRotationMatrix();
  f.views = render::render(make_scene(spec, f.travelled_m), rig);
  for (std::size_t i = 0; i < spec.obstacles.size(); ++i) {
    TrueObstacle t;
    t.id = static_cast<std::uint16_t>(i + 1);
    t.spec = spec.obstacles[i];
    t.range_m = t.spec.range_m - f.travelled_m;
    t.x0 = rig.width;
    t.y0 = rig.height;
    f.obstacles.push_back(t);
  }
  const Image<std::uint16_t>& ids = f.views.ids;
  for (int y = 0; y < ids.height(); ++y) {
    for (int x = 0; x < ids.width(); ++x) {
      const int id = ids.at(x, y);
      if (id < 1 || id > static_cast<int>(f.obstacles.size())) continue;
      TrueObstacle& t = f.obstacles[static_cast<std::size_t>(id - 1)];
      ++t.pixels;
      t.x0 = std::min(t.x0, x);
      t.y0 = std::min(t.y0, y);
      t.x1 = std::max(t.x1, x);
      t.y1 = std::max(t.y1, y);
    }
  }
  for (TrueObstacle& t : f.obstacles) {
    if (t.pixels == 0) t.x0 = t.y0 = 0;
  }
  return f;
}

namespace {
void check_baselines(const std::vector<lut::Baseline>& baselines);
}

RoadTable row_offset_table(int w, int hgt, const std::vector<lut::Baseline>& baselines,
                           int disparities, std::vector<std::int32_t> base16) {
  check_baselines(baselines);
  if (base16.size() != static_cast<std::size_t>(std::max(hgt, 0))) {
    throw std::invalid_argument("row offsets = " + std::to_string(base16.size()) + " for " +
                                std::to_string(hgt) + " rows");
  }
  for (std::size_t y = 0; y < base16.size(); ++y) {
    check_range("row offset of row " + std::to_string(y) + " (1/16 px)", base16[y], 0,
                limits::kSubpix * (2048.0 - disparities));
  }
  RoadTable out;
  out.table = GcTable(w, hgt, static_cast<int>(baselines.size()) + 1, disparities);  // checks sizes
  const int m = limits::kGcMargin * limits::kSubpix;
  const long xlo = -m, xhi = std::min(32767, (w - 1) * limits::kSubpix + m);
  const long ylo = -m, yhi = std::min(32767, (hgt - 1) * limits::kSubpix + m);
  for (std::size_t c = 1; c <= baselines.size(); ++c) {
    const lut::Baseline b = baselines[c - 1];
    for (int k = 0; k < disparities; ++k) {
      for (int y = 0; y < hgt; ++y) {
        const double d16 = base16[static_cast<std::size_t>(y)] + double{limits::kSubpix} * k;
        const long dx = std::lround(b.bx * d16), dy = std::lround(b.by * d16);
        const long ys = std::clamp<long>(long{y} * limits::kSubpix - dy, ylo, yhi);
        GcEntry* e = out.table.row(static_cast<int>(c), k, y);
        for (int x = 0; x < w; ++x) {
          const long xs = std::clamp<long>(long{x} * limits::kSubpix - dx, xlo, xhi);
          e[x] = GcEntry{static_cast<std::int16_t>(xs), static_cast<std::int16_t>(ys)};
        }
      }
    }
  }
  out.row_base16 = std::move(base16);
  return out;
}

namespace {

void check_baselines(const std::vector<lut::Baseline>& baselines) {
  check_range("cameras", static_cast<double>(baselines.size() + 1), limits::kMinCameras,
              limits::kMaxCameras);
  for (std::size_t i = 0; i < baselines.size(); ++i) {
    if (!std::isfinite(baselines[i].bx) || !std::isfinite(baselines[i].by)) {
      throw std::invalid_argument("baseline #" + std::to_string(i + 1) + " is not finite");
    }
  }
}

}  // namespace

RoadTable road_plane_table(int width, int height, const std::vector<lut::Baseline>& baselines,
                           double baseline_m, double camera_height_m, double cy, int disparities,
                           int below_px) {
  check_baselines(baselines);
  check_range("road table below_px", below_px, 0, 255);
  check_range("road table disparities", disparities, limits::kMinDisparities,
              limits::kMaxDisparities);
  check_range("road table baseline_m", baseline_m, 1e-3, 1e3);
  check_range("road table camera_height_m", camera_height_m, 1e-2, 1e3);
  check_range("road table height", height, 1, limits::kMaxHeight);
  std::vector<std::int32_t> base16(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    const double g = baseline_m * (y - cy) / camera_height_m;
    base16[static_cast<std::size_t>(y)] = static_cast<std::int32_t>(
        std::lround(limits::kSubpix * std::clamp(g - below_px, 0.0, 2048.0 - disparities)));
  }
  return row_offset_table(width, height, baselines, disparities, std::move(base16));
}

RoadTable road_plane_table(const RigSpec& rig, int disparities, int below_px) {
  rig.validate();
  return road_plane_table(rig.width, rig.height, rig.baselines(), rig.baseline_m,
                          rig.camera_height_m, rig.cy(), disparities, below_px);
}

RoadTable rectified_road_table(int width, int height, const std::vector<lut::Baseline>& baselines,
                               int disparities, int min_disparity) {
  check_baselines(baselines);
  check_range("table disparities", disparities, limits::kMinDisparities, limits::kMaxDisparities);
  check_range("min_disparity", min_disparity, 0, 1024);
  check_range("table height", height, 1, limits::kMaxHeight);
  return row_offset_table(
      width, height, baselines, disparities,
      std::vector<std::int32_t>(static_cast<std::size_t>(height), limits::kSubpix * min_disparity));
}

RoadTable rectified_road_table(const RigSpec& rig, int disparities) {
  rig.validate();
  return rectified_road_table(rig.width, rig.height, rig.baselines(), disparities);
}

// ---------------------------------------------------------------- machine

TableKind parse_table_kind(const std::string& text) {
  if (text == "rectified") return TableKind::kRectified;
  if (text == "road") return TableKind::kRoadPlane;
  throw std::invalid_argument("table = '" + text + "' is not one of rectified, road");
}

std::string to_string(TableKind kind) {
  return kind == TableKind::kRectified ? "rectified" : "road";
}

void MachineSpec::validate() const {
  check_range("disparities", disparities, limits::kMinDisparities, limits::kMaxDisparities);
  check_range("below_px", below_px, 0, 255);
  if (window < limits::kMinWindow || window > limits::kMaxWindow || window % 2 == 0) {
    throw std::invalid_argument("window = " + std::to_string(window) +
                                " is not an odd value in [1, 13]");
  }
}

namespace {
obstacle::Geometry rig_geometry(const RigSpec& rig) {
  rig.validate();
  obstacle::Geometry g;
  g.focal_px = rig.focal_px();
  g.cx = rig.cx();
  g.cy = rig.cy();
  g.baseline_m = rig.baseline_m;
  g.camera_height_m = rig.camera_height_m;
  return g;
}
}  // namespace

Machine::Machine(const RigSpec& rig, const MachineSpec& spec)
    : Machine(rig.width, rig.height, (rig.validate(), rig.baselines()), rig_geometry(rig), spec) {}

Machine::Machine(int width, int height, const std::vector<lut::Baseline>& baselines,
                 const obstacle::Geometry& geometry, const MachineSpec& spec, int min_disparity)
    : spec_(spec), geometry_(geometry), baselines_(baselines) {
  spec_.validate();
  geometry_.validate();
  PipelineParams p;
  p.num_cameras = static_cast<int>(baselines_.size()) + 1;
  p.width = width;
  p.height = height;
  p.disparities = spec_.disparities;
  p.window = spec_.window;
  p.validate();
  RoadTable t =
      spec_.table == TableKind::kRoadPlane
          ? road_plane_table(width, height, baselines_, geometry_.baseline_m,
                             geometry_.camera_height_m, geometry_.cy, spec_.disparities,
                             spec_.below_px)
          : rectified_road_table(width, height, baselines_, spec_.disparities, min_disparity);
  config_ = PipelineConfig::make(p, std::move(t.table));
  table_base16_ = std::move(t.row_base16);
  row_base16_ = table_base16_;
  width_ = width;
  height_ = height;
  min_disparity_ = min_disparity;
  table_kind_ = spec_.table;
  frame_ = FrameConfig::whole(width, height, spec_.disparities);
}

void Machine::program_rows(std::vector<std::int32_t> row_base16) {
  if (table_kind_ != TableKind::kRectified || min_disparity_ != 0) {
    // the row-offset machine: one rectified table from disparity 0, loaded once
    RoadTable t = rectified_road_table(width_, height_, baselines_, spec_.disparities, 0);
    config_ = PipelineConfig::make(config_.params, std::move(t.table));
    table_base16_ = std::move(t.row_base16);
    table_kind_ = TableKind::kRectified;
    min_disparity_ = 0;
  }
  FrameConfig fc = frame_;
  fc.row_offset16 = std::move(row_base16);
  program_frame(std::move(fc));
}

void Machine::program_frame(FrameConfig fc) {
  fc.steps.clear();
  for (const lut::Baseline& b : baselines_) {
    fc.steps.push_back({epi_step_of(b.bx, "baseline bx"), epi_step_of(b.by, "baseline by")});
  }
  fc.validate(width_, height_, spec_.disparities, static_cast<int>(baselines_.size()) + 1);
  std::vector<std::int32_t> base(table_base16_);
  for (std::size_t y = 0; y < base.size(); ++y) {
    base[y] += fc.offset16(static_cast<int>(y)) + limits::kSubpix * fc.first;
  }
  frame_ = std::move(fc);
  row_base16_ = std::move(base);
}

confidence::Options Machine::confidence_options() const {
  confidence::Options o;
  o.sigma = config_.params.log_sigma;
  o.size = config_.params.log_size;
  o.window = config_.params.window;
  o.baselines = baselines_;
  return o;
}

namespace {

/// The region fc of `img` (img itself when the region is the whole image).
Image<float> crop(const Image<float>& img, const FrameConfig& fc) {
  if (fc.whole_region(img.width(), img.height())) return img;
  Image<float> out(fc.width, fc.height);
  for (int j = 0; j < fc.height; ++j) {
    const float* src = img.row(fc.y0 + j) + fc.x0;
    std::copy(src, src + fc.width, out.row(j));
  }
  return out;
}

/// `region` (fc.width x fc.height) in a width x height image at (fc.x0, fc.y0), `fill` around it.
Image<float> paste(Image<float> region, const FrameConfig& fc, int width, int height, float fill) {
  if (fc.whole_region(width, height)) return region;
  Image<float> into(width, height, fill);
  for (int j = 0; j < fc.height; ++j) {
    std::copy(region.row(j), region.row(j) + fc.width, into.row(fc.y0 + j) + fc.x0);
  }
  return into;
}

/// The road of the last whole frame moved to this frame: a pitch change since moves the road's
/// disparity by about the same amount at every row (d = s (y - horizon)), so the road is moved by
/// the median over the region's rows of (the row's median disparity - the road's), rows with at
/// least 8 disparities where the road is known; unchanged when no row qualifies.
std::vector<double> road_in_region(const Image<float>& disp, const FrameConfig& fc,
                                   std::vector<double> road, std::optional<double>& moved) {
  std::vector<double> shifts;
  std::vector<float> v;
  for (int y = fc.y0; y < fc.y0 + fc.height; ++y) {
    const double r = road[static_cast<std::size_t>(y)];
    if (!std::isfinite(r)) continue;
    v.clear();
    for (int x = fc.x0; x < fc.x0 + fc.width; ++x) {
      if (disp.at(x, y) != obstacle::kNoDisparity) v.push_back(disp.at(x, y));
    }
    if (v.size() < 8) continue;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    shifts.push_back(v[v.size() / 2] - r);
  }
  if (shifts.empty()) return road;
  std::nth_element(shifts.begin(), shifts.begin() + static_cast<long>(shifts.size() / 2),
                   shifts.end());
  const double shift = shifts[shifts.size() / 2];
  for (double& r : road) r += shift;
  moved = shift;
  return road;
}

}  // namespace

Processed Machine::process(const std::vector<RgbImage>& cameras,
                           const obstacle::DetectOptions& plane_opt,
                           const obstacle::RowOptions& row_opt, const std::string& method,
                           const obstacle::Geometry* geometry,
                           const std::vector<double>* tracking_road) const {
  if (method != "plane" && method != "rows" && method != "profile") {
    throw std::invalid_argument("method = '" + method + "' is not one of plane, rows, profile");
  }
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  Processed out;
  PipelineTrace trace;
  const auto t0 = Clock::now();
  const FrameConfig& fc = frame_;
  out.mf = run_pipeline(config_, FullTableSource(&config_.table), cameras, fc, 1, &trace);
  const auto t1 = Clock::now();
  out.base = std::move(trace.grey[0]);
  const confidence::Options co = confidence_options();
  out.confidence.texture = confidence::texture(out.base, co);
  // the region's results in the whole image; outside it nothing is matched
  const std::vector<std::int32_t> rows(row_base16_.begin() + fc.y0,
                                       row_base16_.begin() + fc.y0 + fc.height);
  Image<float> d = obstacle::disparity_px(out.mf, rows, spec_.subpixel);
  if (fc.planes < spec_.disparities) {  // a narrowed range: a minimum on its first or last
    for (std::size_t i = 0; i < d.pixels().size(); ++i) {  // plane may lie beyond the range
      const int k = out.mf.data()[i].disp;
      if (k == 0 || k == fc.planes - 1) d.data()[i] = obstacle::kNoDisparity;
    }
  }
  out.disparity = paste(std::move(d), fc, width_, height_, obstacle::kNoDisparity);
  out.confidence.combined =
      paste(confidence::combined(out.mf, crop(out.confidence.texture, fc), co), fc, width_, height_,
            0.0f);
  const obstacle::Geometry& geo = geometry != nullptr ? *geometry : geometry_;
  if (tracking_road != nullptr) {
    obstacle::DetectOptions o = plane_opt;
    o.min_road_seen = 0.0;  // the region holds little road by design
    out.detection = obstacle::detect_profile(
        out.disparity, out.confidence.combined, geo,
        road_in_region(out.disparity, fc, *tracking_road, out.road_shift_px), o);
    out.detection.tracking = true;
    out.detection.free_range_m.assign(out.detection.free_range_m.size(), std::nullopt);
    std::fill(out.detection.free_space.data(),
              out.detection.free_space.data() + out.detection.free_space.size(), 0);
  } else if (method == "profile") {
    road::ProfileOptions po;
    po.min_confidence = plane_opt.min_confidence;
    out.profile =
        road::estimate(out.disparity, out.confidence.combined, row_base16_, frame_.planes, po);
    out.detection = obstacle::detect_profile(out.disparity, out.confidence.combined, geo,
                                             out.profile->road_disparity(), plane_opt);
    if (!out.profile->found) out.detection.blind_reason = out.profile->reason;
  } else {
    out.detection =
        method == "plane"
            ? obstacle::detect(out.disparity, out.confidence.combined, geo, plane_opt)
            : obstacle::detect_rows(out.disparity, out.confidence.combined, geo, row_opt);
  }
  const auto t2 = Clock::now();
  out.confidence.sharpness = paste(confidence::sharpness(out.mf), fc, width_, height_, 0.0f);
  out.confidence.peak_ratio = paste(confidence::peak_ratio(out.mf), fc, width_, height_, 0.0f);
  out.pipeline_ms = ms(t0, t1);
  out.post_ms = ms(t1, t2);
  return out;
}

namespace {

bool boxes_meet(const obstacle::Obstacle& o, const TrueObstacle& t, int grow) {
  return o.x1 >= t.x0 - grow && o.x0 <= t.x1 + grow && o.y1 >= t.y0 - grow && o.y0 <= t.y1 + grow;
}

/// Kuhn's augmenting path from obstacle t: meets[t] lists its detections, match_of[i] the
/// obstacle detection i is matched with (-1 none).
bool augment(std::size_t t, const std::vector<std::vector<std::size_t>>& meets,
             std::vector<int>& match_of, std::vector<char>& seen) {
  for (std::size_t i : meets[t]) {
    if (seen[i]) continue;
    seen[i] = 1;
    if (match_of[i] < 0 || augment(static_cast<std::size_t>(match_of[i]), meets, match_of, seen)) {
      match_of[i] = static_cast<int>(t);
      return true;
    }
  }
  return false;
}

bool box_holds_rail(const obstacle::Obstacle& o, const Image<std::uint16_t>& ids, int grow) {
  for (int y = std::max(0, o.y0 - grow); y <= std::min(ids.height() - 1, o.y1 + grow); ++y) {
    for (int x = std::max(0, o.x0 - grow); x <= std::min(ids.width() - 1, o.x1 + grow); ++x) {
      if (ids.at(x, y) == kRailId) return true;
    }
  }
  return false;
}

}  // namespace

FrameScore score(const Frame& frame, const obstacle::Detection& det, int grow_px) {
  using obstacle::DetectionClass;
  FrameScore s;
  s.blind = det.blind();
  const std::size_t n = det.obstacles.size();
  // Detections by size, largest first: the order in which each obstacle tries them.
  std::vector<std::size_t> by_size(n);
  for (std::size_t i = 0; i < n; ++i) by_size[i] = i;
  std::stable_sort(by_size.begin(), by_size.end(), [&](std::size_t a, std::size_t b) {
    return det.obstacles[a].pixels > det.obstacles[b].pixels;
  });
  std::vector<std::vector<std::size_t>> meets(frame.obstacles.size());
  s.truth_id.assign(n, 0);
  for (std::size_t t = 0; t < frame.obstacles.size(); ++t) {
    if (frame.obstacles[t].pixels == 0) continue;
    ++s.visible;
    for (std::size_t i : by_size) {
      if (!boxes_meet(det.obstacles[i], frame.obstacles[t], grow_px)) continue;
      meets[t].push_back(i);
      if (s.truth_id[i] == 0) s.truth_id[i] = frame.obstacles[t].id;
    }
  }
  std::vector<int> match_of(n, -1);
  for (std::size_t t = 0; t < meets.size(); ++t) {
    std::vector<char> seen(n, 0);
    augment(t, meets, match_of, seen);
  }
  s.classes.assign(n, DetectionClass::kFalse);
  for (std::size_t t = 0; t < frame.obstacles.size(); ++t) {  // errors in obstacle order
    for (std::size_t i = 0; i < n; ++i) {
      if (match_of[i] != static_cast<int>(t)) continue;
      const TrueObstacle& truth = frame.obstacles[t];
      const obstacle::Obstacle& o = det.obstacles[i];
      ++s.detected;
      s.classes[i] = DetectionClass::kObstacle;
      s.truth_id[i] = truth.id;
      s.range_error.push_back((o.range_m - truth.range_m) / truth.range_m);
      s.height_error.push_back(o.height_m - truth.spec.height_m);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (match_of[i] >= 0) continue;
    if (s.truth_id[i] != 0) {
      s.classes[i] = DetectionClass::kDuplicate;
      ++s.duplicates;
    } else if (box_holds_rail(det.obstacles[i], frame.views.ids, grow_px)) {
      s.classes[i] = DetectionClass::kStructure;
      ++s.structure;
    } else {
      ++s.false_obstacles;
    }
  }
  return s;
}

}  // namespace sm::highway
