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

FrameData::FrameData(const PipelineConfig& config, const std::vector<GreyImage>& grey)
    : config_(config), grey_(grey) {
  PipelineTrace trace;
  // The golden frame on every core (the result does not depend on the thread count).
  const int threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 256u));
  golden_ = run_pipeline(config_, FullTableSource(&config_.table), grey_, threads, &trace);
  codes_ = trace.codes;
  base_ = gc_remap(codes_[0], config_.table, 0, 0);
}

void FrameData::want_subrange(int d0, int d1) {
  if (std::find(wanted_.begin(), wanted_.end(), std::make_pair(d0, d1)) == wanted_.end()) {
    wanted_.push_back({d0, d1});
  }
}

void FrameData::prepare() {
  const int W = width(), H = height(), D = disparities(), N = cameras();
  const std::size_t P = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  const bool keep = P * static_cast<std::size_t>(D) <= (std::size_t{1} << 22) && ssad_.empty();
  struct Acc {
    int d0, d1;
    std::vector<MinFindStream> st;
    Image<MfExt> out;
  };
  std::vector<Acc> acc;
  for (const auto& [d0, d1] : wanted_) {
    if (sub_.count({d0, d1})) continue;
    acc.push_back(Acc{d0, d1, std::vector<MinFindStream>(P), Image<MfExt>(W, H)});
  }
  if (acc.empty() && !keep) return;
  const int window = config_.params.window;
  for (int d = 0; d < D; ++d) {
    bool used = keep;
    for (const Acc& a : acc) used = used || (d >= a.d0 && d < a.d1);
    if (!used) continue;
    std::vector<GreyImage> samples;
    for (int c = 1; c < N; ++c)
      samples.push_back(gc_remap(codes_[static_cast<std::size_t>(c)], config_.table, c, d));
    const Image<std::uint16_t> sp = sm::sad(base_, samples);
    const Image<std::uint32_t> sv = sm::ssad(sp, window);
    for (Acc& a : acc) {
      if (d < a.d0 || d >= a.d1) continue;
      for (std::size_t i = 0; i < P; ++i) {
        const std::uint32_t v = sv.data()[i];
        MfExt& e = a.out.data()[i];
        a.st[i].push(v);
        if (d == a.d0) e.first = v;
        if (d == a.d1 - 1) e.last = v;
        if (d > a.d0) e.excl_first = std::min(e.excl_first, v);
        if (d < a.d1 - 1) e.excl_last = std::min(e.excl_last, v);
      }
    }
    if (keep) {
      sad_.push_back(sp);
      ssad_.push_back(sv);
    }
  }
  for (Acc& a : acc) {
    for (std::size_t i = 0; i < P; ++i) a.out.data()[i].mf = a.st[i].finish();
    sub_[{a.d0, a.d1}] = std::move(a.out);
  }
}

const MfExt& FrameData::sub(int d0, int d1, int x, int y) const {
  const auto it = sub_.find({d0, d1});
  if (it == sub_.end()) throw std::logic_error("FrameData: sub-range not prepared");
  return it->second.at(x, y);
}

std::uint8_t FrameData::base_sample(int x, int y) const { return base_.at(x, y); }
std::uint8_t FrameData::sample(int camera, int d, int x, int y) const {
  return gc_sample(codes_[static_cast<std::size_t>(camera)], config_.table.at(camera, d, x, y));
}
std::uint16_t FrameData::sad(int d, int x, int y) const {
  return sad_.at(static_cast<std::size_t>(d)).at(x, y);
}
std::uint32_t FrameData::ssad(int d, int x, int y) const {
  return ssad_.at(static_cast<std::size_t>(d)).at(x, y);
}

}  // namespace sm::board
