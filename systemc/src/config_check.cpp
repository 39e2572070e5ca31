// SPDX-License-Identifier: MIT
// Board configuration: the checks of a parsed board and the resolution of each slot's fields,
// validate() as a list of named checks (docs/board.md). yaml-cpp is not needed here.
#include "sm/board/config.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <tuple>

#include "config_util.hpp"
#include "sm/board/cost.hpp"
#include "sm/board/kinds.hpp"
#include "sm/golden/beats.hpp"

namespace sm::board {

using namespace cfg;

const char* stream_name(Stream s) {
  switch (s) {
    case Stream::Pixels: return "pixels";
    case Stream::Codes: return "codes";
    case Stream::Gc: return "gc";
    case Stream::Sad: return "sad";
    case Stream::Ssad: return "ssad";
    case Stream::MinFind: return "min_find";
  }
  return "?";
}

int beat_bits(Stream s, int cameras, int lanes, bool split) {
  switch (s) {
    case Stream::Pixels: return beats::joint_bits(beats::kGreyBeat, cameras);
    case Stream::Codes: return beats::joint_bits(beats::kCodeBeat, cameras);
    case Stream::Gc: return beats::gc_bits(lanes, cameras);
    case Stream::Sad: return beats::sad_bits(lanes);
    case Stream::Ssad: return beats::ssad_bits(lanes);
    case Stream::MinFind: return beats::kMfBeat.bits() + (split ? 4 * limits::kSsadBits : 0);
  }
  return 0;
}

const Slot& Board::slot(const std::string& n) const {
  const int i = slot_index(n);
  if (i < 0) throw std::invalid_argument("no slot named '" + n + "'");
  return slots[static_cast<std::size_t>(i)];
}

int Board::slot_index(const std::string& n) const {
  for (std::size_t i = 0; i < slots.size(); ++i) {
    if (slots[i].name == n) return static_cast<int>(i);
  }
  return -1;
}

bool Board::split() const {
  int n = 0;
  for (const Slot& s : slots) n += s.kind == Kind::MinFind;
  return n > 1;
}

int lane_groups(const Slot& s) { return lane_groups(s.d1 - s.d0, s.lanes); }

int steady_first_frame(const Board& b, int frames) {
  if (frames < 2) return -1;
  if (b.schedule.empty()) return 0;
  const int n = static_cast<int>(b.schedule.size());
  const int k = (frames - 1) / n;
  return k == 0 ? -1 : frames - 1 - k * n;
}

std::pair<int, int> matching_span(const Board& b, const Slot& s) {
  const int r = window_radius(b);
  return {std::max(0, s.y0 - r), std::min(b.height, s.y1 + r)};
}

int matching_rows(const Board& b, const Slot& s) {
  const auto [first, end] = matching_span(b, s);
  return end - first;
}

namespace {

/// An odd integer field within r.
void odd_in_range(const std::string& field, int v, Range r) {
  in_range(field, v, r);
  if (v % 2 == 0) fail(field + " = " + std::to_string(v) + " is not odd (it has a centre pixel)");
}

void check_scalars(Board& b) {
  in_range("board.clock_mhz", b.clock_mhz, 0.001, 10000);
  in_range("board.frames", b.frames, kFrames);
  if (b.watchdog_cycles != 0) {
    in_range("board.watchdog_cycles", static_cast<std::int64_t>(b.watchdog_cycles), kWatchdog);
  }
  in_range("cameras.count", b.cameras, Range{limits::kMinCameras, limits::kMaxCameras});
  in_range("cameras.width", b.width, kWidth);
  in_range("cameras.height", b.height, kHeight);
  in_range("cameras.pixel_clock_mhz", b.pixel_clock_mhz, 0.001, 10000);
  if (b.pixel_clock_mhz > b.clock_mhz) {
    fail("cameras.pixel_clock_mhz = " + num(b.pixel_clock_mhz) + " is above board.clock_mhz = " +
         num(b.clock_mhz) + " (the digitizer takes at most one pixel per board cycle)");
  }
  in_range("cameras.h_blank", b.h_blank, kBlank);
  in_range("cameras.v_blank", b.v_blank, kBlank);
  if (b.camera_mode != "trigger" && b.camera_mode != "live") {
    fail("cameras.mode = '" + b.camera_mode + "' is not 'trigger' or 'live'");
  }
  PipelineParams& p = b.params;
  p.num_cameras = b.cameras;
  p.width = b.width;
  p.height = b.height;
  in_range("pipeline.disparities", p.disparities,
           Range{limits::kMinDisparities, limits::kMaxDisparities});
  odd_in_range("pipeline.window", p.window, Range{limits::kMinWindow, limits::kMaxWindow});
  odd_in_range("pipeline.log_size", p.log_size, Range{limits::kMinLogSize, limits::kMaxLogSize});
  in_range("pipeline.log_sigma", p.log_sigma, limits::kMinLogSigma, limits::kMaxLogSigma);
  in_range("pipeline.compress_scale", p.compress_scale, Range{1, limits::kMaxCompressScale});
  try {
    p.validate();  // the golden model's own checks (the same ranges)
  } catch (const std::invalid_argument& e) {
    fail(std::string("pipeline: ") + e.what());
  }
  in_range("pipeline.min_disparity", b.min_disparity, kMinDisparity);
  in_range("fifo_depth", b.fifo_depth, kDepth);
  in_range("crossbar.link_width", b.link_width, kLinkWidth);
  in_range("crossbar.latency", b.link_latency, kLatency);
}

/// Whether a kind takes slot field `param` (the table's params column).
bool takes(const KindInfo& k, const std::string& param) {
  return std::find(k.params.begin(), k.params.end(), param) != k.params.end();
}

/// The kinds that take `param`, for a message.
std::string taking(const std::string& param) {
  return kind_names([&](const KindInfo& k) { return takes(k, param); });
}

/// One slot's name, implementation and the parameters that apply to its kind.
void check_slot(Board& b, Slot& s, std::set<std::string>& names) {
  const std::string w = "slots." + s.name;
  const KindInfo& k = kind_info(s.kind);
  if (s.name.empty() || s.name.find('.') != std::string::npos) {
    fail("slots.name = '" + s.name + "' is empty or contains '.'");
  }
  if (!names.insert(s.name).second) fail("slots.name = '" + s.name + "' is used twice");
  if (s.impl != "model" && s.impl != "rtl") {
    fail(w + ".impl = '" + s.impl + "' is not 'model' or 'rtl'");
  }
  if (s.impl == "rtl" && !k.rtl) {
    fail(w + ".impl = 'rtl': only " + kind_names([](const KindInfo& x) { return x.rtl; }, " and ") +
         " have an RTL wrapper");
  }
  if (s.given.fifo_depth) in_range(w + ".fifo_depth", *s.given.fifo_depth, kDepth);
  s.fifo_depth = s.given.fifo_depth.value_or(b.fifo_depth);
  const Slot::Given& g = s.given;
  if (!takes(k, "lanes") && (g.lanes || g.disparities || g.stripe)) {
    fail(w + ": lanes / disparities / stripe apply only to " + taking("lanes"));
  }
  // 0: not given (a board file cannot give 0)
  if (s.table_ports != 0) {
    if (!takes(k, "table_ports")) fail(w + ".table_ports applies only to " + taking("table_ports"));
    in_range(w + ".table_ports", s.table_ports, kTablePorts);
  }
  if (g.table) {
    if (!takes(k, "table")) fail(w + ".table applies only to " + taking("table"));
    if (*g.table != "full" && *g.table != "compact") {
      fail(w + ".table = '" + *g.table + "' is not 'full' or 'compact'");
    }
  }
  s.compact = g.table == std::optional<std::string>("compact");
  if ((s.stall_after || s.link_mbytes_s != 0) && !takes(k, "stall_after")) {
    fail(w + ".stall_after / link_mbytes_s apply only to " + taking("stall_after"));
  }
  if (s.stall_after) in_range(w + ".stall_after", *s.stall_after, kStallAfter);
  if (s.link_mbytes_s != 0) {
    in_range(w + ".link_mbytes_s", s.link_mbytes_s, kMinLink, kMaxLink);
  }
}

/// Every slot; then how many of each kind (the table's counts: exactly-one kinds first).
void check_slots(Board& b) {
  std::set<std::string> names;
  std::map<Kind, int> n;
  for (Slot& s : b.slots) {
    check_slot(b, s, names);
    ++n[s.kind];
  }
  for (const KindInfo& k : kinds()) {
    if (k.min_count == 1 && k.max_count == 1 && n[k.kind] != 1) {
      fail("the board needs exactly one " + k.name + " (has " + std::to_string(n[k.kind]) + ")");
    }
  }
  for (const KindInfo& k : kinds()) {
    if (k.min_count != k.max_count && n[k.kind] > k.max_count) {
      fail("the board has " + std::to_string(n[k.kind]) + " " + k.name + " modules (at most " +
           std::to_string(k.max_count) + ")");
    }
  }
}

/// The crossbar: "slot.port" of each input -> the "slot.port" output that drives it, and each
/// slot's successors.
struct Graph {
  std::map<std::string, std::string> driver;
  std::map<std::string, std::vector<std::string>> succ;
};

/// The stream of port `port` of slot s among `ports`, if it has one.
std::optional<Stream> port_stream(const std::vector<std::pair<std::string, Stream>>& ports,
                                  const std::string& port) {
  for (const auto& p : ports) {
    if (p.first == port) return p.second;
  }
  return std::nullopt;
}

/// Routes: ports exist, one driver per input, stream kinds agree, every port connected.
Graph check_routes(const Board& b) {
  Graph gr;
  std::set<std::string> driven_outputs;
  for (std::size_t i = 0; i < b.routes.size(); ++i) {
    const Route& r = b.routes[i];
    const std::string where = "crossbar.routes[" + std::to_string(i) + "]";
    const std::string from = r.from_slot + "." + r.from_port;
    const int fi = b.slot_index(r.from_slot);
    if (fi < 0) fail(where + ".from = '" + from + "': no slot '" + r.from_slot + "'");
    const Slot& fs = b.slots[static_cast<std::size_t>(fi)];
    const auto st = port_stream(output_ports(fs.kind), r.from_port);
    if (!st) {
      fail(where + ".from = '" + from + "': a " + kind_name(fs.kind) + " has no output port '" +
           r.from_port + "'");
    }
    if (!driven_outputs.insert(from).second) {
      fail(where + ".from = '" + from +
           "' is routed twice (list all its destinations in one route)");
    }
    for (const auto& [ts, tp] : r.to) {
      const std::string to = ts + "." + tp;
      const int ti = b.slot_index(ts);
      if (ti < 0) fail(where + ".to = '" + to + "': no slot '" + ts + "'");
      const Slot& tsl = b.slots[static_cast<std::size_t>(ti)];
      const auto want = port_stream(input_ports(tsl.kind), tp);
      if (!want) {
        fail(where + ".to = '" + to + "': a " + kind_name(tsl.kind) + " has no input port '" + tp +
             "' (route to a missing port)");
      }
      if (*want != *st) {
        fail(where + ": '" + from + "' carries " + stream_name(*st) + " beats but '" + to +
             "' takes " + stream_name(*want) + " beats");
      }
      const auto it = gr.driver.find(to);
      if (it != gr.driver.end()) {
        fail(where + ".to = '" + to + "' has two drivers: '" + it->second + "' and '" + from + "'");
      }
      gr.driver[to] = from;
      gr.succ[r.from_slot].push_back(ts);
    }
  }
  for (const Slot& s : b.slots) {
    for (const auto& p : input_ports(s.kind)) {
      if (!kind_info(s.kind).inputs_optional && !gr.driver.count(s.name + "." + p.first)) {
        fail("input '" + s.name + "." + p.first + "' has no driver (add a crossbar route to it)");
      }
    }
    for (const auto& p : output_ports(s.kind)) {
      if (!driven_outputs.count(s.name + "." + p.first)) {
        fail("output '" + s.name + "." + p.first + "' is not routed anywhere");
      }
    }
  }
  return gr;
}

/// Refuses a loop (depth-first search over the slot graph), printing it.
void check_loops(const Board& b, const Graph& gr) {
  std::map<std::string, int> state;
  std::vector<std::string> trail;
  std::function<void(const std::string&)> dfs = [&](const std::string& n) {
    state[n] = 1;
    trail.push_back(n);
    const auto it = gr.succ.find(n);
    for (const auto& m : it != gr.succ.end() ? it->second : std::vector<std::string>{}) {
      if (state[m] == 1) {
        std::string loop;
        bool on = false;
        for (const auto& p : trail) {
          if (p == m) on = true;
          if (on) loop += p + " -> ";
        }
        fail("the routes form a loop: " + loop + m);
      }
      if (state[m] == 0) dfs(m);
    }
    trail.pop_back();
    state[n] = 2;
  };
  for (const Slot& s : b.slots) {
    if (state[s.name] == 0) dfs(s.name);
  }
}

/// [first, end) as a board file writes it.
std::string range_text(int a, int c) {
  return "[" + std::to_string(a) + ", " + std::to_string(c) + "]";
}

/// lanes / disparities / stripe of one matching slot: a gc's given or its defaults, a later
/// module's given (which must agree with its input's) or its input's.
void resolve_matching(Slot& s, const Slot* u, int D, int H) {
  const std::string w = "slots." + s.name;
  const Slot::Given& g = s.given;
  const std::pair<int, int> dis = u ? std::pair{u->d0, u->d1} : std::pair{0, D};
  const std::pair<int, int> str = u ? std::pair{u->y0, u->y1} : std::pair{0, H};
  s.lanes = g.lanes.value_or(u ? u->lanes : 8);
  std::tie(s.d0, s.d1) = g.disparities.value_or(dis);
  std::tie(s.y0, s.y1) = g.stripe.value_or(str);
  if (u != nullptr) {
    if (s.lanes != u->lanes) {
      fail(w + ".lanes = " + std::to_string(s.lanes) + " differs from its input '" + u->name +
           "' (" + std::to_string(u->lanes) + ")");
    }
    if (std::pair{s.d0, s.d1} != dis) {
      fail(w + ".disparities = " + range_text(s.d0, s.d1) + " differs from its input '" + u->name +
           "' (" + range_text(dis.first, dis.second) + ")");
    }
    if (std::pair{s.y0, s.y1} != str) {
      fail(w + ".stripe = " + range_text(s.y0, s.y1) + " differs from its input '" + u->name +
           "' (" + range_text(str.first, str.second) + ")");
    }
  }
  in_range(w + ".lanes", s.lanes, kLanes);
  if (!(s.d0 >= 0 && s.d0 < s.d1 && s.d1 <= D)) {
    fail(w + ".disparities = " + range_text(s.d0, s.d1) +
         " is not [first, end) with 0 <= first < end <= " + std::to_string(D) +
         " (pipeline.disparities)");
  }
  if (!(s.y0 >= 0 && s.y0 < s.y1 && s.y1 <= H)) {
    fail(w + ".stripe = " + range_text(s.y0, s.y1) +
         " is not [first, end) with 0 <= first < end <= " + std::to_string(H) +
         " (cameras.height)");
  }
}

/// The min-finders tile disparities x rows exactly once; several feed the merge, one the link.
void check_coverage(const Board& b, int n_merge) {
  const int D = b.params.disparities, H = b.height;
  std::vector<const Slot*> mfs;
  for (const Slot& s : b.slots) {
    if (s.kind == Kind::MinFind) mfs.push_back(&s);
  }
  if (mfs.empty()) fail("the board has no min_find module");
  std::set<int> ycuts{0, H};
  for (const Slot* s : mfs) ycuts.insert(s->y0), ycuts.insert(s->y1);
  for (auto it = ycuts.begin(); std::next(it) != ycuts.end(); ++it) {
    const int y = *it;
    std::vector<int> cover(static_cast<std::size_t>(D), 0);
    for (const Slot* s : mfs) {
      if (s->y0 <= y && y < s->y1) {
        for (int d = s->d0; d < s->d1; ++d) ++cover[static_cast<std::size_t>(d)];
      }
    }
    for (int d = 0; d < D; ++d) {
      if (cover[static_cast<std::size_t>(d)] != 1) {
        fail("the disparity range is not covered exactly once: disparity " + std::to_string(d) +
             " of row " + std::to_string(y) + " is covered by " +
             std::to_string(cover[static_cast<std::size_t>(d)]) + " min_find modules");
      }
    }
  }
  const bool split = mfs.size() > 1;
  for (const Slot* s : mfs) {
    const auto& r = std::find_if(b.routes.begin(), b.routes.end(),
                                 [&](const Route& x) { return x.from_slot == s->name; });
    for (const auto& [ts, tp] : r->to) {
      if (split && b.slot(ts).kind != Kind::Merge) {
        fail("'" + s->name + ".out' goes to '" + ts + "." + tp +
             "' but a board with several min_find modules must merge them (route to a merge)");
      }
    }
  }
  if (split && n_merge != 1) fail("a board with several min_find modules needs a merge module");
  if (!split && n_merge != 0) fail("a merge module needs several min_find modules");
}

/// Every route's beats fit the crossbar links.
void check_link_width(const Board& b) {
  const bool split = b.split();
  for (const Route& r : b.routes) {
    const Slot& fs = b.slot(r.from_slot);
    const Stream st = output_ports(fs.kind).front().second;
    const int lanes = fs.lanes > 0 ? fs.lanes : 1;
    const int bits = beat_bits(st, b.cameras, lanes, split && fs.kind == Kind::MinFind);
    if (bits > b.link_width) {
      fail("crossbar.link_width = " + std::to_string(b.link_width) +
           " bits is too narrow for the " + stream_name(st) + " stream of '" + r.from_slot + "." +
           r.from_port + "' (" + std::to_string(bits) + " bits per beat)");
    }
  }
}

/// Matching parameters: resolved from each chain's head along the chain (kind by kind in table
/// order, so that every input of a kind is resolved before it), consistent everywhere.
void resolve_chains(Board& b, const Graph& gr) {
  for (const KindInfo& k : kinds()) {
    if (k.chain == Chain::None) continue;
    for (Slot& s : b.slots) {
      if (s.kind != k.kind) continue;
      const Slot* u = nullptr;
      if (k.chain == Chain::Member) {
        const std::string& from = gr.driver.at(s.name + "." + k.inputs.front().first);
        u = &b.slot(from.substr(0, from.find('.')));
      }
      resolve_matching(s, u, b.params.disparities, b.height);
    }
  }
}

/// One named check of validate(); `gr` is filled by "routes" for the checks after it.
struct Check {
  const char* name;
  void (*run)(Board& b, Graph& gr);
};

/// validate()'s checks, in order (the first error found is the one reported).
/// The memory: list: every entry names a gc slot (once) whose table fits it (docs/cost.md).
void check_memories(Board& b) {
  for (Slot& s : b.slots) s.memory.reset();
  for (std::size_t i = 0; i < b.memories.size(); ++i) {
    const auto& [name, m] = b.memories[i];
    const std::string w = "memory[" + std::to_string(i) + "]";
    const int k = b.slot_index(name);
    if (k < 0 || b.slots[std::size_t(k)].kind != Kind::Gc) {
      fail(w + ".gc = '" + name + "' is not a gc slot");
    }
    Slot& s = b.slots[std::size_t(k)];
    if (s.memory) fail(w + ".gc = '" + name + "': the gc has a table memory already");
    const double need = double(gc_table_bytes(b, s)) / 1e6;
    if (need > m.size_mbytes) {
      fail(w + ".size_mbytes = " + num(m.size_mbytes) + ": the " +
           (s.compact ? "compact" : "full") + " table of slot " + name + " needs " + num(need) +
           " MB (it does not fit)");
    }
    s.memory = m;
  }
}

/// A schedule needs one matching chain over the whole image and range, every unit a model (the
/// merge of sub-ranges, stripes and the Verilated wrappers do not take per-frame sizes yet).
void check_schedule(const Board& b) {
  if (b.schedule.empty()) return;
  int gcs = 0;
  for (const Slot& s : b.slots) {
    gcs += s.kind == Kind::Gc;
    if (s.impl != "model") {
      fail("schedule: slot " + s.name + " has impl = " + s.impl +
           "; a per-frame schedule runs on the cycle models only");
    }
    if (s.kind == Kind::Merge) {
      fail("schedule: slot " + s.name +
           " is a merge; a per-frame schedule needs one matching "
           "chain over the whole range and image (sub-ranges and stripes are not modelled with "
           "a schedule)");
    }
  }
  if (gcs != 1) {
    fail("schedule: the board has " + std::to_string(gcs) +
         " gc slots; a per-frame schedule needs exactly one matching chain");
  }
}

const Check kChecks[] = {
    {"scalars: clock, cameras, pipeline, FIFO and crossbar fields",
     [](Board& b, Graph&) { check_scalars(b); }},
    {"slots: names, impl, the parameters of each kind, how many of each kind",
     [](Board& b, Graph&) { check_slots(b); }},
    {"routes: ports exist, streams agree, one driver per input, every port connected",
     [](Board& b, Graph& gr) { gr = check_routes(b); }},
    {"loops: the routes form none", [](Board& b, Graph& gr) { check_loops(b, gr); }},
    {"chains: lanes, disparities and stripe along each chain",
     [](Board& b, Graph& gr) { resolve_chains(b, gr); }},
    {"coverage: the min-finders tile disparities x rows once, a merge iff several",
     [](Board& b, Graph&) {
       int n_merge = 0;
       for (const Slot& s : b.slots) n_merge += s.kind == Kind::Merge;
       check_coverage(b, n_merge);
     }},
    {"link width: every stream's beats fit a link", [](Board& b, Graph&) { check_link_width(b); }},
    {"memory: each table memory names a gc, once, and holds its table",
     [](Board& b, Graph&) { check_memories(b); }},
    {"schedule: one chain of cycle models", [](Board& b, Graph&) { check_schedule(b); }},
};

}  // namespace

void validate(Board& b) {
  Graph gr;
  for (const Check& c : kChecks) c.run(b, gr);
}

}  // namespace sm::board
