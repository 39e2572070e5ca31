// SPDX-License-Identifier: MIT
// Digitizer: camera count and size checks, RGB to 8-bit grey.
#include <string>

#include "check.hpp"
#include "rows.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm {

std::uint8_t rgb_to_grey(Rgb p) {
  return static_cast<std::uint8_t>((77u * p.r + 150u * p.g + 29u * p.b + 128u) >> 8);
}

namespace {

template <typename T>
void check_sizes(const std::vector<Image<T>>& cameras) {
  detail::check_range("cameras", static_cast<int>(cameras.size()), limits::kMinCameras,
                      limits::kMaxCameras);
  const int w = cameras[0].width();
  const int h = cameras[0].height();
  detail::check_range("camera 0 width", w, 1, limits::kMaxWidth);
  detail::check_range("camera 0 height", h, 1, limits::kMaxHeight);
  for (std::size_t c = 1; c < cameras.size(); ++c) {
    if (!cameras[c].same_size(w, h)) {
      throw std::invalid_argument("camera " + std::to_string(c) + " is " +
                                  std::to_string(cameras[c].width()) + "x" +
                                  std::to_string(cameras[c].height()) + " but the base camera is " +
                                  std::to_string(w) + "x" + std::to_string(h));
    }
  }
}

}  // namespace

void detail::check_cameras(const std::vector<RgbImage>& cameras) { check_sizes(cameras); }
void detail::check_cameras(const std::vector<GreyImage>& cameras) { check_sizes(cameras); }

void detail::digitize_rows(const RgbImage& in, GreyImage& out, int y0, int y1) {
  const Rgb* __restrict src = in.row(y0);
  std::uint8_t* __restrict dst = out.row(y0);
  const std::size_t n = static_cast<std::size_t>(y1 - y0) * static_cast<std::size_t>(in.width());
  for (std::size_t i = 0; i < n; ++i) dst[i] = rgb_to_grey(src[i]);
}

std::vector<GreyImage> digitize(const std::vector<RgbImage>& cameras) {
  detail::check_cameras(cameras);
  std::vector<GreyImage> out;
  out.reserve(cameras.size());
  for (const RgbImage& cam : cameras) {
    GreyImage g(cam.width(), cam.height());
    detail::digitize_rows(cam, g, 0, cam.height());
    out.push_back(std::move(g));
  }
  return out;
}

std::vector<GreyImage> digitize(const std::vector<GreyImage>& cameras) {
  detail::check_cameras(cameras);
  return cameras;
}

}  // namespace sm
