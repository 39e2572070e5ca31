// SPDX-License-Identifier: MIT
// Golden model of the multi-baseline stereo pipeline: one pure function per unit and the whole
// pipeline, frame at a time, integer arithmetic only. docs/pipeline.md is the prose form of this file;
// every rounding, saturation, border rule and tie-break below is the contract of the RTL and SystemC.
//
// OpenCV StereoBM parameters and ours:
//   numDisparities -> PipelineParams::disparities (any count 1..256, not only multiples of 16)
//   blockSize      -> PipelineParams::window (odd 1..13)
//   preFilterType/Size/Cap -> LoG convolver + compressor (log_size, log_sigma, compress_scale)
//   minDisparity   -> the geometry-compensation table (plane 0 may be any disparity)
//   uniquenessRatio -> host side, from MinFindOut::second (sw/ post-processing)
//   textureThreshold, speckle filtering, disp12MaxDiff -> not supported in the machine.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sm/golden/image.hpp"
#include "sm/golden/limits.hpp"

namespace sm {

/// \brief The user-facing parameters of one pipeline configuration; validate() names bad fields.
struct PipelineParams {
  int num_cameras = 2;       ///< 2..6, camera 0 is the base
  int width = 0;             ///< px, 1..2048
  int height = 0;            ///< px, 1..2048
  int log_size = 11;         ///< odd LoG kernel side, 3..15
  double log_sigma = 1.0;    ///< LoG sigma in px, 0.5..4.0
  int compress_scale = 700;  ///< LoG response per code step near zero, 1..32767 (docs/pipeline.md)
  int disparities = 64;      ///< disparity planes searched, 1..256
  int window = 13;           ///< odd SSAD window side, 1..13

  /// Throws std::invalid_argument naming the first bad field, its value and the legal range.
  void validate() const;
  /// Every field as text (sigma exactly, in hex), for caches keyed by a parameter set.
  std::string key() const;
};

// ---------------------------------------------------------------- digitizer
/// ITU-R BT.601 luma in integers: (77 R + 150 G + 29 B + 128) >> 8, exact in 0..255.
std::uint8_t rgb_to_grey(Rgb p);
/// Digitizes 2..6 cameras of equal size (<= 2048 x 2048) into 8-bit grey; validates count and sizes.
std::vector<GreyImage> digitize(const std::vector<RgbImage>& cameras);
std::vector<GreyImage> digitize(const std::vector<GreyImage>& cameras);

// ---------------------------------------------------------------- LoG convolver
/// \brief Integer LoG kernel, size x size, row-major, positive centre, coefficients summing to 0.
struct LogKernel {
  int size = 0;
  std::vector<std::int16_t> coef;
  int at(int kx, int ky) const { return coef[static_cast<std::size_t>(ky * size + kx)]; }
  /// Sum of the positive coefficients (bounds the response: |resp| <= 255 * positive_sum()).
  int positive_sum() const;
};
/// The kernel -LoG(sigma) sampled at integer offsets, mean removed, scaled so that the positive
/// coefficients sum to 1024, rounded half away from zero; the rounding residue goes to the centre.
LogKernel make_log_kernel(int size, double sigma);
/// Convolution with replicated borders (coordinates clamped into the image). Output is exact int32
/// and fits kLogRespBits signed bits.
Image<std::int32_t> log_convolve(const GreyImage& in, const LogKernel& kernel);

// ---------------------------------------------------------------- compressor
/// \brief 15 ascending thresholds: code = number of thresholds t with response >= t (0..15).
struct CompressTable {
  std::array<std::int32_t, limits::kNumThresholds> threshold{};
  void validate() const;  ///< strictly ascending
};
/// The default non-linear sign-preserving curve: code - 8 follows 8 tanh(r / (8 s)), s = scale.
/// Thresholds t[7+k] = round(8 s atanh(k / 8)) for k = 1..7, t[7] = 0, t[7-k] = 1 - t[7+k].
CompressTable make_compress_table(int scale);
std::uint8_t compress_one(std::int32_t response, const CompressTable& table);
GreyImage compress(const Image<std::int32_t>& response, const CompressTable& table);

// ---------------------------------------------------------------- geometry compensation
/// \brief One table entry: where a base pixel lands in a camera, in 1/16 px (signed 16 bit).
struct GcEntry {
  std::int16_t x16 = 0;
  std::int16_t y16 = 0;
  friend bool operator==(const GcEntry& a, const GcEntry& b) {
    return a.x16 == b.x16 && a.y16 == b.y16;
  }
};

/// \brief The full 3-D table (x, y, disparity, camera) -> (X, Y). Camera 0 (the base) has one plane
/// used for every disparity; cameras 1..N-1 have one plane per disparity.
class GcTable {
 public:
  GcTable() = default;
  /// Allocates an identity table (every entry points at its own pixel). Throws if the size is
  /// illegal or the table would exceed kMaxTableBytes.
  GcTable(int width, int height, int num_cameras, int disparities);

  static constexpr std::uint64_t kMaxTableBytes = std::uint64_t{4} << 30;

  int width() const { return width_; }
  int height() const { return height_; }
  int num_cameras() const { return cameras_; }
  int disparities() const { return disparities_; }
  int planes_of(int camera) const { return camera == 0 ? 1 : disparities_; }

  /// Row y of plane (camera, d); d is ignored for the base camera.
  GcEntry* row(int camera, int d, int y) { return entries_.data() + offset(camera, d, y); }
  const GcEntry* row(int camera, int d, int y) const {
    return entries_.data() + offset(camera, d, y);
  }
  GcEntry& at(int camera, int d, int x, int y) { return row(camera, d, y)[x]; }
  const GcEntry& at(int camera, int d, int x, int y) const { return row(camera, d, y)[x]; }

  /// Every entry lies within kGcMargin px of the image (X in [-16 M, 16 (W - 1 + M)] and likewise
  /// Y). Throws std::invalid_argument naming camera, disparity, pixel and value otherwise.
  void validate() const;

  friend bool operator==(const GcTable& a, const GcTable& b) {
    return a.width_ == b.width_ && a.height_ == b.height_ && a.cameras_ == b.cameras_ &&
           a.disparities_ == b.disparities_ && a.entries_ == b.entries_;
  }

 private:
  std::size_t offset(int camera, int d, int y) const {
    const std::size_t plane =
        camera == 0
            ? 0
            : 1 + static_cast<std::size_t>(camera - 1) * static_cast<std::size_t>(disparities_) +
                  static_cast<std::size_t>(d);
    return (plane * static_cast<std::size_t>(height_) + static_cast<std::size_t>(y)) *
           static_cast<std::size_t>(width_);
  }

  int width_ = 0;
  int height_ = 0;
  int cameras_ = 0;
  int disparities_ = 0;
  std::vector<GcEntry> entries_;
};

/// One re-projected sample: the coordinate is clamped into [0, 16 (W-1)] x [0, 16 (H-1)], then the
/// 4 neighbours p00 p10 p01 p11 of the 4-bit codes are interpolated exactly,
///   top = 16 p00 + fx (p10 - p00), bot = 16 p01 + fx (p11 - p01), v = 16 top + fy (bot - top),
/// and rounded half up to 4.4 fixed point: (v + 8) >> 4, in 0..240.
std::uint8_t gc_sample(const GreyImage& codes, GcEntry entry);
/// Re-projects a whole code image through plane (camera, d) of the table.
GreyImage gc_remap(const GreyImage& codes, const GcTable& table, int camera, int d);

// ---------------------------------------------------------------- SAD, SSAD, min-finder
/// Sum over the non-base cameras of |sample_c - base| for one disparity plane (0..1200).
Image<std::uint16_t> sad(const GreyImage& base_samples, const std::vector<GreyImage>& samples);
/// Window sum of a SAD plane over window x window pixels, the window clipped to the image
/// (equivalently: SAD is 0 outside the image). window is odd 1..13.
Image<std::uint32_t> ssad(const Image<std::uint16_t>& sad_plane, int window);

/// \brief What the min-finder sends to the DSP for one pixel.
struct MinFindOut {
  std::uint16_t disp = 0;                    ///< best disparity index; ties pick the smallest index
  std::uint32_t best = limits::kSsadNone;    ///< C1 = SSAD(disp)
  std::uint32_t left = limits::kSsadNone;    ///< SSAD(disp - 1), kSsadNone when disp == 0
  std::uint32_t right = limits::kSsadNone;   ///< SSAD(disp + 1), kSsadNone when disp == D - 1
  std::uint32_t second = limits::kSsadNone;  ///< C2 = min SSAD(d) over |d - disp| >= 2, or none
  friend bool operator==(const MinFindOut& a, const MinFindOut& b) {
    return a.disp == b.disp && a.best == b.best && a.left == b.left && a.right == b.right &&
           a.second == b.second;
  }
  friend bool operator!=(const MinFindOut& a, const MinFindOut& b) { return !(a == b); }
};
/// Min-finder over the SSAD values of one pixel for d = 0..count-1 (count >= 1), by definition.
MinFindOut min_find(const std::uint32_t* ssad_by_disparity, int count);
/// The match stage composed of the unit functions on given samples: plane k's SAD of `base` and
/// others[k] (the samples of cameras 1..N-1 at plane k), its SSAD over `window`, then min_find
/// per pixel over the planes. The textbook form the fast paths are tested against.
Image<MinFindOut> compose_match(const GreyImage& base,
                                const std::vector<std::vector<GreyImage>>& others, int window);

/// \brief The streaming form of the min-finder, one disparity at a time in ascending order, as the
/// hardware computes it; finish() equals min_find() over the same values (a test proves it).
class MinFindStream {
 public:
  void push(std::uint32_t value);
  MinFindOut finish() const;

 private:
  int next_d_ = 0;
  std::uint32_t prev_ = limits::kSsadNone;         // SSAD(d - 1)
  std::uint32_t prefix_min2_ = limits::kSsadNone;  // min SSAD(0 .. d - 2)
  std::uint32_t before_ = limits::kSsadNone;       // min SSAD(0 .. best - 2)
  std::uint32_t after_ = limits::kSsadNone;        // min SSAD(best + 2 .. d - 1)
  MinFindOut out_;
};

// ---------------------------------------------------------------- whole pipeline
/// \brief Everything a pipeline run needs, with the programmable tables made explicit.
struct PipelineConfig {
  PipelineParams params;
  LogKernel kernel;
  CompressTable compress;
  GcTable table;
  /// Builds kernel and compressor table from params and adopts table; validates all of it
  /// (table size must equal params' size, cameras and disparities).
  static PipelineConfig make(const PipelineParams& params, GcTable table);
  /// Kernel and compressor table only (validated), for runs whose table comes from a GcSource
  /// (sm/golden/table_source.hpp); `table` stays empty.
  static PipelineConfig make_front(const PipelineParams& params);
  void validate() const;
};

/// \brief Per-camera intermediate images of a run, for tests and pictures.
struct PipelineTrace {
  std::vector<GreyImage> grey;
  std::vector<Image<std::int32_t>> response;
  std::vector<GreyImage> codes;
  double front_ms = 0.0;  ///< wall time of digitizer + LoG + compressor, all cameras
  double match_ms = 0.0;  ///< wall time of the match stage
};

/// Matching stage (geometry compensation, SAD, SSAD, min-finder) on the 4-bit code images, row by
/// row with running sums; equal to composing gc_remap, sad, ssad and min_find (tests prove it).
Image<MinFindOut> match(const PipelineConfig& config, const std::vector<GreyImage>& codes);

/// The whole pipeline from camera images to the min-finder output.
Image<MinFindOut> run_pipeline(const PipelineConfig& config, const std::vector<RgbImage>& cameras,
                               PipelineTrace* trace = nullptr);
Image<MinFindOut> run_pipeline(const PipelineConfig& config, const std::vector<GreyImage>& cameras,
                               PipelineTrace* trace = nullptr);

}  // namespace sm
