// SPDX-License-Identifier: MIT
// Sub-command registry of the stereomachine CLI: each cmd_<name>.cpp registers itself with a
// static Registrar, so adding a command means adding one file (no edit of main.cpp).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/text.hpp"

namespace sm::cli {

/// Bad input: main prints "error: <what>", exits with kExitBadInput and nothing is written.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr int kExitBadInput = 2;

// ---- CLI value checks: every numeric option is a finite number in its documented range, every
// text option non-empty. A check's message starts with "= VALUE"; parse_error_message() turns
// CLI11's "NAME: = VALUE ..." into "NAME = VALUE ...".

/// "''" for an empty text, else the text itself (values in messages).
inline std::string shown(const std::string& text) { return text.empty() ? "''" : text; }

/// The number a whole text spells (strtod: "nan", "inf", "1e3" included), or nothing.
inline std::optional<double> parse_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

/// Why v is refused for a field of range [lo, hi] ("" when it is fine): not finite, or outside.
inline std::string range_problem(double v, double lo, double hi) {
  if (!std::isfinite(v))
    return "is not a finite number (range [" + text::num(lo) + ", " + text::num(hi) + "])";
  if (v < lo || v > hi) return "is out of range [" + text::num(lo) + ", " + text::num(hi) + "]";
  return "";
}

/// CLI11 check: a finite number in [lo, hi] (integers or reals; the option's type converts).
/// Refuses an empty text, NaN, +/-inf and values outside. The range shows in --help.
inline CLI::Validator in_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        if (text.empty())
          return "= '' is empty (expected a number in [" + text::num(lo) + ", " + text::num(hi) +
                 "])";
        const std::optional<double> v = parse_number(text);
        if (!v) return "";  // not a number at all: the conversion error names it
        const std::string why = range_problem(*v, lo, hi);
        return why.empty() ? "" : "= " + text + " " + why;
      },
      "[" + text::num(lo) + ", " + text::num(hi) + "]");
}

/// CLI11 check: a non-empty text (file names, prefixes, lists).
inline CLI::Validator non_empty() {
  return CLI::Validator(
      [](std::string& text) -> std::string { return text.empty() ? "= '' is empty" : ""; }, "");
}

/// value when opt was given on the command line, else nothing: "not given" is never spelled as a
/// value a user can type (CLI11's count(), not a sentinel).
template <typename T>
std::optional<T> given(const T& value, const CLI::Option* opt) {
  if (opt->count() == 0) return std::nullopt;
  return value;
}

/// A value read from a file or computed from options: throws InputError
/// "field = v is out of range [lo, hi]" (or "is not a finite number") unless v is in [lo, hi].
inline double check_range(const std::string& field, double v, double lo, double hi) {
  const std::string why = range_problem(v, lo, hi);
  if (!why.empty()) throw InputError(field + " = " + text::num(v) + " " + why);
  return v;
}

/// One `--baseline bx,by` value (the index-th, 0-based, for the message): bx and by finite in
/// [-16, 16], and a length of at least 1/16 (below it a disparity step moves that camera's pixel
/// by less than the table's 1/16 px: a zero baseline measures nothing).
inline lut::Baseline parse_baseline(const std::string& text, std::size_t index) {
  const std::string field = "--baseline #" + std::to_string(index + 1);
  const auto comma = text.find(',');
  const std::optional<double> bx = parse_number(text.substr(0, comma));
  const std::optional<double> by =
      comma == std::string::npos ? std::nullopt : parse_number(text.substr(comma + 1));
  if (!bx || !by) {
    throw InputError(field + " = '" + text + "' is not of the form bx,by (e.g. 1,0)");
  }
  const lut::Baseline b{*bx, *by};
  for (double v : {b.bx, b.by}) {
    const std::string why = range_problem(v, -16, 16);
    if (!why.empty()) throw InputError(field + " = " + text + ": " + text::num(v) + " " + why);
  }
  if (!(std::hypot(b.bx, b.by) >= 1.0 / 16)) {
    throw InputError(field + " = " + text +
                     " is shorter than 1/16 unit baseline (a camera at "
                     "the base camera's place measures nothing)");
  }
  return b;
}

/// The option of app or of one of its sub-commands (recursively) named name, or nullptr.
inline const CLI::Option* find_option(const CLI::App& app, const std::string& name) {
  for (const CLI::Option* opt : app.get_options()) {
    if (opt->get_name() == name || opt->get_name(true) == name) return opt;
  }
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (const CLI::Option* opt = find_option(*sub, name)) return opt;
  }
  return nullptr;
}

/// CLI11's parse errors in the project's form "<field> = <value> ..." where CLI11 knows both.
inline std::string parse_error_message(const CLI::App& app, const CLI::ParseError& e) {
  std::string msg = e.what();
  if (dynamic_cast<const CLI::ValidationError*>(&e)) {
    const auto at = msg.find(": = ");
    if (at != std::string::npos) msg.replace(at, 4, " = ");
    return msg;
  }
  const std::string conv = "Could not convert: ";
  if (dynamic_cast<const CLI::ConversionError*>(&e) && msg.rfind(conv, 0) == 0) {
    msg = msg.substr(conv.size());
    const auto eq = msg.find(" = ");
    if (eq == std::string::npos) return msg;
    const std::string name = msg.substr(0, eq), value = msg.substr(eq + 3);
    const CLI::Option* opt = find_option(app, name);
    const std::string type = opt ? opt->get_type_name() : "";
    std::string want = "a valid value";
    if (type.rfind("INT", 0) == 0) want = "an integer";
    if (type.rfind("UINT", 0) == 0) want = "a non-negative integer";
    if (type.rfind("FLOAT", 0) == 0) want = "a number";
    const auto colon = type.find(':');
    if (colon != std::string::npos) want += " in " + type.substr(colon + 1);
    return name + " = " + shown(value) + " is not " + want;
  }
  return msg;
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
