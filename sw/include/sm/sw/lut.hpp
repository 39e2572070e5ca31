// SPDX-License-Identifier: MIT
// Geometry-compensation tables for rectified rigs whose cameras sit at 2-D baseline vectors.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "sm/golden/pipeline.hpp"
#include "sm/golden/table_source.hpp"

namespace sm::lut {

/// \brief Baseline of one camera relative to the base, in units of the rig's unit baseline.
/// A point at (x, y) in the base with disparity d appears at (x - bx d, y - by d) in the camera.
struct Baseline {
  double bx = 0.0;
  double by = 0.0;
};

/// Table for a rectified rig: camera 0 is the identity, camera c (1..N-1, baselines[c-1]) at
/// plane k points at X16 = 16 x - round(bx * 16 (min_disparity + k)), likewise Y. Entries beyond the
/// kGcMargin band (or int16) are saturated into it: the golden model clamps coordinates into the
/// image before sampling, so saturation never changes a sample (a test proves it).
GcTable rectified_table(int width, int height, const std::vector<Baseline>& baselines,
                        int disparities, int min_disparity = 0);

/// The same rig as a bounded source: per camera and plane the shift (round(bx * 16 (min_disparity
/// + k)), likewise y); its rows give the samples of rectified_table's rows exactly (a test proves
/// it), in O(cameras x disparities) memory.
ShiftSource rectified_source(int width, int height, const std::vector<Baseline>& baselines,
                             int disparities, int min_disparity = 0);

/// \brief A real-valued geometry-compensation mapping: where base pixel (x, y) at disparity plane k
/// lands in camera c, in px. Every table generator (calibrated rig, parallel-plane homographies,
/// ground-plane scheme) is one; the full table rounds it, the compact form approximates it and the
/// report measures the compact form against it.
class Mapping {
 public:
  virtual ~Mapping() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual int num_cameras() const = 0;
  virtual int disparities() const = 0;
  /// Position in camera c of base pixel (x, y) at plane k (k ignored for c = 0). x and y may lie
  /// outside the image (the compact grid's last nodes do). Non-finite when the point is behind the
  /// camera.
  virtual Eigen::Vector2d position(int camera, int plane, double x, double y) const = 0;
};

/// \brief What happened while a mapping was rounded into a table.
struct TableStats {
  /// Where an entry lies: camera, plane, base pixel.
  struct At {
    int camera = 0, plane = 0, x = 0, y = 0;
  };
  std::uint64_t entries = 0;     ///< all entries of all cameras
  std::uint64_t saturated = 0;   ///< entries beyond the kGcMargin band, saturated into it
  std::uint64_t non_finite = 0;  ///< points behind a camera (stored as the band's low corner)
  std::uint64_t outside = 0;     ///< entries outside the image (the sample clamps them)
  At first_saturated;            ///< the first of each kind, in table order
  At first_non_finite;
};

/// One coordinate in px to a table entry: lround(16 v) (half away from zero), saturated into the
/// kGcMargin band of an image `size` px wide and into int16, exactly as rectified_table does.
std::int16_t to_entry16(double v, int size, bool* saturated = nullptr);

/// The full table of a mapping: every entry to_entry16() of the real position; non-finite
/// positions become (-16 kGcMargin, -16 kGcMargin) and are counted.
GcTable table_from_mapping(const Mapping& m, TableStats* stats = nullptr);

/// \brief The mapping of a rectified rig (what rectified_table rounds): camera c at plane k is at
/// (x - bx d, y - by d), d = min_disparity + k.
class RectifiedMapping : public Mapping {
 public:
  RectifiedMapping(int width, int height, std::vector<Baseline> baselines, int disparities,
                   int min_disparity = 0);
  int width() const override { return width_; }
  int height() const override { return height_; }
  int num_cameras() const override { return static_cast<int>(baselines_.size()) + 1; }
  int disparities() const override { return disparities_; }
  Eigen::Vector2d position(int camera, int plane, double x, double y) const override;

 private:
  int width_, height_, disparities_, min_disparity_;
  std::vector<Baseline> baselines_;
};

/// \brief A full table read as a mapping (entries / 16, bilinear between pixels, clamped at the
/// image edge): lets a table from a file be compacted and measured.
class TableMapping : public Mapping {
 public:
  explicit TableMapping(GcTable table) : table_(std::move(table)) {}
  int width() const override { return table_.width(); }
  int height() const override { return table_.height(); }
  int num_cameras() const override { return table_.num_cameras(); }
  int disparities() const override { return table_.disparities(); }
  Eigen::Vector2d position(int camera, int plane, double x, double y) const override;
  const GcTable& table() const { return table_; }

 private:
  GcTable table_;
};

}  // namespace sm::lut
