// SPDX-License-Identifier: MIT
// The whole pipeline: digitizer -> LoG -> compressor per camera, then the match stage.
#include <chrono>
#include <string>

#include "check.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm {

namespace {

Image<MinFindOut> run_grey(const PipelineConfig& config, std::vector<GreyImage> grey,
                           PipelineTrace* trace) {
  const PipelineParams& p = config.params;
  detail::check_range("cameras", static_cast<int>(grey.size()), p.num_cameras, p.num_cameras);
  if (!grey[0].same_size(p.width, p.height)) {
    throw std::invalid_argument("camera images are " + std::to_string(grey[0].width()) + "x" +
                                std::to_string(grey[0].height()) + " but the configuration is " +
                                std::to_string(p.width) + "x" + std::to_string(p.height));
  }
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::vector<GreyImage> codes;
  codes.reserve(grey.size());
  for (const GreyImage& g : grey) {
    Image<std::int32_t> response = log_convolve(g, config.kernel);
    codes.push_back(compress(response, config.compress));
    if (trace != nullptr) trace->response.push_back(std::move(response));
  }
  const auto t1 = Clock::now();
  Image<MinFindOut> out = match(config, codes);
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
  return run_grey(config, digitize(cameras), trace);
}

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const std::vector<GreyImage>& cameras,
                               PipelineTrace* trace) {
  return run_grey(config, digitize(cameras), trace);
}

}  // namespace sm
