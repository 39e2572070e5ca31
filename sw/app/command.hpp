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

}  // namespace sm::cli
