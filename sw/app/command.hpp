// SPDX-License-Identifier: MIT
// Sub-command registry of the stereomachine CLI: each cmd_<name>.cpp registers itself with a
// static Registrar, so adding a command means adding one file (no edit of main.cpp).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace sm::cli {

/// Bad input: main prints "error: <what>", exits with kExitBadInput and nothing is written.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr int kExitBadInput = 2;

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
