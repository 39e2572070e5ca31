// SPDX-License-Identifier: MIT
// The output of the package generators (gen_sm_limits_pkg, gen_sm_pkg): the file named by the
// first argument, or stdout without one (what the up-to-date CTests compare).
#pragma once

#include <fstream>
#include <iostream>
#include <string>

/// Writes text to argv[1] (or stdout); the program's exit code.
inline int write_generated(int argc, char** argv, const std::string& text) {
  if (argc > 1) {
    std::ofstream f(argv[1]);
    f << text;
    return f ? 0 : 1;
  }
  std::cout << text;
  return 0;
}
