// SPDX-License-Identifier: MIT
// A small ray-casting renderer of synthetic multi-camera scenes (rectified pinhole cameras, textured
// planes and boxes) that also writes the exact ground-truth disparity of the base camera.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sm/golden/image.hpp"
#include "sm/sw/lut.hpp"

namespace sm::render {

/// \brief Solid value-noise texture: grey = mean + contrast * noise, noise in [-1, 1].
struct Texture {
  std::uint32_t seed = 1;
  double cell = 0.05;     ///< m, size of the finest noise cell
  int octaves = 4;        ///< each octave doubles the cell and halves the weight
  double mean = 128.0;    ///< grey level
  double contrast = 60.0; ///< grey levels
  Rgb tint{255, 255, 255};
};

/// \brief An infinite plane through point with normal.
struct Plane {
  Eigen::Vector3d point{0, 0, 10};
  Eigen::Vector3d normal{0, 0, -1};
  Texture texture;
};

/// \brief An axis-aligned box [lo, hi] in base-camera coordinates (x right, y down, z forward), m.
struct Box {
  Eigen::Vector3d lo{-0.5, -0.5, 4};
  Eigen::Vector3d hi{0.5, 0.5, 5};
  Texture texture;
};

struct Scene {
  std::vector<Plane> planes;
  std::vector<Box> boxes;
  double sky = 200.0;  ///< grey of rays that hit nothing (ground truth unknown there)
};

/// \brief Rectified rig: identical pinhole cameras, parallel axes, centres at baseline vectors.
struct Rig {
  int width = 384;
  int height = 288;
  double focal_px = 400.0;
  double baseline_m = 0.1;                 ///< length of the unit baseline
  std::vector<lut::Baseline> cameras;      ///< the non-base cameras, in unit baselines
  int supersample = 3;                     ///< n x n rays per pixel
  double noise_sigma = 1.0;                ///< grey levels of Gaussian sensor noise
  std::uint32_t noise_seed = 7;
  void validate() const;
};

struct Rendered {
  std::vector<RgbImage> images;     ///< base first
  Image<std::uint16_t> gt16;        ///< base disparity f B / z in 1/16 px, 0 = unknown (sky)
  double max_disparity = 0.0;       ///< px, largest ground-truth disparity
};

Rendered render(const Scene& scene, const Rig& rig);

/// The built-in default: a textured back wall, a ground plane and three boxes, seen by three
/// cameras in a line (base in the middle, baselines (1, 0) and (-1, 0)), 384 x 288.
Scene default_scene();
Rig default_rig();

}  // namespace sm::render
