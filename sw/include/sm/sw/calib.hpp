// SPDX-License-Identifier: MIT
// Chessboard calibration of a 2..6 camera rig with OpenCV: corners (findChessboardCorners +
// cornerSubPix), intrinsics and distortion per camera (calibrateCamera), then the pose of every
// camera relative to the base (stereoCalibrate with the intrinsics fixed), written as a rig.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "sm/sw/rig.hpp"

namespace sm::calib {

struct BoardOptions {
  int cols = 9;         ///< inner corners per row
  int rows = 6;         ///< inner corners per column
  double square = 1.0;  ///< side of one square, world units (the rig's t is in these units)
};

/// \brief One camera's and one pair's fit, and what was left out.
struct CalibrationReport {
  std::vector<double> camera_rms;       ///< calibrateCamera reprojection RMS per camera, px
  std::vector<int> camera_views;        ///< views with the board found, per camera
  std::vector<double> stereo_rms;       ///< stereoCalibrate RMS of (base, c), c >= 1, px
  std::vector<int> stereo_views;        ///< views used per pair
  std::vector<double> rectified_y_rms;  ///< RMS of y_c - y_0 - by d over the rectified corners
  std::vector<std::string> skipped;     ///< "left07.jpg: board not found", ...
};

struct Calibration {
  rig::Rig rig;
  CalibrationReport report;
};

/// One line per image searched ("view 2/13 camera 'left' FILE (640x480): board found, 0.1 s").
using Progress = std::function<void(const std::string& line)>;

/// views[v][c] is the image of view v in camera c (every view lists every camera, base first);
/// names has one name per camera. Throws std::invalid_argument for bad arguments, unreadable
/// images, images beyond 2048 px, sizes that differ, an image the detector refuses, fewer than 3
/// views with the board found (per camera and pair), or cameras that coincide. progress, if
/// given, is called after each image's corner search.
Calibration calibrate_chessboard(const std::vector<std::vector<std::string>>& views,
                                 const std::vector<std::string>& names, const BoardOptions& board,
                                 const Progress& progress = {});

/// Reads OpenCV's image-list XML/YAML (a sequence of file names, as stereo_calib.xml) relative to
/// the list's folder, grouped into views of `cameras` images each.
std::vector<std::vector<std::string>> read_image_list(const std::string& path, int cameras);

}  // namespace sm::calib
