// SPDX-License-Identifier: MIT
// Ray-casting renderer of textured planes and boxes for rectified multi-camera rigs.
#include "sm/sw/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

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
    amp *= 0.5;
    cell *= 2.0;
  }
  return t.mean + t.contrast * (n / norm) * 1.7;  // value noise rarely leaves +-0.6
}

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  const Texture* texture = nullptr;
};

void intersect(const Scene& s, const Vector3d& o, const Vector3d& dir, Hit& hit) {
  for (const Plane& pl : s.planes) {
    const double den = dir.dot(pl.normal);
    if (std::abs(den) < 1e-12) continue;
    const double t = (pl.point - o).dot(pl.normal) / den;
    if (t > 1e-9 && t < hit.t) hit = Hit{t, &pl.texture};
  }
  for (const Box& b : s.boxes) {
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    bool miss = false;
    for (int a = 0; a < 3 && !miss; ++a) {
      if (std::abs(dir[a]) < 1e-12) {
        miss = o[a] < b.lo[a] || o[a] > b.hi[a];
        continue;
      }
      double ta = (b.lo[a] - o[a]) / dir[a], tb = (b.hi[a] - o[a]) / dir[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      miss = t0 > t1;
    }
    if (!miss && t0 > 1e-9 && t0 < hit.t) hit = Hit{t0, &b.texture};
  }
}

}  // namespace

void Rig::validate() const {
  if (width < 1 || width > limits::kMaxWidth || height < 1 || height > limits::kMaxHeight) {
    throw std::invalid_argument("rig size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is out of range [1, 2048]");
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
}

Rendered render(const Scene& scene, const Rig& rig) {
  rig.validate();
  const double cx = (rig.width - 1) / 2.0;
  const double cy = (rig.height - 1) / 2.0;
  Rendered out;
  std::vector<Vector3d> centres{Vector3d::Zero()};
  for (const lut::Baseline& b : rig.cameras) {
    centres.emplace_back(b.bx * rig.baseline_m, b.by * rig.baseline_m, 0.0);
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
            const Vector3d dir((u - cx) / rig.focal_px, (v - cy) / rig.focal_px, 1.0);
            Hit hit;
            intersect(scene, o, dir, hit);
            if (hit.texture == nullptr) {
              for (double& c : rgb) c += scene.sky;
              continue;
            }
            const double g = texture_grey(*hit.texture, o + hit.t * dir);
            rgb[0] += g * hit.texture->tint.r / 255.0;
            rgb[1] += g * hit.texture->tint.g / 255.0;
            rgb[2] += g * hit.texture->tint.b / 255.0;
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
  for (int y = 0; y < rig.height; ++y) {
    for (int x = 0; x < rig.width; ++x) {
      const Vector3d dir((x - cx) / rig.focal_px, (y - cy) / rig.focal_px, 1.0);
      Hit hit;
      intersect(scene, Vector3d::Zero(), dir, hit);
      if (hit.texture == nullptr) continue;
      const double d = rig.focal_px * rig.baseline_m / hit.t;  // dir.z == 1: t is the depth z
      out.max_disparity = std::max(out.max_disparity, d);
      out.gt16.at(x, y) = static_cast<std::uint16_t>(
          std::clamp(std::lround(d * limits::kSubpix), 1L, 65534L));
    }
  }
  return out;
}

Scene default_scene() {
  Scene s;
  Plane wall;
  wall.point = Vector3d(0, 0, 12);
  wall.normal = Vector3d(0, 0, -1);
  wall.texture = Texture{11, 0.08, 4, 120, 70, Rgb{230, 220, 255}};
  Plane ground;
  ground.point = Vector3d(0, 1.2, 0);
  ground.normal = Vector3d(0, -1, 0);
  ground.texture = Texture{23, 0.04, 4, 110, 60, Rgb{200, 255, 200}};
  s.planes = {wall, ground};
  Box a{Vector3d(-1.6, -0.2, 4.0), Vector3d(-0.6, 1.2, 5.0), Texture{31, 0.03, 4, 140, 70,
                                                                    Rgb{255, 200, 180}}};
  Box b{Vector3d(0.1, -0.6, 2.5), Vector3d(0.9, 1.2, 3.0), Texture{47, 0.02, 4, 130, 70,
                                                                   Rgb{255, 255, 200}}};
  Box c{Vector3d(-3.0, 0.3, 6.0), Vector3d(-2.0, 1.2, 7.0), Texture{59, 0.05, 4, 125, 70,
                                                                  Rgb{200, 230, 255}}};
  s.boxes = {a, b, c};
  return s;
}

Rig default_rig() {
  Rig r;
  r.cameras = {lut::Baseline{1, 0}, lut::Baseline{-1, 0}};
  return r;
}

}  // namespace sm::render
