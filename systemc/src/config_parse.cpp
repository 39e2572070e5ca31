// SPDX-License-Identifier: MIT
// Board configuration: reading the YAML board file, the `matching` shorthand and --set overrides
// (docs/board.md). The checks are in config_check.cpp.
#include "sm/board/config.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

#include <yaml-cpp/yaml.h>

#include "config_util.hpp"
#include "sm/board/cost.hpp"
#include "sm/board/kinds.hpp"

namespace sm::board {
namespace {

using namespace cfg;

/// map or a list in flow style.
std::string shown(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsScalar()) return n.Scalar().empty() ? "''" : n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

/// The path of field `key` in the map at `where` ("" at the top level).
std::string path(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

/// The path of entry i of the list at `where`: `slots.<name>` for a slot with a name.
std::string entry_path(const std::string& where, std::size_t i, const YAML::Node& entry) {
  // a const lookup of a missing key gives an invalid node, on which IsScalar() throws
  const YAML::Node name = entry.IsMap() ? entry["name"] : YAML::Node();
  if (where == "slots" && name.IsDefined() && name.IsScalar() && !name.Scalar().empty()) {
    return "slots." + name.Scalar();
  }
  return where + "[" + std::to_string(i) + "]";
}

/// Refuses a key given twice in any map of the document (yaml-cpp would silently keep the first).
void refuse_duplicates(const YAML::Node& n, const std::string& where) {
  if (n.IsMap()) {
    std::map<std::string, int> line;
    for (const auto& kv : n) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : shown(kv.first);
      const int at = kv.first.Mark().line + 1;
      const auto [it, fresh] = line.emplace(k, at);
      if (!fresh) {
        const std::string lines =
            it->second == at ? "line " + std::to_string(at)
                             : "lines " + std::to_string(it->second) + " and " + std::to_string(at);
        fail(path(where, k) + " = " + shown(kv.second) + " is given twice (" + lines +
             "): give each field once");
      }
      refuse_duplicates(kv.second, path(where, k));
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) refuse_duplicates(n[i], entry_path(where, i, n[i]));
  }
}

void allow_keys(const YAML::Node& map, const std::string& where, std::set<std::string> keys) {
  if (!map.IsMap()) fail(where + " = " + shown(map) + " is not a map");
  for (const auto& kv : map) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : shown(kv.first);
    if (!keys.count(k)) {
      std::string list;
      for (const auto& a : keys) list += (list.empty() ? "" : ", ") + a;
      fail(path(where, k) + " is not a known field (known: " + list + ")");
    }
  }
}

// ---- typed values: every reader refuses a YAML null, an empty string and a wrong type

/// map[key] if the key is given; refuses a null value (`~`, `null` or nothing after the colon).
std::optional<YAML::Node> given(const YAML::Node& map, const std::string& key,
                                const std::string& where) {
  const YAML::Node n = map[key];
  if (!n.IsDefined()) return std::nullopt;
  if (n.IsNull()) {
    fail(path(where, key) + " = null has no value (give a value or leave the field out)");
  }
  return n;
}

/// A decimal integer (an optional sign and digits, no leading zero, no 0x / octal / exponent).
std::int64_t to_integer(const YAML::Node& n, const std::string& field) {
  const std::string t = n.IsScalar() ? n.Scalar() : std::string();
  const std::size_t i = !t.empty() && (t[0] == '+' || t[0] == '-') ? 1 : 0;
  const bool digits = i < t.size() && std::all_of(t.begin() + static_cast<long>(i), t.end(),
                                                  [](char c) { return std::isdigit(c) != 0; });
  if (!n.IsScalar() || !digits) fail(field + " = " + shown(n) + " is not an integer");
  if (t.size() > i + 1 && t[i] == '0') {
    fail(field + " = " + t + " is not a decimal integer (no leading zeros)");
  }
  std::int64_t v = 0;
  const auto r = std::from_chars(t.data() + (t[0] == '+' ? 1 : 0), t.data() + t.size(), v);
  if (r.ec != std::errc()) fail(field + " = " + t + " is out of range (too large)");
  return v;
}

/// A finite number.
double to_number(const YAML::Node& n, const std::string& field) {
  double v = 0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "not a scalar");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(field + " = " + shown(n) + " is not a number");
  }
  if (!std::isfinite(v)) fail(field + " = " + shown(n) + " is not a finite number");
  return v;
}

/// A non-empty string.
std::string to_text(const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) fail(field + " = " + shown(n) + " is not a string");
  if (n.Scalar().empty()) fail(field + " = '' is empty");
  return n.Scalar();
}

/// An integer field within r, if given.
std::optional<int> opt_int(const YAML::Node& map, const std::string& key, const std::string& where,
                           Range r) {
  const auto n = given(map, key, where);
  if (!n) return std::nullopt;
  return static_cast<int>(in_range(path(where, key), to_integer(*n, path(where, key)), r));
}

std::optional<double> opt_number(const YAML::Node& map, const std::string& key,
                                 const std::string& where) {
  const auto n = given(map, key, where);
  if (!n) return std::nullopt;
  return to_number(*n, path(where, key));
}

std::optional<std::string> opt_text(const YAML::Node& map, const std::string& key,
                                    const std::string& where) {
  const auto n = given(map, key, where);
  if (!n) return std::nullopt;
  return to_text(*n, path(where, key));
}

template <typename T>
T required(const std::optional<T>& v, const std::string& field) {
  if (!v) fail(field + " is required");
  return *v;
}

/// [first, end) of two integers, if given.
std::optional<std::pair<int, int>> opt_pair(const YAML::Node& map, const std::string& key,
                                            const std::string& where) {
  const auto n = given(map, key, where);
  if (!n) return std::nullopt;
  const std::string field = path(where, key);
  if (!n->IsSequence() || n->size() != 2) fail(field + " = " + shown(*n) + " is not [first, end)");
  const Range any{std::numeric_limits<int>::min(), std::numeric_limits<int>::max()};
  std::array<int, 2> v{};
  for (std::size_t i = 0; i < 2; ++i) {
    v[i] = static_cast<int>(in_range(field, to_integer((*n)[i], field), any));
  }
  return std::pair{v[0], v[1]};
}

/// The kind named `s` in the table of module kinds.
Kind kind_of(const std::string& s, const std::string& where) {
  const KindInfo* k = find_kind(s);
  if (k == nullptr) {
    fail(where + ".module = '" + s + "' is not a known module (" +
         kind_names([](const KindInfo&) { return true; }) + ")");
  }
  return k->kind;
}

std::pair<std::string, std::string> port_ref(const std::string& text, const std::string& where) {
  const auto dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size()) {
    fail(where + " = '" + text + "' is not of the form slot.port");
  }
  return {text.substr(0, dot), text.substr(dot + 1)};
}

/// The `matching:` shorthand: generates the whole topology.
void expand_matching(const YAML::Node& m, Board& b) {
  allow_keys(m, "matching", {"chains", "split", "lanes", "table_ports", "fifo_depth", "table"});
  const int chains = opt_int(m, "chains", "matching", kChains).value_or(1);
  const std::string split = opt_text(m, "split", "matching").value_or("disparity");
  if (split != "disparity" && split != "stripe") {
    fail("matching.split = '" + split + "' is not 'disparity' or 'stripe'");
  }
  const int lanes = opt_int(m, "lanes", "matching", kLanes).value_or(8);
  const int table_ports = opt_int(m, "table_ports", "matching", kTablePorts).value_or(0);
  const std::optional<int> depth = opt_int(m, "fifo_depth", "matching", kDepth);
  const std::optional<std::string> table = opt_text(m, "table", "matching");
  if (table && *table != "full" && *table != "compact") {
    fail("matching.table = '" + *table + "' is not 'full' or 'compact'");
  }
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
    gc.given.lanes = lanes;
    gc.table_ports = table_ports;
    gc.given.fifo_depth = depth;
    if (split == "disparity") {
      gc.given.disparities = {D * k / parts, D * (k + 1) / parts};
      gc.given.stripe = {0, H};
    } else {
      gc.given.disparities = {0, D};
      gc.given.stripe = {H * k / parts, H * (k + 1) / parts};
    }
    Slot sad = gc, ssad = gc, mf = gc;
    gc.given.table = table;
    b.slots.push_back(gc);
    sad.table_ports = ssad.table_ports = mf.table_ports = 0;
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

void parse_board_section(const YAML::Node& root, Board& b) {
  const YAML::Node bd = root["board"];
  if (!bd.IsDefined()) fail("board is required (board.clock_mhz at least)");
  allow_keys(bd, "board", {"clock_mhz", "frames", "watchdog_cycles", "device"});
  b.clock_mhz = required(opt_number(bd, "clock_mhz", "board"), "board.clock_mhz");
  b.frames = opt_int(bd, "frames", "board", kFrames).value_or(3);
  if (const auto n = given(bd, "watchdog_cycles", "board")) {
    b.watchdog_cycles = static_cast<std::uint64_t>(
        in_range("board.watchdog_cycles", to_integer(*n, "board.watchdog_cycles"), kWatchdog));
  }
  if (const auto d = opt_text(bd, "device", "board")) {
    b.device = device_named("board.device", *d).name;
  }
}

void parse_reference(const YAML::Node& root, Board& b) {
  const YAML::Node r = root["reference"];
  if (!r.IsDefined()) return;
  allow_keys(r, "reference", {"what", "power_w", "note"});
  Board::Reference ref;
  ref.what = required(opt_text(r, "what", "reference"), "reference.what");
  ref.power_w = required(opt_number(r, "power_w", "reference"), "reference.power_w");
  in_range("reference.power_w", ref.power_w, 1e-3, 1e6);
  ref.note = opt_text(r, "note", "reference").value_or("");
  b.reference = ref;
}

void parse_memory(const YAML::Node& root, Board& b) {
  const YAML::Node m = root["memory"];
  if (!m.IsDefined()) return;
  if (!m.IsSequence()) fail("memory = " + shown(m) + " is not a list of table memories");
  for (std::size_t i = 0; i < m.size(); ++i) {
    const YAML::Node e = m[i];
    const std::string w = "memory[" + std::to_string(i) + "]";
    allow_keys(e, w, {"gc", "kind", "size_mbytes", "mbytes_s", "nj_per_access"});
    TableMemory t;
    const std::string gc = required(opt_text(e, "gc", w), w + ".gc");
    t.kind = required(opt_text(e, "kind", w), w + ".kind");
    if (t.kind != "on-chip" && t.kind != "external") {
      fail(w + ".kind = '" + t.kind + "' is not 'on-chip' or 'external'");
    }
    t.size_mbytes = required(opt_number(e, "size_mbytes", w), w + ".size_mbytes");
    in_range(w + ".size_mbytes", t.size_mbytes, 1e-6, 1e9);
    t.mbytes_s = required(opt_number(e, "mbytes_s", w), w + ".mbytes_s");
    in_range(w + ".mbytes_s", t.mbytes_s, kMinLink, 1e9);
    t.nj_per_access = required(opt_number(e, "nj_per_access", w), w + ".nj_per_access");
    in_range(w + ".nj_per_access", t.nj_per_access, 0.0, 1e6);
    b.memories.push_back({gc, t});
  }
}

void parse_cameras(const YAML::Node& root, Board& b) {
  const YAML::Node cam = root["cameras"];
  if (!cam.IsDefined()) fail("cameras is required");
  allow_keys(cam, "cameras",
             {"count", "width", "height", "pixel_clock_mhz", "h_blank", "v_blank", "mode"});
  const Range cams{limits::kMinCameras, limits::kMaxCameras};
  b.cameras = required(opt_int(cam, "count", "cameras", cams), "cameras.count");
  b.width = required(opt_int(cam, "width", "cameras", kWidth), "cameras.width");
  b.height = required(opt_int(cam, "height", "cameras", kHeight), "cameras.height");
  b.pixel_clock_mhz =
      required(opt_number(cam, "pixel_clock_mhz", "cameras"), "cameras.pixel_clock_mhz");
  b.h_blank = opt_int(cam, "h_blank", "cameras", kBlank).value_or(0);
  b.v_blank = opt_int(cam, "v_blank", "cameras", kBlank).value_or(0);
  b.camera_mode = opt_text(cam, "mode", "cameras").value_or("trigger");
}

void parse_pipeline(const YAML::Node& root, Board& b) {
  const YAML::Node pl = root["pipeline"];
  if (pl.IsDefined()) {
    allow_keys(
        pl, "pipeline",
        {"disparities", "window", "log_size", "log_sigma", "compress_scale", "min_disparity"});
    const Range any{std::numeric_limits<int>::min(), std::numeric_limits<int>::max()};
    PipelineParams& p = b.params;
    p.disparities = opt_int(pl, "disparities", "pipeline", any).value_or(p.disparities);
    p.window = opt_int(pl, "window", "pipeline", any).value_or(p.window);
    p.log_size = opt_int(pl, "log_size", "pipeline", any).value_or(p.log_size);
    p.log_sigma = opt_number(pl, "log_sigma", "pipeline").value_or(p.log_sigma);
    p.compress_scale = opt_int(pl, "compress_scale", "pipeline", any).value_or(p.compress_scale);
    b.min_disparity = opt_int(pl, "min_disparity", "pipeline", kMinDisparity).value_or(0);
  }
  b.params.num_cameras = b.cameras;
  b.params.width = b.width;
  b.params.height = b.height;
}

void parse_slots(const YAML::Node& root, Board& b) {
  const YAML::Node sl = root["slots"];
  if (!sl.IsDefined()) fail("slots is required (a list of modules)");
  if (!sl.IsSequence()) fail("slots = " + shown(sl) + " is not a list of modules");
  for (std::size_t i = 0; i < sl.size(); ++i) {
    const YAML::Node s = sl[i];
    const std::string where = "slots[" + std::to_string(i) + "]";
    allow_keys(s, where,
               {"name", "module", "impl", "fifo_depth", "lanes", "disparities", "stripe",
                "table_ports", "table", "stall_after", "link_mbytes_s"});
    Slot slot;
    slot.name = required(opt_text(s, "name", where), where + ".name");
    const std::string w = "slots." + slot.name;
    slot.kind = kind_of(required(opt_text(s, "module", w), w + ".module"), w);
    slot.impl = opt_text(s, "impl", w).value_or("model");
    slot.given.fifo_depth = opt_int(s, "fifo_depth", w, kDepth);
    slot.given.lanes = opt_int(s, "lanes", w, kLanes);
    slot.given.disparities = opt_pair(s, "disparities", w);
    slot.given.stripe = opt_pair(s, "stripe", w);
    slot.table_ports = opt_int(s, "table_ports", w, kTablePorts).value_or(0);
    slot.given.table = opt_text(s, "table", w);
    if (const auto n = given(s, "stall_after", w)) {
      const std::string f = w + ".stall_after";
      slot.stall_after = in_range(f, to_integer(*n, f), kStallAfter);
    }
    if (const auto v = opt_number(s, "link_mbytes_s", w)) {
      in_range(w + ".link_mbytes_s", *v, kMinLink, kMaxLink);
      slot.link_mbytes_s = *v;
    }
    b.slots.push_back(slot);
  }
}

void parse_routes(const YAML::Node& xb, Board& b) {
  if (!xb.IsDefined() || !xb["routes"].IsDefined()) {
    fail("crossbar.routes is required (which output port feeds which input ports)");
  }
  const YAML::Node rs = xb["routes"];
  if (!rs.IsSequence()) fail("crossbar.routes = " + shown(rs) + " is not a list of routes");
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const std::string where = "crossbar.routes[" + std::to_string(i) + "]";
    allow_keys(rs[i], where, {"from", "to"});
    Route r;
    std::tie(r.from_slot, r.from_port) =
        port_ref(required(opt_text(rs[i], "from", where), where + ".from"), where + ".from");
    const YAML::Node to = required(given(rs[i], "to", where), where + ".to");
    std::vector<std::string> targets;
    if (to.IsScalar()) {
      targets.push_back(to_text(to, where + ".to"));
    } else if (to.IsSequence()) {
      for (const auto& t : to) targets.push_back(to_text(t, where + ".to"));
    } else {
      fail(where + ".to = " + shown(to) + " is not a port or a list of ports");
    }
    if (targets.empty()) fail(where + ".to = [] is empty");
    for (const auto& t : targets) r.to.push_back(port_ref(t, where + ".to"));
    b.routes.push_back(r);
  }
}

/// One schedule entry: region [x0, y0, width, height], planes [first, count], row_offset16 (one
/// number for every row, or a list of one per row); each field not given: the whole frame.
FrameConfig parse_frame(const YAML::Node& e, const std::string& w, const Board& b) {
  allow_keys(e, w, {"region", "planes", "row_offset16"});
  FrameConfig fc = FrameConfig::whole(b.width, b.height, b.params.disparities);
  const Range any{std::numeric_limits<int>::min(), std::numeric_limits<int>::max()};
  auto ints = [&](const YAML::Node& n, const std::string& f, std::size_t count) {
    if (!n.IsSequence() || n.size() != count) {
      fail(f + " = " + shown(n) + " is not a list of " + std::to_string(count) + " integers");
    }
    std::vector<int> v;
    for (std::size_t i = 0; i < count; ++i) {
      v.push_back(static_cast<int>(in_range(f, to_integer(n[i], f), any)));
    }
    return v;
  };
  if (const auto r = given(e, "region", w)) {
    const auto v = ints(*r, w + ".region", 4);
    fc.x0 = v[0], fc.y0 = v[1], fc.width = v[2], fc.height = v[3];
  }
  if (const auto p = given(e, "planes", w)) {
    const auto v = ints(*p, w + ".planes", 2);
    fc.first = v[0], fc.planes = v[1];
  }
  if (const auto o = given(e, "row_offset16", w)) {
    const std::string f = w + ".row_offset16";
    const Range off{0, kMaxRowOffset16};
    if (o->IsScalar()) {
      const int v = static_cast<int>(in_range(f, to_integer(*o, f), off));
      fc.row_offset16.assign(static_cast<std::size_t>(b.height), v);
    } else {
      if (!o->IsSequence() || o->size() != static_cast<std::size_t>(b.height)) {
        fail(f + " = " + shown(*o) + " is not one number or a list of one per row (" +
             std::to_string(b.height) + ")");
      }
      for (std::size_t y = 0; y < o->size(); ++y) {
        const std::string fy = f + "[" + std::to_string(y) + "]";
        fc.row_offset16.push_back(static_cast<int>(in_range(fy, to_integer((*o)[y], fy), off)));
      }
    }
  }
  return fc;
}

void parse_schedule(const YAML::Node& root, Board& b) {
  const YAML::Node s = root["schedule"];
  if (!s.IsDefined()) return;
  if (!s.IsSequence() || s.size() == 0) {
    fail("schedule = " + shown(s) + " is not a non-empty list of frame configurations");
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::string w = "schedule[" + std::to_string(i) + "]";
    FrameConfig fc = parse_frame(s[i], w, b);
    try {
      fc.validate(b.width, b.height, b.params.disparities, b.cameras);
    } catch (const std::invalid_argument& e) {
      fail(w + ": " + e.what());
    }
    b.schedule.push_back(std::move(fc));
  }
}

}  // namespace

Board parse_board(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) fail(source + ": the board file must be a YAML map");
  refuse_duplicates(root, "");
  allow_keys(root, "board file",
             {"name", "board", "cameras", "pipeline", "fifo_depth", "crossbar", "slots", "matching",
              "reference", "memory", "schedule"});
  Board b;
  b.source = source;
  b.name = opt_text(root, "name", "").value_or(source);
  parse_board_section(root, b);
  parse_reference(root, b);
  parse_memory(root, b);
  parse_cameras(root, b);
  parse_pipeline(root, b);
  b.fifo_depth = opt_int(root, "fifo_depth", "", kDepth).value_or(4);
  const YAML::Node xb = root["crossbar"];
  if (xb.IsDefined()) {
    allow_keys(xb, "crossbar", {"link_width", "latency", "routes"});
    b.link_width = opt_int(xb, "link_width", "crossbar", kLinkWidth).value_or(512);
    b.link_latency = opt_int(xb, "latency", "crossbar", kLatency).value_or(0);
  }
  // The checks that the shorthand needs come first.
  in_range("pipeline.disparities", b.params.disparities,
           Range{limits::kMinDisparities, limits::kMaxDisparities});
  const YAML::Node m = root["matching"];
  if (m.IsDefined()) {
    if (root["slots"].IsDefined() || (xb.IsDefined() && xb["routes"].IsDefined())) {
      fail("matching (the shorthand) and slots / crossbar.routes exclude each other");
    }
    expand_matching(m, b);
  } else {
    parse_slots(root, b);
    parse_routes(xb, b);
  }
  parse_schedule(root, b);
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

namespace {

/// The node at parts[0 .. n) of root (maps only), for an override of `key`.
YAML::Node walk(YAML::Node root, const std::vector<std::string>& parts, std::size_t n,
                const std::string& key) {
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i < n; ++i) {
    chain.push_back(chain.back()[parts[i]]);
    const YAML::Node& c = chain.back();
    if (c.IsDefined() && !c.IsNull() && !c.IsMap()) {
      fail("--set " + key + ": " + parts[i] + " = " + shown(c) + " is not a map of fields");
    }
  }
  return chain.back();
}

/// One override: key (a dotted path) = value (YAML text).
void apply_override(YAML::Node root, const std::string& key, const std::string& value) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string p;
  while (std::getline(ss, p, '.')) parts.push_back(p);
  if (parts.empty() || key.back() == '.' ||
      std::any_of(parts.begin(), parts.end(), [](const std::string& x) { return x.empty(); })) {
    fail("--set " + key + ": expected field or section.field (e.g. cameras.width)");
  }
  if (value.find_first_not_of(" \t") == std::string::npos) {
    fail(key + " = '" + value + "' (--set) is empty: give a value");
  }
  YAML::Node v;
  try {
    v = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    fail(key + " = '" + value + "' (--set) is not a YAML value: " + e.msg);
  }
  if (parts[0] == "slots") {
    if (parts.size() != 3) fail("--set " + key + ": expected slots.<name>.<field>");
    YAML::Node sl = root["slots"];
    bool found = false;
    for (std::size_t i = 0; sl.IsSequence() && i < sl.size(); ++i) {
      const YAML::Node name = sl[i].IsMap() ? YAML::Node(sl[i]["name"]) : YAML::Node();
      if (name.IsDefined() && name.IsScalar() && name.Scalar() == parts[1]) {
        sl[i][parts[2]] = v;
        found = true;
      }
    }
    if (!found) fail("--set " + key + ": no slot '" + parts[1] + "'");
    return;
  }
  YAML::Node last = walk(root, parts, parts.size() - 1, key);
  last[parts.back()] = v;
}

}  // namespace

std::string apply_overrides(const std::string& text,
                            const std::vector<std::pair<std::string, std::string>>& kv) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail("the board file is not valid YAML: " + std::string(e.what()));
  }
  if (!root.IsMap()) fail("the board file must be a YAML map");
  refuse_duplicates(root, "");  // with the file's line numbers
  try {
    for (const auto& [key, value] : kv) apply_override(root, key, value);
  } catch (const YAML::Exception& e) {
    fail("--set: " + std::string(e.what()));
  }
  YAML::Emitter e;
  e << root;
  return e.c_str();
}

}  // namespace sm::board
