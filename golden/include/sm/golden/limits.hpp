// SPDX-License-Identifier: MIT
// Bit widths, ranges and sentinels of the stereo pipeline: the one table every model follows.
// docs/pipeline.md explains each entry; the RTL package is generated from this header, never retyped.
#pragma once

#include <cstdint>

namespace sm::limits {

// Cameras and image geometry.
inline constexpr int kMinCameras = 2;    ///< base camera + at least one other
inline constexpr int kMaxCameras = 6;    ///< as the CMU machine
inline constexpr int kMaxWidth = 2048;   ///< px
inline constexpr int kMaxHeight = 2048;  ///< px
inline constexpr int kGreyBits = 8;      ///< digitizer output, unsigned

// LoG convolver.
inline constexpr int kMinLogSize = 3;  ///< odd kernel side, px
inline constexpr int kMaxLogSize = 15;
inline constexpr int kLogPosSum = 1024;  ///< target sum of the positive coefficients
inline constexpr int kLogCoefBits = 12;  ///< signed coefficient width
inline constexpr int kLogRespBits = 20;  ///< signed response width (|resp| <= 255 * positive sum)
inline constexpr double kMinLogSigma = 0.5;
inline constexpr double kMaxLogSigma = 4.0;

// Compressor: 15 ascending thresholds map a response to a 4-bit code.
inline constexpr int kCodeBits = 4;
inline constexpr int kNumThresholds = (1 << kCodeBits) - 1;
inline constexpr int kCodeZero = 1 << (kCodeBits - 1);  ///< code of a zero response (8)
/// Largest default-curve scale: its top threshold 8 s atanh(7/8) = 10.83 s stays inside the
/// kLogRespBits signed range, so thresholds are kLogRespBits wide too.
inline constexpr int kMaxCompressScale = 32767;

// Geometry compensation.
inline constexpr int kSubpixBits = 4;  ///< table coordinates in 1/16 px
inline constexpr int kSubpix = 1 << kSubpixBits;
inline constexpr int kGcCoordBits = 16;  ///< signed table entry width per axis
inline constexpr int kGcMargin = 256;    ///< px a table may point outside the image
inline constexpr int kSampleBits =
    kCodeBits + kSubpixBits;  ///< re-projected sample, 4.4 fixed point

// Matching.
inline constexpr int kMinDisparities = 1;
inline constexpr int kMaxDisparities = 256;
inline constexpr int kDispBits = 8;   ///< disparity index 0..255
inline constexpr int kMinWindow = 1;  ///< odd SSAD window side
inline constexpr int kMaxWindow = 13;
inline constexpr int kSadBits = 11;   ///< <= (kMaxCameras-1) * 240 = 1200
inline constexpr int kSsadBits = 18;  ///< <= 1200 * 13 * 13 = 202800
inline constexpr std::uint32_t kSsadNone = (1u << kSsadBits) - 1;  ///< "no such value" sentinel

// Host output.
inline constexpr std::uint16_t kDispInvalid = 65535;  ///< invalid pixel in 1/16-px disparity PNGs

static_assert((kMaxCameras - 1) * 15 * kSubpix < (1 << kSadBits), "SAD width too small");
static_assert(std::uint64_t{(kMaxCameras - 1) * 15 * kSubpix} * kMaxWindow * kMaxWindow < kSsadNone,
              "SSAD width too small: the sentinel must exceed every real SSAD");
static_assert(kMaxDisparities <= (1 << kDispBits), "disparity index width too small");
static_assert(kMaxWidth * kSubpix - 1 <= 32767, "table coordinates must fit in int16");

}  // namespace sm::limits
