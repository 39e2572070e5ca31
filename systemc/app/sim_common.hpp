// SPDX-License-Identifier: MIT
// Shared by `simulate` and `sweep`: board loading with --set overrides, inputs, one run.
#pragma once

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "command.hpp"
#include "sm/board/board.hpp"
#include "sm/board/sc_engine.hpp"
#include "sm/sw/io.hpp"

namespace sm::board::app {

/// Default --quantum of the fused engine (cycles per SystemC activation; docs/board.md).
constexpr unsigned kDefaultQuantum = 256;

/// --engine and --quantum, shared by simulate and sweep; returns the --quantum option (its
/// count() says whether it was given).
inline CLI::Option* add_engine_options(CLI::App& sub, std::string& engine, unsigned& quantum) {
  sub.add_option("--engine", engine,
                 "systemc-fused (one SC_METHOD ticks every module, --quantum cycles per "
                 "activation), systemc (one SC_METHOD per module, a SystemC edge per cycle: the "
                 "reference) or direct (plain C++ loop); all give the same cycles")
      ->capture_default_str();
  return sub
      .add_option("--quantum", quantum,
                  "systemc-fused: cycles per SystemC activation, 1.." +
                      std::to_string(kMaxQuantum) +
                      " (temporal decoupling; every cycle is still "
                      "evaluated)")
      ->capture_default_str()
      ->check(cli::in_range(1, kMaxQuantum));
}

/// Runs `sim` on `engine` (checked by check_engine): waveforms to `trace` if not empty, a
/// progress line on stderr if `progress`.
inline Report run_engine(BoardSim& sim, const std::string& engine, unsigned quantum,
                         const std::string& trace = {}, bool progress = false) {
  if (engine != "direct") {
    ScOptions so;
    so.fused = engine == "systemc-fused";
    so.quantum = so.fused ? quantum : 1;
    so.trace = trace;
    so.progress = progress;
    return run_systemc(sim, so);
  }
  if (!trace.empty()) sim.start_trace(trace);
  const Report r = sim.run_direct([&](std::uint64_t now, int done) {
    if (progress) {
      std::fprintf(stderr, "\r  frame %d/%d, %.1f M cycles", done, sim.board().frames,
                   double(now) / 1e6);
    }
  });
  sim.stop_trace();
  if (progress) std::fprintf(stderr, "\n");
  return r;
}

/// --mode, shared by simulate and sweep.
inline void add_mode_option(CLI::App& sub, std::string& mode) {
  sub.add_option("--mode", mode,
                 "simulate (cycle by cycle) or analytic (the closed-form frame recurrence of "
                 "docs/board.md \"Analytic mode\": cycles per frame, frame rate and limit without "
                 "simulating; a sweep also simulates a random 5 % of its points)")
      ->capture_default_str();
}

/// The --mode name.
inline void check_mode(const std::string& mode) {
  if (mode != "simulate" && mode != "analytic") {
    throw cli::InputError("--mode = '" + mode + "' is not 'simulate' or 'analytic'");
  }
}

/// The --engine name and whether --quantum applies (its range is the option's own check).
inline void check_engine(const std::string& engine, unsigned quantum, bool quantum_given) {
  if (engine != "systemc" && engine != "systemc-fused" && engine != "direct") {
    throw cli::InputError("--engine = '" + engine +
                          "' is not 'systemc-fused', 'systemc' or 'direct'");
  }
  if (engine != "systemc-fused" && quantum_given) {
    throw cli::InputError("--quantum = " + std::to_string(quantum) +
                          " applies to --engine "
                          "systemc-fused only (engine is '" +
                          engine + "')");
  }
}

inline std::vector<std::pair<std::string, std::string>> parse_sets(
    const std::vector<std::string>& sets) {
  std::vector<std::pair<std::string, std::string>> kv;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw cli::InputError("--set '" + s + "' is not of the form key=value");
    }
    kv.push_back({s.substr(0, eq), s.substr(eq + 1)});
  }
  return kv;
}

inline std::string read_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw cli::InputError("--board = '" + path + "' cannot be read");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// The board file with --set overrides and --frames (if given), validated.
inline Board load(const std::string& path,
                  const std::vector<std::pair<std::string, std::string>>& kv,
                  std::optional<int> frames = {}) {
  std::string text = read_text(path);
  if (!kv.empty()) text = apply_overrides(text, kv);
  Board b = parse_board(text, path);
  if (frames) {
    b.frames = *frames;
    validate(b);
  }
  return b;
}

/// Bytes in GiB (or MiB below 1 GiB) for messages.
inline std::string gib(std::uint64_t bytes) {
  char buf[64];
  if (bytes >= (std::uint64_t{1} << 30)) {
    std::snprintf(buf, sizeof buf, "%.2f GiB", double(bytes) / double(std::uint64_t{1} << 30));
  } else {
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / double(1 << 20));
  }
  return buf;
}

/// Refuses a board whose run would not fit in the memory this process may allocate.
inline void check_memory(const Board& b) {
  const std::uint64_t need = memory_estimate(b), have = memory_available();
  if (need > have) {
    throw cli::InputError("board memory = " + gib(need) + " needed (" + std::to_string(b.width) +
                          "x" + std::to_string(b.height) + ", " + std::to_string(b.cameras) +
                          " cameras, " + std::to_string(b.params.disparities) +
                          " disparities: images, golden frame, sub-range results; docs/board.md "
                          "\"Memory\") but only " +
                          gib(have) + " is available");
  }
}

inline BoardInput inputs(const Board& b, const std::vector<std::string>& images,
                         const std::vector<std::string>& baselines) {
  if (images.empty()) {
    if (!baselines.empty()) throw cli::InputError("--baseline given without images");
    return builtin_input(b);
  }
  if (static_cast<int>(images.size()) != b.cameras) {
    throw cli::InputError("images: " + std::to_string(images.size()) +
                          " given but the board has cameras.count = " + std::to_string(b.cameras));
  }
  if (baselines.size() + 1 != images.size()) {
    throw cli::InputError("--baseline: expected " + std::to_string(images.size() - 1) +
                          " (one per non-base image) but got " + std::to_string(baselines.size()));
  }
  BoardInput in;
  for (std::size_t i = 0; i < images.size(); ++i) {
    in.cams.push_back(
        io::read_rgb(images[i], i == 0 ? "camera 0 (base)" : "camera " + std::to_string(i)));
    if (i > 0) in.baselines.push_back(sm::cli::parse_baseline(baselines[i - 1], i - 1));
  }
  in.description = images[0] + " + " + std::to_string(images.size() - 1) + " more";
  return in;
}

}  // namespace sm::board::app
