// SPDX-License-Identifier: MIT
// Board configuration: YAML parsing and validation (docs/board.md). yaml-cpp only, no SystemC.
#include "sm/board/config.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace sm::board {
namespace {

[[noreturn]] void fail(const std::string& msg) { throw std::invalid_argument(msg); }

/// A number in a message: integers in full ("1048576"), others with up to 10 significant digits.
std::string num(double v) {
  char buf[40];
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e18) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.10g", v);
  }
  return buf;
}

/// A value as a message shows it: a scalar as written ('' when empty), a YAML null as `null`, a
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
  if (where == "slots" && entry.IsMap() && entry["name"].IsScalar() &&
      !entry["name"].Scalar().empty()) {
    return "slots." + entry["name"].Scalar();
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
        const std::string lines = it->second == at ? "line " + std::to_string(at)
                                                   : "lines " + std::to_string(it->second) +
                                                         " and " + std::to_string(at);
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

/// A documented integer range: values outside it are refused, printed as integers.
struct Range {
  std::int64_t lo, hi;
};
constexpr Range kFrames{1, 1000};
constexpr Range kWatchdog{1, 1'000'000'000'000};
constexpr Range kWidth{1, limits::kMaxWidth}, kHeight{1, limits::kMaxHeight};
constexpr Range kBlank{0, 100000};
constexpr Range kDepth{1, 1 << 20};
constexpr Range kLinkWidth{1, 1 << 16};
constexpr Range kLatency{0, 1000};
constexpr Range kLanes{1, 16};
constexpr Range kChains{1, 16};
constexpr Range kTablePorts{1, 1 + 16 * (limits::kMaxCameras - 1)};  // a beat's reads at most
constexpr Range kStallAfter{0, std::int64_t{1} << 50};
constexpr Range kMinDisparity{-1000, 1000};
constexpr double kMinLink = 0.001, kMaxLink = 1e6;  // link_mbytes_s

std::int64_t in_range(const std::string& field, std::int64_t v, Range r) {
  if (v < r.lo || v > r.hi) {
    fail(field + " = " + std::to_string(v) + " is out of range [" + std::to_string(r.lo) + ", " +
         std::to_string(r.hi) + "]");
  }
  return v;
}

/// A documented range of a real-valued field.
void in_range(const std::string& field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    fail(field + " = " + num(v) + " is out of range [" + num(lo) + ", " + num(hi) + "]");
  }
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
  const int chains = opt_int(m, "chains", "matching", kChains).value_or(1);
  const std::string split = opt_text(m, "split", "matching").value_or("disparity");
  if (split != "disparity" && split != "stripe") {
    fail("matching.split = '" + split + "' is not 'disparity' or 'stripe'");
  }
  const int lanes = opt_int(m, "lanes", "matching", kLanes).value_or(8);
  const int table_ports = opt_int(m, "table_ports", "matching", kTablePorts).value_or(0);
  const std::optional<int> depth = opt_int(m, "fifo_depth", "matching", kDepth);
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
    b.slots.push_back(gc);
    Slot sad = gc, ssad = gc, mf = gc;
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

namespace {

void parse_board_section(const YAML::Node& root, Board& b) {
  const YAML::Node bd = root["board"];
  if (!bd.IsDefined()) fail("board is required (board.clock_mhz at least)");
  allow_keys(bd, "board", {"clock_mhz", "frames", "watchdog_cycles"});
  b.clock_mhz = required(opt_number(bd, "clock_mhz", "board"), "board.clock_mhz");
  b.frames = opt_int(bd, "frames", "board", kFrames).value_or(3);
  if (const auto n = given(bd, "watchdog_cycles", "board")) {
    b.watchdog_cycles = static_cast<std::uint64_t>(
        in_range("board.watchdog_cycles", to_integer(*n, "board.watchdog_cycles"), kWatchdog));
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
    allow_keys(pl, "pipeline",
               {"disparities", "window", "log_size", "log_sigma", "compress_scale",
                "min_disparity"});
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
                "table_ports", "stall_after", "link_mbytes_s"});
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
             {"name", "board", "cameras", "pipeline", "fifo_depth", "crossbar", "slots",
              "matching"});
  Board b;
  b.source = source;
  b.name = opt_text(root, "name", "").value_or(source);
  parse_board_section(root, b);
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

/// Names, implementations and the parameters that apply to each kind; the counts of the kinds.
void check_slots(Board& b) {
  std::set<std::string> names;
  std::map<Kind, int> n;
  for (Slot& s : b.slots) {
    const std::string w = "slots." + s.name;
    if (s.name.empty() || s.name.find('.') != std::string::npos) {
      fail("slots.name = '" + s.name + "' is empty or contains '.'");
    }
    if (!names.insert(s.name).second) fail("slots.name = '" + s.name + "' is used twice");
    if (s.impl != "model" && s.impl != "rtl") {
      fail(w + ".impl = '" + s.impl + "' is not 'model' or 'rtl'");
    }
    if (s.impl == "rtl" && s.kind != Kind::Front && s.kind != Kind::Sad &&
        s.kind != Kind::Ssad && s.kind != Kind::MinFind) {
      fail(w + ".impl = 'rtl': only front, sad, ssad and min_find have an RTL wrapper");
    }
    if (s.given.fifo_depth) in_range(w + ".fifo_depth", *s.given.fifo_depth, kDepth);
    s.fifo_depth = s.given.fifo_depth.value_or(b.fifo_depth);
    ++n[s.kind];
    const Slot::Given& g = s.given;
    if (!is_matching(s.kind) && (g.lanes || g.disparities || g.stripe)) {
      fail(w + ": lanes / disparities / stripe apply only to gc, sad, ssad, min_find");
    }
    // 0: not given (a board file cannot give 0)
    if (s.table_ports != 0) {
      if (s.kind != Kind::Gc) fail(w + ".table_ports applies only to gc");
      in_range(w + ".table_ports", s.table_ports, kTablePorts);
    }
    if ((s.stall_after || s.link_mbytes_s != 0) && s.kind != Kind::DspLink) {
      fail(w + ".stall_after / link_mbytes_s apply only to dsp_link");
    }
    if (s.stall_after) in_range(w + ".stall_after", *s.stall_after, kStallAfter);
    if (s.link_mbytes_s != 0) {
      in_range(w + ".link_mbytes_s", s.link_mbytes_s, kMinLink, kMaxLink);
    }
  }
  const auto exactly_one = [&](Kind k) {
    if (n[k] != 1) {
      fail(std::string("the board needs exactly one ") + kind_name(k) + " (has " +
           std::to_string(n[k]) + ")");
    }
  };
  exactly_one(Kind::Digitizer);
  exactly_one(Kind::Front);
  exactly_one(Kind::DspLink);
  if (n[Kind::Merge] > 1) {
    fail("the board has " + std::to_string(n[Kind::Merge]) + " merge modules (at most 1)");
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
        fail(where + ".to = '" + to + "': a " + kind_name(tsl.kind) + " has no input port '" +
             tp + "' (route to a missing port)");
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
      if (s.kind != Kind::Merge && !gr.driver.count(s.name + "." + p.first)) {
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
      fail(w + ".disparities = " + range_text(s.d0, s.d1) + " differs from its input '" +
           u->name + "' (" + range_text(dis.first, dis.second) + ")");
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
           " bits is too narrow for the " + stream_name(st) + " stream of '" + r.from_slot +
           "." + r.from_port + "' (" + std::to_string(bits) + " bits per beat)");
    }
  }
}

}  // namespace

void validate(Board& b) {
  check_scalars(b);
  check_slots(b);
  const Graph gr = check_routes(b);
  check_loops(b, gr);
  // matching parameters: resolved from the gc along each chain (kind by kind: every input of a
  // kind is resolved before it), consistent everywhere
  for (Kind k : {Kind::Gc, Kind::Sad, Kind::Ssad, Kind::MinFind}) {
    for (Slot& s : b.slots) {
      if (s.kind != k) continue;
      const Slot* u = nullptr;
      if (k != Kind::Gc) {
        const std::string& from = gr.driver.at(s.name + ".in");
        u = &b.slot(from.substr(0, from.find('.')));
      }
      resolve_matching(s, u, b.params.disparities, b.height);
    }
  }
  int n_merge = 0;
  for (const Slot& s : b.slots) n_merge += s.kind == Kind::Merge;
  check_coverage(b, n_merge);
  check_link_width(b);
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
      if (sl[i].IsMap() && sl[i]["name"].IsScalar() && sl[i]["name"].Scalar() == parts[1]) {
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
