// SPDX-License-Identifier: MIT
// Board configuration (docs/board.md): board clock, cameras and their timing, the pipeline
// parameters, the module in each slot with its parameters, FIFO depths and the crossbar routes.
// Parsing and validation need only yaml-cpp (no SystemC); every error is a std::invalid_argument
// that names the field and its value.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sm/golden/frame_config.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm::board {

/// The stream kinds that travel between modules (docs/rtl.md payloads).
enum class Stream { Pixels, Codes, Gc, Sad, Ssad, MinFind };
const char* stream_name(Stream s);

/// The built-in module kinds; what each is, is in the table of kinds (sm/board/kinds.hpp), which
/// may hold more (add_kind).
enum class Kind : int { Digitizer, Front, Gc, Sad, Ssad, MinFind, Merge, DspLink };
/// The kind's name in a board file (the table of kinds).
const char* kind_name(Kind k);

/// \brief The memory a gc reads its table from (the board file's `memory:` list, docs/cost.md).
struct TableMemory {
  std::string kind = "on-chip";  ///< "on-chip" or "external"
  double size_mbytes = 0;        ///< capacity, MB (10^6 bytes)
  double mbytes_s = 0;           ///< bandwidth, MB/s: table reads above it slow the gc
  double nj_per_access = 0;      ///< energy of one 64-bit access, nJ
};

/// \brief One slot: a module and its parameters.
struct Slot {
  std::string name;
  Kind kind = Kind::Sad;
  std::string impl = "model";  ///< "model" (SystemC cycle model) or "rtl" (Verilated RTL)
  /// What the board file gives (std::nullopt: not given); validate() resolves the fields below.
  struct Given {
    std::optional<int> fifo_depth{};  ///< not given: the board's fifo_depth
    std::optional<int> lanes{};       ///< not given: a gc's 8, a later module its input's
    /// [first, end) sub-range and stripe; not given: a gc's all, a later module its input's
    std::optional<std::pair<int, int>> disparities{}, stripe{};
    std::optional<std::string> table{};  ///< gc: "full" or "compact"; not given: full
  } given{};
  // resolved by validate()
  int fifo_depth = 0;  ///< depth of each input FIFO of this slot
  // matching modules (gc, sad, ssad, min_find): resolved along the routes from the gc
  int lanes = 0;       ///< disparities per beat, 1..16
  int d0 = 0, d1 = 0;  ///< disparity sub-range [d0, d1)
  int y0 = 0, y1 = 0;  ///< image stripe (output rows) [y0, y1)
  /// gc: table-memory reads per cycle; 0: not given, as many as a beat needs (a board file gives
  /// 1..81)
  int table_ports = 0;
  /// gc: the compact table (docs/cost.md "The compact table"): node memories instead of the full
  /// tables, Extra = 5 more pipeline stages and 5 more output FIFO beats (rtl/gc/sm_gc.sv)
  bool compact = false;
  /// gc: its table memory (memory: list); none: on-chip block RAM without a bandwidth limit
  std::optional<TableMemory> memory{};
  // dsp_link
  std::optional<std::int64_t> stall_after{};  ///< stop reading after this many beats (none: never)
  /// host link bandwidth, MB/s; 0: not given, unlimited (a board file gives 0.001..10^6)
  double link_mbytes_s = 0;
};

/// \brief One crossbar route: an output port to one or more input ports (multicast).
struct Route {
  std::string from_slot, from_port;
  std::vector<std::pair<std::string, std::string>> to;  ///< (slot, port)
};

struct Board {
  std::string name;
  std::string source;        ///< file it was read from
  double clock_mhz = 100.0;  ///< board clock
  int frames = 3;            ///< frames to simulate
  /// Cycles without a beat moving before the watchdog fires; 0: automatic (4 camera frame
  /// periods, >= 1 M cycles), what a board file that does not give the field gets (it cannot
  /// give 0).
  std::uint64_t watchdog_cycles = 0;
  /// board.device: the FPGA of configs/cost/devices.json the cost report checks (not given: the
  /// smallest that holds the board, docs/cost.md)
  std::optional<std::string> device{};
  /// reference: the real machine a board stands for, set beside the cost estimate (docs/cost.md)
  struct Reference {
    std::string what;    ///< the machine and its source
    double power_w = 0;  ///< its power, W
    std::string note;    ///< what else the source says it costs (size, price)
  };
  std::optional<Reference> reference{};
  // cameras
  int cameras = 2;
  int width = 0, height = 0;
  double pixel_clock_mhz = 0;
  int h_blank = 0;                      ///< pixel clocks per line outside the active pixels
  int v_blank = 0;                      ///< lines per frame outside the active lines
  std::string camera_mode = "trigger";  ///< trigger: a frame starts when the board can take it
  // pipeline
  PipelineParams params;
  int min_disparity = 0;
  // interconnect
  int fifo_depth = 4;    ///< default depth of every input FIFO, beats
  int link_width = 512;  ///< crossbar link width, bits
  int link_latency = 0;  ///< crossbar cycles on top of the FIFO's own register
  std::vector<Slot> slots;
  std::vector<Route> routes;
  /// memory: entries as given (gc slot name, memory); validate() checks them and sets the slots'
  std::vector<std::pair<std::string, TableMemory>> memories;
  /// schedule: the gc's per-frame configurations (docs/board.md "Per-frame schedule"); frame f
  /// uses entry f mod size(); empty: every frame whole. Steps are left empty (the board's input
  /// gives them, from its baselines).
  std::vector<FrameConfig> schedule;

  const Slot& slot(const std::string& name) const;
  int slot_index(const std::string& name) const;  ///< -1 if absent
  /// The disparity range is split across several min-finders (a merge stage combines them).
  bool split() const;
  /// Camera frame period in pixel clocks.
  std::int64_t camera_frame_clocks() const {
    return std::int64_t{width + h_blank} * (height + v_blank);
  }
};

/// The first frame of the steady-state window of a run of `frames` frames (docs/board.md "The
/// report"): 0 without a schedule (first to last frame); with a schedule of n entries the last
/// k n frame intervals, k = (frames - 1) / n whole periods of it; -1 when there is none (fewer
/// than n + 1 frames, or fewer than 2).
int steady_first_frame(const Board& b, int frames);

/// The SSAD window's radius r = window / 2: the overlap rows a stripe reads above and below.
inline int window_radius(const Board& b) { return b.params.window / 2; }
/// Disparity groups per pixel of a matching slot: ceil((d1 - d0) / lanes).
int lane_groups(const Slot& s);
/// Disparity groups of `planes` planes at `lanes` per beat: ceil(planes / lanes).
inline int lane_groups(int planes, int lanes) { return (planes + lanes - 1) / lanes; }
/// The rows [first, end) a matching module of slot s sees: its stripe with the SSAD window
/// overlap window_radius above and below, clipped to the image.
std::pair<int, int> matching_span(const Board& b, const Slot& s);
/// The number of those rows.
int matching_rows(const Board& b, const Slot& s);

/// Input and output ports of a module kind, with their streams (the table of kinds).
std::vector<std::pair<std::string, Stream>> input_ports(Kind k);
std::vector<std::pair<std::string, Stream>> output_ports(Kind k);

/// Bits of one beat of a stream on a board (docs/rtl.md layouts; min-finder beats of a split
/// board carry the 4 extra sub-range values, docs/board.md "Merge").
int beat_bits(Stream s, int cameras, int lanes, bool split);

/// Parses and validates; throws std::invalid_argument naming field and value.
Board parse_board(const std::string& yaml_text, const std::string& source = "<string>");
Board load_board(const std::string& path);
/// Checks everything and resolves each slot's fields from its `given` ones (called by
/// parse_board; call again after editing a Board in code).
void validate(Board& b);

/// Applies "key=value" overrides (dotted paths like cameras.width, slots.gc0.lanes,
/// board.clock_mhz) to the YAML text before parsing: the sweep's way to vary one parameter. An
/// empty value, a value that is not YAML or a path through a field that is not a map is refused.
std::string apply_overrides(const std::string& yaml_text,
                            const std::vector<std::pair<std::string, std::string>>& kv);

}  // namespace sm::board
