// SPDX-License-Identifier: MIT
// The obstacle pictures: the class overlay with its legend, the confidence map, the free space.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "sm/sw/obstacle.hpp"
#include "sm/sw/plot.hpp"
#include "sm/sw/text.hpp"

namespace sm::obstacle {

using text::size_of;

std::string to_string(DetectionClass c) {
  switch (c) {
    case DetectionClass::kObstacle: return "obstacle";
    case DetectionClass::kDuplicate: return "duplicate";
    case DetectionClass::kStructure: return "structure";
    case DetectionClass::kFalse: return "false";
  }
  return "?";
}

namespace {

constexpr DetectionClass kClasses[] = {DetectionClass::kObstacle, DetectionClass::kStructure,
                                       DetectionClass::kDuplicate, DetectionClass::kFalse};

/// Pixel colour of a class in the overlay (BGR); obstacles keep Williamson's red.
cv::Vec3b class_colour(DetectionClass c) {
  switch (c) {
    case DetectionClass::kObstacle: return {0, 0, 255};
    case DetectionClass::kStructure: return {0, 230, 255};
    case DetectionClass::kDuplicate: return {255, 255, 0};
    case DetectionClass::kFalse: return {255, 0, 255};
  }
  return {255, 255, 255};
}

/// The legend: one swatch and label per class (with its count when scored) and the tint of the
/// unprocessed pixels, on a dark panel in the top-left corner.
void draw_legend(cv::Mat& out, const std::vector<DetectionClass>& classes, std::size_t detections,
                 const cv::Vec3b& tint) {
  std::vector<std::pair<std::string, std::optional<cv::Vec3b>>> rows;
  for (DetectionClass c : kClasses) {
    if (classes.empty() && c != DetectionClass::kObstacle) continue;  // unscored: one class
    const auto n = classes.empty()
                       ? detections
                       : static_cast<std::size_t>(std::count(classes.begin(), classes.end(), c));
    rows.emplace_back(to_string(c) + (c == DetectionClass::kStructure ? " (roadside)" : "") + ": " +
                          std::to_string(n),
                      class_colour(c));
  }
  if (!classes.empty()) rows.emplace_back("(classes from the ground truth)", std::nullopt);
  rows.emplace_back("not processed", tint);
  const int line = 13, width = 190;
  const int height = line * static_cast<int>(rows.size()) + 6;
  cv::Mat panel = out(cv::Rect(0, 0, std::min(width, out.cols), std::min(height, out.rows)));
  panel *= 0.3;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int y = 4 + line * static_cast<int>(i);
    const bool swatch = rows[i].second.has_value();
    if (swatch) {
      const cv::Vec3b& c = *rows[i].second;
      cv::rectangle(out, cv::Rect(4, y, 10, 9), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
    }
    cv::putText(out, rows[i].first, cv::Point(swatch ? 19 : 4, y + 9), cv::FONT_HERSHEY_SIMPLEX,
                0.35, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat overlay(const GreyImage& base, const Detection& det,
                const std::vector<DetectionClass>& classes) {
  if (!base.same_size(det.labels)) {
    throw std::invalid_argument("overlay: base image is " + size_of(base.width(), base.height()) +
                                " but the detection is " +
                                size_of(det.labels.width(), det.labels.height()));
  }
  if (!classes.empty() && classes.size() != det.obstacles.size()) {
    throw std::invalid_argument("overlay: classes = " + std::to_string(classes.size()) +
                                " but the detection has " + std::to_string(det.obstacles.size()) +
                                " obstacles");
  }
  const auto cls = [&](std::size_t i) {
    return classes.empty() ? DetectionClass::kObstacle : classes[i];
  };
  const cv::Vec3b tint(255, 140, 40);  // blue-ish: not processed
  cv::Mat out(base.height(), base.width(), CV_8UC3);
  for (int y = 0; y < base.height(); ++y) {
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < base.width(); ++x) {
      const int g = base.at(x, y);
      const int l = det.labels.at(x, y);
      if (l > 0) {
        o[x] = class_colour(cls(static_cast<std::size_t>(l - 1)));
      } else if (!det.processed.at(x, y)) {
        o[x] = cv::Vec3b(static_cast<std::uint8_t>((g * 6 + tint[0] * 4) / 10),
                         static_cast<std::uint8_t>((g * 6 + tint[1] * 4) / 10),
                         static_cast<std::uint8_t>((g * 6 + tint[2] * 4) / 10));
      } else {
        o[x] = cv::Vec3b(static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(g),
                         static_cast<std::uint8_t>(g));
      }
    }
  }
  for (std::size_t i = 0; i < det.obstacles.size(); ++i) {
    const Obstacle& ob = det.obstacles[i];
    const cv::Vec3b c =
        cls(i) == DetectionClass::kObstacle ? cv::Vec3b(0, 255, 0) : class_colour(cls(i));
    const cv::Scalar colour(c[0], c[1], c[2]);
    cv::rectangle(out, cv::Point(ob.x0 - 3, ob.y0 - 3), cv::Point(ob.x1 + 3, ob.y1 + 3), colour, 1);
    if (cls(i) != DetectionClass::kObstacle) continue;  // labels only on obstacles: legible
    char text[64];
    std::snprintf(text, sizeof text, "%.0f m %.2f m", ob.range_m, ob.height_m);
    cv::putText(out, text, cv::Point(ob.x0, std::max(10, ob.y0 - 6)), cv::FONT_HERSHEY_SIMPLEX,
                0.35, colour, 1, cv::LINE_AA);
  }
  draw_legend(out, classes, det.obstacles.size(), tint);
  if (det.blind()) {
    const cv::Point at(out.cols / 2 - 60, out.rows / 2);
    cv::putText(out, "BLIND", at, cv::FONT_HERSHEY_SIMPLEX, 1.5, cv::Scalar(0, 0, 255), 3,
                cv::LINE_AA);
    cv::putText(out, det.blind_reason.substr(0, 90), cv::Point(4, out.rows - 8),
                cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  return out;
}

cv::Mat confidence_image(const Image<float>& conf) {
  cv::Mat grey(conf.height(), conf.width(), CV_8U);
  for (int y = 0; y < conf.height(); ++y) {
    std::uint8_t* o = grey.ptr<std::uint8_t>(y);
    for (int x = 0; x < conf.width(); ++x) {
      const float c = conf.at(x, y);
      o[x] = static_cast<std::uint8_t>(
          std::lround(255.0 * std::clamp(std::isnan(c) ? 0.0f : c, 0.0f, 1.0f)));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_INFERNO);
  return plot::with_colour_bar(colour, 0.0, 1.0, "combined confidence, 0..1 (no unit)",
                               cv::COLORMAP_INFERNO);
}

cv::Mat free_space_image(const GreyImage& base, const Detection& det) {
  if (!base.same_size(det.free_space)) {
    throw std::invalid_argument("free-space image: base image is " +
                                size_of(base.width(), base.height()) + " but the detection is " +
                                size_of(det.free_space.width(), det.free_space.height()));
  }
  cv::Mat out(base.height(), base.width(), CV_8UC3);
  for (int y = 0; y < base.height(); ++y) {
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < base.width(); ++x) {
      const auto g = static_cast<std::uint8_t>(base.at(x, y));
      if (det.labels.at(x, y) > 0) {
        o[x] = cv::Vec3b(0, 0, 0);
      } else if (det.free_space.at(x, y)) {
        o[x] = cv::Vec3b(static_cast<std::uint8_t>(g / 2), static_cast<std::uint8_t>(g / 2 + 127),
                         static_cast<std::uint8_t>(g / 2));
      } else {
        o[x] = cv::Vec3b(g, g, g);
      }
    }
  }
  return out;
}

}  // namespace sm::obstacle
