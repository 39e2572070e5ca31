// SPDX-License-Identifier: MIT
// Compact geometry-compensation table: on a coarse grid of nodes 2^g px apart, the position of the
// first disparity of a segment of 2^t disparities and the step per disparity, both in fixed point
// with kCompactFracBits fractional bits. expand_compact() is the contract of the hardware's compact
// mode: bilinear interpolation of the four surrounding nodes with shifts, then the step added once
// per disparity, then rounding to the 1/16 px entry of the full table. docs/lut.md states every
// width and rounding; integer arithmetic only.
#pragma once

#include <cstdint>
#include <vector>

#include "sm/golden/limits.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm::compact {

inline constexpr int kFracBits = 16;     ///< fractional bits of node positions and steps
inline constexpr int kMinGridShift = 2;  ///< node spacing 2^g px, g in 2..6 (4..64 px)
inline constexpr int kMaxGridShift = 6;
inline constexpr int kMaxSegmentShift = 8;  ///< 2^t disparities per segment, t in 0..8
/// |node position| <= kPosLimit (just under 4096 px): fits signed 29 bits.
inline constexpr std::int32_t kPosLimit = (std::int32_t{1} << 28) - 1;
/// |node step| <= kStepLimit (just under 256 px per disparity): fits signed 25 bits.
inline constexpr std::int32_t kStepLimit = (std::int32_t{1} << 24) - 1;

static_assert(kFracBits > limits::kSubpixBits + 1, "rounding needs a half-unit bit");

/// \brief One grid node of one segment: position at the segment's first disparity and step per
/// disparity, each axis in 1/2^kFracBits px. The base camera's nodes have step 0.
struct Node {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t sx = 0;
  std::int32_t sy = 0;
  friend bool operator==(const Node& a, const Node& b) {
    return a.x == b.x && a.y == b.y && a.sx == b.sx && a.sy == b.sy;
  }
};

/// \brief The compact table of all cameras. Camera 0 (base) has one segment; camera c >= 1 has
/// ceil(D / 2^t) segments. Each segment is a grid of grid_w() x grid_h() nodes; node (i, j) sits at
/// base pixel (i 2^g, j 2^g), the last column and row of nodes at or beyond the image edge.
class CompactTable {
 public:
  CompactTable() = default;
  /// All nodes zero. Throws std::invalid_argument naming the bad field (sizes as GcTable).
  CompactTable(int width, int height, int num_cameras, int disparities, int grid_shift,
               int segment_shift);

  int width() const { return width_; }
  int height() const { return height_; }
  int num_cameras() const { return cameras_; }
  int disparities() const { return disparities_; }
  int grid_shift() const { return grid_shift_; }
  int segment_shift() const { return segment_shift_; }
  int grid_w() const { return ((width_ - 1) >> grid_shift_) + 2; }
  int grid_h() const { return ((height_ - 1) >> grid_shift_) + 2; }
  int segments_of(int camera) const {
    return camera == 0 ? 1 : ((disparities_ - 1) >> segment_shift_) + 1;
  }
  /// Node (i, j) of segment s of camera c; layout segment-major, then row j, then column i.
  Node& node(int camera, int segment, int i, int j) { return nodes_[index(camera, segment, i, j)]; }
  const Node& node(int camera, int segment, int i, int j) const {
    return nodes_[index(camera, segment, i, j)];
  }
  std::size_t nodes_of(int camera) const {
    return static_cast<std::size_t>(segments_of(camera)) * static_cast<std::size_t>(grid_w()) *
           static_cast<std::size_t>(grid_h());
  }
  /// Bytes the hardware loads: 2 x 32-bit words per base node, 4 per node of the other cameras.
  std::uint64_t bytes() const;

  /// Node ranges (kPosLimit, kStepLimit) and zero base steps; throws naming camera, segment,
  /// node and value.
  void validate() const;

  friend bool operator==(const CompactTable& a, const CompactTable& b) {
    return a.width_ == b.width_ && a.height_ == b.height_ && a.cameras_ == b.cameras_ &&
           a.disparities_ == b.disparities_ && a.grid_shift_ == b.grid_shift_ &&
           a.segment_shift_ == b.segment_shift_ && a.nodes_ == b.nodes_;
  }

 private:
  std::size_t index(int camera, int segment, int i, int j) const;

  int width_ = 0;
  int height_ = 0;
  int cameras_ = 0;
  int disparities_ = 0;
  int grid_shift_ = 4;
  int segment_shift_ = 8;
  std::vector<Node> nodes_;  // camera 0, then camera 1 segment 0, 1, ..., camera 2 ...
};

/// \brief Position and step interpolated at one base pixel, 1/2^kFracBits px.
struct Sample {
  std::int64_t x = 0;
  std::int64_t y = 0;
  std::int64_t sx = 0;
  std::int64_t sy = 0;
};

/// Bilinear interpolation of the four nodes around base pixel (x, y) in segment s of camera c:
///   i = x >> g, u = x & (2^g - 1), j = y >> g, v = y & (2^g - 1),
///   top = N(i, j) (2^g - u) + N(i+1, j) u,  bot = N(i, j+1) (2^g - u) + N(i+1, j+1) u,
///   val = top (2^g - v) + bot v,  result = (val + 2^(2g-1)) >> 2g   (round half up)
/// for each of x, y, sx, sy. x, y must lie in the image.
Sample interpolate(const CompactTable& t, int camera, int segment, int x, int y);

/// Position of plane k (0..D-1; ignored for camera 0) in 1/2^kFracBits px:
/// p = interpolate(segment k >> t) + (k & (2^t - 1)) * step, per axis.
void position(const CompactTable& t, int camera, int plane, int x, int y, std::int64_t& px,
              std::int64_t& py);

/// A fixed-point position rounded half up to 1/16 px, (p + 2^(F-5)) >> (F-4), and saturated into
/// the kGcMargin band of an image `size` px wide (and into int16), as table generators do.
std::int16_t to_entry(std::int64_t p, int size);

/// The full-table entry of (camera, plane, x, y) in compact mode.
GcEntry entry(const CompactTable& t, int camera, int plane, int x, int y);

/// Expands the compact table into the full table the geometry-compensation unit would read;
/// equal to entry() at every (camera, plane, x, y) (a test proves it). Validates t first.
GcTable expand(const CompactTable& t);

}  // namespace sm::compact
