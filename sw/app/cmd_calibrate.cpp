// SPDX-License-Identifier: MIT
// stereomachine calibrate: `chessboard` calibrates a 2..6 camera rig from chessboard views with
// OpenCV and writes the rig file `lut --rig` reads; `homography` estimates the homography of a
// plane between two images from four or more point pairs (normalised DLT) and refines it by
// minimising the SSD over an image region, as Williamson's calibration program does.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "command.hpp"
#include "sm/sw/calib.hpp"
#include "sm/sw/homography.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/output.hpp"
#include "sm/sw/rig.hpp"
#include "sm/sw/text.hpp"

namespace {

namespace fs = std::filesystem;
using sm::cli::InputError;

struct ChessOptions {
  std::string list;
  std::vector<std::string> images;
  int cameras = 2;
  std::vector<std::string> names;
  std::string board = "9x6";
  double square = 1.0;
  std::string name;
  std::string out = "rig.yaml";
};

struct HomOptions {
  std::string base, other;
  std::vector<std::string> points;
  std::string region;
  double sigma = 1.0;
  std::string out = "homography.yaml";
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);) out.push_back(item);
  return out;
}

int cmd_chessboard(const ChessOptions& o) {
  sm::io::OutputTransaction::check_target(o.out);  // before minutes of corner search
  int cols = 0, rows = 0;
  char x = 0;
  std::istringstream bs(o.board);
  std::string rest;
  if (!(bs >> cols >> x >> rows) || x != 'x' || (bs >> rest)) {
    throw InputError("--board = '" + o.board +
                     "' is not of the form COLSxROWS (inner corners, e.g. 9x6)");
  }
  std::vector<std::vector<std::string>> views;
  if (!o.list.empty()) {
    if (!o.images.empty()) throw InputError("give --list or images, not both");
    views = sm::calib::read_image_list(o.list, o.cameras);
  } else {
    if (o.cameras < 2 || o.cameras > 6) {
      throw InputError("--cameras = " + std::to_string(o.cameras) + " is out of range [2, 6]");
    }
    if (o.images.empty() || o.images.size() % static_cast<std::size_t>(o.cameras) != 0) {
      throw InputError("images = " + std::to_string(o.images.size()) + ": give whole views of " +
                       std::to_string(o.cameras) + " images each (view 1 camera 0, camera 1, ...)");
    }
    for (std::size_t i = 0; i < o.images.size(); i += static_cast<std::size_t>(o.cameras)) {
      views.emplace_back(o.images.begin() + static_cast<std::ptrdiff_t>(i),
                         o.images.begin() + static_cast<std::ptrdiff_t>(i) + o.cameras);
    }
  }
  std::vector<std::string> names = o.names;
  if (names.empty()) {
    for (int c = 0; c < o.cameras; ++c)
      names.push_back(c == 0 ? "base" : "camera" + std::to_string(c));
  }
  if (static_cast<int>(names.size()) != o.cameras) {
    throw InputError("--names: " + std::to_string(names.size()) + " names for " +
                     std::to_string(o.cameras) + " cameras");
  }
  sm::calib::BoardOptions board{cols, rows, o.square};
  sm::calib::Calibration cal = sm::calib::calibrate_chessboard(
      views, names, board,
      [](const std::string& line) { std::fprintf(stderr, "calibrate: %s\n", line.c_str()); });
  cal.rig.name = o.name.empty() ? "chessboard calibration" : o.name;
  const std::string warning = sm::rig::x_axis_warning(cal.rig, sm::rig::rectify(cal.rig));
  if (!warning.empty()) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  const auto& r = cal.report;
  std::ostringstream comment;
  comment << "Written by stereomachine calibrate chessboard: board " << cols << "x" << rows
          << " inner corners, square " << o.square << " (t in these units), " << views.size()
          << " views.\n";
  for (int c = 0; c < o.cameras; ++c) {
    comment << "camera " << c << " '" << names[static_cast<std::size_t>(c)]
            << "': calibrateCamera RMS " << r.camera_rms[static_cast<std::size_t>(c)] << " px over "
            << r.camera_views[static_cast<std::size_t>(c)] << " views\n";
  }
  for (int c = 1; c < o.cameras; ++c) {
    comment << "pair (" << names[0] << ", " << names[static_cast<std::size_t>(c)]
            << "): stereoCalibrate RMS " << r.stereo_rms[static_cast<std::size_t>(c - 1)]
            << " px over " << r.stereo_views[static_cast<std::size_t>(c - 1)]
            << " views, rectified epipolar RMS "
            << r.rectified_y_rms[static_cast<std::size_t>(c - 1)] << " px\n";
  }
  for (const auto& s : r.skipped) comment << "skipped " << s << "\n";
  sm::io::write_text_atomic(o.out, sm::rig::to_yaml(cal.rig, comment.str()));
  std::printf("stereomachine calibrate chessboard: %zu views, %d cameras\n%s  wrote %s\n",
              views.size(), o.cameras, comment.str().c_str(), o.out.c_str());
  return 0;
}

int cmd_homography(const HomOptions& o) {
  sm::io::OutputTransaction::check_target(o.out);
  sm::homography::Points src, dst;
  for (std::size_t i = 0; i < o.points.size(); ++i) {
    const std::string& p = o.points[i];
    double a = 0, b = 0, c = 0, d = 0;
    char s1 = 0, s2 = 0, s3 = 0;
    std::istringstream is(p);
    std::string rest;
    if (!(is >> a >> s1 >> b >> s2 >> c >> s3 >> d) || s1 != ',' || s2 != ':' || s3 != ',' ||
        (is >> rest)) {
      throw InputError("--point #" + std::to_string(i + 1) + " = '" + p +
                       "' is not of the form x,y:X,Y (base pixel : other pixel)");
    }
    for (double v : {a, b, c, d}) {
      if (!std::isfinite(v)) {
        throw InputError("--point #" + std::to_string(i + 1) + " = '" + p + "' has " +
                         sm::text::num(v) + ": coordinates must be finite");
      }
    }
    src.emplace_back(a, b);
    dst.emplace_back(c, d);
  }
  const Eigen::Matrix3d h0 = sm::homography::estimate(src, dst);
  const double rms = sm::homography::reprojection_rms(h0, src, dst);
  Eigen::Matrix3d h = h0;
  sm::homography::RefineResult ref;
  const bool refine = !o.region.empty();
  if (refine) {
    const auto parts = split(o.region, ',');
    std::vector<int> v;
    for (const auto& s : parts) {
      try {
        std::size_t used = 0;
        v.push_back(std::stoi(s, &used));
        if (used != s.size()) throw std::invalid_argument("");
      } catch (const std::exception&) {
        v.clear();
        break;
      }
    }
    if (v.size() != 4) {
      throw InputError("--region = '" + o.region +
                       "' is not of the form x0,y0,x1,y1 (base pixels)");
    }
    const cv::Mat a = sm::io::read_image8(o.base, "base");
    const cv::Mat b = sm::io::read_image8(o.other, "other");
    sm::homography::RefineOptions ro;
    ro.sigma = o.sigma;
    ref = sm::homography::refine_ssd(a, b, h0, sm::homography::Region{v[0], v[1], v[2], v[3]}, ro);
    h = ref.h;
  }
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap << YAML::Key << "H" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r)
    e << YAML::Flow << YAML::BeginSeq << h(r, 0) << h(r, 1) << h(r, 2) << YAML::EndSeq;
  e << YAML::EndSeq;
  e << YAML::Key << "points" << YAML::Value << static_cast<int>(src.size());
  e << YAML::Key << "dlt_rms_px" << YAML::Value << rms;
  e << YAML::Key << "refined_rms_px" << YAML::Value
    << sm::homography::reprojection_rms(h, src, dst);
  if (refine) {
    e << YAML::Key << "ssd_rms_before" << YAML::Value << ref.rms_before;
    e << YAML::Key << "ssd_rms_after" << YAML::Value << ref.rms_after;
    e << YAML::Key << "iterations" << YAML::Value << ref.iterations;
  }
  e << YAML::EndMap;
  sm::io::write_text_atomic(
      o.out, std::string("# base -> other homography (x = column, y = row)\n") + e.c_str() + "\n");
  std::printf("stereomachine calibrate homography: %zu point pairs, DLT reprojection RMS %.4f px\n",
              src.size(), rms);
  if (refine) {
    std::printf("  SSD refinement: RMS %.3f -> %.3f grey levels in %d iterations (%zu px)\n",
                ref.rms_before, ref.rms_after, ref.iterations, ref.pixels);
  }
  std::printf("  wrote %s\n", o.out.c_str());
  return 0;
}

const sm::cli::Registrar kCalibrate(
    "calibrate",
    "Calibrate a rig: `chessboard` (OpenCV, 2..6 cameras -> rig YAML for `lut --rig`) or "
    "`homography` (DLT from point pairs, SSD refinement over a region)",
    [](CLI::App& sub) -> std::function<int()> {
      sub.require_subcommand(1);
      auto c = std::make_shared<ChessOptions>();
      CLI::App* ch = sub.add_subcommand("chessboard", "chessboard calibration of 2..6 cameras");
      using sm::cli::in_range;
      using sm::cli::non_empty;
      ch->add_option("images", c->images, "images in view order: view 1 camera 0, camera 1, ...")
          ->check(non_empty());
      ch->add_option("--list", c->list, "OpenCV image list (e.g. stereo_calib.xml), view order")
          ->check(non_empty());
      ch->add_option("--cameras", c->cameras, "cameras per view, 2..6")
          ->check(in_range(2, 6))
          ->capture_default_str();
      ch->add_option("--names", c->names, "camera names, base first (comma separated)")
          ->delimiter(',')
          ->check(non_empty());
      ch->add_option("--board", c->board, "inner corners COLSxROWS, 3..64 each, not square")
          ->check(non_empty())
          ->capture_default_str();
      ch->add_option("--square", c->square, "square side, world units, 1e-6..1e6")
          ->check(in_range(1e-6, 1e6))
          ->capture_default_str();
      ch->add_option("--name", c->name, "rig name written to the file")->check(non_empty());
      ch->add_option("-o,--out", c->out, "rig YAML to write")
          ->check(non_empty())
          ->capture_default_str();
      auto h = std::make_shared<HomOptions>();
      CLI::App* ho = sub.add_subcommand("homography", "plane homography from point pairs");
      ho->add_option("base", h->base, "base image")->required()->check(non_empty());
      ho->add_option("other", h->other, "other image")->required()->check(non_empty());
      ho->add_option("-p,--point", h->points, "point pair x,y:X,Y (base : other), 4 or more")
          ->check(non_empty());
      ho->add_option("--region", h->region, "refine over base region x0,y0,x1,y1 (exclusive end)")
          ->check(non_empty());
      ho->add_option("--sigma", h->sigma, "smoothing before refinement, px, 0.1..20")
          ->check(in_range(sm::homography::kMinSigma, sm::homography::kMaxSigma))
          ->capture_default_str();
      ho->add_option("-o,--out", h->out, "homography YAML to write")
          ->check(non_empty())
          ->capture_default_str();
      return [ch, c, h] { return ch->parsed() ? cmd_chessboard(*c) : cmd_homography(*h); };
    });

}  // namespace
