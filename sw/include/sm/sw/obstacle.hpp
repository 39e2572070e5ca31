// SPDX-License-Identifier: MIT
// Obstacle detection on the stereo machine's output (host side), as Williamson (1997) section 3.5
// does it: the ground plane by a Hough vote in (column, row, disparity) space, each pixel's height
// above it, thresholds on height and confidence, connected components into obstacles with box,
// range, height and lateral offset, and a free-space map; plus the row-accumulation detector
// (docs/references.md) as an alternative. Also the sub-pixel disparity in px of a run and the
// output pictures and JSON.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sm/golden/pipeline.hpp"

namespace sm::obstacle {

/// Disparity of a pixel without a valid estimate.
inline constexpr float kNoDisparity = -1.0f;

/// Disparity in px of every pixel: row_base16[y] / 16 + disp (+ the parabola offset / 16 of
/// sm::post::subpixel_offset16 with subpixel). row_base16 has one entry per row (the plane-0
/// disparity of the row in 1/16 px: all equal for a rectified table, per row for the road-plane
/// table). Throws std::invalid_argument on an empty input or a row count that differs.
Image<float> disparity_px(const Image<MinFindOut>& mf, const std::vector<std::int32_t>& row_base16,
                          bool subpixel);
/// The same in 1/16 px as the machine's u16 output (kDispInvalid where kNoDisparity).
Image<std::uint16_t> to_disparity16(const Image<float>& disp_px);

/// \brief The base camera: pinhole, rectified; disparities are for the unit baseline.
struct Geometry {
  double focal_px = 3500.0;  ///< > 0
  double cx = 319.5;         ///< principal point, px
  double cy = 239.5;
  double baseline_m = 1.0;       ///< unit baseline, > 0
  double camera_height_m = 2.0;  ///< nominal height above the road (row accumulation), > 0
  void validate() const;
  double range_m(double disparity_px) const { return focal_px * baseline_m / disparity_px; }
};

/// \brief A plane in disparity space, d = a (x - cx) + b (y - cy) + c. Every world plane maps to
/// one; for the plane n.X = h (unit normal n, camera coordinates) a = B nx / h, b = B ny / h,
/// c = f B nz / h, so h = B / sqrt(a^2 + b^2 + (c / f)^2), and a point of disparity d at a pixel
/// where the plane has disparity dp is h (1 - dp / d) above it.
struct GroundPlane {
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;
  double camera_height_m = 0.0;  ///< h from (a, b, c) and the geometry
  std::int64_t samples = 0;      ///< confident samples that voted
  std::int64_t support = 0;      ///< of them within the inlier tolerance of the final plane
  bool found = false;
  double disparity(double x, double y, const Geometry& g) const {
    return a * (x - g.cx) + b * (y - g.cy) + c;
  }
};

/// \brief The plane search: camera height, roll and pitch ranges bound the Hough space.
struct HoughOptions {
  int step = 5;                      ///< sample every step-th pixel in x and y, 1..32
  float min_confidence = 0.05f;      ///< samples must be at least this confident
  double min_camera_height_m = 1.0;  ///< searched camera heights above the road, 0 < min < max
  double max_camera_height_m = 4.0;
  double max_roll_deg = 3.0;   ///< 0..30
  double max_pitch_deg = 2.0;  ///< 0..30
  double tolerance_px = 0.75;  ///< inlier band of the least-squares refinement, > 0
  int min_support = 200;       ///< fewer inliers: no plane found
  void validate() const;
};

/// Hough vote for the ground plane (coarse (b, c) vote, then a fine (a, b, c) vote around the
/// peak), refined by least squares over the inliers. Throws std::invalid_argument on an empty or
/// mismatched input; returns found = false when too few samples support any plane.
GroundPlane fit_ground(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                       const HoughOptions& opt);

/// \brief Thresholds of the plane detector.
struct DetectOptions {
  HoughOptions hough;
  float min_confidence = 0.05f;  ///< pixels below are not processed (tinted in the picture)
  double min_height_m = 0.08;    ///< above the road plane, > 0
  double max_height_m = 4.0;     ///< above: not an obstacle (bridges, signs), > min_height_m
  double min_range_m = 5.0;      ///< processed ranges, 0 < min < max (finite)
  double max_range_m = 150.0;
  int min_pixels = 10;  ///< smaller components are dropped, >= 1
  /// Obstacles with |lateral| above are ignored, > 0; not set: no limit.
  std::optional<double> max_lateral_m;
  /// Share of the road region (road_region) that must be processed, 0..1; below it the frame is
  /// blind. Half: if less than half of the road is seen, more of it is unseen than seen, and
  /// "no obstacle" would rest on the smaller part (docs/postprocessing.md).
  double min_road_seen = 0.5;
  void validate() const;
};

/// \brief One detected obstacle.
struct Obstacle {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< inclusive bounding box in the base image, px
  int pixels = 0;
  double disparity_px = 0.0;  ///< median over its pixels
  double range_m = 0.0;       ///< f B / disparity
  double height_m = 0.0;      ///< highest pixel above the road (90th percentile of its pixels)
  double lateral_m = 0.0;     ///< box centre, m right of the base camera axis
  double width_m = 0.0;       ///< box width at its range
  double confidence = 0.0;    ///< mean over its pixels
};

/// \brief The rows where the level road lies between the processed ranges, by the nominal
/// geometry: cy + f h / max_range .. cy + f h / min_range, clipped to the image (empty: first >
/// last). What "the road is seen" is measured on.
struct RoadRegion {
  int first_row = 0;
  int last_row = -1;
  std::int64_t pixels = 0;  ///< rows x image width
};
RoadRegion road_region(int width, int height, const Geometry& geo, double min_range_m,
                       double max_range_m);
/// The rows where a road profile (road disparity per row, non-decreasing down the image, NaN
/// where there is no road) lies between the processed ranges: on any grade the rows that see
/// the road from min_range_m to max_range_m (empty: first > last).
RoadRegion profile_region(const std::vector<double>& road_disp, int width, const Geometry& geo,
                          double min_range_m, double max_range_m);

/// \brief Everything a detector produces for one frame.
struct Detection {
  std::string method;               ///< "plane" or "rows"
  GroundPlane plane;                ///< the plane detector's ground (found = false for rows)
  Image<std::uint8_t> processed;    ///< 1 = valid, confident, in range
  Image<float> height_m;            ///< above the ground, NaN where not processed
  Image<std::int32_t> labels;       ///< 1..N = obstacle index + 1, 0 = none
  std::vector<Obstacle> obstacles;  ///< ordered by range, nearest first
  /// Per column: the range of its nearest obstacle; else of its farthest free road pixel (the
  /// road is seen free up to there); unknown (empty) when neither, and in every column of a
  /// blind frame.
  std::vector<std::optional<float>> free_range_m;
  /// 1 = road free up to the nearest obstacle of the column; all 0 in a blind frame.
  Image<std::uint8_t> free_space;
  RoadRegion road;         ///< the region road_seen is measured on
  double road_seen = 0.0;  ///< processed share of the road region, 0..1
  /// Why the frame is blind (the ground was not found, too little of the road was seen); empty
  /// when it is not. A blind frame vouches for no free space.
  std::string blind_reason;
  /// A tracking frame (sm::track): only a region around a tracked obstacle was matched; its
  /// detections stand, but it vouches for no free space (no free range, no free-space pixel).
  bool tracking = false;
  bool blind() const { return !blind_reason.empty(); }
  /// "blind", "tracking" or "ok".
  std::string status() const { return blind() ? "blind" : tracking ? "tracking" : "ok"; }
};

/// Williamson's detector. Checks inputs (empty disparity, confidence of another size, bad options)
/// with std::invalid_argument naming the field and value before computing anything. The frame is
/// blind when the ground plane is not found (nothing is then processed) or when less than
/// min_road_seen of the road region is processed; blind_reason says which, with the figures.
Detection detect(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                 const DetectOptions& opt);

/// \brief Row accumulation (docs/references.md).
struct RowOptions {
  float min_confidence = 0.05f;
  /// A disparity bin (1 px) holding at least this fraction of a row's processed pixels is ground,
  /// 0 < fraction <= 1. Bins adjacent to a ground bin are ground too (sub-pixel spread).
  double min_fraction = 0.15;
  double min_height_m = 0.0;  ///< optional height threshold (0: none, as in the paper), >= 0
  double max_height_m = 4.0;  ///< > min_height_m
  double min_range_m = 5.0;
  double max_range_m = 150.0;
  int min_pixels = 10;
  std::optional<double> max_lateral_m;  ///< as DetectOptions
  double min_road_seen = 0.5;           ///< as DetectOptions
  void validate() const;
};
/// Per row, disparities whose 1-px bin collects >= min_fraction of the row are ground; the other
/// processed pixels nearer than the row's ground are obstacle pixels; then components as detect.
/// Heights use the nominal camera height and the row's ground disparity. Blind when no row has a
/// ground disparity or less than min_road_seen of the road region is processed.
Detection detect_rows(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                      const RowOptions& opt);

/// Obstacles over a road given by its profile (any grade; the row-by-row road disparity
/// `road_disp`, non-decreasing down the image, NaN above the road): a pixel of disparity d at row
/// y stands (y_b - y) B / d above the road, y_b the row where the road has disparity d (the road
/// under the pixel; beyond the bottom row the profile's last slope carries on). On a level road
/// this is the plane detector's h (1 - dp / d); on a climb it stays the true height where
/// h (1 - dp / d) shrinks. Pixels within [min_height_m, max_height_m] and at least 1 px nearer
/// than the road at their row (above its sub-pixel noise) are obstacle pixels, then
/// components and free space as detect; the road region of the sight test is the profile's own
/// (profile_region: the rows where road_disp lies between the processed ranges), not the level
/// road's; opt.hough is unused. Blind when road_disp has no road row or less than min_road_seen
/// of that region is processed.
Detection detect_profile(const Image<float>& disp, const Image<float>& conf, const Geometry& geo,
                         const std::vector<double>& road_disp, const DetectOptions& opt);

/// \brief What a detection is, when it has been scored against a ground truth.
enum class DetectionClass {
  kObstacle,   ///< an obstacle (a hit, or not scored)
  kDuplicate,  ///< a second detection of an obstacle another detection already hit
  kStructure,  ///< roadside structure (guard rails)
  kFalse,      ///< none of these
};
std::string to_string(DetectionClass c);  ///< "obstacle", "duplicate", "structure", "false"

/// The obstacle image of Williamson's Figure 6: the base image in grey, unprocessed pixels tinted
/// blue, each detection's pixels and box in its class's colour (obstacles red with a green box,
/// structure yellow, duplicates cyan, false magenta) with its range and height, a legend of the
/// classes drawn, and BLIND across a blind frame. `classes`: one per detection (empty: all
/// obstacles); throws std::invalid_argument on a count or size that differs.
cv::Mat overlay(const GreyImage& base, const Detection& det,
                const std::vector<DetectionClass>& classes = {});
/// Confidence in [0, 1] through the INFERNO colour map (clamped, NaN as 0), the image's size,
/// with a labelled colour bar of the same map stacked below it (sm::plot::colour_bar).
cv::Mat confidence_image(const Image<float>& conf);
/// Free space (green) and obstacles (black) over the base image, as the free-space map of the
/// row-accumulation paper.
cv::Mat free_space_image(const GreyImage& base, const Detection& det);

/// The obstacle list and the plane as JSON (docs/postprocessing.md).
nlohmann::json to_json(const Detection& det);

}  // namespace sm::obstacle
