// SPDX-License-Identifier: MIT
// Sub-command registry of the stereomachine CLI: each cmd_<name>.cpp registers itself with a
// static Registrar, so adding a command means adding one file (no edit of main.cpp).
#pragma once

#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"

namespace sm::cli {

/// Bad input: main prints "error: <what>", exits with kExitBadInput and nothing is written.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr int kExitBadInput = 2;

/// One `--baseline bx,by` value (the index-th, 0-based, for the message).
inline lut::Baseline parse_baseline(const std::string& text, std::size_t index) {
  std::istringstream is(text);
  lut::Baseline b;
  char comma = 0;
  std::string rest;
  if (!(is >> b.bx >> comma >> b.by) || comma != ',' || (is >> rest)) {
    throw InputError("--baseline #" + std::to_string(index + 1) + " = '" + text +
                     "' is not of the form bx,by (e.g. 1,0)");
  }
  return b;
}

/// A command adds its options to its sub-app and returns the action run after parsing.
using Setup = std::function<std::function<int()>(CLI::App& sub)>;

struct Command {
  std::string name;
  std::string help;
  Setup setup;
};

inline std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

struct Registrar {
  Registrar(std::string name, std::string help, Setup setup) {
    registry().push_back(Command{std::move(name), std::move(help), std::move(setup)});
  }
};

/// \brief The cameras of a run: images (base first, downscaled) and their baselines.
struct CameraInputs {
  std::vector<RgbImage> cams;
  std::vector<lut::Baseline> baselines;
};

/// Checks the image and baseline counts, parses the baselines, reads and downscales every image
/// and checks that all have the base camera's size; each failure is an InputError naming it.
inline CameraInputs load_cameras(const std::vector<std::string>& images,
                                 const std::vector<std::string>& baselines, int downscale) {
  if (images.size() < 2 || images.size() > 6) {
    throw InputError("cameras = " + std::to_string(images.size()) +
                     " is out of range [2, 6] (give the base image first, then 1..5 others)");
  }
  if (baselines.size() != images.size() - 1) {
    throw InputError("--baseline: expected " + std::to_string(images.size() - 1) +
                     " (one per non-base image) but got " + std::to_string(baselines.size()));
  }
  CameraInputs in;
  for (std::size_t i = 0; i < baselines.size(); ++i) {
    in.baselines.push_back(parse_baseline(baselines[i], i));
  }
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string role = i == 0 ? "camera 0 (base)" : "camera " + std::to_string(i);
    in.cams.push_back(io::downscale(io::read_rgb(images[i], role), downscale));
    const RgbImage& c = in.cams.back();
    if (!c.same_size(in.cams[0])) {
      throw InputError("camera " + std::to_string(i) + " is " + std::to_string(c.width()) + "x" +
                       std::to_string(c.height()) + " but the base camera is " +
                       std::to_string(in.cams[0].width()) + "x" +
                       std::to_string(in.cams[0].height()));
    }
  }
  return in;
}

}  // namespace sm::cli
