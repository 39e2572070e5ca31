// SPDX-License-Identifier: MIT
// The board: modules built from a Board configuration, joined by FIFO channels through the
// crossbar routes, run for a number of frames, and the report (frame rate, latency, per-module
// busy/stall/idle, FIFO high-water marks, link utilisation, bottleneck, bit-exactness).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sm/board/config.hpp"
#include "sm/board/frame_data.hpp"
#include "sm/board/models.hpp"
#include "sm/board/wave.hpp"
#include "sm/chan/chan.hpp"
#include "sm/sw/lut.hpp"

namespace sm::board {

struct ModuleReport {
  std::string name, kind, impl;
  Activity act;
  std::uint64_t frame_cycles = 0;  ///< its own work per frame (0: none)
  double bound_fps = 0;            ///< clock / frame_cycles
};
struct FifoReport {
  std::string name;
  unsigned capacity = 0, high_water = 0;
  std::uint64_t beats = 0, full_cycles = 0;
  int bits = 0;
  double link_utilisation = 0;  ///< beats x bits / (cycles x link width)
};

struct Report {
  std::string board, source, engine;
  int frames = 0, frames_dropped = 0;
  std::uint64_t cycles = 0;
  double cycles_per_frame = 0, fps = 0, mpds = 0;
  double latency_cycles = 0, latency_first_cycles = 0;
  double camera_fps = 0, matching_bound_fps = 0, ideal_fps = 0, ratio = 0;
  std::string ideal_limit;  ///< "camera" or "matching"
  std::string bottleneck, explanation;
  std::vector<ModuleReport> modules;
  std::vector<FifoReport> fifos;
  bool bit_exact = false;
  std::uint64_t mismatches = 0;
  int first_x = -1, first_y = -1;
  double wall_s = 0, cycles_per_s = 0;
  // configuration echo
  double clock_mhz = 0, pixel_clock_mhz = 0;
  int cameras = 0, width = 0, height = 0, disparities = 0, window = 0, chains = 0;

  nlohmann::json to_json() const;
  std::string to_table() const;
};

/// Build-time hook for units implemented by their Verilated RTL (sm/board/rtl_units.hpp).
using RtlFactory = std::function<std::unique_ptr<Unit>(const Board&, const Slot&, const FrameData&,
                                                       int rows, int y_offset)>;
void set_rtl_factory(RtlFactory f);
/// Installs the Verilated wrappers of this build (src/rtl_units.cpp) as the RTL factory; false
/// when the build has none (then impl: rtl is rejected). Call before building a BoardSim.
bool install_rtl_units();

/// \brief A board ready to run: modules, channels and the clock loop.
class BoardSim {
 public:
  BoardSim(const Board& board, const PipelineConfig& config, const std::vector<GreyImage>& grey);
  ~BoardSim();
  BoardSim(const BoardSim&) = delete;
  BoardSim& operator=(const BoardSim&) = delete;

  const Board& board() const { return board_; }
  chan::Kernel& kernel() { return kernel_; }
  const std::vector<std::unique_ptr<Unit>>& units() const { return units_; }
  const std::vector<std::unique_ptr<BeatBuffer>>& buffers() const { return buffers_; }
  const FrameData& data() const { return *data_; }
  const DspLinkModel& sink() const { return *sink_; }

  /// All frames received.
  bool finished() const;
  /// Called every few thousand cycles: throws std::runtime_error naming the stalled FIFO and
  /// module when no beat has moved for watchdog_cycles.
  void watchdog(std::uint64_t now);
  /// Bookkeeping after every clock edge, whatever the engine: the waveform sample (if tracing),
  /// the watchdog every 4096 cycles. Returns finished().
  bool after_edge() {
    const std::uint64_t now = kernel_.now();
    if (trace_ != nullptr) trace_->sample(now - 1);
    if ((now & 4095) == 0) watchdog(now);
    return finished();
  }
  /// Waveforms of every following cycle go to the FST file `path` (any engine samples them in
  /// after_edge); std::runtime_error if it cannot be created.
  void start_trace(const std::string& path) { trace_ = std::make_unique<WaveTrace>(path, *this); }
  /// Flushes and closes the waveform file (also done when the BoardSim is destroyed).
  void stop_trace() { trace_.reset(); }
  /// Runs on the plain clock loop (the fast engine); progress(cycle, frames_done) is called
  /// every 64 K cycles.
  Report run_direct(const std::function<void(std::uint64_t, int)>& progress = {});
  /// The report after a run (any engine).
  Report report(const std::string& engine, double wall_s) const;
  std::uint64_t watchdog_limit() const { return watchdog_limit_; }

 private:
  BeatBuffer* make_buffer(const std::string& name, unsigned depth);
  Board board_;
  std::unique_ptr<FrameData> data_;
  FrameGate gate_;
  std::vector<std::unique_ptr<Unit>> units_;
  std::vector<std::unique_ptr<BeatBuffer>> buffers_;
  std::vector<int> buffer_bits_;
  DigitizerModel* dig_ = nullptr;
  DspLinkModel* sink_ = nullptr;
  chan::Kernel kernel_;
  std::uint64_t watchdog_limit_ = 0;
  std::uint64_t last_moves_ = 0, last_move_cycle_ = 0;
  std::unique_ptr<WaveTrace> trace_;
};

/// Input images for a board: files (base first) or, when empty, the built-in scene rendered at
/// the board's size with the board's camera count (baselines 1, -1, 2, -2, 3 along x).
struct BoardInput {
  std::vector<RgbImage> cams;
  std::vector<lut::Baseline> baselines;  ///< per non-base camera
  std::string description;
};
BoardInput builtin_input(const Board& b);
/// The golden configuration for a board and input: rectified table along x.
PipelineConfig make_config(const Board& b, const BoardInput& in);

}  // namespace sm::board
