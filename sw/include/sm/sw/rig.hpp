// SPDX-License-Identifier: MIT
// Calibrated camera rigs (2..6 cameras: intrinsics, lens distortion, pose), their YAML file
// (docs/lut.md, "Rig file"), a common rectification of all cameras, and the mapping that turns a
// rig into geometry-compensation tables: every rectified base pixel at disparity d is sent back
// through the rectification and the lens distortion into each raw camera image.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sm/sw/lut.hpp"

namespace sm::rig {

/// \brief One camera: OpenCV's pinhole + 5-coefficient distortion model and its pose.
struct Camera {
  std::string name;
  int width = 0;
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< [fx 0 cx; 0 fy cy; 0 0 1], px
  std::array<double, 5> distortion{};               ///< k1 k2 p1 p2 k3
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< rig (world) -> camera rotation
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      ///< X_cam = R X_world + t
  std::vector<std::string> images;                  ///< optional, for people

  Eigen::Vector3d centre() const;  ///< -R^T t, world units
  /// Pixel of a point in camera coordinates (distortion applied); NaN when z <= 0.
  Eigen::Vector2d project(const Eigen::Vector3d& xc) const;
};

/// \brief Optional choice of the rectified view; what is not given derives from the base camera.
struct RectifiedView {
  std::optional<double> focal_px;  ///< px, 1..100000; not given: mean of the base's fx and fy
  std::optional<double> cx;        ///< px, 0..width - 1; not given: (width - 1) / 2
  std::optional<double> cy;        ///< px, 0..height - 1; not given: (height - 1) / 2
};

/// Smallest distance between two camera centres, relative to max(1 unit of t, the centres'
/// distance from the rig origin): 1e-6 (1 micrometre when t is in metres). Closer centres are one
/// place: a calibration of the same images for two cameras gives |t| ~ 1e-12, and tables built
/// from such a baseline are rounding noise.
inline constexpr double kMinRelativeBaseline = 1e-6;

struct Rig {
  std::string name;
  std::vector<Camera> cameras;  ///< base first
  RectifiedView rectified;
  /// 2..6 cameras, all of one size (1..2048 px), K with zero skew and positive focal lengths, R a
  /// rotation, centres at least kMinRelativeBaseline apart, the rectified view in range. Throws
  /// std::invalid_argument naming the camera and the field.
  void validate() const;
  /// The named cameras in the given order (the base first). Throws std::invalid_argument naming a
  /// camera that is not in the rig and listing those that are.
  Rig select(const std::vector<std::string>& names) const;
};

/// Reads a rig file; every missing, malformed, unknown or repeated field is an
/// std::invalid_argument naming the file, the camera and the field. Relative image paths stay as
/// written. Validates.
Rig load(const std::string& path);
/// The YAML text of a rig (full double precision), with an optional comment block on top.
std::string to_yaml(const Rig& rig, const std::string& comment = "");

/// \brief A common rectification of all cameras: one rotation and one pinhole K for every
/// rectified view. x runs along camera 1's baseline, pointing along whichever of the base camera's
/// +x and +y axes the baseline is closer to (+x when a baseline within 45 degrees of the base's
/// rows, +y for a vertical pair), so a small roll never flips it; ambiguous_x marks a baseline
/// within 5 degrees of the diagonal where that choice changes (lut and calibrate warn). When the centres
/// clearly span a plane (off-line spread > 10 % of the extent) z is its normal, otherwise the mean
/// optical axis made orthogonal to x; y = z x x.
struct Rectification {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< world -> rectified
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< rectified intrinsics (all cameras)
  int width = 0;
  int height = 0;
  double unit_baseline = 1.0;             ///< |C1 - C0|, world units
  std::vector<Eigen::Vector3d> baseline;  ///< per camera: rectified (C_c - C_0) / unit
  double x_angle_deg = 0.0;               ///< camera 1's baseline to the base's rows, 0..90 degrees
  bool ambiguous_x = false;  ///< x_angle_deg within 5 degrees of 45: x_axis_warning() says so
  /// Rotation from camera c's frame into the rectified frame: what cv::initUndistortRectifyMap
  /// takes as R (with K as the new camera matrix).
  Eigen::Matrix3d camera_rotation(const Rig& rig, int c) const;
};

Rectification rectify(const Rig& rig);
/// The warning the tools print when the rectified x axis is ambiguous, else "".
std::string x_axis_warning(const Rig& rig, const Rectification& r);

/// \brief A rig as a geometry-compensation mapping. Base pixel (x, y) of the rectified base view at
/// plane k lies on the plane of constant disparity d = min_disparity + k (depth f B / d in the
/// rectified frame, d = 0 at infinity); its position in camera c is that 3-D point projected
/// through camera c's pose, K and distortion. On a coplanar rig, camera c's rectified view sees it
/// at (x - bx d, y - by d) and the table plane equals initUndistortRectifyMap of that view there.
/// The constructor refuses a lens whose distortion folds over inside the used image area.
class RigMapping : public lut::Mapping {
 public:
  RigMapping(Rig rig, int disparities, int min_disparity = 0);
  int width() const override { return rect_.width; }
  int height() const override { return rect_.height; }
  int num_cameras() const override { return static_cast<int>(rig_.cameras.size()); }
  int disparities() const override { return disparities_; }
  Eigen::Vector2d position(int camera, int plane, double x, double y) const override;
  const Rig& rig() const { return rig_; }
  const Rectification& rectification() const { return rect_; }

 private:
  /// Largest normalised radius |(x/z, y/z)| of table points (every 4th pixel of the first, middle
  /// and last planes) that land inside camera's image: the used area of its lens model.
  double used_radius(int camera) const;
  /// Throws std::invalid_argument when the radial distortion is not monotonic over [0,
  /// used_radius()]: folded lenses map two rays to one pixel (k1 = -2 folds at r = 0.41).
  void check_distortion(int camera) const;
  Rig rig_;
  Rectification rect_;
  int disparities_;
  int min_disparity_;
  std::vector<Eigen::Matrix3d> m_;  // per camera: R_c R_rect^T K_rect^-1
  std::vector<Eigen::Vector3d> v_;  // per camera: (R_c C_0 + t_c) / (f B)
};

}  // namespace sm::rig
