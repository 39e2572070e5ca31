// SPDX-License-Identifier: MIT
// The per-frame configuration of the geometry-compensation unit (docs/pipeline.md "Per-frame
// configuration"): the region of the base image matched, the range of table planes searched and a
// row-offset memory that moves every plane of a row along each camera's epipolar step. The DSP
// writes it while the previous frame runs; the gc latches it when it starts matching a frame.
// match_frame() is the golden model of one frame under its configuration; frame_samples() is the
// textbook form (gc_sample per sample) the tests and the RTL testbench compare with.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sm/golden/limits.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/golden/table_source.hpp"

namespace sm {

/// Fractional bits of an epipolar step (Q4.12: -8 .. +8 px of shift per px of row offset).
inline constexpr int kEpiStepFracBits = 12;
/// Largest row offset, 1/16 px (just under 2048 px).
inline constexpr std::int32_t kMaxRowOffset16 = 32767;

/// \brief The shift of camera c >= 1 per unit of row offset, Q4.12 signed 16 bit, per axis. For a
/// rectified camera at (bx, by) unit baselines: round(4096 bx), round(4096 by) (epi_step_of).
struct EpiStep {
  std::int16_t ex = 0;
  std::int16_t ey = 0;
  friend bool operator==(const EpiStep& a, const EpiStep& b) {
    return a.ex == b.ex && a.ey == b.ey;
  }
};

/// The Q4.12 step of a baseline component, rounded half away from zero; throws
/// std::invalid_argument naming `field` unless it is finite and |b| < 8.
std::int16_t epi_step_of(double b, const char* field);

/// Shift of one sample, 1/16 px: (off16 e + 2^11) >> 12 (round half up, arithmetic shift).
inline std::int32_t epi_shift(std::int32_t off16, std::int16_t e) {
  return (off16 * std::int32_t{e} + (std::int32_t{1} << (kEpiStepFracBits - 1))) >>
         kEpiStepFracBits;
}

/// \brief One frame's configuration. The defaults of whole() match the whole image and every plane
/// with no offset: the machine without per-frame configuration.
struct FrameConfig {
  int x0 = 0, y0 = 0;         ///< region origin in the base image, px
  int width = 0, height = 0;  ///< region size, px, >= 1
  int first = 0;              ///< first table plane searched
  int planes = 0;             ///< planes searched, >= 1; first + planes <= table disparities
  /// Row-offset memory, 1/16 px, one per base-image row, each 0..kMaxRowOffset16; empty = all 0.
  std::vector<std::int32_t> row_offset16;
  /// Epipolar step of camera c at [c - 1] (quasi-static in hardware: set with the table); empty =
  /// all 0 (the offsets then move nothing).
  std::vector<EpiStep> steps;

  /// The whole image, every plane, no offsets.
  static FrameConfig whole(int width, int height, int disparities);
  /// Throws std::invalid_argument naming the field and value unless the configuration fits an
  /// image of width x height, a table of `disparities` planes and `cameras` cameras.
  void validate(int image_width, int image_height, int disparities, int cameras) const;
  bool is_whole(int image_width, int image_height, int disparities) const;
  /// The region is the whole image (whatever the planes and offsets).
  bool whole_region(int image_width, int image_height) const {
    return x0 == 0 && y0 == 0 && width == image_width && height == image_height;
  }
  std::int32_t offset16(int y) const {
    return row_offset16.empty() ? 0 : row_offset16[static_cast<std::size_t>(y)];
  }
  EpiStep step(int camera) const {
    return steps.empty() ? EpiStep{} : steps[static_cast<std::size_t>(camera - 1)];
  }
  /// Every field as text (for caches and messages).
  std::string key() const;
  friend bool operator==(const FrameConfig& a, const FrameConfig& b) {
    return a.x0 == b.x0 && a.y0 == b.y0 && a.width == b.width && a.height == b.height &&
           a.first == b.first && a.planes == b.planes && a.row_offset16 == b.row_offset16 &&
           a.steps == b.steps;
  }
};

/// The region's view of a table: width x height pixels, `planes` planes; row (c, k, j) holds the
/// entries of table row (c, first + k, y0 + j) from column x0 on, each moved by camera c's shift
/// at row y0 + j (explicit entries clamped into the image, which leaves every sample unchanged).
class FrameSource : public GcSource {
 public:
  /// `source` and `fc` must outlive the view; validates fc against the source.
  FrameSource(const GcSource& source, const FrameConfig& fc);
  int width() const override { return fc_.width; }
  int height() const override { return fc_.height; }
  int num_cameras() const override { return src_.num_cameras(); }
  int disparities() const override { return fc_.planes; }
  GcRow row(int camera, int d, int y, GcScratch& scratch) const override;
  std::uint64_t bytes() const override { return src_.bytes(); }
  void validate() const override { src_.validate(); }

 private:
  const GcSource& src_;
  const FrameConfig& fc_;
};

/// One frame under its configuration: the min-finder output of the region (fc.width x fc.height,
/// disparity index k = plane first + k), from the full-size code images. `full` holds the image
/// size, table disparities and the window. Equal to match(params of the region, FrameSource).
Image<MinFindOut> match_frame(const PipelineParams& full, const GcSource& source,
                              const std::vector<GreyImage>& codes, const FrameConfig& fc,
                              int threads = 1);

/// The whole pipeline for one frame under its configuration: the front end on the whole camera
/// images, then match_frame (the region's min-finder output).
Image<MinFindOut> run_pipeline(const PipelineConfig& config, const GcSource& source,
                               const std::vector<RgbImage>& cameras, const FrameConfig& fc,
                               int threads = 1, PipelineTrace* trace = nullptr);

/// The textbook samples of one frame: out[camera][k] is the region image of camera `camera` at
/// plane k (camera 0: its single plane, k = 0 only), each sample gc_sample of the table entry
/// moved by the camera's shift (docs/pipeline.md "Per-frame configuration").
std::vector<std::vector<GreyImage>> frame_samples(const GcSource& source,
                                                  const std::vector<GreyImage>& codes,
                                                  const FrameConfig& fc);

/// The textbook frame: frame_samples, then sad, ssad and min_find (the tests' reference).
Image<MinFindOut> match_frame_reference(const PipelineParams& full, const GcSource& source,
                                        const std::vector<GreyImage>& codes, const FrameConfig& fc);

}  // namespace sm
