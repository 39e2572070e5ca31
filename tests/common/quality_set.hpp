// SPDX-License-Identifier: MIT
// A quality data set for the tests: the built-in scene at 128 x 96 written as a data-set file
// (docs/formats.md "Quality data sets") of 2 frames of 3 cameras with their ground truth.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "sm/sw/io.hpp"
#include "sm/sw/render.hpp"

namespace sm::test {

/// The built-in scene at 128 x 96 (the focal length scaled with the width).
inline render::Rendered quality_scene() {
  render::Rig rig = render::default_rig();
  rig.width = 128;
  rig.height = 96;
  rig.focal_px = rig.focal_px * 128.0 / 384.0;
  return render::render(render::default_scene(), rig);
}

/// Writes r as 2 frames (list files, PNG images, 1/16 px ground truth) into dir; returns the
/// data-set file.
inline std::string write_quality_set(const std::filesystem::path& dir, const render::Rendered& r) {
  std::ofstream list(dir / "frames.txt"), gt(dir / "gt.txt");
  for (int f = 0; f < 2; ++f) {
    for (std::size_t c = 0; c < r.images.size(); ++c) {
      const std::string name = "f" + std::to_string(f) + "_c" + std::to_string(c) + ".png";
      io::write_png((dir / name).string(), io::to_mat(r.images[c]));
      list << (c ? " " : "") << name;
    }
    list << "\n";
    const std::string g = "gt" + std::to_string(f) + ".png";
    io::write_png((dir / g).string(), io::to_mat(r.gt16));
    gt << g << "\n";
  }
  std::ofstream(dir / "set.yaml") << "name: scene\nsequence: frames.txt\nground_truth: gt.txt\n"
                                     "baselines: [[1, 0], [-1, 0]]\ngt_scale: 16\n";
  return (dir / "set.yaml").string();
}

}  // namespace sm::test
