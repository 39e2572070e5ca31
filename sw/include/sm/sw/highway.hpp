// SPDX-License-Identifier: MIT
// Synthetic highway scenes for obstacle detection: a textured road with lane markings, optional
// guard rails, boxes and traffic cones of given height, width and range, sky; the camera rig of the
// Williamson's Figure 5 (1 m baseline, 35 mm lenses, 1/2" CCD, 2 m above the road) with three
// cameras in a line or in an L; a moving vehicle over a sequence of frames; ground truth
// (disparity, obstacle pixels and boxes). Also the road-plane geometry-compensation table of
// Williamson (1997) section 3.3.2.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sm/golden/frame_config.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/confidence.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/obstacle.hpp"
#include "sm/sw/render.hpp"
#include "sm/sw/road_profile.hpp"

namespace sm::highway {

/// \brief Three cameras in a line (base, then 0.5 and 1 unit baselines to the right) or in an L
/// (base, 1 unit to the right, 0.5 unit below): the same longest horizontal baseline, the L adds a
/// vertical one.
enum class RigShape { kLine, kL };

/// "line" or "L" (also "l"); throws std::invalid_argument naming the value otherwise.
RigShape parse_rig_shape(const std::string& text);
std::string to_string(RigShape shape);

/// \brief The camera rig: level pinhole cameras, rectified, at camera_height_m above the road.
struct RigSpec {
  RigShape shape = RigShape::kLine;
  int width = 640;               ///< px, 16..2048
  int height = 480;              ///< px, 16..2048
  double focal_mm = 35.0;        ///< lens focal length, 1..1000 mm
  double sensor_width_mm = 6.4;  ///< 1/2" CCD: 6.4 x 4.8 mm; square pixels, 0.5..100 mm
  double baseline_m = 1.0;       ///< unit baseline, 0.01..10 m
  double camera_height_m = 2.0;  ///< above the road, 0.2..20 m
  double noise_sigma = 1.5;      ///< grey levels of sensor noise, 0..50
  int supersample = 2;           ///< rays per pixel per axis, 1..8

  /// Throws std::invalid_argument naming the first impossible field and its value.
  void validate() const;
  /// f in px: focal_mm / (sensor_width_mm / width); 35 mm on a 6.4 mm, 640 px sensor = 3500 px.
  double focal_px() const { return focal_mm * width / sensor_width_mm; }
  double cx() const { return (width - 1) / 2.0; }
  double cy() const { return (height - 1) / 2.0; }
  /// The two non-base cameras in unit baselines (sm::lut convention).
  std::vector<lut::Baseline> baselines() const;
};

enum class ObstacleKind { kBox, kCone };
/// "box" or "cone"; throws std::invalid_argument naming the value otherwise.
ObstacleKind parse_obstacle_kind(const std::string& text);

/// \brief One obstacle on the road, placed in world coordinates at frame 0.
struct ObstacleSpec {
  ObstacleKind kind = ObstacleKind::kBox;
  double range_m = 100.0;  ///< distance of its front from the vehicle at frame 0, 5..1000 m
  double height_m = 0.2;   ///< 0.01..5 m
  double width_m = 0.5;    ///< 0.05..10 m (a cone's base diameter)
  double lateral_m = 0.0;  ///< centre, m to the right of the base camera
};

/// Label of guard-rail pixels in Rendered::ids (obstacles are labelled 1..N in spec order).
inline constexpr std::uint16_t kRailId = 1000;

/// \brief Around distance at_m along the road (m from the vehicle's start) the road's grade
/// changes to pct % (negative: descends), kept until the next change. A crest is a rise then a
/// fall, a sag the reverse.
struct GradeChange {
  double at_m = 100.0;  ///< 0..10000 m, strictly increasing over a scene's list
  double pct = 0.0;     ///< -10..10 %
};

/// \brief A whole test drive.
struct SceneSpec {
  RigSpec rig;
  std::vector<ObstacleSpec> obstacles;
  bool lane_markings = true;      ///< dashed lane lines at +-lane_width/2, solid edge lines
  bool guard_rails = true;        ///< a W-beam rail with posts on each side
  double lane_width_m = 3.6;      ///< 2..6 m
  double speed_mps = 25.0;        ///< vehicle speed, 0..100 m/s (90 km/h)
  double frame_rate = 30.0;       ///< frames/s of the sequence, 1..1000
  double pitch_jitter_deg = 0.0;  ///< s.d. of a random per-frame rig pitch (vehicle bounce), 0..2
  /// Pitch motion of the vehicle: amplitude sin(2 pi hz t) degrees, nose up > 0, on top of the
  /// jitter; amplitude 0..5 deg, hz 0.01..10.
  double pitch_amplitude_deg = 0.0;
  double pitch_hz = 1.0;
  std::vector<GradeChange> grades;  ///< the vertical profile (empty: level road)
  /// Length of the vertical curve that joins two grades, centred on the change's at_m (the grade
  /// changes linearly along it), 0..1000 m; 0: a kink. Changes must be at least this far apart.
  double grade_transition_m = 100.0;
  /// Radius of a curve of constant radius that the road (and the vehicle) follows, m, to the
  /// right when > 0; |radius| >= 50 m. Not given: a straight road.
  std::optional<double> curve_radius_m;
  std::uint32_t seed = 1;  ///< road texture, obstacle textures, noise and pitch

  /// Checks the rig and every obstacle (naming obstacle index, field and value); also rejects an
  /// obstacle whose range the vehicle passes within `frames` frames.
  void validate(int frames = 1) const;
};

/// \brief Ground truth of one obstacle in one frame (pixels and box from Rendered::ids).
struct TrueObstacle {
  std::uint16_t id = 0;  ///< 1..N
  ObstacleSpec spec;
  double range_m = 0.0;                  ///< distance of its front at this frame
  int pixels = 0;                        ///< base-image pixels that see it
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  ///< inclusive bounding box, empty when pixels == 0
};

struct Frame {
  render::Rendered views;               ///< images (base first), gt16, ids
  std::vector<TrueObstacle> obstacles;  ///< in spec order
  double travelled_m = 0.0;             ///< vehicle position along the road
  double pitch_deg = 0.0;  ///< rig pitch against the road under the vehicle (jitter + motion)
  double grade_pct = 0.0;  ///< grade of the road under the vehicle
  render::Rig rig;         ///< the rig as rendered
};

/// Height of the road above its start at distance z along it (m; the grades' integral).
double road_rise_m(const SceneSpec& spec, double z);
/// Grade of the road at distance z, %: linear along each vertical curve (SceneSpec::
/// grade_transition_m), constant between them (with no transition the change at z applies).
double road_grade_pct(const SceneSpec& spec, double z);

/// The scene with the vehicle at distance travelled_m (world coordinates: x right, y down, z along
/// the road; the road starts level at y = camera height). The road is one plane piece per grade
/// and pieces of at most 4 m along each vertical curve (chords of the exact profile);
/// on a curve the lane lines, rails and obstacles bend away from the vehicle's heading by
/// (z - travelled_m)^2 / (2 radius) (a curve of constant radius looks the same from every point
/// of it). Guard rails on a curved or graded road are beams of short straight pieces, without
/// posts.
render::Scene make_scene(const SceneSpec& spec, double travelled_m = 0.0);
/// Renders frame k (0-based): the vehicle has moved k speed / frame_rate along the road.
Frame render_frame(const SceneSpec& spec, int frame);

/// \brief Road-plane geometry compensation (Williamson (1997) section 3.3.2): at row y, plane k
/// searches the disparity base(y) + k px, where base(y) = max(0, g(y) - below_px) and g(y) = B (y -
/// cy) / h is the disparity of the level road (unit baseline B, camera height h). A road pixel then
/// matches near plane below_px at every row, with a square window, and D planes cover heights from
/// below the road up to about D - below_px px of disparity above it.
struct RoadTable {
  GcTable table;
  std::vector<std::int32_t> row_base16;  ///< base(y) in 1/16 px, one per row
};
RoadTable road_plane_table(const RigSpec& rig, int disparities, int below_px);
/// The same for any rectified rig: baselines in units of baseline_m, road camera_height_m below
/// the camera, horizon at row cy.
RoadTable road_plane_table(int width, int height, const std::vector<lut::Baseline>& baselines,
                           double baseline_m, double camera_height_m, double cy, int disparities,
                           int below_px);

/// One rectified table plus a row-offset memory: at row y plane k searches base16[y] / 16 + k px
/// (base16: one offset per row, 1/16 px). The two road tables above are two choices of base16.
RoadTable row_offset_table(int width, int height, const std::vector<lut::Baseline>& baselines,
                           int disparities, std::vector<std::int32_t> base16);

/// A plain rectified table (every row base min_disparity), in the same form.
RoadTable rectified_road_table(const RigSpec& rig, int disparities);
RoadTable rectified_road_table(int width, int height, const std::vector<lut::Baseline>& baselines,
                               int disparities, int min_disparity = 0);

// ---------------------------------------------------------------- the machine on a highway

enum class TableKind { kRectified, kRoadPlane };
/// "rectified" or "road"; throws std::invalid_argument naming the value otherwise.
TableKind parse_table_kind(const std::string& text);
std::string to_string(TableKind kind);

/// \brief How the machine is configured for the road (docs/postprocessing.md explains the
/// defaults and measures the alternative): the road-plane table of Williamson (1997) 3.3.2 with 48
/// planes from 8 px below the road, and a 7 x 7 window (a 20 cm obstacle at 100 m is 7 px tall). A
/// rectified table needs 128 disparities to reach the bottom row (29 m) and matches the slanted
/// road badly.
struct MachineSpec {
  TableKind table = TableKind::kRoadPlane;
  int disparities = 48;  ///< 1..256; road table: the road at plane below_px, up to 39 px above it
  int below_px = 8;      ///< road-plane table: planes below the road
  int window = 7;        ///< odd SSAD window side 1..13
  bool subpixel = true;
  void validate() const;
};

/// \brief One processed frame: min-finder output, disparity, confidence, detection, timings.
struct Processed {
  Image<MinFindOut> mf;
  GreyImage base;               ///< digitized base camera
  Image<float> disparity;       ///< px, sub-pixel
  confidence::Maps confidence;  ///< all four measures
  obstacle::Detection detection;
  /// method "profile": the frame's road profile the detector used (the DSP's loop reuses it).
  std::optional<road::Profile> profile;
  /// A tracking frame: how far the road of the last whole frame was moved to this one (px of
  /// disparity; none when no row of the region could measure it).
  std::optional<double> road_shift_px;
  double pipeline_ms = 0.0;  ///< golden pipeline (the machine)
  double post_ms = 0.0;      ///< sub-pixel + confidence (combined) + detection (the DSP)
};

/// \brief The stereo machine configured for a rig, with its table built once.
class Machine {
 public:
  /// The highway rig (three cameras, RigSpec geometry).
  Machine(const RigSpec& rig, const MachineSpec& spec);
  /// Any rectified rig of width x height images: baselines of the non-base cameras in unit
  /// baselines, geometry of the base camera (its camera height places the road-plane table).
  Machine(int width, int height, const std::vector<lut::Baseline>& baselines,
          const obstacle::Geometry& geometry, const MachineSpec& spec, int min_disparity = 0);
  const MachineSpec& spec() const { return spec_; }
  /// The disparity of plane 0 at every row, 1/16 px: the table's own row base, plus the
  /// frame's row offset and 16 x its first plane.
  const std::vector<std::int32_t>& row_base16() const { return row_base16_; }
  const PipelineConfig& config() const { return config_; }
  const obstacle::Geometry& geometry() const { return geometry_; }
  const std::vector<lut::Baseline>& baselines() const { return baselines_; }
  confidence::Options confidence_options() const;
  /// Writes the row-offset memory for the next frame (the DSP between frames): one offset per
  /// row, 1/16 px, each 0..16 (2048 - disparities). Needs the rectified table from disparity 0
  /// (its planes then search row_base16[y] / 16 + k px at row y, as row_offset_table); the
  /// offsets move each camera along its baseline (program_frame). Keeps region and planes.
  void program_rows(std::vector<std::int32_t> row_base16);
  /// Programs the next frame's configuration (docs/pipeline.md "Per-frame configuration"):
  /// region, plane range and row offsets on top of the table's own rows; the epipolar steps
  /// are the baselines' (fc.steps is replaced). Throws std::invalid_argument naming the field.
  void program_frame(FrameConfig fc);
  const FrameConfig& frame() const { return frame_; }
  /// Runs the pipeline on the camera images (base first) and post-processes with `method`
  /// ("plane" or "rows").
  /// `geometry` (optional) replaces the rig's for the detector (a pitch-corrected horizon).
  /// `tracking_road` (a tracking frame, sm::track): the road disparity of every row from the last
  /// whole frame; the region is searched with detect_profile over it, the frame is marked
  /// tracking (no free space) and the road region's sight is not required.
  Processed process(const std::vector<RgbImage>& cameras, const obstacle::DetectOptions& plane_opt,
                    const obstacle::RowOptions& row_opt, const std::string& method,
                    const obstacle::Geometry* geometry = nullptr,
                    const std::vector<double>* tracking_road = nullptr) const;

 private:
  MachineSpec spec_;
  obstacle::Geometry geometry_;
  std::vector<lut::Baseline> baselines_;
  PipelineConfig config_;
  std::vector<std::int32_t> table_base16_;  ///< the table's own plane-0 disparity per row
  std::vector<std::int32_t> row_base16_;    ///< with the frame's offsets and first plane
  FrameConfig frame_;
  int width_ = 0, height_ = 0;
  int min_disparity_ = 0;
  TableKind table_kind_ = TableKind::kRoadPlane;
};

/// \brief Detections of one frame against its ground truth, strictly: a detection meets a true
/// obstacle when its box meets the obstacle's box grown by `grow_px` (the SSAD window fattens the
/// foreground), and detections are matched one to one with the obstacles they meet (a maximum
/// matching, larger detections tried first), so one detection covering two obstacles is one hit.
/// An unmatched detection that meets an obstacle is a duplicate; one that meets none is roadside
/// structure when its box, grown alike, contains guard-rail pixels, else a false obstacle.
struct FrameScore {
  bool blind = false;  ///< the detection's status was "blind"
  int visible = 0;     ///< true obstacles with pixels in the base image
  int detected = 0;    ///< of them matched with a detection
  int duplicates = 0;  ///< detections of obstacles already matched with another
  int false_obstacles = 0;
  int structure = 0;                              ///< detections of the guard rails
  std::vector<obstacle::DetectionClass> classes;  ///< per detection
  std::vector<int> truth_id;        ///< per detection: the obstacle matched or met (1..N), 0 = none
  std::vector<double> range_error;  ///< per detected obstacle: (range - true) / true
  std::vector<double> height_error;  ///< per detected obstacle: height - true height, m
};
FrameScore score(const Frame& frame, const obstacle::Detection& det, int grow_px);

}  // namespace sm::highway
