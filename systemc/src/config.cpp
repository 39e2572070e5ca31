// SPDX-License-Identifier: MIT
// Board configuration: YAML parsing and validation (docs/board.md). yaml-cpp only, no SystemC.
#include "sm/board/config.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace sm::board {
namespace {

[[noreturn]] void fail(const std::string& msg) { throw std::invalid_argument(msg); }

std::string str(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "(null)";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

void allow_keys(const YAML::Node& map, const std::string& where, std::set<std::string> keys) {
  if (!map.IsMap()) fail(where + " = " + str(map) + " is not a map");
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (!keys.count(k)) {
      std::string list;
      for (const auto& a : keys) list += (list.empty() ? "" : ", ") + a;
      fail(where + "." + k + " is not a known field (known: " + list + ")");
    }
  }
}

template <typename T>
T get(const YAML::Node& map, const std::string& key, const std::string& where, T fallback,
      bool required = false) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) {
    if (required) fail(where + "." + key + " is required");
    return fallback;
  }
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    fail(where + "." + key + " = " + str(n) + " has the wrong type");
  }
}

void range(const std::string& field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os << field << " = " << v << " is out of range [" << lo << ", " << hi << "]";
    fail(os.str());
  }
}

std::pair<int, int> pair_of(const YAML::Node& map, const std::string& key,
                            const std::string& where) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) return {-1, -1};
  if (!n.IsSequence() || n.size() != 2) {
    fail(where + "." + key + " = " + str(n) + " is not [first, end)");
  }
  try {
    return {n[0].as<int>(), n[1].as<int>()};
  } catch (const YAML::Exception&) {
    fail(where + "." + key + " = " + str(n) + " is not a pair of integers");
  }
}

Kind kind_of(const std::string& s, const std::string& where) {
  static const std::map<std::string, Kind> kinds{
      {"digitizer", Kind::Digitizer}, {"front", Kind::Front},        {"gc", Kind::Gc},
      {"sad", Kind::Sad},             {"ssad", Kind::Ssad},          {"min_find", Kind::MinFind},
      {"merge", Kind::Merge},         {"dsp_link", Kind::DspLink}};
  const auto it = kinds.find(s);
  if (it == kinds.end()) {
    fail(where + ".module = '" + s +
         "' is not a known module (digitizer, front, gc, sad, ssad, min_find, merge, dsp_link)");
  }
  return it->second;
}

std::pair<std::string, std::string> port_ref(const std::string& text, const std::string& where) {
  const auto dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size()) {
    fail(where + " = '" + text + "' is not of the form slot.port");
  }
  return {text.substr(0, dot), text.substr(dot + 1)};
}

bool is_matching(Kind k) {
  return k == Kind::Gc || k == Kind::Sad || k == Kind::Ssad || k == Kind::MinFind;
}

/// The `matching:` shorthand: generates the whole topology.
void expand_matching(const YAML::Node& m, Board& b) {
  allow_keys(m, "matching", {"chains", "split", "lanes", "table_ports", "fifo_depth"});
  const int chains = get<int>(m, "chains", "matching", 1);
  range("matching.chains", chains, 1, 16);
  const std::string split = get<std::string>(m, "split", "matching", "disparity");
  if (split != "disparity" && split != "stripe") {
    fail("matching.split = '" + split + "' is not 'disparity' or 'stripe'");
  }
  const int lanes = get<int>(m, "lanes", "matching", 8);
  const int table_ports = get<int>(m, "table_ports", "matching", 0);
  const int depth = get<int>(m, "fifo_depth", "matching", 0);
  const int D = b.params.disparities, H = b.height;
  const int parts = chains;
  if (split == "disparity" && parts > D) {
    fail("matching.chains = " + std::to_string(parts) + " is more than the disparities (" +
         std::to_string(D) + ")");
  }
  if (split == "stripe" && parts > H) {
    fail("matching.chains = " + std::to_string(parts) + " is more than the image rows (" +
         std::to_string(H) + ")");
  }
  b.slots.push_back(Slot{"dig", Kind::Digitizer});
  b.slots.push_back(Slot{"front", Kind::Front});
  b.routes.push_back(Route{"dig", "out", {{"front", "in"}}});
  Route fan{"front", "out", {}};
  for (int k = 0; k < chains; ++k) {
    const std::string s = std::to_string(k);
    Slot gc{"gc" + s, Kind::Gc};
    gc.lanes = lanes;
    gc.table_ports = table_ports;
    gc.fifo_depth = depth;
    if (split == "disparity") {
      gc.d0 = D * k / parts;
      gc.d1 = D * (k + 1) / parts;
      gc.y0 = 0;
      gc.y1 = H;
    } else {
      gc.d0 = 0;
      gc.d1 = D;
      gc.y0 = H * k / parts;
      gc.y1 = H * (k + 1) / parts;
    }
    b.slots.push_back(gc);
    Slot sad = gc, ssad = gc, mf = gc;
    sad.name = "sad" + s, sad.kind = Kind::Sad;
    ssad.name = "ssad" + s, ssad.kind = Kind::Ssad;
    mf.name = "mf" + s, mf.kind = Kind::MinFind;
    b.slots.push_back(sad);
    b.slots.push_back(ssad);
    b.slots.push_back(mf);
    fan.to.push_back({gc.name, "in"});
    b.routes.push_back(Route{gc.name, "out", {{sad.name, "in"}}});
    b.routes.push_back(Route{sad.name, "out", {{ssad.name, "in"}}});
    b.routes.push_back(Route{ssad.name, "out", {{mf.name, "in"}}});
    b.routes.push_back(
        Route{mf.name, "out", {{chains > 1 ? "merge" : "link", chains > 1 ? "in" + s : "in"}}});
  }
  b.routes.insert(b.routes.begin() + 1, fan);
  if (chains > 1) {
    b.slots.push_back(Slot{"merge", Kind::Merge});
    b.routes.push_back(Route{"merge", "out", {{"link", "in"}}});
  }
  b.slots.push_back(Slot{"link", Kind::DspLink});
}

}  // namespace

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

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Digitizer: return "digitizer";
    case Kind::Front: return "front";
    case Kind::Gc: return "gc";
    case Kind::Sad: return "sad";
    case Kind::Ssad: return "ssad";
    case Kind::MinFind: return "min_find";
    case Kind::Merge: return "merge";
    case Kind::DspLink: return "dsp_link";
  }
  return "?";
}

std::vector<std::pair<std::string, Stream>> input_ports(Kind k) {
  switch (k) {
    case Kind::Digitizer: return {};
    case Kind::Front: return {{"in", Stream::Pixels}};
    case Kind::Gc: return {{"in", Stream::Codes}};
    case Kind::Sad: return {{"in", Stream::Gc}};
    case Kind::Ssad: return {{"in", Stream::Sad}};
    case Kind::MinFind: return {{"in", Stream::Ssad}};
    case Kind::Merge: {
      std::vector<std::pair<std::string, Stream>> v;
      for (int i = 0; i < 16; ++i) v.push_back({"in" + std::to_string(i), Stream::MinFind});
      return v;
    }
    case Kind::DspLink: return {{"in", Stream::MinFind}};
  }
  return {};
}

std::vector<std::pair<std::string, Stream>> output_ports(Kind k) {
  switch (k) {
    case Kind::Digitizer: return {{"out", Stream::Pixels}};
    case Kind::Front: return {{"out", Stream::Codes}};
    case Kind::Gc: return {{"out", Stream::Gc}};
    case Kind::Sad: return {{"out", Stream::Sad}};
    case Kind::Ssad: return {{"out", Stream::Ssad}};
    case Kind::MinFind: return {{"out", Stream::MinFind}};
    case Kind::Merge: return {{"out", Stream::MinFind}};
    case Kind::DspLink: return {};
  }
  return {};
}

int beat_bits(Stream s, int cameras, int lanes, bool split) {
  switch (s) {
    case Stream::Pixels: return 2 + 8 * cameras;
    case Stream::Codes: return 2 + 4 * cameras;
    case Stream::Gc: return 11 + 8 * lanes * (cameras - 1);
    case Stream::Sad: return 3 + 11 * lanes;
    case Stream::Ssad: return 3 + 18 * lanes;
    case Stream::MinFind: return 82 + (split ? 4 * 18 : 0);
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

Board parse_board(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) fail(source + ": the board file must be a YAML map");
  allow_keys(root, "board file",
             {"name", "board", "cameras", "pipeline", "fifo_depth", "crossbar", "slots",
              "matching"});
  Board b;
  b.source = source;
  b.name = get<std::string>(root, "name", "", source);

  const YAML::Node bd = root["board"];
  if (!bd.IsDefined()) fail("board is required (board.clock_mhz at least)");
  allow_keys(bd, "board", {"clock_mhz", "frames", "watchdog_cycles"});
  b.clock_mhz = get<double>(bd, "clock_mhz", "board", 0, true);
  b.frames = get<int>(bd, "frames", "board", 3);
  b.watchdog_cycles = get<std::uint64_t>(bd, "watchdog_cycles", "board", 0);

  const YAML::Node cam = root["cameras"];
  if (!cam.IsDefined()) fail("cameras is required");
  allow_keys(cam, "cameras",
             {"count", "width", "height", "pixel_clock_mhz", "h_blank", "v_blank", "mode"});
  b.cameras = get<int>(cam, "count", "cameras", 0, true);
  b.width = get<int>(cam, "width", "cameras", 0, true);
  b.height = get<int>(cam, "height", "cameras", 0, true);
  b.pixel_clock_mhz = get<double>(cam, "pixel_clock_mhz", "cameras", 0, true);
  b.h_blank = get<int>(cam, "h_blank", "cameras", 0);
  b.v_blank = get<int>(cam, "v_blank", "cameras", 0);
  b.camera_mode = get<std::string>(cam, "mode", "cameras", "trigger");

  const YAML::Node pl = root["pipeline"];
  if (pl.IsDefined()) {
    allow_keys(pl, "pipeline",
               {"disparities", "window", "log_size", "log_sigma", "compress_scale",
                "min_disparity"});
    b.params.disparities = get<int>(pl, "disparities", "pipeline", 64);
    b.params.window = get<int>(pl, "window", "pipeline", 13);
    b.params.log_size = get<int>(pl, "log_size", "pipeline", 11);
    b.params.log_sigma = get<double>(pl, "log_sigma", "pipeline", 1.0);
    b.params.compress_scale = get<int>(pl, "compress_scale", "pipeline", 700);
    b.min_disparity = get<int>(pl, "min_disparity", "pipeline", 0);
  }
  b.params.num_cameras = b.cameras;
  b.params.width = b.width;
  b.params.height = b.height;
  b.fifo_depth = get<int>(root, "fifo_depth", "", 4);

  const YAML::Node xb = root["crossbar"];
  if (xb.IsDefined()) {
    allow_keys(xb, "crossbar", {"link_width", "latency", "routes"});
    b.link_width = get<int>(xb, "link_width", "crossbar", 512);
    b.link_latency = get<int>(xb, "latency", "crossbar", 0);
  }
  // The checks that the shorthand needs come first.
  range("cameras.count", b.cameras, limits::kMinCameras, limits::kMaxCameras);
  range("cameras.width", b.width, 1, limits::kMaxWidth);
  range("cameras.height", b.height, 1, limits::kMaxHeight);
  range("pipeline.disparities", b.params.disparities, 1, limits::kMaxDisparities);

  const YAML::Node m = root["matching"];
  if (m.IsDefined()) {
    if (root["slots"].IsDefined() || (xb.IsDefined() && xb["routes"].IsDefined())) {
      fail("matching (the shorthand) and slots / crossbar.routes exclude each other");
    }
    expand_matching(m, b);
  } else {
    const YAML::Node sl = root["slots"];
    if (!sl.IsDefined() || !sl.IsSequence()) fail("slots is required (a list of modules)");
    for (std::size_t i = 0; i < sl.size(); ++i) {
      const YAML::Node s = sl[i];
      const std::string where = "slots[" + std::to_string(i) + "]";
      allow_keys(s, where,
                 {"name", "module", "impl", "fifo_depth", "lanes", "disparities", "stripe",
                  "table_ports", "stall_after", "link_mbytes_s"});
      Slot slot;
      slot.name = get<std::string>(s, "name", where, "", true);
      const std::string w = "slots." + slot.name;
      slot.kind = kind_of(get<std::string>(s, "module", w, "", true), w);
      slot.impl = get<std::string>(s, "impl", w, "model");
      slot.fifo_depth = get<int>(s, "fifo_depth", w, 0);
      slot.lanes = get<int>(s, "lanes", w, 0);
      std::tie(slot.d0, slot.d1) = pair_of(s, "disparities", w);
      std::tie(slot.y0, slot.y1) = pair_of(s, "stripe", w);
      slot.table_ports = get<int>(s, "table_ports", w, 0);
      slot.stall_after = get<std::int64_t>(s, "stall_after", w, -1);
      slot.link_mbytes_s = get<double>(s, "link_mbytes_s", w, 0);
      b.slots.push_back(slot);
    }
    if (!xb.IsDefined() || !xb["routes"].IsDefined() || !xb["routes"].IsSequence()) {
      fail("crossbar.routes is required (which output port feeds which input ports)");
    }
    const YAML::Node rs = xb["routes"];
    for (std::size_t i = 0; i < rs.size(); ++i) {
      const std::string where = "crossbar.routes[" + std::to_string(i) + "]";
      allow_keys(rs[i], where, {"from", "to"});
      Route r;
      std::tie(r.from_slot, r.from_port) =
          port_ref(get<std::string>(rs[i], "from", where, "", true), where + ".from");
      const YAML::Node to = rs[i]["to"];
      if (!to.IsDefined()) fail(where + ".to is required");
      std::vector<std::string> targets;
      if (to.IsScalar()) {
        targets.push_back(to.as<std::string>());
      } else if (to.IsSequence()) {
        for (const auto& t : to) targets.push_back(t.as<std::string>());
      } else {
        fail(where + ".to = " + str(to) + " is not a port or a list of ports");
      }
      if (targets.empty()) fail(where + ".to is empty");
      for (const auto& t : targets) r.to.push_back(port_ref(t, where + ".to"));
      b.routes.push_back(r);
    }
  }
  validate(b);
  return b;
}

Board load_board(const std::string& path) {
  std::ifstream f(path);
  if (!f) fail("board file '" + path + "' cannot be read");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_board(ss.str(), path);
}

void validate(Board& b) {
  range("board.clock_mhz", b.clock_mhz, 0.001, 10000);
  range("board.frames", b.frames, 1, 1000);
  range("cameras.count", b.cameras, limits::kMinCameras, limits::kMaxCameras);
  range("cameras.width", b.width, 1, limits::kMaxWidth);
  range("cameras.height", b.height, 1, limits::kMaxHeight);
  range("cameras.pixel_clock_mhz", b.pixel_clock_mhz, 0.001, 10000);
  if (b.pixel_clock_mhz > b.clock_mhz) {
    std::ostringstream os;
    os << "cameras.pixel_clock_mhz = " << b.pixel_clock_mhz
       << " is above board.clock_mhz = " << b.clock_mhz
       << " (the digitizer takes at most one pixel per board cycle)";
    fail(os.str());
  }
  range("cameras.h_blank", b.h_blank, 0, 100000);
  range("cameras.v_blank", b.v_blank, 0, 100000);
  if (b.camera_mode != "trigger" && b.camera_mode != "live") {
    fail("cameras.mode = '" + b.camera_mode + "' is not 'trigger' or 'live'");
  }
  b.params.num_cameras = b.cameras;
  b.params.width = b.width;
  b.params.height = b.height;
  try {
    b.params.validate();
  } catch (const std::invalid_argument& e) {
    fail(std::string("pipeline: ") + e.what());
  }
  range("pipeline.min_disparity", b.min_disparity, -1000, 1000);
  range("fifo_depth", b.fifo_depth, 1, 1 << 20);
  range("crossbar.link_width", b.link_width, 1, 1 << 16);
  range("crossbar.latency", b.link_latency, 0, 1000);

  // ---- slots
  std::set<std::string> names;
  int n_dig = 0, n_link = 0, n_merge = 0, n_front = 0;
  for (Slot& s : b.slots) {
    const std::string w = "slots." + s.name;
    if (s.name.empty() || s.name.find('.') != std::string::npos) {
      fail("slot name '" + s.name + "' is empty or contains '.'");
    }
    if (!names.insert(s.name).second) fail("slot name '" + s.name + "' is used twice");
    if (s.impl != "model" && s.impl != "rtl") {
      fail(w + ".impl = '" + s.impl + "' is not 'model' or 'rtl'");
    }
    if (s.impl == "rtl" && s.kind != Kind::Front && s.kind != Kind::Sad &&
        s.kind != Kind::Ssad && s.kind != Kind::MinFind) {
      fail(w + ".impl = 'rtl': only front, sad, ssad and min_find have an RTL wrapper");
    }
    if (s.fifo_depth != 0) range(w + ".fifo_depth", s.fifo_depth, 1, 1 << 20);
    n_dig += s.kind == Kind::Digitizer;
    n_link += s.kind == Kind::DspLink;
    n_merge += s.kind == Kind::Merge;
    n_front += s.kind == Kind::Front;
    if (!is_matching(s.kind)) {
      if (s.lanes != 0 || s.d0 != -1 || s.y0 != -1) {
        fail(w + ": lanes / disparities / stripe apply only to gc, sad, ssad, min_find");
      }
    }
    if (s.table_ports != 0 && s.kind != Kind::Gc) fail(w + ".table_ports applies only to gc");
    if (s.table_ports < 0) fail(w + ".table_ports = " + std::to_string(s.table_ports) + " < 0");
    if ((s.stall_after != -1 || s.link_mbytes_s != 0) && s.kind != Kind::DspLink) {
      fail(w + ".stall_after / link_mbytes_s apply only to dsp_link");
    }
    if (s.link_mbytes_s < 0) fail(w + ".link_mbytes_s must be >= 0");
  }
  if (n_dig != 1) fail("the board needs exactly one digitizer (has " + std::to_string(n_dig) + ")");
  if (n_front != 1) fail("the board needs exactly one front (has " + std::to_string(n_front) + ")");
  if (n_link != 1) fail("the board needs exactly one dsp_link (has " + std::to_string(n_link) + ")");
  if (n_merge > 1) fail("the board has " + std::to_string(n_merge) + " merge modules (at most 1)");

  // ---- routes: ports exist, one driver per input, stream kinds agree, link width
  std::map<std::string, std::string> driver;  // "slot.port" (input) -> "slot.port" (output)
  std::set<std::string> driven_outputs;
  std::map<std::string, std::vector<std::string>> succ;
  for (std::size_t i = 0; i < b.routes.size(); ++i) {
    const Route& r = b.routes[i];
    const std::string where = "crossbar.routes[" + std::to_string(i) + "]";
    const int fi = b.slot_index(r.from_slot);
    if (fi < 0) fail(where + ".from = '" + r.from_slot + "." + r.from_port + "': no slot '" + r.from_slot + "'");
    const Slot& fs = b.slots[static_cast<std::size_t>(fi)];
    Stream st{};
    bool found = false;
    for (const auto& p : output_ports(fs.kind)) {
      if (p.first == r.from_port) st = p.second, found = true;
    }
    if (!found) {
      fail(where + ".from = '" + r.from_slot + "." + r.from_port + "': a " + kind_name(fs.kind) +
           " has no output port '" + r.from_port + "'");
    }
    const std::string from = r.from_slot + "." + r.from_port;
    if (!driven_outputs.insert(from).second) {
      fail(where + ".from = '" + from + "' is routed twice (list all its destinations in one route)");
    }
    for (const auto& [ts, tp] : r.to) {
      const std::string to = ts + "." + tp;
      const int ti = b.slot_index(ts);
      if (ti < 0) fail(where + ".to = '" + to + "': no slot '" + ts + "'");
      const Slot& tsl = b.slots[static_cast<std::size_t>(ti)];
      bool ok = false;
      Stream want{};
      for (const auto& p : input_ports(tsl.kind)) {
        if (p.first == tp) want = p.second, ok = true;
      }
      if (!ok) {
        fail(where + ".to = '" + to + "': a " + kind_name(tsl.kind) + " has no input port '" +
             tp + "' (route to a missing port)");
      }
      if (want != st) {
        fail(where + ": '" + from + "' carries " + stream_name(st) + " beats but '" + to +
             "' takes " + stream_name(want) + " beats");
      }
      const auto it = driver.find(to);
      if (it != driver.end()) {
        fail(where + ".to = '" + to + "' has two drivers: '" + it->second + "' and '" + from + "'");
      }
      driver[to] = from;
      succ[r.from_slot].push_back(ts);
    }
  }
  // every input is driven, every output routed
  for (const Slot& s : b.slots) {
    for (const auto& p : input_ports(s.kind)) {
      if (s.kind == Kind::Merge) continue;
      if (!driver.count(s.name + "." + p.first)) {
        fail("input '" + s.name + "." + p.first + "' has no driver (add a crossbar route to it)");
      }
    }
    for (const auto& p : output_ports(s.kind)) {
      if (!driven_outputs.count(s.name + "." + p.first)) {
        fail("output '" + s.name + "." + p.first + "' is not routed anywhere");
      }
    }
  }
  // loops (depth-first search over the slot graph)
  {
    std::map<std::string, int> state;
    std::vector<std::string> path;
    std::function<void(const std::string&)> dfs = [&](const std::string& n) {
      state[n] = 1;
      path.push_back(n);
      for (const auto& m : succ[n]) {
        if (state[m] == 1) {
          std::string loop;
          bool on = false;
          for (const auto& p : path) {
            if (p == m) on = true;
            if (on) loop += p + " -> ";
          }
          fail("the routes form a loop: " + loop + m);
        }
        if (state[m] == 0) dfs(m);
      }
      path.pop_back();
      state[n] = 2;
    };
    for (const Slot& s : b.slots) {
      if (state[s.name] == 0) dfs(s.name);
    }
  }
  // ---- matching parameters: resolved from the gc along the chain, consistent everywhere
  auto upstream = [&](const Slot& s) -> Slot* {
    const auto it = driver.find(s.name + ".in");
    if (it == driver.end()) return nullptr;
    return &b.slots[static_cast<std::size_t>(b.slot_index(it->second.substr(0, it->second.find('.'))))];
  };
  const int D = b.params.disparities, H = b.height;
  for (Kind k : {Kind::Gc, Kind::Sad, Kind::Ssad, Kind::MinFind}) {
    for (Slot& s : b.slots) {
      if (s.kind != k) continue;
      const std::string w = "slots." + s.name;
      if (k == Kind::Gc) {
        if (s.lanes == 0) s.lanes = 8;
        if (s.d0 == -1) s.d0 = 0, s.d1 = D;
        if (s.y0 == -1) s.y0 = 0, s.y1 = H;
      } else {
        const Slot* u = upstream(s);
        if (s.lanes == 0) s.lanes = u->lanes;
        if (s.d0 == -1) s.d0 = u->d0, s.d1 = u->d1;
        if (s.y0 == -1) s.y0 = u->y0, s.y1 = u->y1;
        if (s.lanes != u->lanes) {
          fail(w + ".lanes = " + std::to_string(s.lanes) + " differs from its input '" +
               u->name + "' (" + std::to_string(u->lanes) + ")");
        }
        if (s.d0 != u->d0 || s.d1 != u->d1) {
          fail(w + ".disparities = [" + std::to_string(s.d0) + ", " + std::to_string(s.d1) +
               ") differs from its input '" + u->name + "' ([" + std::to_string(u->d0) + ", " +
               std::to_string(u->d1) + "))");
        }
        if (s.y0 != u->y0 || s.y1 != u->y1) {
          fail(w + ".stripe = [" + std::to_string(s.y0) + ", " + std::to_string(s.y1) +
               ") differs from its input '" + u->name + "'");
        }
      }
      range(w + ".lanes", s.lanes, 1, 16);
      if (!(s.d0 >= 0 && s.d0 < s.d1 && s.d1 <= D)) {
        fail(w + ".disparities = [" + std::to_string(s.d0) + ", " + std::to_string(s.d1) +
             ") is not a non-empty sub-range of [0, " + std::to_string(D) + ")");
      }
      if (!(s.y0 >= 0 && s.y0 < s.y1 && s.y1 <= H)) {
        fail(w + ".stripe = [" + std::to_string(s.y0) + ", " + std::to_string(s.y1) +
             ") is not a non-empty row range of [0, " + std::to_string(H) + ")");
      }
    }
  }
  // ---- coverage: the min-finders tile disparities x rows exactly once
  std::vector<const Slot*> mfs;
  for (const Slot& s : b.slots) {
    if (s.kind == Kind::MinFind) mfs.push_back(&s);
  }
  if (mfs.empty()) fail("the board has no min_find module");
  {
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
  }
  const bool split = mfs.size() > 1;
  // min-finders feed the merge when there are several, the dsp link when there is one
  for (const Slot* s : mfs) {
    const auto& r = std::find_if(b.routes.begin(), b.routes.end(),
                                 [&](const Route& x) { return x.from_slot == s->name; });
    for (const auto& [ts, tp] : r->to) {
      const Kind tk = b.slot(ts).kind;
      if (split && tk != Kind::Merge) {
        fail("'" + s->name + ".out' goes to '" + ts + "." + tp +
             "' but a board with several min_find modules must merge them (route to a merge)");
      }
    }
  }
  if (split && n_merge != 1) fail("a board with several min_find modules needs a merge module");
  if (!split && n_merge != 0) fail("a merge module needs several min_find modules");
  // link width
  for (std::size_t i = 0; i < b.routes.size(); ++i) {
    const Route& r = b.routes[i];
    const Slot& fs = b.slot(r.from_slot);
    const Stream st = output_ports(fs.kind).front().second;
    const int lanes = fs.lanes > 0 ? fs.lanes : 1;
    const int bits = beat_bits(st, b.cameras, lanes, split && st == Stream::MinFind &&
                                                         fs.kind == Kind::MinFind);
    if (bits > b.link_width) {
      fail("crossbar.link_width = " + std::to_string(b.link_width) +
           " bits is too narrow for the " + stream_name(st) + " stream of '" + r.from_slot +
           "." + r.from_port + "' (" + std::to_string(bits) + " bits per beat)");
    }
  }
}

std::string apply_overrides(const std::string& text,
                            const std::vector<std::pair<std::string, std::string>>& kv) {
  YAML::Node root = YAML::Load(text);
  for (const auto& [key, value] : kv) {
    std::vector<std::string> parts;
    std::stringstream ss(key);
    std::string p;
    while (std::getline(ss, p, '.')) parts.push_back(p);
    if (parts.size() < 2) fail("--set " + key + ": expected section.field (e.g. cameras.width)");
    YAML::Node n = root;
    if (parts[0] == "slots") {
      if (parts.size() != 3) fail("--set " + key + ": expected slots.<name>.<field>");
      YAML::Node sl = root["slots"];
      bool found = false;
      for (std::size_t i = 0; i < sl.size(); ++i) {
        if (sl[i]["name"].as<std::string>() == parts[1]) {
          YAML::Node s = sl[i];
          s[parts[2]] = YAML::Load(value);
          found = true;
        }
      }
      if (!found) fail("--set " + key + ": no slot '" + parts[1] + "'");
      continue;
    }
    std::vector<YAML::Node> chain{root};
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node next = chain.back()[parts[i]];
      chain.push_back(next);
    }
    YAML::Node last = chain.back();
    last[parts.back()] = YAML::Load(value);
  }
  YAML::Emitter e;
  e << root;
  return e.c_str();
}

}  // namespace sm::board
