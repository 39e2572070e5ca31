// SPDX-License-Identifier: MIT
// What a board costs (docs/cost.md): FPGA resources from the resource library that scripts/synth
// and scripts/synth-fit made from the RTL (configs/cost/resources.json), on-chip memory bits and
// table bytes from the parameters, block RAMs from the 36 Kbit block geometry, the smallest
// device of configs/cost/devices.json that holds the board, and an energy estimate per frame from
// the run's activity counts (configs/cost/energy.json). Every figure is an estimate; docs/cost.md
// says how each is made.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sm/board/config.hpp"
#include "sm/golden/compact.hpp"

namespace sm::board {

struct Report;

/// configs/cost/resources.json, devices.json and energy.json, built into the program by CMake
/// (systemc/src/cost_data.cpp.in).
extern const char* const kCostResourcesJson;
extern const char* const kCostDevicesJson;
extern const char* const kCostEnergyJson;

/// LUT, FF, 36 Kbit block RAMs (halves as 0.5) and DSP48 slices.
struct Resources {
  double lut = 0, ff = 0, bram36 = 0, dsp = 0;
  Resources& operator+=(const Resources& o);
};

/// The resource library: one fitted model per RTL unit (a sum of coefficients times products of
/// the unit's parameters, docs/cost.md), built into the program from configs/cost/resources.json.
class ResourceLibrary {
 public:
  /// The library built into the program.
  static const ResourceLibrary& builtin();
  explicit ResourceLibrary(const nlohmann::json& j);
  /// Logic LUT, FF and DSP of `model` (sm_gc, sm_gc_compact, sm_sad, ...) at `params`
  /// (bram36 stays 0: memories are the analytic part); std::out_of_range for an unknown model.
  Resources logic(const std::string& model, const std::map<std::string, double>& params) const;
  const nlohmann::json& json() const { return j_; }

 private:
  nlohmann::json j_;
};

/// The variables a model's features multiply: the parameters and C1 = NumCams - 1,
/// S = 1 + Lanes C1, M1 = 1 if Lanes > 1 else 0, LogDepth = log2 Depth, LogD = log2 MaxDisp,
/// LogW = log2 MaxWidth, LogWH = log2 (MaxWidth MaxHeight), LogWG = log2 (MaxWidth
/// ceil(MaxDisp / Lanes)) (the SSAD's column-sum memory depth).
std::map<std::string, double> model_variables(const std::map<std::string, double>& params);

/// The hash of the RTL sources the way scripts/synth-fit records it (FNV-1a 64 over every
/// rtl/**/*.sv and *.svh under `root`, sorted by path: path, NUL, bytes, NUL), as 16 hex digits.
std::string rtl_hash(const std::string& root, int* files = nullptr);

/// 36 Kbit blocks for a memory of `depth` words of `width` bits: the cheapest of the block's
/// aspect ratios (32K x 1, 16K x 2, 8K x 4, 4K x 9, 2K x 18, 1K x 36, 512 x 72), a 18 Kbit half
/// counting 0.5 when the memory fits one. Capacity only: read ports beyond the block's two are
/// not replicated here (docs/cost.md).
double bram36_blocks(std::uint64_t depth, std::uint64_t width);

struct Device {
  std::string name, family;
  double lut = 0, ff = 0, bram36 = 0, dsp = 0, static_w = 0;
  bool holds(const Resources& r) const {
    return r.lut <= lut && r.ff <= ff && r.bram36 <= bram36 && r.dsp <= dsp;
  }
};
/// The devices built into the program (configs/cost/devices.json), smallest first.
const std::vector<Device>& devices();
/// The device called `name`; std::invalid_argument `field = 'name': ...` listing the known ones.
const Device& device_named(const std::string& field, const std::string& name);
/// The smallest device (in the file's order) that holds `r`; none if no device does.
std::optional<Device> smallest_device(const Resources& r);

/// The geometry of gc slot s's compact table (docs/cost.md "The compact table"): nodes 64 px
/// apart (grid shift 6) and one segment over the slot's disparities, the smallest compact table,
/// exact for a rectified rig (nodes zero: what the size depends on).
compact::CompactTable compact_geometry(const Board& b, const Slot& s);

/// Bytes of gc slot s's table: (1 + (N - 1) D) W H 4 (full), or the compact table's.
std::uint64_t gc_table_bytes(const Board& b, const Slot& s);
/// Table bytes gc slot s reads per output beat: S 4-byte entries (full), or 4 nodes per camera of
/// 8 (base) and 16 bytes (compact).
double gc_beat_table_bytes(const Board& b, const Slot& s);

/// One slot's cost.
struct SlotCost {
  std::string name, kind, model;  ///< model: the library unit ("-" when the kind has no RTL)
  Resources res;
  std::uint64_t onchip_bits = 0;  ///< frame stores, line buffers, FIFOs, tables held on chip
  std::uint64_t table_bytes = 0;  ///< gc: the geometry table it reads
  double bandwidth_bytes_s = 0;   ///< gc: table bytes read per second at the simulated rate
  double energy_mj = 0;           ///< dynamic energy per frame, mJ
  std::string device;             ///< smallest device that holds the slot alone ("" none)
};

struct CostReport {
  std::vector<SlotCost> slots;
  SlotCost total;
  std::string device;         ///< board.device, or the smallest device that holds the board
  bool device_given = false;  ///< board.device named it
  bool fits = false;          ///< the board fits `device`
  double static_w = 0;        ///< the device's static power
  double static_mj = 0;       ///< static energy per frame at the simulated frame rate
  double power_w = 0;         ///< (dynamic + static energy per frame) x frame rate
  std::optional<double> fps;  ///< the simulated frame rate the rates are at
  std::optional<Board::Reference> reference;  ///< the real machine the board stands for
  nlohmann::json to_json() const;
  std::string to_table() const;
};

/// The cost of board `b` after the run that produced report `r` (activity counts, frame rate).
CostReport board_cost(const Board& b, const Report& r);

}  // namespace sm::board
