// SPDX-License-Identifier: MIT
// Image I/O (OpenCV) and conversions between OpenCV and the golden model's image types.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "sm/golden/image.hpp"

namespace sm::io {

/// Reads an 8-bit grey, RGB or opaque RGBA image (PNG, PPM, PGM, JPEG ...) as OpenCV's BGR
/// (docs/formats.md, "Camera images"): 16-bit, float, 2-channel and transparent images, truncated
/// JPEGs and headers beyond OpenCV's decoder limits throw std::runtime_error naming the file and
/// the role ("camera 2"); an opaque alpha channel is dropped with a note on stderr.
cv::Mat read_image8(const std::string& path, const std::string& role);
/// read_image8() as the golden model's RGB image.
RgbImage read_rgb(const std::string& path, const std::string& role);
/// Reads a ground-truth disparity image (8 or 16 bit, single channel) unchanged; other depths or
/// channel counts throw std::runtime_error.
Image<std::uint16_t> read_gt(const std::string& path);
/// A CV_16UC1 ground-truth frame (seq::GroundTruth::frame) as an image.
Image<std::uint16_t> gt_from_mat(const cv::Mat& m16);

cv::Mat to_mat(const RgbImage& img);              ///< CV_8UC3, BGR
cv::Mat to_mat(const GreyImage& img);             ///< CV_8UC1
cv::Mat to_mat(const Image<std::uint16_t>& img);  ///< CV_16UC1
RgbImage rgb_from_mat(const cv::Mat& bgr);        ///< CV_8UC3 or CV_8UC1 input

/// Area-averaged downscale by an integer factor (1 = unchanged), as cv::resize INTER_AREA; a factor
/// outside [1, 8] or larger than the image throws std::invalid_argument.
RgbImage downscale(const RgbImage& img, int factor);
/// Ground truth downscaled by an integer factor: the sample nearest each block centre (values
/// unchanged: divide them by the factor, i.e. multiply the ground-truth scale by it).
Image<std::uint16_t> downscale_gt(const Image<std::uint16_t>& gt, int factor);

/// Writes one PNG all or nothing (an OutputTransaction of one file, sm/sw/output.hpp).
void write_png(const std::string& path, const cv::Mat& img);

/// Writes one text file all or nothing (an OutputTransaction of one file).
void write_text_atomic(const std::string& path, const std::string& text);

/// Colour map for people: disparity in 1/16 px, 0..max16 mapped through TURBO, invalid black.
cv::Mat colorize_disparity(const Image<std::uint16_t>& disp16, int max16);

}  // namespace sm::io
