// SPDX-License-Identifier: MIT
// Frame sequences for `stereomachine run --sequence` (docs/formats.md, "Sequences"): a list file
// (one line per frame, the images of every camera, base first), printf-style patterns (one per
// camera, `cam0_%04d.png`) or video files OpenCV can read (one per camera). Frames are read one at
// a time; every failure throws std::runtime_error naming the camera, the frame and the file.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>

#include "sm/golden/table_source.hpp"
#include "sm/sw/post.hpp"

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

/// The disparity of one frame as `run --sequence` computes it: the images (8-bit BGR or grey, base
/// first) as pipeline input (downscaled by `downscale`), the golden pipeline on `threads` threads
/// and the host's disparity conversion. The bench's warm figure times this same call.
Image<std::uint16_t> frame_disparity(const PipelineConfig& config, const GcSource& source,
                                     const std::vector<cv::Mat>& images, int downscale, int threads,
                                     const post::DisparityOptions& options);

/// \brief A first-in first-out queue of at most `capacity` items between threads. close() ends
/// it: push() then fails and pop() returns what is left, then nothing; cancel() also drops it.
template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}
  /// Waits for room; false (the item dropped) once the queue is closed.
  bool push(T item) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }
  /// Waits for an item; nothing once the queue is closed and empty.
  std::optional<T> pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return std::nullopt;
    std::optional<T> item(std::move(items_.front()));
    items_.pop_front();
    not_full_.notify_one();
    return item;
  }
  void close() { end(false); }
  void cancel() { end(true); }

 private:
  void end(bool drop) {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    if (drop) items_.clear();
    not_full_.notify_all();
    not_empty_.notify_all();
  }

  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable not_full_, not_empty_;
  std::deque<T> items_;
  bool closed_ = false;
};

/// Runs every item of a sequence through read -> compute -> write, overlapped and in order: read()
/// on a reader thread up to `ahead` items ahead of compute(), which runs on the calling thread,
/// and write() on a writer thread up to `ahead` items behind it. read() returns nothing after the
/// last item. The first failure stops the run and is rethrown once both threads have finished: a
/// failure to read or compute item k leaves items 0..k-1 written and nothing after them (items
/// read ahead are dropped); a failure to write item k stops the writing there.
template <typename Read, typename Compute, typename Write>
void run_overlapped(Read read, Compute compute, Write write, std::size_t ahead = 2) {
  using In = typename std::invoke_result_t<Read&>::value_type;
  using Out = std::invoke_result_t<Compute&, In&>;
  struct Item {
    std::optional<In> in;
    std::exception_ptr error;
  };
  BoundedQueue<Item> inputs(ahead);
  BoundedQueue<Out> outputs(ahead);
  std::exception_ptr write_error, error;
  std::thread reader([&] {
    try {
      for (std::optional<In> in = read(); in; in = read()) {
        if (!inputs.push(Item{std::move(in), nullptr})) break;
      }
    } catch (...) {
      inputs.push(Item{std::nullopt, std::current_exception()});
    }
    inputs.close();
  });
  std::thread writer([&] {
    try {
      for (std::optional<Out> out = outputs.pop(); out; out = outputs.pop()) write(*out);
    } catch (...) {
      write_error = std::current_exception();
      outputs.cancel();
    }
  });
  try {
    for (std::optional<Item> item = inputs.pop(); item; item = inputs.pop()) {
      if (item->error) {
        error = item->error;
        break;
      }
      if (!outputs.push(compute(*item->in))) break;  // the writer failed
    }
  } catch (...) {
    error = std::current_exception();
  }
  inputs.cancel();
  reader.join();
  outputs.close();
  writer.join();
  if (write_error) std::rethrow_exception(write_error);
  if (error) std::rethrow_exception(error);
}

}  // namespace sm::seq
