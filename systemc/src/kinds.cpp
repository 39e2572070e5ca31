// SPDX-License-Identifier: MIT
// The table of module kinds (kinds.hpp): one row per kind.
#include "sm/board/cost.hpp"
#include "sm/board/kinds.hpp"

#include <sstream>
#include <stdexcept>

#include "sm/board/models.hpp"

namespace sm::board {
namespace {

std::string camera_limited(const Board&, const Slot&, const Unit& u) {
  return ": the board is camera-limited (frame period " + std::to_string(u.frame_cycles()) +
         " cycles including blanking)";
}

std::string one_beat_per_cycle(const Board&, const Slot&, const Unit&) {
  return "; it handles at most one beat per cycle (bound 'front' / 'merge')";
}

std::string host_link(const Board&, const Slot&, const Unit&) {
  return ": the host link is the limit";
}

/// A matching module: the terms of its chain's matching bound (docs/board.md "Bounds").
std::string matching_chain(const Board& b, const Slot& s, const Unit&) {
  std::ostringstream os;
  const int G = lane_groups(s);
  os << "; its chain's matching bound counts ceil(D / lanes) = " << G << " groups";
  if (G * s.lanes != s.d1 - s.d0) {
    os << " (lanes do not divide the " << s.d1 - s.d0 << " disparities)";
  }
  os << " and the SSAD's r (W + rows) = " << window_radius(b) * (b.width + matching_rows(b, s))
     << " flush slots per group";
  if (s.y1 - s.y0 < b.height) os << "; its stripe re-reads the window overlap rows";
  return os.str();
}

/// A gc: its chain's terms and, when its table memory's bandwidth limits it, the memory.
std::string gc_explain(const Board& b, const Slot& s, const Unit& u) {
  std::string out = matching_chain(b, s, u);
  if (!s.memory) return out;
  const double beat = gc_beat_table_bytes(b, s), per_cycle = s.memory->mbytes_s / b.clock_mhz;
  if (per_cycle >= beat) return out;
  std::ostringstream os;
  os.precision(4);
  os << "; its " << s.memory->kind << " table memory is the bottleneck: " << s.memory->mbytes_s
     << " MB/s delivers " << per_cycle << " bytes per cycle against " << beat
     << " table bytes per beat, one beat every " << beat / per_cycle << " cycles";
  return out + os.str();
}

/// The merge's inputs: the sub-range and stripe of the min-finder routed to each of its ports.
std::vector<MergeModel::Input> merge_inputs(const Board& b, const Slot& merge) {
  std::vector<MergeModel::Input> v;
  for (const Route& r : b.routes) {
    for (const auto& [ts, tp] : r.to) {
      if (ts == merge.name) {
        const Slot& m = b.slot(r.from_slot);
        v.push_back(MergeModel::Input{tp, m.d0, m.d1, m.y0, m.y1});
      }
    }
  }
  return v;
}

Ports merge_ports() {
  Ports v;
  for (int i = 0; i < 16; ++i) v.push_back({"in" + std::to_string(i), Stream::MinFind});
  return v;
}

const std::vector<std::string> kMatchingParams{"lanes", "disparities", "stripe"};

/// A row for a member of a matching chain (SAD, SSAD, min-finder): one input, one output, the
/// chain's parameters from its head, any number per board, an RTL wrapper.
KindInfo matching_member(Kind kind, const char* name, Stream in, Stream out,
                         std::function<std::unique_ptr<Unit>(const BuildContext&)> build) {
  return {kind,    name, {{"in", in}},     {{"out", out}}, false, kMatchingParams, Chain::Member, 0,
          1 << 30, true, std::move(build), matching_chain};
}

std::deque<KindInfo>& table() {
  static std::deque<KindInfo> t{
      {Kind::Digitizer,
       "digitizer",
       {},
       {{"out", Stream::Pixels}},
       false,
       {},
       Chain::None,
       1,
       1,
       false,
       [](const BuildContext& c) {
         return std::make_unique<DigitizerModel>(c.slot.name, c.board, c.data, c.gate);
       },
       camera_limited},
      {Kind::Front,
       "front",
       {{"in", Stream::Pixels}},
       {{"out", Stream::Codes}},
       false,
       {},
       Chain::None,
       1,
       1,
       true,
       [](const BuildContext& c) {
         return std::make_unique<FrontModel>(c.slot.name, c.board, c.data);
       },
       one_beat_per_cycle},
      {Kind::Gc,
       "gc",
       {{"in", Stream::Codes}},
       {{"out", Stream::Gc}},
       false,
       {"lanes", "disparities", "stripe", "table_ports", "table"},
       Chain::Head,
       0,
       1 << 30,
       false,
       [](const BuildContext& c) {
         return std::make_unique<GcModel>(c.slot.name, c.board, c.slot, c.gate);
       },
       gc_explain},
      matching_member(Kind::Sad, "sad", Stream::Gc, Stream::Sad,
                      [](const BuildContext& c) {
                        return std::make_unique<SadModel>(c.slot.name, c.board, c.slot);
                      }),
      matching_member(Kind::Ssad, "ssad", Stream::Sad, Stream::Ssad,
                      [](const BuildContext& c) {
                        const auto [y0, y1] = matching_span(c.board, c.slot);
                        return std::make_unique<SsadModel>(c.slot.name, c.board, c.slot, y1 - y0,
                                                           y0);
                      }),
      matching_member(Kind::MinFind, "min_find", Stream::Ssad, Stream::MinFind,
                      [](const BuildContext& c) {
                        return std::make_unique<MinFindModel>(c.slot.name, c.board, c.slot, c.data);
                      }),
      {Kind::Merge,
       "merge",
       merge_ports(),
       {{"out", Stream::MinFind}},
       true,
       {},
       Chain::None,
       0,
       1,
       false,
       [](const BuildContext& c) {
         return std::make_unique<MergeModel>(c.slot.name, c.board, merge_inputs(c.board, c.slot));
       },
       one_beat_per_cycle},
      {Kind::DspLink,
       "dsp_link",
       {{"in", Stream::MinFind}},
       {},
       false,
       {"stall_after", "link_mbytes_s"},
       Chain::None,
       1,
       1,
       false,
       [](const BuildContext& c) {
         return std::make_unique<DspLinkModel>(c.slot.name, c.board, c.slot, c.data);
       },
       host_link},
  };
  return t;
}

}  // namespace

const std::deque<KindInfo>& kinds() { return table(); }

const KindInfo& kind_info(Kind k) {
  const auto i = static_cast<std::size_t>(k);
  if (i >= table().size()) throw std::logic_error("kind_info: no kind " + std::to_string(i));
  const KindInfo& info = table()[i];
  if (info.kind != k) throw std::logic_error("kinds table: row " + info.name + " out of order");
  return info;
}

const KindInfo* find_kind(const std::string& name) {
  for (const KindInfo& k : table()) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

std::string kind_names(const std::function<bool(const KindInfo&)>& pred,
                       const std::string& last_sep) {
  std::vector<std::string> names;
  for (const KindInfo& k : table()) {
    if (pred(k)) names.push_back(k.name);
  }
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += i + 1 == names.size() ? last_sep : ", ";
    s += names[i];
  }
  return s;
}

Kind add_kind(KindInfo info) {
  if (find_kind(info.name) != nullptr) {
    throw std::invalid_argument("add_kind: a kind named '" + info.name + "' exists");
  }
  info.kind = static_cast<Kind>(table().size());
  table().push_back(std::move(info));
  return table().back().kind;
}

void remove_kind(Kind k) {
  if (static_cast<std::size_t>(k) + 1 != table().size() ||
      static_cast<int>(k) <= static_cast<int>(Kind::DspLink)) {
    throw std::logic_error("remove_kind: only the last kind added by add_kind can be removed");
  }
  table().pop_back();
}

const char* kind_name(Kind k) { return kind_info(k).name.c_str(); }

std::vector<std::pair<std::string, Stream>> input_ports(Kind k) { return kind_info(k).inputs; }

std::vector<std::pair<std::string, Stream>> output_ports(Kind k) { return kind_info(k).outputs; }

}  // namespace sm::board
