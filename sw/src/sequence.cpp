// SPDX-License-Identifier: MIT
// Frame sequences: list files, printf-style patterns and videos (OpenCV VideoCapture).
#include "sm/sw/sequence.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include "sm/sw/io.hpp"

namespace sm::seq {

namespace fs = std::filesystem;

namespace {

/// Reads one image file (path, role) as the caller needs it (camera BGR or ground truth).
using Reader = std::function<cv::Mat(const std::string&, const std::string&)>;

std::string frame_role(int camera, int index) {
  return "camera " + std::to_string(camera) + " frame " + std::to_string(index);
}

/// \brief One camera's frames: nothing once it has ended.
class Stream {
 public:
  virtual ~Stream() = default;
  virtual std::optional<cv::Mat> read(int index, const std::string& role, std::string& name) = 0;
  virtual std::optional<int> size() const { return std::nullopt; }
};

/// A printf pattern with exactly one integer conversion (%d, %04d ...), else nothing.
bool valid_pattern(const std::string& p) {
  const auto at = p.find('%');
  if (at == std::string::npos || p.find('%', at + 1) != std::string::npos) return false;
  std::size_t i = at + 1;
  while (i < p.size() && (std::isdigit(static_cast<unsigned char>(p[i])) != 0)) ++i;
  return i < p.size() && p[i] == 'd';
}

std::string format_pattern(const std::string& p, int index) {
  std::vector<char> buf(p.size() + 32);
  std::snprintf(buf.data(), buf.size(), p.c_str(), index);
  return buf.data();
}

/// Files pattern % (first + index); the pattern's first frame is 0 when that file exists, else 1.
class PatternStream : public Stream {
 public:
  PatternStream(std::string pattern, Reader reader, const std::string& field)
      : pattern_(std::move(pattern)), reader_(std::move(reader)) {
    if (!valid_pattern(pattern_)) {
      throw std::runtime_error(field + " = '" + pattern_ +
                               "' is not a pattern with one integer field (e.g. cam0_%04d.png)");
    }
    first_ = fs::exists(format_pattern(pattern_, 0)) ? 0 : 1;
    if (!fs::exists(format_pattern(pattern_, first_))) {
      throw std::runtime_error(field + " = '" + pattern_ + "': neither '" +
                               format_pattern(pattern_, 0) + "' nor '" +
                               format_pattern(pattern_, 1) + "' exists");
    }
  }
  std::optional<cv::Mat> read(int index, const std::string& role, std::string& name) override {
    name = format_pattern(pattern_, first_ + index);
    if (!fs::exists(name)) return std::nullopt;
    return reader_(name, role);
  }
  std::optional<int> size() const override {
    int n = 0;
    while (fs::exists(format_pattern(pattern_, first_ + n))) ++n;
    return n;
  }

 private:
  std::string pattern_;
  Reader reader_;
  int first_ = 0;
};

/// Opens a video file with the back-ends that read files only: CAP_ANY would also try the camera
/// back-ends (gPhoto2 scans the USB bus) on a file none of them can read.
bool open_video_file(cv::VideoCapture& cap, const std::string& path) {
  for (const cv::VideoCaptureAPIs api : cv::videoio_registry::getStreamBackends()) {
    if (api == cv::CAP_GPHOTO2) continue;
    if (cap.open(path, api) && cap.isOpened()) return true;
  }
  return false;
}

/// The frames of a video file, 8-bit BGR (or the first channel for ground truth).
class VideoStream : public Stream {
 public:
  VideoStream(const std::string& path, bool grey, const std::string& field)
      : path_(path), grey_(grey) {
    if (!fs::is_regular_file(path) || !open_video_file(cap_, path)) {
      throw std::runtime_error(field + " = '" + path + "' is not a video OpenCV can read");
    }
  }
  std::optional<cv::Mat> read(int index, const std::string& role, std::string& name) override {
    name = path_ + ":" + std::to_string(index);
    cv::Mat m;
    if (!cap_.read(m) || m.empty()) return std::nullopt;
    if (m.depth() != CV_8U || (m.channels() != 1 && m.channels() != 3)) {
      throw std::runtime_error(role + ": video '" + path_ + "' frame is not 8-bit grey or colour");
    }
    if (grey_) {
      cv::Mat c0, out;
      cv::extractChannel(m, c0, 0);
      c0.convertTo(out, CV_16U);
      return out;
    }
    if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
    return m;
  }
  std::optional<int> size() const override {
    const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    if (n >= 1 && n < 1e7) return static_cast<int>(n);
    return std::nullopt;
  }

 private:
  std::string path_;
  bool grey_;
  mutable cv::VideoCapture cap_;
};

/// One stream per camera, base first; the base's end is the sequence's end.
class PerCamera : public Sequence {
 public:
  explicit PerCamera(std::vector<std::unique_ptr<Stream>> s) : streams_(std::move(s)) {}
  int cameras() const override { return static_cast<int>(streams_.size()); }
  std::optional<int> size() const override { return streams_[0]->size(); }
  std::optional<Frame> next() override {
    Frame f;
    f.index = next_;
    for (std::size_t c = 0; c < streams_.size(); ++c) {
      const std::string role = frame_role(static_cast<int>(c), next_);
      std::string name;
      std::optional<cv::Mat> m = streams_[c]->read(next_, role, name);
      if (!m) {
        if (c == 0) return std::nullopt;
        throw std::runtime_error(role + " = '" + name + "' is missing (camera 0 has this frame)");
      }
      f.images.push_back(std::move(*m));
      f.names.push_back(name);
    }
    ++next_;
    return f;
  }

 private:
  std::vector<std::unique_ptr<Stream>> streams_;
  int next_ = 0;
};

/// A list file: one line per frame, the files of every camera separated by spaces; empty lines
/// and lines starting with '#' are skipped; relative paths are relative to the list's directory.
class ListSequence : public Sequence {
 public:
  ListSequence(const std::string& path, Reader reader, const std::string& field)
      : reader_(std::move(reader)), truth_(field == "--ground-truth") {
    std::ifstream in(path);
    if (!fs::is_regular_file(path) || !in) {
      throw std::runtime_error(field + " = '" + path + "' is not a readable list file");
    }
    const fs::path dir = fs::path(path).parent_path();
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      std::istringstream ls(line);
      std::vector<std::string> files;
      for (std::string f; ls >> f;) files.push_back((dir / f).lexically_normal().string());
      if (!lines_.empty() && files.size() != lines_[0].size()) {
        throw std::runtime_error(field + " = '" + path + "' line " + std::to_string(number) +
                                 " has " + std::to_string(files.size()) + " files but the first " +
                                 "frame has " + std::to_string(lines_[0].size()));
      }
      lines_.push_back(std::move(files));
    }
    if (lines_.empty()) throw std::runtime_error(field + " = '" + path + "' lists no frame");
  }
  int cameras() const override { return static_cast<int>(lines_[0].size()); }
  std::optional<int> size() const override { return static_cast<int>(lines_.size()); }
  std::optional<Frame> next() override {
    if (next_ >= lines_.size()) return std::nullopt;
    Frame f;
    f.index = static_cast<int>(next_);
    const std::vector<std::string>& files = lines_[next_];
    for (std::size_t c = 0; c < files.size(); ++c) {
      const std::string role = truth_ ? "ground truth frame " + std::to_string(f.index)
                                      : frame_role(static_cast<int>(c), f.index);
      if (!fs::exists(files[c]))
        throw std::runtime_error(role + " = '" + files[c] + "' is missing");
      f.images.push_back(reader_(files[c], role));
      f.names.push_back(files[c]);
    }
    ++next_;
    return f;
  }

 private:
  Reader reader_;
  bool truth_;  ///< ground-truth frames: errors name the ground truth, not a camera
  std::vector<std::vector<std::string>> lines_;
  std::size_t next_ = 0;
};

/// Checks every image of a frame against the base image of the first frame.
class SizeChecked : public Sequence {
 public:
  explicit SizeChecked(std::unique_ptr<Sequence> s) : s_(std::move(s)) {}
  int cameras() const override { return s_->cameras(); }
  std::optional<int> size() const override { return s_->size(); }
  std::optional<Frame> next() override {
    std::optional<Frame> f = s_->next();
    if (!f) return f;
    if (size_.empty()) size_ = f->images[0].size();
    for (std::size_t c = 0; c < f->images.size(); ++c) {
      const cv::Size s = f->images[c].size();
      if (s != size_) {
        throw std::runtime_error(frame_role(static_cast<int>(c), f->index) + " = '" + f->names[c] +
                                 "' is " + std::to_string(s.width) + "x" +
                                 std::to_string(s.height) + " but frame 0 of camera 0 is " +
                                 std::to_string(size_.width) + "x" + std::to_string(size_.height));
      }
    }
    return f;
  }

 private:
  std::unique_ptr<Sequence> s_;
  cv::Size size_;
};

std::unique_ptr<Stream> stream(const std::string& spec, const Reader& reader, bool grey) {
  const std::string field = grey ? "--ground-truth" : "--sequence";
  if (kind_of(spec) == Kind::kPattern) return std::make_unique<PatternStream>(spec, reader, field);
  return std::make_unique<VideoStream>(spec, grey, field);
}

const Reader kCamera = [](const std::string& path, const std::string& role) {
  return io::read_image8(path, role);
};

const Reader kTruth = [](const std::string& path, const std::string& /*role*/) {
  return io::to_mat(io::read_gt(path));
};

}  // namespace

Kind kind_of(const std::string& spec) {
  if (spec.find('%') != std::string::npos) return Kind::kPattern;
  const std::string ext = fs::path(spec).extension().string();
  if (ext == ".txt" || ext == ".lst") return Kind::kList;
  return Kind::kVideo;
}

std::unique_ptr<Sequence> open(const std::vector<std::string>& specs) {
  if (specs.size() == 1 && kind_of(specs[0]) == Kind::kList) {
    return std::make_unique<SizeChecked>(
        std::make_unique<ListSequence>(specs[0], kCamera, "--sequence"));
  }
  std::vector<std::unique_ptr<Stream>> streams;
  for (const std::string& s : specs) {
    if (kind_of(s) == Kind::kList) {
      throw std::runtime_error("--sequence = '" + s +
                               "' is a list file: give it alone (it names every camera)");
    }
    streams.push_back(stream(s, kCamera, false));
  }
  return std::make_unique<SizeChecked>(std::make_unique<PerCamera>(std::move(streams)));
}

GroundTruth::GroundTruth(const std::string& spec) {
  if (kind_of(spec) == Kind::kList) {
    src_ = std::make_unique<ListSequence>(spec, kTruth, "--ground-truth");
    if (src_->cameras() != 1) {
      throw std::runtime_error("--ground-truth = '" + spec + "' must list one file per line");
    }
  } else {
    std::vector<std::unique_ptr<Stream>> one;
    one.push_back(stream(spec, kTruth, true));
    src_ = std::make_unique<PerCamera>(std::move(one));
  }
}

cv::Mat GroundTruth::frame(int index) {
  std::optional<Frame> f = src_->next();
  if (!f || f->index != index) {
    throw std::runtime_error("ground truth frame " + std::to_string(index) +
                             " is missing (the sequence has more frames than its ground truth)");
  }
  name_ = f->names[0];
  return f->images[0];
}

void progress(int done, std::optional<int> total) {
  if (total && *total > 0) {
    const int bar = 30 * std::min(done, *total) / *total;
    std::fprintf(stderr, "\r  [%.*s%.*s] frame %d/%d", bar, "##############################",
                 30 - bar, "                              ", done, *total);
  } else {
    std::fprintf(stderr, "\r  frame %d", done);
  }
  std::fflush(stderr);
}

Image<std::uint16_t> frame_disparity(const PipelineConfig& config, const GcSource& source,
                                     const std::vector<cv::Mat>& images, int downscale, int threads,
                                     const post::DisparityOptions& options) {
  std::vector<RgbImage> cams;
  cams.reserve(images.size());
  for (const cv::Mat& m : images) {
    RgbImage rgb = io::rgb_from_mat(m);
    cams.push_back(downscale == 1 ? std::move(rgb) : io::downscale(rgb, downscale));
  }
  return post::to_disparity16(run_pipeline(config, source, cams, threads), options);
}

}  // namespace sm::seq
