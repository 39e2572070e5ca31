// SPDX-License-Identifier: MIT
// Quality data sets and the memoised golden-model scores of pipeline points.
#include "sm/sw/quality.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "sm/golden/table_source.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/post.hpp"
#include "sm/sw/sequence.hpp"
#include "sm/sw/yaml_keys.hpp"

namespace sm::quality {
namespace {

namespace fs = std::filesystem;

/// The directory of the opencv-doc package's sample data (Debian).
constexpr const char* kOpenCvData = "/usr/share/doc/opencv-doc/examples/data";

[[noreturn]] void fail(const std::string& spec, const std::string& why) {
  throw std::invalid_argument("quality = '" + spec + "': " + why);
}

std::string need_file(const std::string& spec, const fs::path& p) {
  if (!fs::is_regular_file(p)) fail(spec, p.string() + " not found");
  return p.string();
}

DataSet::Frame read_frame(const std::vector<std::string>& files, const std::string& gt,
                          int downscale) {
  DataSet::Frame f;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string role = i == 0 ? "camera 0 (base)" : "camera " + std::to_string(i);
    f.cams.push_back(io::downscale(io::read_rgb(files[i], role), downscale));
  }
  f.gt = io::downscale_gt(io::read_gt(gt), downscale);
  return f;
}

DataSet tsukuba(const std::string& spec, const fs::path& dir) {
  DataSet s;
  s.name = "tsukuba";
  s.origin = dir.string();
  std::vector<std::string> files;
  for (int col : {3, 4, 5, 2, 1}) {  // base col3; baselines +1, +2, -1, -2
    files.push_back(need_file(spec, dir / ("scene1.row3.col" + std::to_string(col) + ".ppm")));
  }
  s.baselines = {{1, 0}, {2, 0}, {-1, 0}, {-2, 0}};
  s.gt_scale = 16;
  s.frames.push_back(read_frame(files, need_file(spec, dir / "truedisp.row3.col3.pgm"), 1));
  return s;
}

DataSet aloe(const std::string& spec, const fs::path& dir) {
  DataSet s;
  s.name = "aloe";
  s.origin = dir.string();
  s.baselines = {{1, 0}};
  s.downscale = 2;  // 641 x 555 with disparities up to about 220 px: half size
  s.gt_scale = 1.0 * s.downscale;
  std::vector<std::string> files;  // checked in this order
  files.push_back(need_file(spec, dir / "aloeL.jpg"));
  files.push_back(need_file(spec, dir / "aloeR.jpg"));
  const std::string gt = need_file(spec, dir / "aloeGT.png");
  s.frames.push_back(read_frame(files, gt, s.downscale));
  return s;
}

std::string resolve(const fs::path& base, const std::string& p) {
  return fs::path(p).is_absolute() ? p : (base / p).string();
}

/// A data-set file (docs/formats.md "Quality data sets").
DataSet from_file(const std::string& spec) {
  if (!fs::is_regular_file(spec)) fail(spec, "no such data-set file");
  YAML::Node n;
  try {
    n = YAML::LoadFile(spec);
  } catch (const YAML::Exception& e) {
    fail(spec, std::string("not YAML: ") + e.what());
  }
  if (!n.IsMap()) fail(spec, "not a map of keys");
  yaml::check_keys(
      n, {"name", "sequence", "ground_truth", "baselines", "gt_scale", "downscale", "max_frames"},
      "quality = '" + spec + "': ");
  for (const char* k : {"sequence", "ground_truth", "baselines"}) {
    if (!n[k]) fail(spec, std::string(k) + " is missing");
  }
  const fs::path base = fs::path(spec).parent_path();
  DataSet s;
  s.origin = spec;
  s.name = n["name"] ? n["name"].as<std::string>() : fs::path(spec).stem().string();
  try {
    s.downscale = n["downscale"] ? n["downscale"].as<int>() : 1;
    const double scale = n["gt_scale"] ? n["gt_scale"].as<double>() : 1.0;
    if (!(scale >= 0.001 && scale <= 1000)) {
      fail(spec, "gt_scale = " + n["gt_scale"].as<std::string>() + " is not in [0.001, 1000]");
    }
    s.gt_scale = scale * s.downscale;
    for (const auto& b : n["baselines"]) {
      if (!b.IsSequence() || b.size() != 2) fail(spec, "baselines: each is [bx, by]");
      s.baselines.push_back({b[0].as<double>(), b[1].as<double>()});
    }
  } catch (const YAML::Exception& e) {
    fail(spec, std::string("a value is not a number: ") + e.what());
  }
  if (s.downscale < 1 || s.downscale > 8) {
    fail(spec, "downscale = " + std::to_string(s.downscale) + " is not in [1, 8]");
  }
  std::vector<std::string> seq;  // one list file, or a pattern or video per camera
  if (n["sequence"].IsScalar()) seq.push_back(resolve(base, n["sequence"].as<std::string>()));
  if (n["sequence"].IsSequence()) {
    for (const auto& v : n["sequence"]) seq.push_back(resolve(base, v.as<std::string>()));
  }
  const int max_frames = n["max_frames"] ? n["max_frames"].as<int>() : 1 << 30;
  if (max_frames < 1) fail(spec, "max_frames = " + std::to_string(max_frames) + " is not >= 1");
  try {
    auto frames = seq::open(seq);
    seq::GroundTruth gt(resolve(base, n["ground_truth"].as<std::string>()));
    if (frames->cameras() != s.cameras()) {
      fail(spec, "baselines: " + std::to_string(s.baselines.size()) + " given for " +
                     std::to_string(frames->cameras()) + " cameras (one per non-base camera)");
    }
    while (static_cast<int>(s.frames.size()) < max_frames) {
      const std::optional<seq::Frame> f = frames->next();
      if (!f) break;
      DataSet::Frame q;
      for (const cv::Mat& m : f->images)
        q.cams.push_back(io::downscale(io::rgb_from_mat(m), s.downscale));
      q.gt = io::downscale_gt(io::gt_from_mat(gt.frame(f->index)), s.downscale);
      if (!q.gt.same_size(q.cams[0].width(), q.cams[0].height())) {
        fail(spec, "ground truth " + gt.name() + " is not the size of its frame");
      }
      s.frames.push_back(std::move(q));
    }
  } catch (const std::runtime_error& e) {
    fail(spec, e.what());
  }
  if (s.frames.empty()) fail(spec, "the sequence has no frames");
  return s;
}

/// The point's fields the scores depend on: not its width and height (the set's are used).
std::string key(const Point& p) {
  PipelineParams q = p.params;
  q.width = q.height = 0;
  return q.key() + " from " + std::to_string(p.min_disparity);
}

}  // namespace

DataSet load(const std::string& spec) {
  const std::size_t eq = spec.find('=');
  const std::string name = spec.substr(0, eq);
  const std::string dir = eq == std::string::npos ? "" : spec.substr(eq + 1);
  if (name == "tsukuba") {
    if (dir.empty()) fail(spec, "give the directory of the Tsukuba set: tsukuba=DIR");
    return tsukuba(spec, dir);
  }
  if (name == "aloe") return aloe(spec, dir.empty() ? kOpenCvData : dir);
  const std::string ext = fs::path(spec).extension().string();
  if (ext == ".yaml" || ext == ".yml") return from_file(spec);
  fail(spec, "not tsukuba=DIR, aloe[=DIR] or a data-set file (.yaml, .yml)");
}

Evaluator::Evaluator(DataSet set, int threads) : set_(std::move(set)), threads_(threads) {
  check_threads(threads);
  if (set_.frames.empty()) throw std::invalid_argument("quality: data set has no frames");
}

int Evaluator::computed() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(memo_.size());
}

Result Evaluator::evaluate(const Point& p) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const std::string k = key(p);
  const auto it = memo_.find(k);
  if (it != memo_.end()) return it->second;
  return memo_[k] = compute(p);
}

Result Evaluator::compute(const Point& pt) const {
  Result r;
  if (pt.params.num_cameras > set_.cameras()) {
    r.reason = set_.name + " has " + std::to_string(set_.cameras()) + " cameras, the point " +
               std::to_string(pt.params.num_cameras);
    return r;
  }
  PipelineParams p = pt.params;
  p.width = set_.width();
  p.height = set_.height();
  const PipelineConfig config = PipelineConfig::make_front(p);
  const std::vector<lut::Baseline> bl(set_.baselines.begin(),
                                      set_.baselines.begin() + (p.num_cameras - 1));
  const ShiftSource table =
      lut::rectified_source(p.width, p.height, bl, p.disparities, pt.min_disparity);
  post::DisparityOptions opt;
  opt.min_disparity = pt.min_disparity;
  std::int64_t known = 0, bad1 = 0, bad2 = 0, valid = 0;
  double abs_err = 0;
  for (const DataSet::Frame& f : set_.frames) {
    const std::vector<RgbImage> cams(f.cams.begin(), f.cams.begin() + p.num_cameras);
    const Image<std::uint16_t> disp =
        post::to_disparity16(run_pipeline(config, table, cams, threads_), opt);
    const eval::Scores s = eval::score(disp, f.gt, set_.gt_scale);
    const std::int64_t v = std::llround(s.density * double(s.known));
    known += s.known;
    bad1 += std::llround(s.bad1 * double(s.known));
    bad2 += std::llround(s.bad2 * double(s.known));
    valid += v;
    abs_err += s.mae * double(v);
  }
  r.ok = known > 0;
  if (!r.ok) r.reason = set_.name + ": no pixel with known ground truth inside the border";
  r.frames = static_cast<int>(set_.frames.size());
  r.scores.known = known;
  if (known > 0) {
    r.scores.bad1 = double(bad1) / double(known);
    r.scores.bad2 = double(bad2) / double(known);
    r.scores.density = double(valid) / double(known);
  }
  if (valid > 0) r.scores.mae = abs_err / double(valid);
  return r;
}

}  // namespace sm::quality
