// SPDX-License-Identifier: MIT
// `detect --board FILE`: the frames' configurations as a per-frame schedule on the board's cycle
// models (docs/postprocessing.md "Simulated frame rate").
#include <string>
#include <vector>

#include "frame_rate_hook.hpp"
#include "sm/board/board.hpp"
#include "sm/board/config.hpp"

namespace {

using sm::board::Board;

Board load_matching(const std::string& file, const sm::cli::BoardMachine& m) {
  Board b = sm::board::load_board(file);
  auto same = [&](const char* field, int board, int machine, const char* what) {
    if (board != machine) {
      throw std::invalid_argument("--board '" + file + "': " + field + " = " +
                                  std::to_string(board) + " but detect runs " +
                                  std::to_string(machine) + " " + what);
    }
  };
  same("cameras.count", b.cameras, m.cameras, "cameras");
  same("cameras.width", b.width, m.width, "px wide images");
  same("cameras.height", b.height, m.height, "px high images");
  same("pipeline.disparities", b.params.disparities, m.disparities, "planes");
  same("pipeline.window", b.params.window, m.window, "as its window");
  if (!b.schedule.empty()) {
    throw std::invalid_argument("--board '" + file +
                                "': the board has a schedule; detect gives each frame's "
                                "configuration itself");
  }
  b.schedule.push_back(sm::FrameConfig::whole(b.width, b.height, b.params.disparities));
  sm::board::validate(b);  // one chain of cycle models, as a schedule needs
  b.schedule.clear();
  return b;
}

nlohmann::json run(const std::string& file, const sm::cli::BoardMachine& m,
                   const std::vector<sm::FrameConfig>& frames) {
  Board b = load_matching(file, m);
  b.schedule = frames;
  for (sm::FrameConfig& fc : b.schedule) fc.steps.clear();  // the board's input gives them
  b.frames = static_cast<int>(frames.size());
  sm::board::validate(b);
  sm::board::BoardSim sim(b, sm::board::builtin_frame_data(b));
  const sm::board::Report r = sim.run_direct();
  nlohmann::json per = nlohmann::json::array();
  for (const sm::board::FrameTime& t : r.per_frame) {
    per.push_back(t.fps ? nlohmann::json(*t.fps) : nlohmann::json(nullptr));
  }
  // the run's frames are no periodic schedule: the mean over frames 1 .. F-1
  nlohmann::json mean = nullptr;
  const std::size_t F = r.per_frame.size();
  if (F >= 2) {
    const double span = double(r.per_frame[F - 1].done_cycle - r.per_frame[0].done_cycle);
    mean = b.clock_mhz * 1e6 * double(F - 1) / span;
  }
  return {{"board", b.name},         {"board_file", file}, {"clock_mhz", b.clock_mhz},
          {"fps_per_frame", per},    {"mean_fps", mean},   {"limit", r.limit},
          {"bit_exact", r.bit_exact}};
}

const bool kInstalled = [] {
  sm::cli::frame_rate_hook().check = [](const std::string& f, const sm::cli::BoardMachine& m) {
    (void)load_matching(f, m);
  };
  sm::cli::frame_rate_hook().run = run;
  return true;
}();

}  // namespace
