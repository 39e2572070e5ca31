// SPDX-License-Identifier: MIT
// The quality axis of design-space exploration (docs/formats.md "Quality data sets"): a data set
// with ground truth (the Middlebury Tsukuba five views, the Aloe pair of opencv-doc, or a data-set
// file naming `run --sequence` / `--ground-truth` inputs) read once, and the golden model's scores
// for a pipeline parameter set (cameras, disparities, window, LoG, compressor, first disparity),
// each parameter set computed once (memoised).
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sm/golden/pipeline.hpp"
#include "sm/sw/eval.hpp"
#include "sm/sw/lut.hpp"

namespace sm::quality {

/// \brief What a data set's frames hold, read once: the camera images (downscaled, base first) and
/// the ground truth (downscaled as `run --downscale` does) of every frame.
struct DataSet {
  std::string name;                      ///< "tsukuba", "aloe" or the file's `name`
  std::string origin;                    ///< the directory or file it was read from
  std::vector<lut::Baseline> baselines;  ///< per non-base camera, in camera order
  double gt_scale = 1;  ///< ground-truth value per px of disparity, after downscale
  int downscale = 1;
  struct Frame {
    std::vector<RgbImage> cams;
    Image<std::uint16_t> gt;
  };
  std::vector<Frame> frames;
  int cameras() const { return static_cast<int>(baselines.size()) + 1; }
  int width() const { return frames.front().cams.front().width(); }
  int height() const { return frames.front().cams.front().height(); }
};

/// Reads a data set: `tsukuba=DIR` (the Middlebury Tsukuba set: scene1.row3.col1..5.ppm,
/// truedisp.row3.col3.pgm), `aloe` or `aloe=DIR` (aloeL.jpg, aloeR.jpg, aloeGT.png; DIR defaults
/// to opencv-doc's examples/data; read at half size), or a data-set file (.yaml/.yml). Throws
/// std::invalid_argument naming the value, the key or the file that is wrong.
DataSet load(const std::string& spec);

/// \brief The pipeline fields the scores depend on (a sweep point's board gives them): every field
/// of `params` but its width and height (the set's own), and the first disparity.
struct Point {
  PipelineParams params;
  int min_disparity = 0;
};

/// \brief The scores of one point over every frame (pixel counts summed over the frames), or why
/// the data set cannot score it.
struct Result {
  bool ok = false;
  std::string reason;  ///< when !ok, e.g. "aloe has 2 cameras, the point 3"
  eval::Scores scores;
  int frames = 0;
};

/// \brief Scores points on one data set; each distinct point is computed once. Thread-safe.
class Evaluator {
 public:
  /// threads: of the golden model, 1..256.
  explicit Evaluator(DataSet set, int threads = 1);
  const DataSet& set() const { return set_; }
  /// The point's scores: the first `cameras` cameras of every frame through the golden model
  /// (rectified table from the baselines, integer disparity as `run` without --subpixel).
  Result evaluate(const Point& p);
  /// Points computed so far (not served from the memo).
  int computed() const;

 private:
  Result compute(const Point& p) const;
  DataSet set_;
  int threads_;
  mutable std::mutex mutex_;
  std::map<std::string, Result> memo_;  ///< by key of the point
};

}  // namespace sm::quality
