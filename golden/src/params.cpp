// SPDX-License-Identifier: MIT
// PipelineParams::validate and PipelineConfig: every parameter checked once, when built.
#include <sstream>
#include <utility>

#include "check.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm {

using detail::check_odd;
using detail::check_range;

void PipelineParams::validate() const {
  check_range("num_cameras", num_cameras, limits::kMinCameras, limits::kMaxCameras);
  check_range("width", width, 1, limits::kMaxWidth);
  check_range("height", height, 1, limits::kMaxHeight);
  check_range("log_size", log_size, limits::kMinLogSize, limits::kMaxLogSize);
  check_odd("log_size", log_size);
  check_range("log_sigma", log_sigma, limits::kMinLogSigma, limits::kMaxLogSigma);
  check_range("compress_scale", compress_scale, 1, limits::kMaxCompressScale);
  check_range("disparities", disparities, limits::kMinDisparities, limits::kMaxDisparities);
  check_range("window", window, limits::kMinWindow, limits::kMaxWindow);
  check_odd("window", window);
}

std::string PipelineParams::key() const {
  std::ostringstream k;
  k << num_cameras << ' ' << width << 'x' << height << ' ' << log_size << ' ' << std::hexfloat
    << log_sigma << std::defaultfloat << ' ' << compress_scale << ' ' << disparities << ' '
    << window;
  return k.str();
}

PipelineConfig PipelineConfig::make(const PipelineParams& params, GcTable table) {
  params.validate();
  PipelineConfig config = make_front(params);
  config.table = std::move(table);
  config.validate();
  return config;
}

PipelineConfig PipelineConfig::make_front(const PipelineParams& params) {
  params.validate();
  PipelineConfig config;
  config.params = params;
  config.kernel = make_log_kernel(params.log_size, params.log_sigma);
  config.compress = make_compress_table(params.compress_scale);
  return config;
}

void PipelineConfig::validate() const {
  params.validate();
  if (kernel.size != params.log_size ||
      kernel.coef.size() != static_cast<std::size_t>(kernel.size * kernel.size)) {
    throw std::invalid_argument("kernel.size = " + std::to_string(kernel.size) +
                                " does not match log_size = " + std::to_string(params.log_size));
  }
  compress.validate();
  if (table.width() != params.width || table.height() != params.height) {
    throw std::invalid_argument("table size " + std::to_string(table.width()) + "x" +
                                std::to_string(table.height()) + " does not match the image size " +
                                std::to_string(params.width) + "x" + std::to_string(params.height));
  }
  if (table.num_cameras() != params.num_cameras) {
    throw std::invalid_argument(
        "table cameras = " + std::to_string(table.num_cameras()) +
        " does not match num_cameras = " + std::to_string(params.num_cameras));
  }
  if (table.disparities() != params.disparities) {
    throw std::invalid_argument(
        "table disparities = " + std::to_string(table.disparities()) +
        " does not match disparities = " + std::to_string(params.disparities));
  }
  table.validate();
}

}  // namespace sm
