// SPDX-License-Identifier: MIT
// Per-pixel confidence of the stereo machine's output (host side): Williamson's texture measure
// (absolute derivative of Gaussian along the epipolar direction, the LoG's sigma and size), the
// sharpness of the SSAD minimum, the peak ratio (C2 - C1) / C1 of Hedenberg and Åstrand, and a
// combined measure (docs/postprocessing.md derives it); plus the bad-pixel rate against coverage
// used to compare them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sm/golden/pipeline.hpp"
#include "sm/sw/eval.hpp"
#include "sm/sw/lut.hpp"

namespace sm::confidence {

enum class Measure { kTexture, kSharpness, kPeakRatio, kCombined };
inline constexpr Measure kAllMeasures[] = {Measure::kTexture, Measure::kSharpness,
                                           Measure::kPeakRatio, Measure::kCombined};
std::string to_string(Measure m);  ///< "texture", "sharpness", "peak_ratio", "combined"

/// \brief Parameters of the confidence measures.
struct Options {
  double sigma = 1.0;                    ///< Gaussian sigma, px: the LoG's (0.5..4)
  int size = 11;                         ///< odd filter side, px: the LoG's (3..15)
  int window = 13;                       ///< the SSAD window side (odd 1..13), for the combined
  std::vector<lut::Baseline> baselines;  ///< the non-base cameras (epipolar directions), 1..5
  /// Combined measure: SSAD per window pixel and camera pair that counts as "noise" (4.4 fixed
  /// point sample units; 16 = one 4-bit code step), >= 0.
  double ssad_floor = 1.0;
  /// Combined measure: windowed texture (grey levels per px) at which the texture factor is 1/2,
  /// > 0. About the derivative filter's response to sensor noise of 1.5 grey levels.
  double texture_half = 0.5;
  /// Combined measure: a pixel whose disparity index exceeds a 4-neighbour's by >= edge_jump is
  /// the near side of a depth jump (1..255).
  int edge_jump = 2;
  /// Combined measure: factor (0..1] applied within half a window of the near side of a jump,
  /// where the SSAD window straddles two depths and fattens the foreground.
  double edge_factor = 0.25;
  void validate() const;
};

/// Williamson's texture measure: at every pixel, the largest over the cameras of |dG/du|, u the
/// unit epipolar direction (bx, by) / |b|, G the base image smoothed by a Gaussian of sigma (size x
/// size taps, replicated border). Units: grey levels per pixel (a unit ramp gives 1).
Image<float> texture(const GreyImage& base, const Options& opt);

/// Sharpness of the SSAD minimum: left + right - 2 C1 (the parabola's second difference); at the
/// ends of the range 2 (neighbour - C1); 0 with a single disparity.
Image<float> sharpness(const Image<MinFindOut>& mf);

/// Hedenberg and Åstrand's peak ratio (C2 - C1) / C1 (C1 = 0 counts as 1); +infinity where C2 does
/// not exist.
Image<float> peak_ratio(const Image<MinFindOut>& mf);

/// The combined measure, in [0, 1]: margin term x texture term x edge term,
///   m = (C2 - C1) / (C1 + F),   F = ssad_floor * window^2 * (cameras - 1)
///   conf = m / (1 + m) * T_w^2 / (T_w^2 + texture_half^2) * (edge_factor near a jump, else 1)
/// with T_w the mean of the texture measure over the SSAD window. F keeps a near-zero C1 in a
/// featureless region from making the ratio huge; the texture term says whether the LoG had real
/// signal or amplified noise (Williamson (1997) section 3.4); the edge term marks pixels within
/// window / 2 of the near side of a disparity jump (>= edge_jump indices between 4-neighbours),
/// where the window straddles two depths: on Tsukuba every bad pixel among the 50 % with the best
/// peak ratio lies there (docs/postprocessing.md). C2 missing counts as m = +infinity.
Image<float> combined(const Image<MinFindOut>& mf, const Image<float>& texture_map,
                      const Options& opt);

/// \brief All four maps of one frame.
struct Maps {
  Image<float> texture;
  Image<float> sharpness;
  Image<float> peak_ratio;
  Image<float> combined;
  const Image<float>& get(Measure m) const;
};
/// Checks that base and mf have the same size (naming both sizes) and computes every measure.
Maps compute(const GreyImage& base, const Image<MinFindOut>& mf, const Options& opt);

/// \brief One point of a bad-pixel-against-coverage curve.
struct CoveragePoint {
  double coverage = 0.0;   ///< fraction of the known pixels kept (the most confident ones)
  double bad_rate = 0.0;   ///< fraction of the kept pixels with |error| > bad_px (invalid = bad)
  std::int64_t kept = 0;   ///< pixels kept
  double threshold = 0.0;  ///< confidence of the last pixel kept
};

/// Sorts the known ground-truth pixels (value != 0, outside `border`) by confidence, most confident
/// first, and for each coverage in (0, 1] reports the bad-pixel rate of the kept ones. Pixels tied
/// at the cut count with their average badness (as if ties were broken at random), so a measure
/// with many equal values is neither helped nor hurt by pixel order. disp16 in 1/16 px
/// (kDispInvalid invalid), gt raw / gt_scale = px. Throws std::invalid_argument on mismatched
/// sizes (naming both), an empty image, a bad coverage or gt_scale.
std::vector<CoveragePoint> bad_vs_coverage(const Image<float>& conf,
                                           const Image<std::uint16_t>& disp16,
                                           const Image<std::uint16_t>& gt, double gt_scale,
                                           const std::vector<double>& coverages,
                                           int border = eval::kBorderPx, double bad_px = 1.0);

}  // namespace sm::confidence
