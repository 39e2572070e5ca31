// SPDX-License-Identifier: MIT
// Plane homographies for weakly calibrated rigs (Williamson's calibration program): normalised DLT
// from four or more point pairs, refinement by minimising the SSD between an image region and its
// warp (Levenberg-Marquardt), interpolation of parallel-plane homographies in 1/z (plane at
// infinity included), and the two table schemes built on them: planes of constant disparity and
// the ground-plane scheme. Homographies map base-image pixels to camera pixels (pinhole images:
// undistort first), x = column, y = row, pixel centres at integers.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sm/sw/lut.hpp"

namespace sm::homography {

using Points = std::vector<Eigen::Vector2d>;

/// Normalised DLT (Hartley): both point sets translated to their centroid and scaled to mean
/// distance sqrt(2), the 2n x 9 system solved by SVD, then denormalised. The result has unit
/// Frobenius norm and H(2,2) >= 0. Throws std::invalid_argument for fewer than 4 pairs, sizes that
/// differ, non-finite coordinates, collinear points or a degenerate configuration (e.g. three of
/// four points on a line).
Eigen::Matrix3d estimate(const Points& src, const Points& dst);

/// H applied to p with the perspective division.
Eigen::Vector2d apply(const Eigen::Matrix3d& h, const Eigen::Vector2d& p);

/// RMS over the pairs of |apply(h, src) - dst|, px.
double reprojection_rms(const Eigen::Matrix3d& h, const Points& src, const Points& dst);

/// \brief A rectangle of base pixels, [x0, x1) x [y0, y1).
struct Region {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

inline constexpr double kMinSigma = 0.1;   ///< px, smallest refinement smoothing
inline constexpr double kMaxSigma = 20.0;  ///< px, largest

struct RefineOptions {
  double sigma = 1.0;  ///< px, kMinSigma..kMaxSigma, Gaussian pre-smoothing of both images
  int max_iterations = 50;
  double tolerance = 1e-8;  ///< stop when the relative cost decrease is below this
};

struct RefineResult {
  Eigen::Matrix3d h;        ///< refined, unit Frobenius norm
  double rms_before = 0.0;  ///< grey levels, RMS of I_other(H p) - I_base(p) over the region
  double rms_after = 0.0;
  int iterations = 0;
  std::size_t pixels = 0;  ///< region pixels whose warp lies inside the other image at the end
};

/// Levenberg-Marquardt on the 8 parameters of H (H(2,2) fixed after scaling) minimising
/// sum over p in region of (I_other(H p) - I_base(p))^2, bilinear sampling, analytic Jacobian.
/// Images are 8-bit grey or colour (converted to grey). Throws std::invalid_argument when the
/// region is not inside the base image, is smaller than 8 x 8, or when less than half of it warps
/// into the other image.
RefineResult refine_ssd(const cv::Mat& base, const cv::Mat& other, const Eigen::Matrix3d& h0,
                        const Region& region, const RefineOptions& opt = {});

/// The scale that makes two homographies of parallel planes consistent: the repeated eigenvalue
/// of h2^-1 h1 (a planar homology or elation), taken as the median of the eigenvalues' real
/// parts. h1 / relative_scale(h1, h2) and h2 then interpolate correctly.
double relative_scale(const Eigen::Matrix3d& h1, const Eigen::Matrix3d& h2);

/// Williamson's interpolation of parallel-plane homographies in 1/z:
///   H_z = ((1/z - 1/z2) H_z1 + (1/z1 - 1/z) H_z2) / (1/z1 - 1/z2),
/// z2 may be +infinity (the plane at infinity: H_z = (z1/z) H_z1 + (1 - z1/z) H_inf). h1 is first
/// brought to h2's scale (relative_scale). Result has unit Frobenius norm.
Eigen::Matrix3d interpolate_planes(const Eigen::Matrix3d& h1, const Eigen::Matrix3d& h2, double z1,
                                   double z2, double z);

/// \brief Planes of constant disparity from two parallel-plane homographies per non-base camera.
/// Plane k has interpolation weight a_k = (min_disparity + k) / D0 towards plane 1, where D0 is the
/// displacement in camera 1 between plane 2 and plane 1 at the base image centre: disparity 0 is
/// plane 2 (e.g. infinity) and consecutive planes are 1 px apart at the centre of camera 1. The
/// base camera's plane is the identity.
struct PlanesScheme {
  int width = 0, height = 0;
  double z1 = 0.0;                  ///< distance of plane 1 (only for depth_of)
  double z2 = 0.0;                  ///< distance of plane 2, may be +infinity
  std::vector<Eigen::Matrix3d> h1;  ///< per non-base camera: base -> camera for plane 1
  std::vector<Eigen::Matrix3d> h2;  ///< per non-base camera: base -> camera for plane 2
  int disparities = 64;
  int min_disparity = 0;
};

class PlanesMapping : public lut::Mapping {
 public:
  explicit PlanesMapping(const PlanesScheme& s);  // validates, throws std::invalid_argument
  int width() const override { return s_.width; }
  int height() const override { return s_.height; }
  int num_cameras() const override { return static_cast<int>(s_.h1.size()) + 1; }
  int disparities() const override { return s_.disparities; }
  Eigen::Vector2d position(int camera, int plane, double x, double y) const override;
  double weight(int plane) const;    ///< a_k
  double depth_of(int plane) const;  ///< 1 / (a_k (1/z1 - 1/z2) + 1/z2); infinity at a_k = 0
  double centre_displacement() const { return d0_; }

 private:
  PlanesScheme s_;
  std::vector<Eigen::Matrix3d> base_, diff_;  // h2 and h1 / scale - h2
  double d0_ = 0.0;
};

/// \brief The ground-plane scheme: the ground homography gives disparity 0, every further level
/// steps 1 px along each pixel's epipolar line in camera 1 (towards larger disparity, i.e. nearer
/// points); the other cameras see the same 3-D point of the base ray. The epipolar geometry comes
/// from the homography of the plane at infinity (Williamson points the cameras at the horizon; a
/// rectified rig has the identity). The bottom-centre base pixel must see the ground.
struct GroundScheme {
  int width = 0, height = 0;
  std::vector<Eigen::Matrix3d> ground;    ///< per non-base camera: base -> camera, ground plane
  std::vector<Eigen::Matrix3d> infinity;  ///< per non-base camera: base -> camera, plane at inf.
  int disparities = 64;
  int min_disparity = 0;  ///< may be negative (levels below the ground)
};

class GroundMapping : public lut::Mapping {
 public:
  explicit GroundMapping(const GroundScheme& s);  // validates, throws std::invalid_argument
  int width() const override { return s_.width; }
  int height() const override { return s_.height; }
  int num_cameras() const override { return static_cast<int>(s_.ground.size()) + 1; }
  int disparities() const override { return s_.disparities; }
  Eigen::Vector2d position(int camera, int plane, double x, double y) const override;
  /// The horizon of the ground in the base image: pixels p with horizon().dot((x, y, 1)) > 0 see
  /// the ground in front of the camera.
  Eigen::Vector3d horizon() const { return w_; }

 private:
  GroundScheme s_;
  std::vector<Eigen::Matrix3d> inf_;  // H_inf per camera
  std::vector<Eigen::Vector3d> epi_;  // scaled epipole per camera: H_ground = H_inf + e w^T
  Eigen::Vector3d w_;
};

}  // namespace sm::homography
