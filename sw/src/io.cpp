// SPDX-License-Identifier: MIT
// Image I/O with OpenCV; atomic PNG writes.
#include "sm/sw/io.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace sm::io {

RgbImage rgb_from_mat(const cv::Mat& m) {
  cv::Mat bgr;
  if (m.type() == CV_8UC3) {
    bgr = m;
  } else if (m.type() == CV_8UC1) {
    cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
  } else {
    throw std::runtime_error("unsupported image type " + std::to_string(m.type()));
  }
  RgbImage out(bgr.cols, bgr.rows);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* src = bgr.ptr<cv::Vec3b>(y);
    Rgb* dst = out.row(y);
    for (int x = 0; x < bgr.cols; ++x) dst[x] = Rgb{src[x][2], src[x][1], src[x][0]};
  }
  return out;
}

RgbImage read_rgb(const std::string& path, const std::string& role) {
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) {
    throw std::runtime_error("cannot read image '" + path + "' (" + role + ")");
  }
  return rgb_from_mat(m);
}

Image<std::uint16_t> read_gt(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw std::runtime_error("cannot read ground truth '" + path + "'");
  cv::Mat m16;
  m.convertTo(m16, CV_16U);
  Image<std::uint16_t> out(m16.cols, m16.rows);
  for (int y = 0; y < m16.rows; ++y) {
    const std::uint16_t* src = m16.ptr<std::uint16_t>(y);
    std::copy(src, src + m16.cols, out.row(y));
  }
  return out;
}

cv::Mat to_mat(const RgbImage& img) {
  cv::Mat m(img.height(), img.width(), CV_8UC3);
  for (int y = 0; y < img.height(); ++y) {
    cv::Vec3b* dst = m.ptr<cv::Vec3b>(y);
    const Rgb* src = img.row(y);
    for (int x = 0; x < img.width(); ++x) dst[x] = cv::Vec3b(src[x].b, src[x].g, src[x].r);
  }
  return m;
}

cv::Mat to_mat(const GreyImage& img) {
  cv::Mat m(img.height(), img.width(), CV_8UC1);
  for (int y = 0; y < img.height(); ++y) std::copy(img.row(y), img.row(y) + img.width(), m.ptr(y));
  return m;
}

cv::Mat to_mat(const Image<std::uint16_t>& img) {
  cv::Mat m(img.height(), img.width(), CV_16UC1);
  for (int y = 0; y < img.height(); ++y) {
    std::copy(img.row(y), img.row(y) + img.width(), m.ptr<std::uint16_t>(y));
  }
  return m;
}

RgbImage downscale(const RgbImage& img, int factor) {
  if (factor < 1 || factor > 8) {
    throw std::invalid_argument("downscale = " + std::to_string(factor) +
                                " is out of range [1, 8]");
  }
  if (factor == 1) return img;
  cv::Mat small;
  cv::resize(to_mat(img), small, cv::Size(img.width() / factor, img.height() / factor), 0, 0,
             cv::INTER_AREA);
  return rgb_from_mat(small);
}

void write_png(const std::string& path, const cv::Mat& img) {
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = target.parent_path() / (target.filename().string() + ".tmp.png");
  if (!cv::imwrite(tmp.string(), img)) {
    std::remove(tmp.string().c_str());
    throw std::runtime_error("cannot write '" + path + "'");
  }
  std::filesystem::rename(tmp, target);
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = target.parent_path() / (target.filename().string() + ".tmp");
  {
    std::ofstream os(tmp);
    os << text;
    if (!os) {
      std::remove(tmp.string().c_str());
      throw std::runtime_error("cannot write '" + path + "'");
    }
  }
  std::filesystem::rename(tmp, target);
}

cv::Mat colorize_disparity(const Image<std::uint16_t>& disp16, int max16) {
  cv::Mat grey(disp16.height(), disp16.width(), CV_8UC1);
  const int top = max16 > 0 ? max16 : 1;
  for (int y = 0; y < disp16.height(); ++y) {
    for (int x = 0; x < disp16.width(); ++x) {
      const int v = disp16.at(x, y);
      grey.at<std::uint8_t>(y, x) =
          v == 65535 ? 0 : static_cast<std::uint8_t>(std::min(255, v * 255 / top));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  for (int y = 0; y < disp16.height(); ++y) {
    for (int x = 0; x < disp16.width(); ++x) {
      if (disp16.at(x, y) == 65535) colour.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 0);
    }
  }
  return colour;
}

}  // namespace sm::io
