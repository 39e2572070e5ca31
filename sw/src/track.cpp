// SPDX-License-Identifier: MIT
// The tracking mode: region and plane range around the nearest detected obstacle.
#include "sm/sw/track.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sm::track {

void Options::validate() const {
  auto bad = [](const std::string& f, double v, const std::string& range) {
    throw std::invalid_argument("tracking " + f + " = " + std::to_string(v) + " is out of range " +
                                range);
  };
  if (margin_px < 0 || margin_px > 2048) bad("margin_px", margin_px, "[0, 2048]");
  if (!(grow >= 0 && grow <= 10)) bad("grow", grow, "[0, 10]");
  if (plane_margin < 1 || plane_margin > 256) bad("plane_margin", plane_margin, "[1, 256]");
  if (full_every < 0 || full_every > 100000) bad("full_every", full_every, "[0, 100000]");
  if (!(max_lateral_m > 0 && max_lateral_m <= 100)) bad("max_lateral_m", max_lateral_m, "(0, 100]");
}

std::string to_string(Mode m) { return m == Mode::kFull ? "full" : "tracking"; }

Tracker::Tracker(int width, int height, int planes, const Options& opt)
    : w_(width), h_(height), planes_(planes), opt_(opt) {
  opt_.validate();
  next_ = FrameConfig::whole(w_, h_, planes_);
}

void Tracker::go_full(const std::string& why) {
  next_ = FrameConfig::whole(w_, h_, planes_);
  mode_ = Mode::kFull;
  frames_since_full_ = 0;
  reason_ = why;
}

Mode Tracker::update(const obstacle::Detection& det, const Image<float>& disp,
                     const std::vector<std::int32_t>& row_base16) {
  if (mode_ == Mode::kFull) frames_since_full_ = 0;
  ++frames_since_full_;
  // the nearest obstacle in the vehicle's path (the list is nearest first)
  std::size_t index = det.obstacles.size();
  for (std::size_t i = 0; i < det.obstacles.size() && index == det.obstacles.size(); ++i) {
    if (std::abs(det.obstacles[i].lateral_m) <= opt_.max_lateral_m) index = i;
  }
  if (index == det.obstacles.size()) {
    go_full(mode_ == Mode::kTracking ? "lost: no obstacle in the path in the tracked region"
                                     : "no obstacle in the path");
    return mode_;
  }
  if (opt_.full_every > 0 && frames_since_full_ >= opt_.full_every) {
    go_full("a whole frame every " + std::to_string(opt_.full_every) + " frames");
    return mode_;
  }
  const obstacle::Obstacle& ob = det.obstacles[index];
  const std::int32_t label = static_cast<std::int32_t>(index) + 1;
  // the obstacle's disparities, px
  float dmin = 1e30f, dmax = -1e30f;
  for (int y = ob.y0; y <= ob.y1; ++y) {
    const std::int32_t* lab = det.labels.row(y);
    const float* d = disp.row(y);
    for (int x = ob.x0; x <= ob.x1; ++x) {
      if (lab[x] != label || d[x] == obstacle::kNoDisparity) continue;
      dmin = std::min(dmin, d[x]);
      dmax = std::max(dmax, d[x]);
    }
  }
  if (dmax < dmin) {
    go_full("the obstacle has no disparity");
    return mode_;
  }
  const int gx = opt_.margin_px + static_cast<int>(std::lround(opt_.grow * (ob.x1 - ob.x0 + 1)));
  const int gy = opt_.margin_px + static_cast<int>(std::lround(opt_.grow * (ob.y1 - ob.y0 + 1)));
  const int x0 = std::max(0, ob.x0 - gx), x1 = std::min(w_ - 1, ob.x1 + gx);
  const int y0 = std::max(0, ob.y0 - gy), y1 = std::min(h_ - 1, ob.y1 + gy);
  // the planes of those disparities +- plane_margin px at every row of the region (the obstacle
  // may move to any of them: the table's plane 0 differs from row to row); absolute planes
  // (row_base16 holds this frame's first plane)
  const double base0 = static_cast<double>(next_.first) * limits::kSubpix;
  int kmin = planes_, kmax = -1;
  for (int y = y0; y <= y1; ++y) {
    const double b = (row_base16[static_cast<std::size_t>(y)] - base0) / limits::kSubpix;
    kmin = std::min(kmin, static_cast<int>(std::floor(dmin - opt_.plane_margin - b)));
    kmax = std::max(kmax, static_cast<int>(std::ceil(dmax + opt_.plane_margin - b)));
  }
  const int first = std::clamp(kmin, 0, planes_ - 1);
  const int last = std::clamp(kmax, first, planes_ - 1);
  next_.x0 = x0;
  next_.y0 = y0;
  next_.width = x1 - x0 + 1;
  next_.height = y1 - y0 + 1;
  next_.first = first;
  next_.planes = last - first + 1;
  mode_ = Mode::kTracking;
  reason_ = "obstacle at (" + std::to_string(ob.x0) + ", " + std::to_string(ob.y0) + ")-(" +
            std::to_string(ob.x1) + ", " + std::to_string(ob.y1) + "), planes " +
            std::to_string(first) + ".." + std::to_string(last);
  return mode_;
}

}  // namespace sm::track
