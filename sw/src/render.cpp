// SPDX-License-Identifier: MIT
// Ray-casting renderer of textured planes (with painted markings), boxes, rows of boxes and upright
// cones for rectified multi-camera rigs.
#include "sm/sw/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "sm/golden/limits.hpp"

namespace sm::render {

namespace {

using Eigen::Vector3d;

std::uint32_t hash3(std::int64_t x, std::int64_t y, std::int64_t z, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                    static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^
                    static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull ^ seed;
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return static_cast<std::uint32_t>(h);
}

double lattice(std::int64_t x, std::int64_t y, std::int64_t z, std::uint32_t seed) {
  return hash3(x, y, z, seed) * (2.0 / 4294967295.0) - 1.0;
}

double smooth(double t) { return t * t * (3.0 - 2.0 * t); }

/// Trilinear value noise with smoothstep weights, in [-1, 1].
double value_noise(const Vector3d& p, std::uint32_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy),
             iz = static_cast<std::int64_t>(fz);
  const double tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  double acc = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = c >> 2;
    const double wgt = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) * (dz ? tz : 1 - tz);
    acc += wgt * lattice(ix + dx, iy + dy, iz + dz, seed);
  }
  return acc;
}

double texture_grey(const Texture& t, const Vector3d& p) {
  double n = 0.0, norm = 0.0, amp = 1.0, cell = t.cell;
  for (int o = 0; o < t.octaves; ++o) {
    n += amp * value_noise(p / cell, t.seed + static_cast<std::uint32_t>(o) * 101u);
    norm += amp;
    amp *= t.gain;
    cell *= 2.0;
  }
  return t.mean + t.contrast * (n / norm) * 1.7;  // value noise rarely leaves +-0.6
}

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  const Texture* texture = nullptr;
  const Plane* plane = nullptr;  ///< set for plane hits (markings)
  const Cone* cone = nullptr;    ///< set for cone hits (collar band)
  std::uint16_t id = 0;
};

/// Slab test of the ray o + t dir against [lo, hi]: false on a miss, else the clipped parameter
/// interval [t0, t1] of the ray inside the box (t0 = 0 when the ray starts inside).
bool slab(const Vector3d& lo, const Vector3d& hi, const Vector3d& o, const Vector3d& dir,
          double& t0, double& t1) {
  t0 = 0.0;
  t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / dir[a], tb = (hi[a] - o[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

void hit_box(const Vector3d& lo, const Vector3d& hi, const Box& b, const Vector3d& o,
             const Vector3d& dir, Hit& hit) {
  double t0 = 0.0, t1 = 0.0;
  if (slab(lo, hi, o, dir, t0, t1) && t0 > 1e-9 && t0 < hit.t) {
    hit = Hit{t0, &b.texture, nullptr, nullptr, b.id};
  }
}

void intersect_box(const Box& b, const Vector3d& o, const Vector3d& dir, Hit& hit) {
  if (b.repeat_count <= 1) {
    hit_box(b.lo, b.hi, b, o, dir, hit);
    return;
  }
  // A row of copies: clip the ray to the envelope of all copies, then test only the copies whose
  // z span the clipped ray crosses.
  const Vector3d shift(0, 0, b.repeat_z);
  double t0 = 0.0, t1 = 0.0;
  if (!slab(b.lo, b.hi + shift * (b.repeat_count - 1), o, dir, t0, t1)) return;
  const double za = o.z() + t0 * dir.z(), zb = o.z() + t1 * dir.z();
  const double zmin = std::min(za, zb), zmax = std::max(za, zb);
  const double k0 = std::floor((zmin - b.hi.z()) / b.repeat_z);
  const double k1 = std::ceil((zmax - b.lo.z()) / b.repeat_z);
  const int first = static_cast<int>(std::max(0.0, k0));
  const int last = static_cast<int>(std::min<double>(b.repeat_count - 1, k1));
  for (int k = first; k <= last; ++k) hit_box(b.lo + shift * k, b.hi + shift * k, b, o, dir, hit);
}

void intersect_cone(const Cone& c, const Vector3d& o, const Vector3d& dir, Hit& hit) {
  // Radius at height s above the base (s = base.y - y): r(s) = R0 + k s, k = (R1 - R0) / H.
  const double k = (c.top_radius - c.base_radius) / c.height;
  const double ex = o.x() - c.base.x(), ez = o.z() - c.base.z();
  const double a0 = c.base_radius + k * (c.base.y() - o.y());  // r along the ray: a0 + a1 t
  const double a1 = -k * dir.y();
  const double qa = dir.x() * dir.x() + dir.z() * dir.z() - a1 * a1;
  const double qb = 2 * (ex * dir.x() + ez * dir.z() - a0 * a1);
  const double qc = ex * ex + ez * ez - a0 * a0;
  auto accept = [&](double t) {
    if (!(t > 1e-9) || t >= hit.t) return;
    const double s = c.base.y() - (o.y() + t * dir.y());
    if (s < 0 || s > c.height) return;
    hit = Hit{t, &c.texture, nullptr, &c, c.id};
  };
  if (std::abs(qa) > 1e-15) {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      accept((-qb - sq) / (2 * qa));
      accept((-qb + sq) / (2 * qa));
    }
  } else if (std::abs(qb) > 1e-15) {
    accept(-qc / qb);
  }
  // Top and bottom discs.
  if (std::abs(dir.y()) > 1e-12) {
    for (int cap = 0; cap < 2; ++cap) {
      const double y = c.base.y() - (cap == 0 ? c.height : 0.0);
      const double r = cap == 0 ? c.top_radius : c.base_radius;
      const double t = (y - o.y()) / dir.y();
      if (!(t > 1e-9) || t >= hit.t) continue;
      const double px = o.x() + t * dir.x() - c.base.x(), pz = o.z() + t * dir.z() - c.base.z();
      if (px * px + pz * pz <= r * r) hit = Hit{t, &c.texture, nullptr, &c, c.id};
    }
  }
}

/// Consecutive boxes of a scene grouped under one envelope (a rail of many short pieces is tested
/// as a few envelopes): boxes [first, last) lie inside [lo, hi].
struct BoxChunk {
  std::size_t first = 0, last = 0;
  Vector3d lo, hi;
};

std::vector<BoxChunk> chunk_boxes(const std::vector<Box>& boxes) {
  constexpr std::size_t kChunk = 16;
  std::vector<BoxChunk> out;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box& b = boxes[i];
    const Vector3d hi = b.hi + Vector3d(0, 0, b.repeat_z * (b.repeat_count - 1));
    if (out.empty() || out.back().last - out.back().first == kChunk) {
      out.push_back({i, i, b.lo, hi});
    }
    BoxChunk& c = out.back();
    c.last = i + 1;
    c.lo = c.lo.cwiseMin(b.lo);
    c.hi = c.hi.cwiseMax(hi);
  }
  return out;
}

void intersect(const Scene& s, const std::vector<BoxChunk>& chunks, const Vector3d& o,
               const Vector3d& dir, Hit& hit) {
  for (const Plane& pl : s.planes) {
    const double den = dir.dot(pl.normal);
    if (std::abs(den) < 1e-12) continue;
    const double t = (pl.point - o).dot(pl.normal) / den;
    if (!(t > 1e-9 && t < hit.t)) continue;
    const double z = o.z() + t * dir.z();
    if (z >= pl.z_min && z < pl.z_max) hit = Hit{t, &pl.texture, &pl, nullptr, 0};
  }
  for (const BoxChunk& c : chunks) {
    double t0 = 0.0, t1 = 0.0;
    if (c.last - c.first > 1 && !(slab(c.lo, c.hi, o, dir, t0, t1) && t0 < hit.t)) continue;
    for (std::size_t i = c.first; i < c.last; ++i) intersect_box(s.boxes[i], o, dir, hit);
  }
  for (const Cone& c : s.cones) intersect_cone(c, o, dir, hit);
}

/// Colour of a hit point: the texture, the paint of a marking, or a cone's collar.
void shade(const Hit& hit, const Vector3d& p, double rgb[3]) {
  const Texture& tex = *hit.texture;
  const double g = texture_grey(tex, p);
  if (hit.plane != nullptr) {
    for (const Marking& m : hit.plane->markings) {
      const double dz = p.z() - m.bend_z0;
      const double x = p.x() - m.bend * dz * dz / 2;
      if (x < m.x0 || x > m.x1 || p.z() < m.z0 || p.z() > m.z1) continue;
      if (m.dash > 0 && std::fmod(p.z() - m.z0, m.dash + m.gap) >= m.dash) continue;
      const double paint = m.grey + m.texture_keep * (g - tex.mean);
      for (int i = 0; i < 3; ++i) rgb[i] += paint;
      return;
    }
  }
  if (hit.cone != nullptr && hit.cone->band) {
    const double s = (hit.cone->base.y() - p.y()) / hit.cone->height;
    if (s >= 0.45 && s <= 0.65) {
      const double white = 235.0 + 0.3 * (g - tex.mean);
      for (int i = 0; i < 3; ++i) rgb[i] += white;
      return;
    }
  }
  rgb[0] += g * tex.tint.r / 255.0;
  rgb[1] += g * tex.tint.g / 255.0;
  rgb[2] += g * tex.tint.b / 255.0;
}

void check_texture(const Texture& t, const std::string& what) {
  if (!(t.cell > 0)) {
    throw std::invalid_argument(what + " texture cell = " + std::to_string(t.cell) +
                                " must be > 0");
  }
  if (t.octaves < 1 || t.octaves > 16) {
    throw std::invalid_argument(what + " texture octaves = " + std::to_string(t.octaves) +
                                " is out of range [1, 16]");
  }
  if (!(t.gain > 0) || t.gain > 4) {
    throw std::invalid_argument(what + " texture gain = " + std::to_string(t.gain) +
                                " is out of range (0, 4]");
  }
}

}  // namespace

void Scene::validate() const {
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const std::string what = "plane " + std::to_string(i);
    if (!(planes[i].normal.norm() > 0)) throw std::invalid_argument(what + " normal is zero");
    if (!(planes[i].z_min < planes[i].z_max)) {
      throw std::invalid_argument(what + " z_min = " + std::to_string(planes[i].z_min) +
                                  " is not below z_max = " + std::to_string(planes[i].z_max));
    }
    check_texture(planes[i].texture, what);
    for (std::size_t j = 0; j < planes[i].markings.size(); ++j) {
      const Marking& m = planes[i].markings[j];
      const std::string mw = what + " marking " + std::to_string(j);
      if (!(m.x0 < m.x1) || !(m.z0 < m.z1)) {
        throw std::invalid_argument(
            mw + " needs x0 < x1 and z0 < z1 (x0 = " + std::to_string(m.x0) +
            ", x1 = " + std::to_string(m.x1) + ", z0 = " + std::to_string(m.z0) +
            ", z1 = " + std::to_string(m.z1) + ")");
      }
      if (!std::isfinite(m.bend) || !std::isfinite(m.bend_z0)) {
        throw std::invalid_argument(mw + " bend = " + std::to_string(m.bend) +
                                    ", bend_z0 = " + std::to_string(m.bend_z0) + " must be finite");
      }
      if (m.dash < 0 || m.gap < 0) {
        throw std::invalid_argument(mw + " dash = " + std::to_string(m.dash) +
                                    ", gap = " + std::to_string(m.gap) + " must be >= 0");
      }
    }
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box& b = boxes[i];
    const std::string what = "box " + std::to_string(i);
    for (int a = 0; a < 3; ++a) {
      if (!(b.lo[a] < b.hi[a])) {
        throw std::invalid_argument(what + " lo[" + std::to_string(a) +
                                    "] = " + std::to_string(b.lo[a]) +
                                    " is not below hi = " + std::to_string(b.hi[a]));
      }
    }
    if (b.repeat_count < 1 || b.repeat_count > 100000) {
      throw std::invalid_argument(what + " repeat_count = " + std::to_string(b.repeat_count) +
                                  " is out of range [1, 100000]");
    }
    if (b.repeat_count > 1 && !(b.repeat_z >= b.hi.z() - b.lo.z())) {
      throw std::invalid_argument(what + " repeat_z = " + std::to_string(b.repeat_z) +
                                  " must be >= the box depth " +
                                  std::to_string(b.hi.z() - b.lo.z()) + " m");
    }
    check_texture(b.texture, what);
  }
  for (std::size_t i = 0; i < cones.size(); ++i) {
    const Cone& c = cones[i];
    const std::string what = "cone " + std::to_string(i);
    if (!(c.height > 0)) {
      throw std::invalid_argument(what + " height = " + std::to_string(c.height) + " must be > 0");
    }
    if (!(c.base_radius > 0) || !(c.top_radius >= 0) || c.top_radius > c.base_radius) {
      throw std::invalid_argument(what + " radii base = " + std::to_string(c.base_radius) +
                                  ", top = " + std::to_string(c.top_radius) +
                                  " need 0 <= top <= base and base > 0");
    }
    check_texture(c.texture, what);
  }
}

void Rig::validate() const {
  if (width < 1 || width > limits::kMaxWidth || height < 1 || height > limits::kMaxHeight) {
    throw std::invalid_argument("rig size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is out of range [1, 2048]");
  }
  if (!(focal_px > 0)) throw std::invalid_argument("rig focal_px must be > 0");
  if (!(baseline_m > 0)) throw std::invalid_argument("rig baseline_m must be > 0");
  const int n = static_cast<int>(cameras.size()) + 1;
  if (n < limits::kMinCameras || n > limits::kMaxCameras) {
    throw std::invalid_argument("rig cameras = " + std::to_string(n) + " is out of range [2, 6]");
  }
  if (supersample < 1 || supersample > 8) {
    throw std::invalid_argument("supersample = " + std::to_string(supersample) +
                                " is out of range [1, 8]");
  }
  if (noise_sigma < 0) throw std::invalid_argument("noise_sigma must be >= 0");
  const double ortho = (orientation.transpose() * orientation - Eigen::Matrix3d::Identity()).norm();
  if (!(ortho < 1e-6) || !(orientation.determinant() > 0)) {
    throw std::invalid_argument(
        "rig orientation is not a rotation (|R^T R - I| = " + std::to_string(ortho) + ")");
  }
  if (!position.allFinite()) throw std::invalid_argument("rig position is not finite");
}

Rendered render(const Scene& scene, const Rig& rig) {
  rig.validate();
  scene.validate();
  const std::vector<BoxChunk> chunks = chunk_boxes(scene.boxes);
  const double cx = (rig.width - 1) / 2.0;
  const double cy = (rig.height - 1) / 2.0;
  Rendered out;
  const Eigen::Matrix3d& rot = rig.orientation;
  std::vector<Vector3d> centres{rig.position};
  for (const lut::Baseline& b : rig.cameras) {
    centres.push_back(rig.position +
                      rot * Vector3d(b.bx * rig.baseline_m, b.by * rig.baseline_m, 0.0));
  }
  std::mt19937 rng(rig.noise_seed);
  std::normal_distribution<double> noise(0.0, rig.noise_sigma > 0 ? rig.noise_sigma : 1.0);
  const int n = rig.supersample;
  for (const Vector3d& o : centres) {
    RgbImage img(rig.width, rig.height);
    for (int y = 0; y < rig.height; ++y) {
      for (int x = 0; x < rig.width; ++x) {
        double rgb[3] = {0, 0, 0};
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            const double u = x - 0.5 + (sx + 0.5) / n;
            const double v = y - 0.5 + (sy + 0.5) / n;
            const Vector3d dir =
                rot * Vector3d((u - cx) / rig.focal_px, (v - cy) / rig.focal_px, 1.0);
            Hit hit;
            intersect(scene, chunks, o, dir, hit);
            if (hit.texture == nullptr) {
              for (double& c : rgb) c += scene.sky;
              continue;
            }
            shade(hit, o + hit.t * dir, rgb);
          }
        }
        const double nz = rig.noise_sigma > 0 ? noise(rng) : 0.0;
        auto to8 = [&](double c) {
          return static_cast<std::uint8_t>(std::clamp(std::lround(c / (n * n) + nz), 0L, 255L));
        };
        img.at(x, y) = Rgb{to8(rgb[0]), to8(rgb[1]), to8(rgb[2])};
      }
    }
    out.images.push_back(std::move(img));
  }
  // Ground truth of the base camera at pixel centres: d = f B / z.
  out.gt16 = Image<std::uint16_t>(rig.width, rig.height);
  out.ids = Image<std::uint16_t>(rig.width, rig.height);
  for (int y = 0; y < rig.height; ++y) {
    for (int x = 0; x < rig.width; ++x) {
      const Vector3d dir = rot * Vector3d((x - cx) / rig.focal_px, (y - cy) / rig.focal_px, 1.0);
      Hit hit;
      intersect(scene, chunks, rig.position, dir, hit);
      if (hit.texture == nullptr) continue;
      out.ids.at(x, y) = hit.id;
      // The camera-frame ray has z = 1 and the rotation keeps lengths: t is the depth z.
      const double d = rig.focal_px * rig.baseline_m / hit.t;
      out.max_disparity = std::max(out.max_disparity, d);
      out.gt16.at(x, y) =
          static_cast<std::uint16_t>(std::clamp(std::lround(d * limits::kSubpix), 1L, 65534L));
    }
  }
  return out;
}

Scene default_scene() {
  Scene s;
  Plane wall;
  wall.point = Vector3d(0, 0, 12);
  wall.normal = Vector3d(0, 0, -1);
  wall.texture = Texture{11, 0.08, 4, 120, 70, Rgb{230, 220, 255}, 0.5};
  Plane ground;
  ground.point = Vector3d(0, 1.2, 0);
  ground.normal = Vector3d(0, -1, 0);
  ground.texture = Texture{23, 0.04, 4, 110, 60, Rgb{200, 255, 200}, 0.5};
  s.planes = {wall, ground};
  auto box = [](Vector3d lo, Vector3d hi, Texture t) {
    Box b;
    b.lo = lo;
    b.hi = hi;
    b.texture = t;
    return b;
  };
  const Box a = box(Vector3d(-1.6, -0.2, 4.0), Vector3d(-0.6, 1.2, 5.0),
                    Texture{31, 0.03, 4, 140, 70, Rgb{255, 200, 180}, 0.5});
  const Box b = box(Vector3d(0.1, -0.6, 2.5), Vector3d(0.9, 1.2, 3.0),
                    Texture{47, 0.02, 4, 130, 70, Rgb{255, 255, 200}, 0.5});
  const Box c = box(Vector3d(-3.0, 0.3, 6.0), Vector3d(-2.0, 1.2, 7.0),
                    Texture{59, 0.05, 4, 125, 70, Rgb{200, 230, 255}, 0.5});
  s.boxes = {a, b, c};
  return s;
}

Rig default_rig() {
  Rig r;
  r.cameras = {lut::Baseline{1, 0}, lut::Baseline{-1, 0}};
  return r;
}

}  // namespace sm::render
