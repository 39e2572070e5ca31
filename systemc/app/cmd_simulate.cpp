// SPDX-License-Identifier: MIT
// stereomachine simulate --board FILE: runs the board cycle by cycle (SystemC engine, or the plain
// clock loop with --engine direct) on camera images or the built-in scene, and reports frame rate,
// latency, per-module busy/stall/idle, FIFO high-water marks, link utilisation, the bottleneck
// and whether the disparity equals the golden model bit for bit (docs/board.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "sim_common.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/post.hpp"

namespace {

namespace fs = std::filesystem;
using sm::cli::InputError;

struct SimOptions {
  std::string board;
  std::vector<std::string> images, baselines, sets;
  int frames = 0;
  std::string engine = "systemc-fused";
  unsigned quantum = sm::board::app::kDefaultQuantum;
  bool quantum_given = false;  ///< --quantum on the command line
  std::string trace;
  std::string out_dir = "out";
  std::string prefix = "sim";
  bool no_progress = false;
};

int cmd_simulate(const SimOptions& o) {
  sm::board::Board b = sm::board::app::load(o.board, sm::board::app::parse_sets(o.sets));
  if (o.frames != 0) {
    b.frames = o.frames;
    sm::board::validate(b);
  }
  sm::board::app::check_engine(o.engine, o.quantum, o.quantum_given);
  if (!o.trace.empty() && fs::path(o.trace).extension() != ".fst") {
    throw InputError("--trace = '" + o.trace + "' must end in .fst (the waveforms are FST)");
  }
  const sm::board::BoardInput in = sm::board::app::inputs(b, o.images, o.baselines);
  const sm::PipelineConfig config = sm::board::make_config(b, in);
  sm::board::install_rtl_units();
  sm::board::BoardSim sim(b, config, sm::digitize(in.cams));
  const bool progress = !o.no_progress && isatty(2);
  if (!o.trace.empty() && fs::path(o.trace).has_parent_path()) {
    fs::create_directories(fs::path(o.trace).parent_path());
  }
  sm::board::Report r;
  try {
    r = sm::board::app::run_engine(sim, o.engine, o.quantum, o.trace, progress);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "simulation failed: %s\n", e.what());
    sim.stop_trace();
    if (!o.trace.empty() && fs::exists(o.trace)) {
      std::fprintf(stderr, "waveforms up to the failure: %s\n", o.trace.c_str());
    }
    return 1;
  }
  // outputs
  const fs::path dir(o.out_dir);
  fs::create_directories(dir);
  const fs::path f_disp = dir / (o.prefix + "_disparity16.png");
  const fs::path f_col = dir / (o.prefix + "_disparity_color.png");
  const fs::path f_rep = dir / (o.prefix + "_report.json");
  sm::post::DisparityOptions dopt;
  dopt.min_disparity = b.min_disparity;
  const sm::Image<std::uint16_t> disp = sm::post::to_disparity16(sim.sink().last_frame(), dopt);
  sm::io::write_png(f_disp.string(), sm::io::to_mat(disp));
  sm::io::write_png(f_col.string(),
                    sm::io::colorize_disparity(disp, sm::limits::kSubpix *
                                                         (b.min_disparity + b.params.disparities - 1)));
  nlohmann::json j = r.to_json();
  j["tool"] = "stereomachine simulate";
  j["input"] = in.description;
  j["outputs"] = {{"disparity16", f_disp.string()}, {"color", f_col.string()},
                  {"report", f_rep.string()}};
  if (!o.trace.empty()) j["outputs"]["trace"] = o.trace;
  sm::io::write_text_atomic(f_rep.string(), j.dump(2) + "\n");
  std::printf("stereomachine simulate: %s\n%s", in.description.c_str(), r.to_table().c_str());
  if (!o.trace.empty()) {
    std::printf("  waveforms: %s (every cycle: FIFO levels, push/pop strobes, module states 0 "
                "idle / 1 busy / 2 stalled; docs/board.md)\n", o.trace.c_str());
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
      sub.add_option("--frames", o->frames, "frames to simulate (overrides board.frames)");
      sub.add_option("--set", o->sets, "override a field, e.g. --set cameras.width=128 (repeat)");
      CLI::Option* q = sm::board::app::add_engine_options(sub, o->engine, o->quantum);
      sub.add_option("--trace", o->trace, "write every cycle's waveforms to FILE.fst (any engine)");
      sub.add_option("-o,--out", o->out_dir, "output directory")->capture_default_str();
      sub.add_option("--prefix", o->prefix, "output file prefix")->capture_default_str();
      sub.add_flag("--no-progress", o->no_progress, "no progress bar on stderr");
      return [o, q] {
        o->quantum_given = q->count() > 0;
        return cmd_simulate(*o);
      };
    });

}  // namespace
