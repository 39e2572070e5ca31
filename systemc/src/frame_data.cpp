// SPDX-License-Identifier: MIT
// Golden data of a frame for the board's cycle models, and the exact sub-range merge.
#include "sm/board/frame_data.hpp"

#include <algorithm>
#include <stdexcept>
#include <thread>

#include "sm/golden/table_source.hpp"

namespace sm::board {

MinFindOut merge_subranges(const std::vector<const MfExt*>& p, const std::vector<int>& n) {
  constexpr std::uint32_t kNone = limits::kSsadNone;
  const std::size_t K = p.size();
  std::size_t k = 0;
  for (std::size_t j = 1; j < K; ++j) {
    if (p[j]->mf.best < p[k]->mf.best) k = j;  // strict: ties keep the smaller disparity
  }
  int base = 0;
  for (std::size_t j = 0; j < k; ++j) base += n[j];
  const int local = p[k]->mf.disp;
  const bool at_first = local == 0, at_last = local == n[k] - 1;
  MinFindOut out;
  out.disp = static_cast<std::uint16_t>(base + local);
  out.best = p[k]->mf.best;
  out.left = !at_first ? p[k]->mf.left : (k > 0 ? p[k - 1]->last : kNone);
  out.right = !at_last ? p[k]->mf.right : (k + 1 < K ? p[k + 1]->first : kNone);
  std::uint32_t c2 = p[k]->mf.second;
  for (std::size_t j = 0; j < K; ++j) {
    if (j == k) continue;
    std::uint32_t v = p[j]->mf.best;                  // min over the whole sub-range
    if (j + 1 == k && at_first) v = p[j]->excl_last;  // its last d is the left neighbour
    if (j == k + 1 && at_last) v = p[j]->excl_first;  // its first d is the right neighbour
    c2 = std::min(c2, v);
  }
  out.second = c2;
  return out;
}

namespace {

/// One plane of samples: row y of (camera, d) through the source, sampled as gc_sample does.
GreyImage remap(const GcSource& src, const GreyImage& codes, int camera, int d) {
  const RowSampler sampler(codes);
  GcScratch scratch;
  GreyImage out(src.width(), src.height());
  for (int y = 0; y < src.height(); ++y) {
    sampler.sample(src.row(camera, d, y, scratch), out.row(y));
  }
  return out;
}

}  // namespace

FrameData::FrameData(const PipelineConfig& config, std::shared_ptr<const GcSource> table,
                     const std::vector<GreyImage>& grey)
    : config_(config),
      table_(std::move(table)),
      full_params_(config.params),
      grey_(std::make_shared<const std::vector<GreyImage>>(grey)) {
  config_.table = GcTable();
  init();
}

FrameData::FrameData(PipelineConfig config, const std::vector<GreyImage>& grey)
    : config_(std::move(config)),
      full_params_(config_.params),
      grey_(std::make_shared<const std::vector<GreyImage>>(grey)) {
  table_ = std::make_shared<const FullTableSource>(&config_.table);  // borrowed: not copyable
  init();
}

void FrameData::init() {
  // The golden frame on every core (the result does not depend on the thread count).
  threads_ = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 256u));
  PipelineTrace trace;
  golden_ = run_pipeline(config_, *table_, *grey_, threads_, &trace);
  codes_ = std::make_shared<const std::vector<GreyImage>>(std::move(trace.codes));
  base_ = remap(*table_, codes()[0], 0, 0);
  const std::size_t P = static_cast<std::size_t>(width()) * static_cast<std::size_t>(height());
  if (P * static_cast<std::size_t>(disparities()) <= (std::size_t{1} << 22)) keep_volumes();
}

FrameData::FrameData(const FrameData& full, const FrameConfig& fc)
    : config_(full.config_),
      table_(full.table_),
      frame_(fc),
      full_params_(full.config_.params),
      epi_steps_(full.epi_steps_),
      threads_(full.threads_),
      grey_(full.grey_),
      codes_(full.codes_) {
  config_.params.width = fc.width;
  config_.params.height = fc.height;
  config_.params.disparities = fc.planes;
  if (frame_->steps.empty()) frame_->steps = epi_steps_;
  golden_ = match_frame(full_params_, *table_, codes(), *frame_, threads_);
}

Image<MinFindOut> FrameData::run_range(int first, int count) const {
  FrameConfig fc =
      frame_ ? *frame_ : FrameConfig::whole(width(), height(), config_.params.disparities);
  fc.first += first;
  fc.planes = count;
  return match_frame(full_params_, *table_, codes(), fc, threads_);
}

void FrameData::want_subrange(int d0, int d1) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (std::find(wanted_.begin(), wanted_.end(), std::make_pair(d0, d1)) == wanted_.end()) {
    wanted_.push_back({d0, d1});
  }
}

Image<MfExt> FrameData::subrange(int d0, int d1) const {
  const int n = d1 - d0;
  const auto run = [&](int first, int count) { return run_range(first, count); };
  // the whole range is the golden frame itself
  const Image<MinFindOut> ranged = d0 == 0 && n == disparities() ? Image<MinFindOut>() : run(d0, n);
  const Image<MinFindOut>& all = ranged.empty() ? golden_ : ranged;
  Image<MinFindOut> at_first, at_last;  // SSAD(d0), SSAD(d1 - 1) where the min-finder lacks them
  Image<MfExt> out(width(), height());
  for (std::size_t i = 0; i < out.pixels().size(); ++i) {
    const MinFindOut& m = all.data()[i];
    MfExt& e = out.data()[i];
    e.mf = m;
    const int b = m.disp;
    // min over local 1..n-1 and over 0..n-2 (docs/board.md "Scaling: disparity sub-ranges,
    // stripes, the merge"); none when n == 1
    if (n > 1) e.excl_first = b != 0 ? m.best : std::min(m.right, m.second);
    if (n > 1) e.excl_last = b != n - 1 ? m.best : std::min(m.left, m.second);
    e.first = b == 0 ? m.best : b == 1 ? m.left : limits::kSsadNone;
    e.last = b == n - 1 ? m.best : b == n - 2 ? m.right : limits::kSsadNone;
    if (e.first == limits::kSsadNone && at_first.empty()) at_first = run(d0, 1);
    if (e.last == limits::kSsadNone && at_last.empty()) at_last = run(d1 - 1, 1);
    if (e.first == limits::kSsadNone) e.first = at_first.data()[i].best;
    if (e.last == limits::kSsadNone) e.last = at_last.data()[i].best;
  }
  return out;
}

void FrameData::keep_volumes() {
  const int D = disparities(), N = cameras(), window = config_.params.window;
  for (int d = 0; d < D; ++d) {
    std::vector<GreyImage> samples;
    for (int c = 1; c < N; ++c) samples.push_back(remap(*table_, codes()[std::size_t(c)], c, d));
    const Image<std::uint16_t> sp = sm::sad(base_, samples);
    sad_.push_back(sp);
    ssad_.push_back(sm::ssad(sp, window));
    for (GreyImage& s : samples) samples_.push_back(std::move(s));
  }
}

void FrameData::prepare() {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [d0, d1] : wanted_) {
    if (!sub_.count({d0, d1})) {
      sub_[{d0, d1}] = std::make_unique<const Image<MfExt>>(subrange(d0, d1));
    }
  }
}

const Image<MfExt>& FrameData::sub_image(int d0, int d1) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = sub_.find({d0, d1});
  if (it == sub_.end()) throw std::logic_error("FrameData: sub-range not prepared");
  return *it->second;
}

std::uint8_t FrameData::base_sample(int x, int y) const { return base_.at(x, y); }
std::uint8_t FrameData::sample(int camera, int d, int x, int y) const {
  return samples_.at(static_cast<std::size_t>(d * (cameras() - 1) + camera - 1)).at(x, y);
}
std::uint16_t FrameData::sad(int d, int x, int y) const {
  return sad_.at(static_cast<std::size_t>(d)).at(x, y);
}
std::uint32_t FrameData::ssad(int d, int x, int y) const {
  return ssad_.at(static_cast<std::size_t>(d)).at(x, y);
}

}  // namespace sm::board
