// SPDX-License-Identifier: MIT
// The table of module kinds (docs/board.md "Module kinds"): for each kind its name in a board
// file, its ports and their streams, the slot parameters that apply to it, how many a board may
// have, whether an RTL wrapper exists, how its cycle model is built and how a report explains it
// as the bottleneck. The configuration checks, the board's construction and the report read it;
// adding a kind is one row here (kinds.cpp), one model class, one doc row and a test.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sm/board/config.hpp"

namespace sm::board {

class Unit;
class FrameData;
struct FrameGate;

/// Named ports and the stream each carries.
using Ports = std::vector<std::pair<std::string, Stream>>;

/// What a kind's factory gets to build the cycle model of one slot.
struct BuildContext {
  const Board& board;
  const Slot& slot;
  FrameData& data;  ///< the golden replay; a factory may ask for what it needs (want_subrange)
  FrameGate* gate;  ///< frame-buffer credits between the digitizer and the gcs
};

/// How a kind takes part in a matching chain (lanes, disparity sub-range and stripe).
enum class Chain {
  None,    ///< no matching parameters
  Head,    ///< its own (given, or the defaults: 8 lanes, every disparity, every row)
  Member,  ///< its input's (given: must agree with its input's)
};

/// One row of the table.
struct KindInfo {
  Kind kind;
  std::string name;  ///< as a board file writes it (`module: <name>`)
  Ports inputs, outputs;
  /// Inputs need no driver (the merge's in0 .. in15: as many as there are min-finders).
  bool inputs_optional = false;
  /// Slot fields of a board file that apply to this kind, besides name, module, impl, fifo_depth.
  std::vector<std::string> params;
  Chain chain = Chain::None;
  int min_count = 0, max_count = 1 << 30;  ///< how many slots of this kind a board has
  bool rtl = false;  ///< a Verilated RTL wrapper exists (impl: rtl; sm/board/rtl_units.hpp)
  /// The cycle model of a slot of this kind.
  std::function<std::unique_ptr<Unit>(const BuildContext&)> build;
  /// The report's explanation when a unit of this kind is busy the most: what follows "'name'
  /// (kind) is busy x % of the cycles".
  std::function<std::string(const Board&, const Slot&, const Unit&)> explain;
};

/// Every kind, in Kind order (the built-in ones, then any added by add_kind; a deque: rows stay
/// where they are when one is added).
const std::deque<KindInfo>& kinds();
const KindInfo& kind_info(Kind k);
/// The kind named `name` in a board file; nullptr if there is none.
const KindInfo* find_kind(const std::string& name);
/// The names of the kinds with `pred` true, "a, b, c" (last_sep between the last two).
std::string kind_names(const std::function<bool(const KindInfo&)>& pred,
                       const std::string& last_sep = ", ");
/// Adds a kind (its `kind` field is ignored) and returns its Kind value: for kinds defined
/// outside this library (a test's). Its name must be new.
Kind add_kind(KindInfo info);
/// Removes kind k, which must be the last one added by add_kind (a test's clean-up).
void remove_kind(Kind k);

}  // namespace sm::board
