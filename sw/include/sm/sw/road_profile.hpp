// SPDX-License-Identifier: MIT
// The road profile in v-disparity (Labayrade, Aubert and Tarel, "Real time obstacle detection in
// stereovision on non flat road geometry through v-disparity representation", 2002) and the DSP's
// loop that programs the next frame's row offsets from it: plane k at row y is searched at
// disparity offset(y) + k, so one rectified table plus a row-offset memory follows any road
// profile and any pitch of the vehicle. docs/postprocessing.md "Adaptive row offsets".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sm/golden/image.hpp"
#include "sm/sw/obstacle.hpp"

namespace sm::road {

/// \brief How the road profile is read from one frame.
struct ProfileOptions {
  float min_confidence = 0.05f;  ///< pixels below it do not vote, 0..1
  /// A row's road disparity is the peak of its histogram of 1/4 px bins when the peak (with its
  /// two neighbours) holds at least this share of the row's voting pixels, 0 < fraction <= 1.
  double min_fraction = 0.15;
  int min_votes = 16;   ///< voting pixels a row needs, >= 1
  int min_rows = 24;    ///< measured rows a profile needs, else it is not found, >= 2
  int smooth_rows = 9;  ///< odd median window over the measured rows, 1..99
  void validate() const;
};

/// \brief The road of one frame, row by row.
struct Profile {
  bool found = false;
  std::string reason;        ///< why not found (empty when found)
  std::vector<double> disp;  ///< per row: measured road disparity, px; NaN where not measured
  int rows_measured = 0;     ///< rows on the near-road line
  int rows_clipped = 0;      ///< rows whose peak lies on the lowest plane searched
  double slope = 0.0;        ///< fitted near-road line d = slope (y - horizon), px per row
  double horizon_row = 0.0;  ///< where that line reaches disparity 0
  int top_row = 0;           ///< the highest row the road was followed to (found only)
  /// The road followed up from the near line minus the line (the grades), on every row: 0 below
  /// the line's rows, joined linearly between road rows, constant above top_row.
  std::vector<double> residual;
  /// The road disparity of every row for obstacle::detect_profile: the line plus the residual
  /// (the followed road), made non-decreasing down the image (a running maximum), NaN where it is
  /// not above 0 (above the horizon); all NaN when not found.
  std::vector<double> road_disparity() const;
};

/// The profile of one frame from its disparity (px, obstacle::kNoDisparity where none) and
/// confidence. `row_base16` and `planes` are the frame's search range (row offsets in 1/16 px and
/// the plane count): a row whose peak is on its lowest plane is clipped (the road may be below it)
/// and is not used. The near-road line is grown up from the bottom: fitted by least squares to
/// the lowest min_rows measured rows, then to every measured row up to where 3 consecutive ones
/// lie more than 1.5 px off it. Above it the road is followed row by row: a row is road when its
/// peak is at most 1 px nearer than the road below it (a row nearer than that holds something
/// standing on the road), rows between are joined linearly (docs/postprocessing.md "Adaptive row
/// offsets"). Throws std::invalid_argument on sizes that differ or bad options.
Profile estimate(const Image<float>& disp, const Image<float>& conf,
                 const std::vector<std::int32_t>& row_base16, int planes,
                 const ProfileOptions& opt);

/// \brief The DSP's loop: row offsets for the next frame from the profiles of the last ones.
struct TrackerOptions {
  int planes = 48;    ///< planes the machine searches per row, 1..256
  int below_px = 16;  ///< planes kept below the predicted road, 0..planes - 1
  ProfileOptions profile;
  void validate() const;
};

enum class TrackState {
  kNominal,   ///< no frame yet: the level road of the nominal geometry
  kTracking,  ///< offsets from the last profile, its row shift predicted one frame ahead
  kLost,      ///< the last profile was not found: the level road, the road at the middle plane
};
std::string to_string(TrackState s);  ///< "nominal", "tracking", "lost"

class RoadTracker {
 public:
  /// geometry: the nominal rig (horizon row cy, camera height, unit baseline); height: rows.
  RoadTracker(const obstacle::Geometry& geometry, int height, const TrackerOptions& opt);
  /// The row offsets (1/16 px) to program for the next frame.
  const std::vector<std::int32_t>& offsets() const { return offsets_; }
  TrackState state() const { return state_; }
  /// The geometry with the horizon row the tracker expects for the next frame (cy moved by the
  /// predicted pitch), for the detector's road region.
  obstacle::Geometry geometry() const;
  /// After a frame searched with offsets(): reads its profile and computes the next offsets.
  const Profile& update(const Image<float>& disp, const Image<float>& conf);
  /// The same with the profile already read from the frame (road::estimate with offsets(),
  /// the tracker's planes and its profile options).
  const Profile& update(Profile profile);
  const Profile& last() const { return last_; }

 private:
  void set_level(double horizon_row, int below_px);
  obstacle::Geometry geo_;
  int height_;
  TrackerOptions opt_;
  std::vector<std::int32_t> offsets_;
  TrackState state_ = TrackState::kNominal;
  Profile last_;
  double horizon_ = 0.0;       ///< horizon row expected for the next frame
  double prev_horizon_ = 0.0;  ///< measured horizon of the frame before the last
  bool have_prev_ = false;
};

}  // namespace sm::road
