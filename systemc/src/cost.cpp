// SPDX-License-Identifier: MIT
// The cost of a board after a run (docs/cost.md): per slot the resource estimate of its RTL unit
// and its input FIFOs, on-chip memory bits, table bytes and bandwidth, dynamic energy from the
// run's activity counts, the smallest device; totals, the static power, the report table.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "sm/board/board.hpp"
#include "sm/board/cost.hpp"

namespace sm::board {
std::uint64_t gc_table_bytes(const Board& b, const Slot& s) {
  if (s.compact) return compact_geometry(b, s).bytes();
  const std::uint64_t planes = 1 + std::uint64_t(b.cameras - 1) * std::uint64_t(s.d1 - s.d0);
  return planes * std::uint64_t(b.width) * std::uint64_t(b.height) * 4;
}

double gc_beat_table_bytes(const Board& b, const Slot& s) {
  const double N = b.cameras;
  return s.compact ? 32 + 64 * (N - 1) : (1 + std::max(1, s.lanes) * (N - 1)) * 4;
}

namespace {

using Params = std::map<std::string, double>;

}  // namespace

compact::CompactTable compact_geometry(const Board& b, const Slot& s) {
  const int D = s.d1 - s.d0;
  int t = 0;
  while ((1 << t) < D) ++t;
  return compact::CompactTable(b.width, b.height, b.cameras, D, 6, t);
}

namespace {

/// Energy of one operation of configs/cost/energy.json on the FPGA, pJ.
double pj(const char* op) {
  static const nlohmann::json e = nlohmann::json::parse(kCostEnergyJson);
  return e.at("pj").at(op).get<double>() * e.at("fpga_factor").get<double>();
}

int ceil_log2(int v) {
  int b = 0;
  while ((1 << b) < v) ++b;
  return b;
}

/// A memory that yosys maps to LUT RAM (below 1 Kbit: FIFO slices, small buffers) costs LUTs
/// (RAM32M: 4 LUTs hold 32 x 6 bits), a larger one 36 Kbit blocks.
void add_memory(SlotCost& c, std::uint64_t depth, std::uint64_t width) {
  const std::uint64_t bits = depth * width;
  c.onchip_bits += bits;
  if (bits < 1024) {
    c.res.lut += 4.0 * std::ceil(double(depth) / 32) * std::ceil(double(width) / 6);
  } else {
    c.res.bram36 += bram36_blocks(depth, width);
  }
}

/// The library model and its parameters for slot s, and its memories (analytic, docs/cost.md).
std::string unit_model(const Board& b, const Slot& s, SlotCost& c, Params& p) {
  const int N = b.cameras, W = b.width, H = b.height, P = std::max(1, s.lanes);
  const int D = s.d1 - s.d0, G = (D + P - 1) / P;
  switch (s.kind) {
    case Kind::Front: {
      const int L = b.params.log_size;
      p = {{"NumCams", N}, {"LogSize", L}, {"MaxWidth", W}, {"MaxHeight", H}};
      for (int k = 0; k < N; ++k) {
        for (int r = 0; r < L - 1; ++r) add_memory(c, std::uint64_t(W), 8);  // LoG line memories
        add_memory(c, std::uint64_t(L / 2 + 8), 22);  // the convolver's output FIFO
      }
      return "sm_front";
    }
    case Kind::Gc: {
      p = {{"NumCams", N}, {"Lanes", P}, {"MaxWidth", W}, {"MaxHeight", H}, {"MaxDisp", D}};
      const std::uint64_t store = 2ULL << (ceil_log2(H) + ceil_log2(W));
      for (int k = 0; k < N; ++k) add_memory(c, store, 4);  // double-buffered code frames
      const std::uint64_t out_bits = std::uint64_t(beat_bits(Stream::Gc, N, P, false));
      c.table_bytes = gc_table_bytes(b, s);
      add_memory(c, s.compact ? 11 : 6, out_bits);     // output FIFO, GcFifoDepth (+ Extra)
      add_memory(c, 2ULL * std::uint64_t(H), 15);      // row-offset memory, two banks
      if (s.memory && s.memory->kind == "external") {  // the table is off chip
      } else if (s.compact) {
        const compact::CompactTable t = compact_geometry(b, s);
        for (int k = 0; k < N; ++k) {  // node memories: 2 words per base node, 4 per other node
          add_memory(c, t.nodes_of(k) * (k == 0 ? 2 : 4), 32);
        }
      } else {
        add_memory(c, c.table_bytes / 4, 32);  // the full table, one 32-bit word per entry
      }
      return s.compact ? "sm_gc_compact" : "sm_gc";
    }
    case Kind::Sad: p = {{"NumCams", N}, {"Lanes", P}}; return "sm_sad";
    case Kind::Ssad: {
      p = {{"Lanes", P}, {"MaxWidth", W}, {"MaxHeight", H}, {"MaxDisp", D}};
      const std::uint64_t win = 13, csw = 14, x = std::uint64_t(W) * std::uint64_t(G);
      add_memory(c, x, csw * P);                   // column sums
      add_memory(c, win * x, 11ULL * P);           // SAD history of the window's rows
      add_memory(c, win * G, csw * P);             // column-sum delay line
      add_memory(c, std::uint64_t(G), 18ULL * P);  // horizontal sums
      return "sm_ssad";
    }
    case Kind::MinFind: p = {{"Lanes", P}, {"MaxDisp", D}}; return "sm_min_find";
    default: return "-";
  }
}

/// Dynamic energy per beat of slot s, pJ (operations per beat: docs/cost.md "Energy").
double beat_pj(const Board& b, const Slot& s) {
  const double N = b.cameras, P = std::max(1, s.lanes), L = b.params.log_size;
  const double S = 1 + P * (N - 1);
  switch (s.kind) {
    case Kind::Digitizer: return N * (3 * pj("mul8") + 2 * pj("add8"));
    case Kind::Front:
      return N * (L * L * (pj("mul8") + pj("add32")) + (L - 1) / 8 * pj("sram_small_64b"));
    case Kind::Gc: {  // the table read from its memory (nj_per_access per 64 bits when given)
      const double table = s.memory ? gc_beat_table_bytes(b, s) / 8 * s.memory->nj_per_access * 1e3
                                    : S * 0.5 * pj("sram_large_64b");
      return table + S * (0.25 * pj("sram_small_64b") + 4 * pj("mul8") + 3 * pj("add32"));
    }
    case Kind::Sad: return P * (N - 1) * 2 * pj("add8") + P * (N - 2) * pj("add32");
    case Kind::Ssad: return P * (4 * pj("add32") + 0.75 * pj("sram_small_64b"));
    case Kind::MinFind: return P * pj("add32");
    case Kind::Merge: return 4 * pj("add32");
    case Kind::DspLink: return (beat_bits(Stream::MinFind, 2, 1, false) / 64.0) * pj("dram_64b");
  }
  return 0;
}

/// The destination slot of a FIFO named "from.port->slot.port".
std::string fifo_slot(const std::string& name) {
  const std::string to = name.substr(name.find("->") + 2);
  return to.substr(0, to.find('.'));
}

SlotCost slot_cost(const Board& b, const Slot& s, const Report& r) {
  SlotCost c;
  c.name = s.name;
  c.kind = kind_name(s.kind);
  Params p;
  c.model = unit_model(b, s, c, p);
  if (c.model != "-") c.res += ResourceLibrary::builtin().logic(c.model, p);
  const double frames = std::max(1, r.frames);
  for (const FifoReport& f : r.fifos) {
    if (fifo_slot(f.name) != s.name) continue;
    c.res += ResourceLibrary::builtin().logic(
        "sm_stream_fifo", {{"Width", f.bits}, {"Depth", std::max(2u, f.depth)}});
    add_memory(c, f.depth, std::uint64_t(f.bits));
    c.energy_mj += double(f.beats) * f.bits / 64.0 * 2 * pj("sram_small_64b") * 1e-9 / frames;
  }
  for (const ModuleReport& m : r.modules) {
    if (m.name != s.name) continue;
    // a gc's busy cycles include those it waits for its table memory: count its beats instead
    const double gc_beats =
        s.kind == Kind::Gc ? double(lane_groups(s)) * b.width * matching_rows(b, s) * r.frames : 0;
    const double beats = s.kind == Kind::Gc ? gc_beats : double(m.act.busy);
    c.energy_mj += beats * beat_pj(b, s) * 1e-9 / frames;
    if (s.kind == Kind::Gc && r.fps) {
      c.bandwidth_bytes_s = gc_beats / frames * gc_beat_table_bytes(b, s) * *r.fps;
    }
  }
  const std::optional<Device> d = smallest_device(c.res);
  c.device = d ? d->name : "";
  return c;
}

}  // namespace

CostReport board_cost(const Board& b, const Report& r) {
  CostReport out;
  out.total.name = "total";
  out.fps = r.fps;
  out.reference = b.reference;
  for (const Slot& s : b.slots) {
    out.slots.push_back(slot_cost(b, s, r));
    const SlotCost& c = out.slots.back();
    out.total.res += c.res;
    out.total.onchip_bits += c.onchip_bits;
    out.total.table_bytes += c.table_bytes;
    out.total.bandwidth_bytes_s += c.bandwidth_bytes_s;
    out.total.energy_mj += c.energy_mj;
  }
  std::optional<Device> d;
  if (b.device) {
    d = device_named("board.device", *b.device);
    out.device_given = true;
  } else {
    d = smallest_device(out.total.res);
  }
  out.fits = d && d->holds(out.total.res);
  out.device = d ? d->name : "";
  out.total.device = out.fits ? out.device : "";
  out.static_w = d ? d->static_w : 0;
  if (r.fps) {  // without a device: the dynamic power alone
    out.static_mj = d ? out.static_w / *r.fps * 1e3 : 0;
    out.power_w = (out.total.energy_mj + out.static_mj) * 1e-3 * *r.fps;
  }
  return out;
}

namespace {

nlohmann::json slot_json(const SlotCost& c) {
  return {{"name", c.name},
          {"kind", c.kind},
          {"model", c.model},
          {"lut", c.res.lut},
          {"ff", c.res.ff},
          {"bram36", c.res.bram36},
          {"dsp", c.res.dsp},
          {"onchip_bits", c.onchip_bits},
          {"table_bytes", c.table_bytes},
          {"bandwidth_bytes_s", c.bandwidth_bytes_s},
          {"energy_mj_per_frame", c.energy_mj},
          {"device", c.device.empty() ? nlohmann::json() : nlohmann::json(c.device)}};
}

}  // namespace

nlohmann::json CostReport::to_json() const {
  nlohmann::json s = nlohmann::json::array();
  for (const SlotCost& c : slots) s.push_back(slot_json(c));
  nlohmann::json t = slot_json(total);
  t.erase("name");
  t.erase("kind");
  t.erase("model");
  t.erase("device");
  // no frame rate (1 frame): no power; no device: no static power (power_w is the dynamic one)
  t["static_w"] = device.empty() ? nlohmann::json() : nlohmann::json(static_w);
  t["power_w"] = fps ? nlohmann::json(power_w) : nlohmann::json();
  return {{"estimate",
           "resources: fitted models of yosys synth_xilinx runs (configs/cost/resources.json); "
           "memories from the parameters; energy: operations counted in the run x per-operation "
           "energies (configs/cost/energy.json); docs/cost.md"},
          {"slots", s},
          {"total", t},
          {"device", device.empty() ? nlohmann::json() : nlohmann::json(device)},
          {"device_given", device_given},
          {"fits", fits},
          {"reference", reference ? nlohmann::json{{"what", reference->what},
                                                   {"power_w", reference->power_w},
                                                   {"note", reference->note}}
                                  : nlohmann::json()}};
}

std::string CostReport::to_table() const {
  std::ostringstream os;
  char line[320];
  os << "\n  cost (estimate: fitted yosys synth_xilinx models, memories from the parameters, "
        "energy from the run's activity; docs/cost.md)\n";
  os << "  slot         LUT       FF   BRAM36    DSP   on-chip Mbit   table MB   table GB/s"
        "   mJ/frame  smallest device\n";
  auto row = [&](const SlotCost& c) {
    std::snprintf(
        line, sizeof line, "  %-8s %8.0f %8.0f %8.1f %6.0f %14.3f %10.3f %12.3f %10.4f  %s\n",
        c.name.c_str(), c.res.lut, c.res.ff, c.res.bram36, c.res.dsp, double(c.onchip_bits) / 1e6,
        double(c.table_bytes) / 1e6, c.bandwidth_bytes_s / 1e9, c.energy_mj,
        c.device.empty() ? "none" : c.device.c_str());
    os << line;
  };
  for (const SlotCost& c : slots) row(c);
  row(total);
  if (device.empty()) {
    os << "  device: none of configs/cost/devices.json holds the board\n";
  } else {
    std::snprintf(line, sizeof line, "  device: %s (%s)%s, static power %.2f W (assumed)\n",
                  device.c_str(), device_given ? "board.device" : "the smallest that holds it",
                  fits ? "" : " DOES NOT hold the board", static_w);
    os << line;
  }
  std::string est;  // the power estimate, also set beside a reference machine
  if (fps && !device.empty()) {
    std::snprintf(line, sizeof line, "%.2f W on one %s", power_w, device.c_str());
    est = line;
    std::snprintf(line, sizeof line,
                  "  energy per frame %.4f mJ dynamic + %.4f mJ static; power %.3f W at %.2f "
                  "frames/s (estimate)\n",
                  total.energy_mj, static_mj, power_w, *fps);
  } else if (fps) {
    std::snprintf(line, sizeof line, "%.2f W dynamic (no device holds the board)", power_w);
    est = line;
    std::snprintf(line, sizeof line,
                  "  energy per frame %.4f mJ dynamic; power %.3f W dynamic at %.2f frames/s "
                  "(estimate; no device holds the board, so no static power)\n",
                  total.energy_mj, power_w, *fps);
  } else {
    est = "no power figure (a frame rate needs 2 frames)";
    std::snprintf(line, sizeof line,
                  "  energy per frame %.4f mJ dynamic; power: not measured (%s)\n", total.energy_mj,
                  "a frame rate needs 2 frames");
  }
  os << line;
  if (reference) {
    os << "  beside the real machine: " << reference->what << ": " << reference->note
       << "; this estimate: " << est << "\n";
  }
  return os.str();
}

}  // namespace sm::board
