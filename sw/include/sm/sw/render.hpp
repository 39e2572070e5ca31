// SPDX-License-Identifier: MIT
// A small ray-casting renderer of synthetic multi-camera scenes (rectified pinhole cameras,
// textured planes with painted markings, boxes, rows of boxes and upright cones) that also writes
// the exact ground-truth disparity of the base camera and which labelled object each pixel sees.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "sm/golden/image.hpp"
#include "sm/sw/lut.hpp"

namespace sm::render {

/// \brief Solid value-noise texture: grey = mean + contrast * noise, noise in [-1, 1].
struct Texture {
  std::uint32_t seed = 1;
  double cell = 0.05;      ///< m, size of the finest noise cell
  int octaves = 4;         ///< each octave doubles the cell and halves the weight
  double mean = 128.0;     ///< grey level
  double contrast = 60.0;  ///< grey levels
  Rgb tint{255, 255, 255};
  double gain = 0.5;  ///< weight of each coarser octave relative to the finer one (0.5: 1/f)
};

/// \brief Paint on a plane: the hit points with x - bend (z - bend_z0)^2 / 2 in [x0, x1] and z in
/// [z0, z1] (m, scene coordinates) take grey `grey` (plus `texture_keep` of the plane's own
/// texture deviation). With dash > 0 only the first `dash` m of every `dash + gap` m along z (from
/// z0) is painted. bend != 0 draws the line along a curve of radius 1 / bend (to the right for
/// bend > 0) whose tangent at z = bend_z0 is the z axis (the parabola of the circle).
struct Marking {
  double x0 = -0.075;
  double x1 = 0.075;
  double z0 = 0.0;
  double z1 = 1e9;
  double dash = 0.0;     ///< m, 0 = solid line
  double gap = 0.0;      ///< m
  double bend = 0.0;     ///< 1/m, curvature of the line (0: straight)
  double bend_z0 = 0.0;  ///< m, where the curved line runs along z
  double grey = 220.0;
  double texture_keep = 0.3;  ///< fraction of the plane texture's deviation kept on the paint
};

/// \brief A plane through point with normal; only the part with scene z in [z_min, z_max) is
/// there (the default: all of it), so a road of several grades is a row of plane pieces.
struct Plane {
  Eigen::Vector3d point{0, 0, 10};
  Eigen::Vector3d normal{0, 0, -1};
  double z_min = -std::numeric_limits<double>::infinity();  ///< m
  double z_max = std::numeric_limits<double>::infinity();   ///< m, > z_min
  Texture texture;
  std::vector<Marking> markings;  ///< painted on top of the texture (lane lines)
};

/// \brief An axis-aligned box [lo, hi] in base-camera coordinates (x right, y down, z forward), m.
/// With repeat_count > 1 it is a row of repeat_count equal boxes, each repeat_z m further in z
/// (guard-rail posts), intersected without testing every copy.
struct Box {
  Eigen::Vector3d lo{-0.5, -0.5, 4};
  Eigen::Vector3d hi{0.5, 0.5, 5};
  Texture texture;
  std::uint16_t id = 0;   ///< label written to Rendered::ids (0 = unlabelled)
  int repeat_count = 1;   ///< 1..100000 copies
  double repeat_z = 0.0;  ///< m between copies, > hi.z - lo.z when repeat_count > 1
};

/// \brief An upright (truncated) cone standing on its base, axis along -y (up), e.g. a traffic
/// cone. A band between 45 % and 65 % of the height is brightened (the reflective collar).
struct Cone {
  Eigen::Vector3d base{0, 2, 20};  ///< centre of the base disc, m
  double base_radius = 0.15;       ///< m, > 0
  double top_radius = 0.025;       ///< m, 0..base_radius
  double height = 0.5;             ///< m, > 0
  Texture texture;
  std::uint16_t id = 0;  ///< label written to Rendered::ids (0 = unlabelled)
  bool band = true;      ///< reflective collar
};

struct Scene {
  std::vector<Plane> planes;
  std::vector<Box> boxes;
  std::vector<Cone> cones;
  double sky = 200.0;  ///< grey of rays that hit nothing (ground truth unknown there)
  /// Throws std::invalid_argument naming the first bad object field (a degenerate box or cone,
  /// a zero plane normal, a bad repeat).
  void validate() const;
};

/// \brief Rectified rig: identical pinhole cameras, parallel axes, centres at baseline vectors.
/// The rig as a whole may sit anywhere in the scene: the base camera's centre is `position` and
/// `orientation` turns camera coordinates (x right, y down, z along the axis) into scene
/// coordinates; the cameras stay rectified relative to each other. The defaults (identity, origin)
/// make scene and base-camera coordinates the same.
struct Rig {
  int width = 384;
  int height = 288;
  double focal_px = 400.0;
  double baseline_m = 0.1;             ///< length of the unit baseline
  std::vector<lut::Baseline> cameras;  ///< the non-base cameras, in unit baselines
  int supersample = 3;                 ///< n x n rays per pixel
  double noise_sigma = 1.0;            ///< grey levels of Gaussian sensor noise
  std::uint32_t noise_seed = 7;
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();  ///< camera -> scene rotation
  Eigen::Vector3d position = Eigen::Vector3d::Zero();         ///< base camera centre, m
  void validate() const;
};

struct Rendered {
  std::vector<RgbImage> images;  ///< base first
  Image<std::uint16_t> gt16;     ///< base disparity f B / z in 1/16 px, 0 = unknown (sky);
                                 ///< z is the depth along the camera axis
  Image<std::uint16_t> ids;      ///< id of the box or cone each base pixel centre sees, else 0
  double max_disparity = 0.0;    ///< px, largest ground-truth disparity
};

Rendered render(const Scene& scene, const Rig& rig);

/// The built-in default: a textured back wall, a ground plane and three boxes, seen by three
/// cameras in a line (base in the middle, baselines (1, 0) and (-1, 0)), 384 x 288.
Scene default_scene();
Rig default_rig();

}  // namespace sm::render
