// SPDX-License-Identifier: MIT
// The whole pipeline: digitizer -> LoG -> compressor per camera, then the match stage.
#include <chrono>
#include <string>
#include <thread>
#include <exception>
#include <algorithm>

#include "check.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/golden/table_source.hpp"

namespace sm {

namespace {

/// Digitizer, LoG and compressor of every camera (cameras in parallel on up to `threads` threads).
std::vector<GreyImage> front(const PipelineConfig& config, const std::vector<GreyImage>& grey,
                             int threads, PipelineTrace* trace) {
  const std::size_t n = grey.size();
  std::vector<GreyImage> codes(n);
  std::vector<Image<std::int32_t>> responses(n);
  auto one = [&](std::size_t c) {
    responses[c] = log_convolve(grey[c], config.kernel);
    codes[c] = compress(responses[c], config.compress);
  };
  const int workers = std::min<int>(threads, static_cast<int>(n));
  if (workers <= 1) {
    for (std::size_t c = 0; c < n; ++c) one(c);
  } else {
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(workers));
    for (int t = 0; t < workers; ++t) {
      pool.emplace_back([&, t] {
        try {
          for (std::size_t c = static_cast<std::size_t>(t); c < n;
               c += static_cast<std::size_t>(workers))
            one(c);
        } catch (...) {
          errors[static_cast<std::size_t>(t)] = std::current_exception();
        }
      });
    }
    for (std::thread& th : pool) th.join();
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
  }
  if (trace != nullptr) trace->response = std::move(responses);
  return codes;
}

/// The camera count and size must be the configuration's.
void check_grey(const PipelineParams& p, const std::vector<GreyImage>& grey) {
  detail::check_range("cameras", static_cast<int>(grey.size()), p.num_cameras, p.num_cameras);
  if (!grey[0].same_size(p.width, p.height)) {
    throw std::invalid_argument("camera images are " + std::to_string(grey[0].width()) + "x" +
                                std::to_string(grey[0].height()) + " but the configuration is " +
                                std::to_string(p.width) + "x" + std::to_string(p.height));
  }
}

Image<MinFindOut> run_grey(const PipelineConfig& config, const GcSource& source,
                           std::vector<GreyImage> grey, int threads, PipelineTrace* trace) {
  check_threads(threads);
  check_grey(config.params, grey);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::vector<GreyImage> codes = front(config, grey, threads, trace);
  const auto t1 = Clock::now();
  Image<MinFindOut> out = match(config.params, source, codes, threads);
  const auto t2 = Clock::now();
  if (trace != nullptr) {
    trace->front_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    trace->match_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
    trace->grey = std::move(grey);
    trace->codes = std::move(codes);
  }
  return out;
}

}  // namespace

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const std::vector<RgbImage>& cameras,
                               PipelineTrace* trace) {
  return run_pipeline(config, FullTableSource(&config.table), cameras, 1, trace);
}

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const std::vector<GreyImage>& cameras,
                               PipelineTrace* trace) {
  return run_pipeline(config, FullTableSource(&config.table), cameras, 1, trace);
}

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const GcSource& source,
                               const std::vector<RgbImage>& cameras, int threads,
                               PipelineTrace* trace) {
  return run_grey(config, source, digitize(cameras), threads, trace);
}

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const GcSource& source,
                               const std::vector<GreyImage>& cameras, int threads,
                               PipelineTrace* trace) {
  return run_grey(config, source, digitize(cameras), threads, trace);
}

}  // namespace sm
