// SPDX-License-Identifier: MIT
// stereomachine simulate --board FILE: runs the board cycle by cycle (SystemC engine, or the plain
// clock loop with --engine direct) on camera images or the built-in scene, and reports frame rate,
// latency, per-module busy/stall/idle, FIFO high-water marks, link utilisation, the bottleneck
// and whether the disparity equals the golden model bit for bit (docs/board.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

#include "sim_common.hpp"
#include "sm/board/analytic.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/output.hpp"
#include "sm/sw/post.hpp"

namespace {

namespace fs = std::filesystem;
using sm::cli::InputError;

struct SimOptions {
  std::string board;
  std::vector<std::string> images, baselines, sets;
  std::optional<int> frames;  ///< --frames (not given: board.frames)
  std::string engine = "systemc-fused";
  unsigned quantum = sm::board::app::kDefaultQuantum;
  bool quantum_given = false;  ///< --quantum on the command line
  std::string trace;
  std::string out_dir = "out";
  std::string prefix = "sim";
  bool no_progress = false;
  std::string mode = "simulate";  ///< simulate or analytic (docs/board.md "Analytic mode")
};

/// Refuses a --trace path that cannot be created, before the run: it must end in .fst and its
/// directory must exist or be creatable (its nearest existing ancestor a writable directory).
void check_trace(const std::string& trace) {
  if (trace.empty()) return;
  const fs::path p(trace);
  if (p.extension() != ".fst" || p.filename() == ".fst") {
    throw InputError("--trace = '" + trace + "' must end in .fst (the waveforms are FST)");
  }
  if (fs::is_directory(p)) throw InputError("--trace = '" + trace + "' is a directory");
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  while (!fs::exists(dir) && dir.has_parent_path() && dir.parent_path() != dir) {
    dir = dir.parent_path();
  }
  if (!fs::exists(dir)) dir = ".";
  if (!fs::is_directory(dir) || access(dir.c_str(), W_OK) != 0) {
    throw InputError("--trace = '" + trace + "' cannot be created: '" + dir.string() +
                     "' is not a writable directory");
  }
}

/// Running out of memory anyway (after the estimate passed): a clear error naming the size.
[[noreturn]] void out_of_memory(const sm::board::Board& b) {
  throw InputError("board memory = " + sm::board::app::gib(sm::board::memory_estimate(b)) +
                   " (estimated) could not be allocated: out of memory");
}

/// Builds the board and its golden data.
std::unique_ptr<sm::board::BoardSim> build(const sm::board::Board& b,
                                           const sm::board::BoardInput& in) {
  try {
    sm::board::install_rtl_units();
    return std::make_unique<sm::board::BoardSim>(b, sm::board::make_frame_data(b, in));
  } catch (const std::bad_alloc&) {
    out_of_memory(b);
  }
}

/// simulate --mode analytic: the frame recurrence's figures, printed and in PREFIX_analytic.json.
int analytic(const SimOptions& o, const sm::board::Board& b) {
  if (!o.images.empty() || !o.trace.empty()) {
    throw InputError(std::string(o.images.empty() ? "--trace" : "images") +
                     " given with --mode analytic, which runs no simulation");
  }
  if (b.frames < 2) {
    throw InputError("board.frames = " + std::to_string(b.frames) +
                     ": --mode analytic gives a frame rate, which needs at least 2 frames");
  }
  const fs::path f = fs::path(o.out_dir) / (o.prefix + "_analytic.json");
  sm::io::OutputTransaction::check_target(f);
  const sm::board::Analytic a = sm::board::analytic_frame(b);
  nlohmann::json terms = nlohmann::json::array();
  std::printf("stereomachine simulate --mode analytic: board '%s' (%s)\n", b.name.c_str(),
              b.source.c_str());
  for (const auto& t : a.terms) {
    terms.push_back({{"name", t.name}, {"cycles", t.cycles}, {"formula", t.formula}});
    std::printf("  %-12s %12llu cycles/frame  %s%s\n", t.name.c_str(),
                static_cast<unsigned long long>(t.cycles), t.formula.c_str(),
                t.name == a.limit ? "  <- limit" : "");
  }
  std::printf(
      "  cycles/frame %.2f over %d frames (limit: %s)   frame rate %.2f frames/s   %.1f "
      "Mpds/s\n",
      a.cycles_per_frame, b.frames, a.limit.c_str(), a.fps, a.mpds);
  for (const auto& n : a.not_modelled) std::printf("  not modelled (an estimate): %s\n", n.c_str());
  const nlohmann::json j{{"tool", "stereomachine simulate"},
                         {"mode", "analytic"},
                         {"board", b.name},
                         {"frames", b.frames},
                         {"cycles_per_frame", a.cycles_per_frame},
                         {"fps", a.fps},
                         {"mpds_per_s", a.mpds},
                         {"limit", a.limit},
                         {"largest_term", a.largest_term},
                         {"terms", terms},
                         {"not_modelled", a.not_modelled}};
  sm::io::OutputTransaction out;
  out.add(f.string(), j.dump(2) + "\n");
  out.commit();
  std::printf("  wrote %s\n", f.c_str());
  return 0;
}

int cmd_simulate(const SimOptions& o) {
  sm::board::app::check_mode(o.mode);
  const sm::board::Board b =
      sm::board::app::load(o.board, sm::board::app::parse_sets(o.sets), o.frames);
  if (o.mode == "analytic") return analytic(o, b);
  sm::board::app::check_engine(o.engine, o.quantum, o.quantum_given);
  check_trace(o.trace);
  const fs::path dir(o.out_dir);
  const fs::path f_disp = dir / (o.prefix + "_disparity16.png");
  const fs::path f_col = dir / (o.prefix + "_disparity_color.png");
  const fs::path f_rep = dir / (o.prefix + "_report.json");
  for (const fs::path& f : {f_disp, f_col, f_rep}) sm::io::OutputTransaction::check_target(f);
  sm::board::app::check_memory(b);
  const sm::board::BoardInput in = sm::board::app::inputs(b, o.images, o.baselines);
  const std::unique_ptr<sm::board::BoardSim> sim = build(b, in);
  const bool progress = !o.no_progress && isatty(2);
  // every output (the waveforms first) under a temporary name, renamed together at the end
  sm::io::OutputTransaction out;
  const std::string trace_tmp = o.trace.empty() ? "" : out.reserve(o.trace);
  sm::board::Report r;
  try {
    r = sm::board::app::run_engine(*sim, o.engine, o.quantum, trace_tmp, progress);
  } catch (const std::bad_alloc&) {
    sim->stop_trace();
    out_of_memory(b);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "simulation failed: %s\n", e.what());
    sim->stop_trace();
    if (!trace_tmp.empty() && fs::exists(trace_tmp)) {
      const std::string kept = o.trace + ".part";  // not the final name, not ending in .fst
      fs::rename(trace_tmp, kept);
      std::fprintf(stderr, "waveforms up to the failure (FST, not renamed to --trace): %s\n",
                   kept.c_str());
    }
    return 1;
  }
  sm::post::DisparityOptions dopt;
  dopt.min_disparity = b.min_disparity;
  const sm::Image<std::uint16_t> disp = sm::post::to_disparity16(sim->sink().last_frame(), dopt);
  out.add_png(f_disp.string(), sm::io::to_mat(disp));
  out.add_png(f_col.string(),
              sm::io::colorize_disparity(
                  disp, sm::limits::kSubpix * (b.min_disparity + b.params.disparities - 1)));
  nlohmann::json j = r.to_json();
  j["tool"] = "stereomachine simulate";
  j["input"] = in.description;
  j["outputs"] = {
      {"disparity16", f_disp.string()}, {"color", f_col.string()}, {"report", f_rep.string()}};
  if (!o.trace.empty()) j["outputs"]["trace"] = o.trace;
  out.add(f_rep.string(), j.dump(2) + "\n");
  out.commit();
  std::printf("stereomachine simulate: %s\n%s", in.description.c_str(), r.to_table().c_str());
  if (!o.trace.empty()) {
    std::printf(
        "  waveforms: %s (every cycle: FIFO levels, push/pop strobes, module states 0 "
        "idle / 1 busy / 2 stalled; docs/board.md)\n",
        o.trace.c_str());
  }
  std::printf("  wrote %s, %s, %s\n", f_disp.c_str(), f_col.c_str(), f_rep.c_str());
  return r.bit_exact ? 0 : 1;
}

const sm::cli::Registrar kSimulate(
    "simulate",
    "Simulate a board configuration (YAML, docs/board.md) cycle by cycle on camera images (base "
    "first) or the built-in scene: frame rate, latency, per-module activity, FIFO high-water "
    "marks, link use, bottleneck, and a bit-exact check against the golden model",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<SimOptions>();
      sub.add_option("--board", o->board, "board configuration file (configs/*.yaml)")->required();
      sub.add_option("images", o->images, "camera images, base first (default: built-in scene)");
      sub.add_option("-b,--baseline", o->baselines, "baseline bx,by of each non-base image");
      sub.add_option("--frames", o->frames,
                     "frames to simulate, 1..1000 (overrides board.frames; a frame rate needs 2)")
          ->check(sm::cli::in_range(1, 1000));
      sub.add_option("--set", o->sets, "override a field, e.g. --set cameras.width=128 (repeat)");
      CLI::Option* q = sm::board::app::add_engine_options(sub, o->engine, o->quantum);
      sub.add_option("--trace", o->trace, "write every cycle's waveforms to FILE.fst (any engine)");
      sub.add_option("-o,--out", o->out_dir, "output directory")
          ->capture_default_str()
          ->check(sm::cli::non_empty());
      sub.add_option("--prefix", o->prefix, "output file prefix")
          ->capture_default_str()
          ->check(sm::cli::non_empty());
      sub.add_flag("--no-progress", o->no_progress, "no progress bar on stderr");
      sm::board::app::add_mode_option(sub, o->mode);
      return [o, q] {
        o->quantum_given = q->count() > 0;
        return cmd_simulate(*o);
      };
    });

}  // namespace
