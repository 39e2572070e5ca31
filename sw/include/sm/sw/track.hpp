// SPDX-License-Identifier: MIT
// The DSP's tracking mode (docs/postprocessing.md "Tracking"): after a frame with an obstacle the
// machine matches only a region around it and the planes its disparities span, for as long as
// the obstacle stays detected; every full_every-th frame, and the frame after it is lost, the
// whole image and range again. The frame configurations go to the gc (sm::FrameConfig).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sm/golden/frame_config.hpp"
#include "sm/golden/image.hpp"
#include "sm/sw/obstacle.hpp"

namespace sm::track {

/// \brief How the region and the plane range are chosen.
struct Options {
  /// Region: the obstacle's box grown by margin_px plus grow times its size on every side, px.
  int margin_px = 24;
  double grow = 0.5;  ///< 0..10
  /// Planes: those of the obstacle's disparities +- plane_margin px at every row of the region
  /// (>= 1 covers the next frame's approach).
  int plane_margin = 2;
  /// Every full_every-th frame is whole (new obstacles, the road); 0: only after a loss.
  int full_every = 10;
  /// The tracked obstacle is the nearest one in the vehicle's path: |lateral| <= this, m (> 0).
  double max_lateral_m = 1.8;
  void validate() const;
};

enum class Mode {
  kFull,      ///< the whole image and every plane
  kTracking,  ///< a region and plane range around the tracked obstacle
};
std::string to_string(Mode m);  ///< "full", "tracking"

/// \brief The tracker: the next frame's configuration from the last frame's detection.
class Tracker {
 public:
  /// width x height image, `planes` planes in the table.
  Tracker(int width, int height, int planes, const Options& opt);
  /// The configuration to program for the next frame (whole before the first update).
  const FrameConfig& next() const { return next_; }
  Mode mode() const { return mode_; }
  /// After a frame processed with next(): its detection (the tracked obstacle is the nearest
  /// one within max_lateral_m of the vehicle's axis), disparity (px, kNoDisparity where none) and row base (1/16 px per row, the plane-0
  /// disparity, sm::highway::Machine::row_base16). Returns the next mode.
  Mode update(const obstacle::Detection& det, const Image<float>& disp,
              const std::vector<std::int32_t>& row_base16);
  /// Why the last update chose its mode ("obstacle at (x, y)-(x, y), planes a..b", "lost", ...).
  const std::string& reason() const { return reason_; }

 private:
  void go_full(const std::string& why);
  int w_, h_, planes_;
  Options opt_;
  FrameConfig next_;
  Mode mode_ = Mode::kFull;
  int frames_since_full_ = 0;
  std::string reason_ = "first frame";
};

}  // namespace sm::track
