// SPDX-License-Identifier: MIT
// calibrate chessboard on large images: a progress line per image, a downscaled corner search and
// the tables' 2048 px limit checked before any search;
// the same images for both cameras are refused as coinciding cameras; an image too small for the
// detector is the project's error, not OpenCV's assertion.
#include <chrono>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_run.hpp"

namespace fs = std::filesystem;

namespace {

/// A side x side picture of a 10 x 7 square chessboard (9 x 6 inner corners) seen through a
/// homography that tilts it by `tilt` (one view of several).
cv::Mat board_view(int side, double tilt) {
  const int sq = side / 16;
  cv::Mat flat(7 * sq + 2 * sq, 10 * sq + 2 * sq, CV_8UC1, cv::Scalar(255));
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 10; ++c) {
      if ((r + c) % 2 == 0) {
        cv::rectangle(flat, cv::Rect(sq + c * sq, sq + r * sq, sq, sq), cv::Scalar(0), cv::FILLED);
      }
    }
  }
  const float w = static_cast<float>(flat.cols), h = static_cast<float>(flat.rows);
  const float s = static_cast<float>(side);
  const cv::Point2f src[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  const float d = static_cast<float>(tilt) * s;
  const cv::Point2f dst[4] = {{0.15f * s + d, 0.2f * s},
                              {0.85f * s - d, 0.2f * s + d},
                              {0.85f * s, 0.8f * s - d},
                              {0.15f * s, 0.8f * s}};
  cv::Mat out;
  cv::warpPerspective(flat, out, cv::getPerspectiveTransform(src, dst), cv::Size(side, side),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
  return out;
}

}  // namespace

TEST_CASE(
    "calibrate chessboard reports each image, searches large ones downscaled, and refuses "
    "cameras that coincide",
    "[cli][calibrate][refuse][sw]") {
  const fs::path dir = sm::test::fresh_dir("sm_refuse_calib_");
  std::string images;
  for (int v = 0; v < 3; ++v) {
    const fs::path f = dir / ("view" + std::to_string(v) + ".png");
    cv::imwrite(f.string(), board_view(2000, 0.03 * v));
    images += " " + f.string() + " " + f.string();  // the same image for both cameras
  }
  const auto t0 = std::chrono::steady_clock::now();
  const sm::test::CliResult r =
      sm::test::run_cli("calibrate chessboard" + images + " -o " + (dir / "rig.yaml").string());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(r.output << "\n" << s << " s");
  CHECK(r.code == 2);
  for (int v = 1; v <= 3; ++v) {
    for (const char* cam : {"base", "camera1"}) {
      CHECK_THAT(r.output, Catch::Contains("calibrate: view " + std::to_string(v) + "/3 camera '" +
                                           cam + "'"));
    }
  }
  CHECK_THAT(r.output, Catch::Contains("(2000x2000, searched at 1/2): board found"));
  CHECK_THAT(r.output, !Catch::Contains("NOT found"));
  CHECK_THAT(r.output, Catch::Contains("error: camera 1 'camera1' baseline |C - C_base| = ") &&
                           Catch::Contains("the cameras coincide"));
  CHECK_FALSE(fs::exists(dir / "rig.yaml"));
  // Beyond the tables' 2048 px: refused at the first image, before any corner search.
  const fs::path big = dir / "big.png";
  cv::imwrite(big.string(), board_view(3000, 0.0));
  const std::string b = " " + big.string();
  const sm::test::CliResult rb = sm::test::run_cli("calibrate chessboard" + b + b + b + b + b + b +
                                                   " -o " + (dir / "rig.yaml").string());
  INFO(rb.output);
  CHECK(rb.code == 2);
  CHECK_THAT(rb.output, Catch::StartsWith("error: image '" + big.string() +
                                          "' is 3000x3000: "
                                          "larger than the 2048x2048 px the tables support"));
  CHECK_FALSE(fs::exists(dir / "rig.yaml"));
  fs::remove_all(dir);
}

TEST_CASE("an image too small for the chessboard detector is the project's error",
          "[cli][calibrate][refuse][sw]") {
  const fs::path dir = sm::test::fresh_dir("sm_refuse_small_");
  const fs::path f = dir / "small.png";
  cv::imwrite(f.string(), cv::Mat(3, 3, CV_8UC1, cv::Scalar(128)));
  const std::string img = " " + f.string();
  const sm::test::CliResult r = sm::test::run_cli("calibrate chessboard" + img + img + img + img +
                                                  img + img + " -o " + (dir / "rig.yaml").string());
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK_THAT(r.output, Catch::Contains("error: ") && !Catch::Contains("internal error") &&
                           !Catch::Contains("OpenCV("));
  CHECK_FALSE(fs::exists(dir / "rig.yaml"));
  fs::remove_all(dir);
}
