// SPDX-License-Identifier: MIT
// Chessboard calibration of multi-camera rigs with OpenCV's calib3d.
#include "sm/sw/calib.hpp"
#include "sm/golden/limits.hpp"
#include "sm/sw/io.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace sm::calib {

namespace {

using Corners = std::vector<cv::Point2f>;

/// Longest image side searched for the board at full size (see find_corners()).
constexpr int kSearchSide = 1024;

/// An 8-bit image as grey (io::read_image8's checks: depth, truncated JPEG, decoder limits).
cv::Mat read_grey(const std::string& file, const std::string& role) {
  cv::Mat grey;
  try {
    cv::cvtColor(io::read_image8(file, role), grey, cv::COLOR_BGR2GRAY);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  return grey;
}

/// Corners of a board in one image. Images larger than kSearchSide px are searched on a copy
/// area-downscaled by f = ceil(max side / kSearchSide) (findChessboardCorners' cost grows with the
/// area and ran past a minute at 3000 x 3000); the corners found there, (x + 0.5) f - 0.5, are then
/// refined by cornerSubPix on the full image with a window grown by f. An image too small for the
/// detector (OpenCV refuses it) throws std::invalid_argument naming it.
bool find_corners(const cv::Mat& grey, const BoardOptions& b, const std::string& file, Corners& out,
                  int& factor) {
  const cv::Size size(b.cols, b.rows);
  factor = (std::max(grey.cols, grey.rows) + kSearchSide - 1) / kSearchSide;
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  try {
    cv::Mat search = grey;
    if (factor > 1) {
      cv::resize(grey, search, cv::Size(grey.cols / factor, grey.rows / factor), 0, 0,
                 cv::INTER_AREA);
    }
    if (!cv::findChessboardCorners(search, size, out, flags)) return false;
    for (auto& p : out)
      p = (p + cv::Point2f(0.5f, 0.5f)) * static_cast<float>(factor) - cv::Point2f(0.5f, 0.5f);
    const int half = 5 * factor;
    cv::cornerSubPix(grey, out, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(
        "image '" + file + "' (" + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
        ") is refused by OpenCV's chessboard "
        "detector (too small for a " +
        std::to_string(b.cols) + "x" + std::to_string(b.rows) + " board?): " + e.err);
  }
  return true;
}

/// Reads every image (all of one size) and finds the board in each, reporting each image to
/// progress; corners[v][c] stays empty where the board is not found.
std::vector<std::vector<Corners>> find_all_corners(
    const std::vector<std::vector<std::string>>& views, const std::vector<std::string>& names,
    const BoardOptions& board, cv::Size& size, CalibrationReport& report,
    const Progress& progress) {
  const std::size_t n = names.size();
  std::vector<std::vector<Corners>> corners(views.size(), std::vector<Corners>(n));
  for (std::size_t v = 0; v < views.size(); ++v) {
    for (std::size_t c = 0; c < n; ++c) {
      const std::string& file = views[v][c];
      const auto t0 = std::chrono::steady_clock::now();
      const cv::Mat grey = read_grey(file, "camera '" + names[c] + "'");
      if (grey.cols > limits::kMaxWidth || grey.rows > limits::kMaxHeight) {
        throw std::invalid_argument("image '" + file + "' is " + std::to_string(grey.cols) + "x" +
                                    std::to_string(grey.rows) + ": larger than the " +
                                    std::to_string(limits::kMaxWidth) + "x" +
                                    std::to_string(limits::kMaxHeight) +
                                    " px the tables support (downscale the views first)");
      }
      if (size.area() == 0) size = grey.size();
      if (grey.size() != size) {
        throw std::invalid_argument("image '" + file + "' is " + std::to_string(grey.cols) + "x" +
                                    std::to_string(grey.rows) + " but the first image is " +
                                    std::to_string(size.width) + "x" + std::to_string(size.height));
      }
      int factor = 1;
      const bool found = find_corners(grey, board, file, corners[v][c], factor);
      if (!found) {
        corners[v][c].clear();
        report.skipped.push_back(file + ": board " + std::to_string(board.cols) + "x" +
                                 std::to_string(board.rows) + " not found");
      }
      if (!progress) continue;
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      char line[64];
      std::snprintf(line, sizeof line, "): board %s, %.1f s", found ? "found" : "NOT found", s);
      progress("view " + std::to_string(v + 1) + "/" + std::to_string(views.size()) + " camera '" +
               names[c] + "' " + file + " (" + std::to_string(grey.cols) + "x" +
               std::to_string(grey.rows) +
               (factor > 1 ? ", searched at 1/" + std::to_string(factor) : "") + line);
    }
  }
  return corners;
}

}  // namespace

std::vector<std::vector<std::string>> read_image_list(const std::string& path, int cameras) {
  if (cameras < 2 || cameras > 6) {
    throw std::invalid_argument("cameras = " + std::to_string(cameras) + " is out of range [2, 6]");
  }
  std::vector<std::string> files;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) throw std::invalid_argument("image list '" + path + "' cannot be read");
    cv::FileNode n = fs.getFirstTopLevelNode();
    if (n.type() != cv::FileNode::SEQ) {
      throw std::invalid_argument("image list '" + path + "' is not a sequence of file names");
    }
    for (const auto& item : n) files.push_back(static_cast<std::string>(item));
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("image list '" + path + "' cannot be parsed: " + e.what());
  }
  if (files.empty() || files.size() % static_cast<std::size_t>(cameras) != 0) {
    throw std::invalid_argument("image list '" + path + "' has " + std::to_string(files.size()) +
                                " files: not a multiple of " + std::to_string(cameras) +
                                " cameras");
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<std::vector<std::string>> views;
  for (std::size_t i = 0; i < files.size(); i += static_cast<std::size_t>(cameras)) {
    std::vector<std::string> v;
    for (int c = 0; c < cameras; ++c) {
      const std::filesystem::path f(files[i + static_cast<std::size_t>(c)]);
      v.push_back(f.is_absolute() ? f.string() : (dir / f).string());
    }
    views.push_back(v);
  }
  return views;
}

namespace {

/// 2..6 cameras, a board of 3..64 inner corners each way and not square, a positive square size,
/// one image per camera in every view.
void check_chessboard_inputs(const std::vector<std::vector<std::string>>& views, int n,
                             const BoardOptions& board) {
  if (n < 2 || n > 6) {
    throw std::invalid_argument("cameras = " + std::to_string(n) + " is out of range [2, 6]");
  }
  if (board.cols < 3 || board.rows < 3 || board.cols > 64 || board.rows > 64 ||
      board.cols == board.rows) {
    throw std::invalid_argument("board = " + std::to_string(board.cols) + "x" +
                                std::to_string(board.rows) +
                                ": inner corners must be 3..64 each way and not square (the "
                                "board's orientation must be unambiguous)");
  }
  if (!(board.square > 0) || !std::isfinite(board.square)) {
    throw std::invalid_argument("square = " + std::to_string(board.square) + " must be > 0");
  }
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (static_cast<int>(views[v].size()) != n) {
      throw std::invalid_argument("view #" + std::to_string(v + 1) + " has " +
                                  std::to_string(views[v].size()) + " images, expected " +
                                  std::to_string(n) + " (one per camera)");
    }
  }
}

/// The board's inner corners in board coordinates (z = 0), row by row.
std::vector<cv::Point3f> board_points(const BoardOptions& board) {
  std::vector<cv::Point3f> object;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      object.emplace_back(static_cast<float>(c * board.square),
                          static_cast<float>(r * board.square), 0.0f);
    }
  }
  return object;
}

/// Rectified epipolar check: each corner of camera c must sit at (x0 - bx d, y0 - by d); per camera
/// c >= 1 the rms of the residual perpendicular to its rectified baseline, px.
std::vector<double> rectified_y_rms(const rig::Rig& rig,
                                    const std::vector<std::vector<Corners>>& corners,
                                    const std::vector<cv::Mat>& k,
                                    const std::vector<cv::Mat>& dist) {
  const int n = static_cast<int>(rig.cameras.size());
  std::vector<double> rms;
  const rig::Rectification rect = rig::rectify(rig);
  cv::Mat kr;
  cv::eigen2cv(rect.K, kr);
  for (int c = 1; c < n; ++c) {
    double sum = 0.0;
    std::size_t count = 0;
    const Eigen::Vector3d b = rect.baseline[static_cast<std::size_t>(c)];
    for (std::size_t v = 0; v < corners.size(); ++v) {
      if (corners[v][0].empty() || corners[v][static_cast<std::size_t>(c)].empty()) continue;
      Corners r0, rc;
      cv::Mat rot0, rotc;
      cv::eigen2cv(rect.camera_rotation(rig, 0), rot0);
      cv::eigen2cv(rect.camera_rotation(rig, c), rotc);
      cv::undistortPoints(corners[v][0], r0, k[0], dist[0], rot0, kr);
      cv::undistortPoints(corners[v][static_cast<std::size_t>(c)], rc,
                          k[static_cast<std::size_t>(c)], dist[static_cast<std::size_t>(c)], rotc,
                          kr);
      for (std::size_t i = 0; i < r0.size(); ++i) {
        // Residual perpendicular to the rectified baseline (bx, by).
        const Eigen::Vector2d dir = b.head<2>().normalized();
        const Eigen::Vector2d dp(rc[i].x - r0[i].x, rc[i].y - r0[i].y);
        const double perp = dp.x() * -dir.y() + dp.y() * dir.x();
        sum += perp * perp;
        ++count;
      }
    }
    rms.push_back(std::sqrt(sum / static_cast<double>(count)));
  }
  return rms;
}

}  // namespace

Calibration calibrate_chessboard(const std::vector<std::vector<std::string>>& views,
                                 const std::vector<std::string>& names, const BoardOptions& board,
                                 const Progress& progress) {
  const int n = static_cast<int>(names.size());
  check_chessboard_inputs(views, n, board);
  const std::vector<cv::Point3f> object = board_points(board);
  // Corners of every view and camera (empty: not found); read and check every image first.
  cv::Size size;
  Calibration out;
  const std::vector<std::vector<Corners>> corners =
      find_all_corners(views, names, board, size, out.report, progress);
  std::vector<cv::Mat> k(static_cast<std::size_t>(n)), dist(static_cast<std::size_t>(n));
  for (int c = 0; c < n; ++c) {
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<Corners> img;
    for (std::size_t v = 0; v < views.size(); ++v) {
      if (!corners[v][static_cast<std::size_t>(c)].empty()) {
        obj.push_back(object);
        img.push_back(corners[v][static_cast<std::size_t>(c)]);
      }
    }
    if (img.size() < 3) {
      throw std::invalid_argument("camera '" + names[static_cast<std::size_t>(c)] +
                                  "': the board was found in " + std::to_string(img.size()) +
                                  " views, at least 3 are needed");
    }
    std::vector<cv::Mat> rv, tv;
    const double rms = cv::calibrateCamera(obj, img, size, k[static_cast<std::size_t>(c)],
                                           dist[static_cast<std::size_t>(c)], rv, tv);
    out.report.camera_rms.push_back(rms);
    out.report.camera_views.push_back(static_cast<int>(img.size()));
  }
  out.rig.cameras.resize(static_cast<std::size_t>(n));
  for (int c = 0; c < n; ++c) {
    rig::Camera& cam = out.rig.cameras[static_cast<std::size_t>(c)];
    cam.name = names[static_cast<std::size_t>(c)];
    cam.width = size.width;
    cam.height = size.height;
    cv::cv2eigen(k[static_cast<std::size_t>(c)], cam.K);
    cam.K(0, 1) = 0.0;  // calibrateCamera fits no skew; keep the model exact
    const cv::Mat d = dist[static_cast<std::size_t>(c)];
    for (int i = 0; i < 5; ++i) cam.distortion[static_cast<std::size_t>(i)] = d.at<double>(i);
    for (const auto& view : views)
      cam.images.push_back(
          std::filesystem::path(view[static_cast<std::size_t>(c)]).filename().string());
  }
  for (int c = 1; c < n; ++c) {
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<Corners> i0, ic;
    for (std::size_t v = 0; v < views.size(); ++v) {
      if (!corners[v][0].empty() && !corners[v][static_cast<std::size_t>(c)].empty()) {
        obj.push_back(object);
        i0.push_back(corners[v][0]);
        ic.push_back(corners[v][static_cast<std::size_t>(c)]);
      }
    }
    if (i0.size() < 3) {
      throw std::invalid_argument("cameras '" + names[0] + "' and '" +
                                  names[static_cast<std::size_t>(c)] +
                                  "': the board was found in both in " + std::to_string(i0.size()) +
                                  " views, at least 3 are needed");
    }
    cv::Mat r, t, e, f;
    const double rms = cv::stereoCalibrate(
        obj, i0, ic, k[0], dist[0], k[static_cast<std::size_t>(c)],
        dist[static_cast<std::size_t>(c)], size, r, t, e, f, cv::CALIB_FIX_INTRINSIC,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));
    out.report.stereo_rms.push_back(rms);
    out.report.stereo_views.push_back(static_cast<int>(i0.size()));
    rig::Camera& cam = out.rig.cameras[static_cast<std::size_t>(c)];
    cv::cv2eigen(r, cam.R);
    Eigen::Vector3d te;
    cv::cv2eigen(t, te);
    cam.t = te;
  }
  out.rig.validate();
  out.report.rectified_y_rms = rectified_y_rms(out.rig, corners, k, dist);
  return out;
}

}  // namespace sm::calib
