// SPDX-License-Identifier: MIT
// Frame sequences for `stereomachine run --sequence` (docs/formats.md, "Sequences"): a list file
// (one line per frame, the images of every camera, base first), printf-style patterns (one per
// camera, `cam0_%04d.png`) or video files OpenCV can read (one per camera). Frames are read one at
// a time; every failure throws std::runtime_error naming the camera, the frame and the file.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sm::seq {

/// \brief How one --sequence (or --ground-truth) value is read.
enum class Kind { kList, kPattern, kVideo };

/// A value containing '%' is a pattern, one ending in .txt or .lst a list file, anything else a
/// video file.
Kind kind_of(const std::string& spec);

/// \brief One frame of every camera (8-bit BGR, as sm::io::read_image8) and where it came from.
struct Frame {
  int index = 0;                   ///< 0-based position in the sequence
  std::vector<cv::Mat> images;     ///< base first
  std::vector<std::string> names;  ///< file (or "video:frame") of each image, for the report
};

/// \brief The frames of a multi-camera sequence, read in order.
class Sequence {
 public:
  virtual ~Sequence() = default;
  /// Number of cameras (images per frame).
  virtual int cameras() const = 0;
  /// Frames known in advance (list files, patterns), or nothing (a video whose count OpenCV cannot
  /// tell).
  virtual std::optional<int> size() const = 0;
  /// The next frame, or nothing after the last. Throws std::runtime_error naming the camera, the
  /// frame and the file when an image is missing, unreadable or not of the base frame's size.
  virtual std::optional<Frame> next() = 0;
};

/// Opens the --sequence values: one list file, or one pattern or video per camera (base first).
/// Throws std::runtime_error (an unreadable list or video, a pattern with no first frame, mixed
/// kinds) naming the value.
std::unique_ptr<Sequence> open(const std::vector<std::string>& specs);

/// \brief Ground-truth frames in the same forms (one value: list of one file per line, pattern or
/// video; 8- or 16-bit single channel, a video's first channel).
class GroundTruth {
 public:
  explicit GroundTruth(const std::string& spec);
  /// Ground truth of frame `index` (called in order 0, 1, ...): CV_16UC1. Throws
  /// std::runtime_error naming the frame and the file when it is missing or unreadable.
  cv::Mat frame(int index);
  /// What frame `index` was read from (after frame()).
  const std::string& name() const { return name_; }

 private:
  std::unique_ptr<Sequence> src_;
  std::string name_;
};

/// The progress bar on stderr: "\r  [#####     ] frame 3/30" (total unknown: "frame 3").
void progress(int done, std::optional<int> total);

}  // namespace sm::seq
