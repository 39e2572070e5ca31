// SPDX-License-Identifier: MIT
// Image I/O with OpenCV; atomic PNG writes.
#include "sm/sw/io.hpp"
#include "sm/sw/output.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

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

namespace {

/// "8-bit", "16-bit", "32-bit float" ... for messages.
std::string depth_name(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "depth " + std::to_string(depth);
  }
}

std::string read_bytes(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  std::ostringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

/// A JPEG must end its last scan with the end-of-image marker FF D9; a truncated file has none
/// after its last start-of-scan FF DA (libjpeg would only warn and fill the rest grey).
void check_jpeg_complete(const std::string& bytes, const std::string& what) {
  if (bytes.size() < 2 || static_cast<unsigned char>(bytes[0]) != 0xFF ||
      static_cast<unsigned char>(bytes[1]) != 0xD8) {
    return;  // not a JPEG
  }
  const auto sos = bytes.rfind("\xFF\xDA");
  const auto eoi = bytes.rfind("\xFF\xD9");
  if (sos == std::string::npos || eoi == std::string::npos || eoi < sos) {
    throw std::runtime_error(what +
                             " is a truncated JPEG (no end-of-image marker after its last "
                             "scan; " +
                             std::to_string(bytes.size()) + " bytes)");
  }
}

/// \brief Captures what the image decoders print on stderr (libpng errors, libjpeg warnings,
/// OpenCV's own "imdecode_(...)" lines) while it lives, so that none precedes the project's
/// message. The tools are single-threaded while they decode.
class StderrCapture {
 public:
  StderrCapture() : file_(std::tmpfile()) {
    std::fflush(stderr);
    saved_ = ::dup(2);
    if (file_ && saved_ >= 0) ::dup2(::fileno(file_), 2);
  }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;
  ~StderrCapture() { restore(); }
  /// Restores stderr and returns what was printed, lines joined by "; ".
  std::string restore() {
    if (saved_ < 0) return text_;
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
    if (!file_) return text_;
    std::rewind(file_);
    for (int ch = std::fgetc(file_); ch != EOF; ch = std::fgetc(file_)) {
      text_ += ch == '\n' ? "; " : std::string(1, static_cast<char>(ch));
    }
    std::fclose(file_);
    file_ = nullptr;
    while (text_.size() >= 2 && text_.compare(text_.size() - 2, 2, "; ") == 0)
      text_.resize(text_.size() - 2);
    return text_;
  }

 private:
  std::FILE* file_;
  int saved_ = -1;
  std::string text_;
};

/// A decoder's stderr text for a message: OpenCV's "imdecode_(''): ... OpenCV(4.6.0) FILE:LINE:
/// error: (-2:Unspecified error) WHAT in function 'F'" shortened to WHAT.
std::string decoder_text(std::string s) {
  const auto e = s.find("error: (");
  const auto close = e == std::string::npos ? e : s.find(") ", e);
  if (s.find("OpenCV(") != std::string::npos && close != std::string::npos) {
    s = s.substr(close + 2);
    const auto fn = s.find(" in function");
    if (fn != std::string::npos) s.resize(fn);
  }
  return s.substr(0, 200);
}

/// Decodes a file unchanged (depth, channels, alpha kept). A decoder that fails, throws (a header
/// beyond its limits) or complains on stderr while it decodes (a damaged file it would fill with
/// grey) is a std::runtime_error naming the file and quoting the decoder.
cv::Mat decode(const std::string& path, const std::string& what, int flags) {
  const std::string bytes = read_bytes(path);
  if (bytes.empty()) throw std::runtime_error("cannot read " + what + " (missing or empty file)");
  check_jpeg_complete(bytes, what);
  cv::Mat m;
  std::string refused;
  StderrCapture capture;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    m = cv::imdecode(raw, flags);
  } catch (const cv::Exception& e) {
    refused = e.err;
  }
  const std::string printed = capture.restore();
  if (!refused.empty()) {
    throw std::runtime_error("cannot read " + what + ": OpenCV refused it (" + refused + ")");
  }
  if (m.empty()) {
    throw std::runtime_error("cannot read " + what + " (not an image OpenCV decodes" +
                             (printed.empty() ? "" : ": " + decoder_text(printed)) + ")");
  }
  if (!printed.empty()) {
    throw std::runtime_error(what + " is damaged (the decoder says: " + decoder_text(printed) +
                             ")");
  }
  return m;
}

/// True for a PNG file with no eXIf chunk (a chance "eXIf" in the compressed data only costs a
/// second decode).
bool png_without_exif(const std::string& path) {
  const std::string bytes = read_bytes(path);
  return bytes.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0 &&
         bytes.find("eXIf") == std::string::npos;
}

}  // namespace

cv::Mat read_image8(const std::string& path, const std::string& role) {
  const std::string what = "image '" + path + "' (" + role + ")";
  const cv::Mat raw = decode(path, what, cv::IMREAD_UNCHANGED);
  if (raw.depth() != CV_8U) {
    throw std::runtime_error(what + " is " + depth_name(raw.depth()) +
                             ": camera images must be 8 bits per channel (docs/formats.md)");
  }
  if (raw.channels() == 2 || raw.channels() > 4) {
    throw std::runtime_error(what + " has " + std::to_string(raw.channels()) +
                             " channels: camera images are grey, RGB or opaque RGBA");
  }
  if (raw.channels() == 4) {
    double lo = 0, hi = 0;
    cv::Mat alpha;
    cv::extractChannel(raw, alpha, 3);
    cv::minMaxLoc(alpha, &lo, &hi);
    if (lo < 255) {
      throw std::runtime_error(what + " has transparent pixels (alpha down to " +
                               std::to_string(static_cast<int>(lo)) +
                               "): camera images are grey, RGB or opaque RGBA");
    }
    std::fprintf(stderr, "note: %s has an opaque alpha channel: ignored\n", what.c_str());
  }
  // A grey or colour PNG without EXIF data: OpenCV's IMREAD_COLOR gives the image decoded above,
  // grey replicated into B, G, R (no orientation to apply); anything else is decoded again as
  // IMREAD_COLOR does (EXIF orientation applied, grey -> BGR).
  if ((raw.channels() == 1 || raw.channels() == 3) && png_without_exif(path)) {
    if (raw.channels() == 3) return raw;
    cv::Mat bgr;
    cv::cvtColor(raw, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }
  return decode(path, what, cv::IMREAD_COLOR);
}

RgbImage read_rgb(const std::string& path, const std::string& role) {
  return rgb_from_mat(read_image8(path, role));
}

Image<std::uint16_t> read_gt(const std::string& path) {
  const std::string what = "ground truth '" + path + "'";
  const cv::Mat m = decode(path, what, cv::IMREAD_UNCHANGED);
  if (m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_16U)) {
    throw std::runtime_error(what + " is " + depth_name(m.depth()) + " with " +
                             std::to_string(m.channels()) +
                             " channels: ground truth is one 8- or 16-bit channel");
  }
  cv::Mat m16;
  m.convertTo(m16, CV_16U);
  return gt_from_mat(m16);
}

Image<std::uint16_t> gt_from_mat(const cv::Mat& m16) {
  if (m16.type() != CV_16UC1) throw std::invalid_argument("gt_from_mat: not CV_16UC1");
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

Image<std::uint16_t> downscale_gt(const Image<std::uint16_t>& gt, int f) {
  if (f == 1) return gt;
  Image<std::uint16_t> out(gt.width() / f, gt.height() / f);
  for (int y = 0; y < out.height(); ++y) {
    for (int x = 0; x < out.width(); ++x) out.at(x, y) = gt.at(x * f + f / 2, y * f + f / 2);
  }
  return out;
}

RgbImage downscale(const RgbImage& img, int factor) {
  if (factor < 1 || factor > 8) {
    throw std::invalid_argument("downscale = " + std::to_string(factor) +
                                " is out of range [1, 8]");
  }
  if (factor == 1) return img;
  if (img.width() / factor < 1 || img.height() / factor < 1) {
    throw std::invalid_argument("downscale = " + std::to_string(factor) + " is larger than the " +
                                std::to_string(img.width()) + "x" + std::to_string(img.height()) +
                                " image");
  }
  cv::Mat small;
  cv::resize(to_mat(img), small, cv::Size(img.width() / factor, img.height() / factor), 0, 0,
             cv::INTER_AREA);
  return rgb_from_mat(small);
}

void write_png(const std::string& path, const cv::Mat& img) {
  OutputTransaction out;
  out.add_png(path, img);
  out.commit();
}

void write_text_atomic(const std::string& path, const std::string& text) {
  OutputTransaction out;
  out.add(path, text);
  out.commit();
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
