// SPDX-License-Identifier: MIT
// The board: modules built from a Board configuration, joined by FIFO channels through the
// crossbar routes, run for a number of frames, and the report (frame rate, latency, per-module
// busy/stall/idle, FIFO high-water marks, link utilisation, bottleneck, bit-exactness).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sm/board/config.hpp"
#include "sm/board/cost.hpp"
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
  /// Beats the FIFO holds when full: its depth (fifo_depth, or the line buffer of a striped
  /// merge's input) plus the crossbar's link registers (docs/board.md "FIFO depth").
  unsigned depth = 0, high_water = 0;
  std::string depth_from;  ///< how depth came about, e.g. "fifo_depth 4 + 1 link register"
  std::uint64_t beats = 0, full_cycles = 0;
  int bits = 0;
  double link_utilisation = 0;  ///< beats x bits / (cycles x link width)
};

/// One limit of the board's frame rate in frames/s (docs/board.md "Bounds").
struct Bound {
  std::string name;  ///< camera, front, matching, table, merge or link (or a chain's slot)
  double fps = 0;
  std::string formula;  ///< the formula with the board's numbers
};

/// Every limit of a board's steady-state frame rate that the models have.
struct Bounds {
  std::vector<Bound> limits;  ///< camera, front, matching, then table, merge, link if they apply
  std::vector<Bound> chains;  ///< matching per chain (named by its min-finder slot)
  double peak_fps = 0;        ///< lanes x clock / (W x rows x D) per chain, lowest: no overheads
  /// The lowest limit.
  const Bound& lowest() const;
};
Bounds board_bounds(const Board& b);

/// One frame as the host received it (docs/board.md "Per-frame schedule").
struct FrameTime {
  int frame = 0;  ///< 0-based, in completion order
  int entry = 0;  ///< its schedule entry (frame mod schedule length; 0 without a schedule)
  int width = 0, height = 0, planes = 0;  ///< what the gc matched
  std::uint64_t done_cycle = 0;           ///< cycle its last result reached the host
  /// Cycles since the previous frame's last result and the rate they make; none for frame 0
  /// (its time is the latency).
  std::optional<double> cycles, fps;
};

struct Report {
  std::string board, source, engine;
  int frames = 0, frames_dropped = 0;
  std::uint64_t cycles = 0;
  /// Steady state: from the first to the last frame's end over frames - 1 (with a schedule: over
  /// its last whole periods, steady_first_frame); none with one frame (the time of a single
  /// frame is its latency, not a rate).
  std::optional<double> cycles_per_frame, fps, mpds, ratio;
  double latency_cycles = 0, latency_first_cycles = 0;
  std::vector<FrameTime> per_frame;
  bool scheduled = false;  ///< the board ran a per-frame schedule
  /// The steady-state window starts at this frame (steady_first_frame); why there is no rate.
  int steady_from = 0;
  std::string steady_note;
  Bounds bounds;
  std::string limit;     ///< name of the lowest bound
  double bound_fps = 0;  ///< the lowest bound; ratio = fps / bound_fps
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
  CostReport cost;  ///< what the board costs (docs/cost.md)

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
  /// On golden data that other boards with the same input may share (make_frame_data,
  /// builtin_frame_data); the board's sub-ranges are prepared in it.
  BoardSim(const Board& board, std::shared_ptr<FrameData> data);
  /// On its own golden data; config.table is the materialised table (the reference form).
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
  /// The per-frame schedule the units follow (empty without one).
  const FramePlan& plan() const { return plan_; }

  /// All frames received.
  bool finished() const;
  /// Called after every edge: throws std::runtime_error naming the stalled FIFO and module on
  /// the cycle when no beat has moved for exactly watchdog_cycles (cycles last_move + 1 ..
  /// last_move + watchdog_cycles, where last_move is the cycle count after the last edge that
  /// moved a beat into a FIFO or took a camera pixel).
  void watchdog(std::uint64_t now) {
    const std::uint64_t moves = moves_ + dig_->activity().busy;
    if (moves != last_moves_) {
      last_moves_ = moves;
      last_move_cycle_ = now;
    } else if (now - last_move_cycle_ >= watchdog_limit_) {
      stalled(now);
    }
  }
  /// Bookkeeping after every clock edge, whatever the engine: the waveform sample (if tracing),
  /// the watchdog. Returns finished().
  bool after_edge() {
    const std::uint64_t now = kernel_.now();
    if (trace_ != nullptr) trace_->sample(now - 1);
    watchdog(now);
    return finished();
  }
  /// Waveforms of every following cycle go to the FST file `path` (any engine samples them in
  /// after_edge); std::runtime_error if it cannot be created.
  void start_trace(const std::string& path) { trace_ = std::make_unique<WaveTrace>(path, *this); }
  /// Flushes and closes the waveform file (also done when the BoardSim is destroyed).
  void stop_trace() { trace_.reset(); }
  /// One clock cycle of the plain loop: every unit ticked (by model class, TickLists), every
  /// channel committed by a direct call. The same modules and channels as kernel().step().
  void step() {
    const std::uint64_t t = kernel_.now();
    ticks_.tick(t);
    for (BeatBuffer* b : fifos_) b->BeatBuffer::commit(t);
    gate_.commit(t);
    kernel_.advance();
  }
  /// Runs on the plain clock loop (the fast engine); progress(cycle, frames_done) is called
  /// every 64 K cycles.
  Report run_direct(const std::function<void(std::uint64_t, int)>& progress = {});
  /// The report after a run (any engine).
  Report report(const std::string& engine, double wall_s) const;
  std::uint64_t watchdog_limit() const { return watchdog_limit_; }

 private:
  /// A FIFO of `depth` beats plus the crossbar's link registers; `from` says where depth came from.
  BeatBuffer* make_buffer(const std::string& name, unsigned depth, std::string from);
  /// Builds slot s's unit (its kind's factory, or the RTL factory for impl: rtl) into units_.
  Unit* build_unit(const Slot& s);
  /// The explanation of the bottleneck `top` (busy the most) after `cycles`.
  std::string explain(const Unit& top, std::uint64_t cycles) const;
  /// The schedule's golden data, one per distinct configuration, and the plan the units read.
  void build_plan();
  Board board_;
  std::shared_ptr<FrameData> data_;
  std::vector<std::shared_ptr<FrameData>> frame_data_;
  FramePlan plan_;
  FrameGate gate_;
  std::vector<std::unique_ptr<Unit>> units_;
  std::vector<std::unique_ptr<BeatBuffer>> buffers_;
  ModelTicks ticks_;                ///< units_ by model class, for step()
  std::vector<BeatBuffer*> fifos_;  ///< buffers_, for step()
  std::vector<int> buffer_bits_;
  std::vector<std::string> buffer_from_;
  DigitizerModel* dig_ = nullptr;
  DspLinkModel* sink_ = nullptr;
  chan::Kernel kernel_;
  std::uint64_t watchdog_limit_ = 0;
  std::uint64_t last_moves_ = 0, last_move_cycle_ = 0;
  std::uint64_t moves_ = 0;  ///< beats pushed into any FIFO (Buffer::count_pushes_in)
  /// Throws the watchdog's error: the root of the stall at cycle `now`.
  [[noreturn]] void stalled(std::uint64_t now) const;
  std::unique_ptr<WaveTrace> trace_;
};

/// Bytes a run of the board allocates, estimated from its sizes before anything is allocated
/// (docs/board.md "Memory"): the rectified table, the golden planes and sub-range results, the
/// images and the frames the host link assembles.
std::uint64_t memory_estimate(const Board& b);
/// Bytes this process may still allocate: MemAvailable of /proc/meminfo (else the free pages of
/// sysconf), and no more than the address-space limit (ulimit -v) minus what is mapped already.
std::uint64_t memory_available();

/// Input images for a board: files (base first) or, when empty, the built-in scene rendered at
/// the board's size with the board's camera count (baselines 1, -1, 2, -2, 3 along x).
struct BoardInput {
  std::vector<RgbImage> cams;
  std::vector<lut::Baseline> baselines;  ///< per non-base camera
  std::string description;
};
BoardInput builtin_input(const Board& b);
/// The golden configuration for a board and input (params, kernel, compressor; checks the images
/// against the board). Its table is left empty: make_table_source() gives it.
PipelineConfig make_config(const Board& b, const BoardInput& in);
/// The board's geometry table, the rectified rig of in.baselines along x (min_disparity first),
/// as entries computed from the baselines (never materialised; docs/pipeline.md "Bounded tables").
std::shared_ptr<const ShiftSource> make_table_source(const Board& b, const BoardInput& in);
/// The golden data of the board on `in` (digitized, front end, golden frame).
std::shared_ptr<FrameData> make_frame_data(const Board& b, const BoardInput& in);
/// make_frame_data() on the built-in scene, shared: boards whose input and pipeline are the same
/// (size, cameras, first disparity, disparities, window, LoG, compressor) get the same FrameData
/// (the last 2 kept). Thread-safe.
std::shared_ptr<FrameData> builtin_frame_data(const Board& b);
/// What builtin_frame_data() keys its data by: exactly the fields the input and golden data
/// depend on.
std::string frame_data_key(const Board& b);
/// builtin_frame_data() with the sub-ranges of the board's min-finders prepared: what a
/// BoardSim of `b` needs, computed before a sweep forks the point's process (the child then
/// finds it all in its copy of the memory).
std::shared_ptr<FrameData> prepared_frame_data(const Board& b);

}  // namespace sm::board
