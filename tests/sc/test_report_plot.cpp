// SPDX-License-Identifier: MIT
// The PLplot module: a bound drawn after a thicker measured line stays visible where they coincide,
// a log2 axis refuses values it cannot draw, the colour bar has the colour map's ends.
#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include "sm/sw/plot.hpp"

using namespace sm::plot;

namespace {

/// Pixels close to colour c (BGR image).
int count_colour(const cv::Mat& bgr, const Rgb& c) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      if (std::abs(p[2] - c.r) < 40 && std::abs(p[1] - c.g) < 40 && std::abs(p[0] - c.b) < 40) ++n;
    }
  }
  return n;
}

}  // namespace

TEST_CASE("plot: the bound drawn after the measured line stays visible", "[sc][plot]") {
  Figure f;
  f.title = "test";
  f.x = {"lanes", true, {}, {}, {}};
  f.y = {"frame rate (frames/s)", false, {}, {}, {}};
  const std::vector<double> x{1, 2, 4, 8}, y{10, 20, 40, 80};
  Series measured{x, y, "", {0, 0, 255}, Line::solid, Marker::none, 4.0};
  Series bound{x, y, "", {255, 0, 0}, Line::dashed, Marker::none, 1.5};
  f.series = {measured, bound};
  const cv::Mat img = render(f);
  REQUIRE(img.type() == CV_8UC3);
  REQUIRE(img.cols == 900);
  REQUIRE(count_colour(img, {255, 0, 0}) > 200);  // the dashed red bound over the blue line
  REQUIRE(count_colour(img, {0, 0, 255}) > 200);  // and the blue line between the dashes
  f.series = {bound, measured};                   // drawn first, the thick line hides the bound
  REQUIRE(count_colour(render(f), {255, 0, 0}) < count_colour(img, {255, 0, 0}) / 2);
}

TEST_CASE("plot: a log2 axis refuses a value <= 0", "[sc][plot]") {
  Figure f;
  f.x.log2 = true;
  f.series = {Series{{0, 1}, {1, 2}, "", {}, Line::solid, Marker::none, 1.0}};
  REQUIRE_THROWS_WITH(render(f), Catch::Contains("log2"));
  REQUIRE_THROWS(render(Figure{}));
}

TEST_CASE("plot: the colour bar runs from the map's low to its high colour", "[sc][plot]") {
  const cv::Mat bar = colour_bar(400, 0, 3.5, "error (1/16 px)", cv::COLORMAP_JET);
  REQUIRE(bar.cols == 400);
  const int y = bar.rows * 30 / 100;  // inside the strip
  const cv::Vec3b left = bar.at<cv::Vec3b>(y, 30), right = bar.at<cv::Vec3b>(y, 370);
  REQUIRE(left[0] > 100);  // JET starts blue
  REQUIRE(left[2] < 60);
  REQUIRE(right[2] > 100);  // and ends red
  REQUIRE(right[0] < 60);
}
