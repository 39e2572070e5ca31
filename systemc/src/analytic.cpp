// SPDX-License-Identifier: MIT
// The closed-form cycles per frame (docs/board.md "Analytic mode"), derived from the cycle models
// of models.cpp: the digitizer's camera period, each chain's gc issue and SSAD sequencer slots,
// the merge's beats and the host link's token rate.
#include "sm/board/analytic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "sm/board/board.hpp"
#include "sm/board/cost.hpp"
#include "sm/golden/beats.hpp"

namespace sm::board {
namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0, double e = 0,
                double g = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d, e, g);
  return buf;
}

using u64 = std::uint64_t;

/// Cycles from the front's last code leaving it to the gc's first issue of the frame, on top of
/// the link registers (see docs/board.md \"Analytic mode\").
constexpr u64 kStoreCycles = 19;
/// Cycles from a gc issue to the SSAD taking that beat, on top of the link registers.
constexpr u64 kIssueToSsad = 8;
/// Cycles from an SSAD slot to its result in the merge's line buffer (SSAD output register,
/// min-finder), on top of the link registers.
constexpr u64 kSsadToMerge = 4;

}  // namespace

namespace {

/// One matching chain as the recurrence sees it (its gc, SAD and SSAD slots).
struct ChainModel {
  u64 W = 0, rows = 0, G = 0, r = 0;
  u64 beats = 0;       ///< N = W rows G beats its gc issues per frame
  u64 slots = 0;       ///< M = G (W rows + r (W + rows)) SSAD sequencer slots per frame
  u64 ahead = 0;       ///< Q: beats the gc can issue before the SSAD has taken them
  u64 extra = 0;       ///< the compact table's 5 more gc pipeline stages (0 for the full table)
  int y0 = 0, y1 = 0;  ///< its stripe (output rows)
  u64 last_core = 0;   ///< the line of its span (from the first) that is its stripe's last row
  /// The SSAD slot (from the frame's first) that takes input beat m of a frame: rows above r
  /// have W slots, the others W + r (the r flush columns).
  u64 slot_of(u64 m) const {
    const u64 p = m / G, g = m % G, y = p / W, x = p % W;
    const u64 pos = y < r ? y * W + x : r * W + (y - r) * (W + r) + x;
    return pos * G + g;
  }
};

/// The slot of kind `k` that `from`'s output feeds (the chain's next module).
const Slot* next_slot(const Board& b, const Slot& from) {
  for (const Route& rt : b.routes) {
    if (rt.from_slot != from.name || rt.to.empty()) continue;
    return &b.slot(rt.to.front().first);
  }
  return nullptr;
}

/// The chains of the board; with `fc` (a schedule's entry, one chain) its region and planes.
std::vector<ChainModel> chain_models(const Board& b, const FrameConfig* fc = nullptr) {
  std::vector<ChainModel> out;
  const u64 L = u64(b.link_latency);
  for (const Slot& s : b.slots) {
    if (s.kind != Kind::Gc) continue;
    const Slot* sad = next_slot(b, s);
    const Slot* ssad = sad != nullptr ? next_slot(b, *sad) : nullptr;
    ChainModel c;
    c.W = u64(fc != nullptr ? fc->width : b.width);
    c.rows = u64(fc != nullptr ? fc->height : matching_rows(b, s));
    c.G = u64(fc != nullptr ? lane_groups(fc->planes, s.lanes) : lane_groups(s));
    c.r = u64(window_radius(b));
    c.beats = c.W * c.rows * c.G;
    c.slots = c.G * (c.W * c.rows + c.r * (c.W + c.rows));
    c.extra = s.compact ? 5 : 0;
    c.y0 = s.y0;
    c.y1 = s.y1;
    c.last_core = u64(s.y1 - 1 - matching_span(b, s).first);
    // the gc's credit counter (its output FIFO) and the two FIFOs to the SSAD, link registers in
    c.ahead = u64(beats::kGcFifoDepth) + c.extra + 2 * L;
    c.ahead += sad != nullptr ? u64(sad->fifo_depth) : 0;
    c.ahead += ssad != nullptr ? u64(ssad->fifo_depth) : 0;
    out.push_back(c);
  }
  return out;
}

/// The merge of a striped board, line by line: it grants a stripe a whole line (W beats, one a
/// cycle) once the line is in the stripe's line buffer, the stripes in turn (round robin from the
/// one after the last granted); a stripe whose next line would overflow its line buffer (W + 2 +
/// L beats) before its line is granted waits (its chain is held for as long).
class LineMerge {
 public:
  LineMerge(const Board& b, const std::vector<ChainModel>& ch)
      : ch_(ch), W_(u64(b.width)), L_(u64(b.link_latency)) {
    for (std::size_t c = 0; c < ch.size(); ++c) {
      auto it = std::find_if(groups_.begin(), groups_.end(), [&](const Group& g) {
        return ch[g.chains.front()].y0 == ch[c].y0 && ch[g.chains.front()].y1 == ch[c].y1;
      });
      if (it == groups_.end()) {
        groups_.push_back(Group{{}, ch[c].rows, ch[c].last_core});
        it = groups_.end() - 1;
      }
      it->chains.push_back(c);
    }
    std::sort(groups_.begin(), groups_.end(), [&](const Group& a, const Group& g) {
      return ch_[a.chains.front()].y0 < ch_[g.chains.front()].y0;
    });
  }
  bool striped() const { return groups_.size() > 1; }

  /// Every frame's lines in one arbitration, the chains' first SSAD slots first[f][c]: the frame
  /// ends, and in holds[f][c] the cycles chain c waits for the merge in frame f (its line buffer
  /// full while the merge serves others: lines of the next frame compete with the last of this).
  std::vector<u64> arbitrate(const std::vector<std::vector<u64>>& first,
                             std::vector<std::vector<u64>>& holds) const {
    const std::size_t n = groups_.size(), F = first.size();
    std::vector<u64> done(F, 0), wait(n, 0);
    std::vector<std::size_t> fr(n, 0);
    std::vector<u64> line(n, 0);
    u64 free = 0;
    std::size_t rr = 0, left = n;
    if (F == 0) return done;
    while (left > 0) {
      std::size_t pick = n;
      u64 soonest = ~u64(0);
      for (std::size_t k = 0; k < n && pick == n; ++k) {
        const std::size_t g = (rr + k) % n;
        if (fr[g] == F) continue;
        const u64 t = ready(g, line[g], first[fr[g]]) + wait[g];
        if (t <= free) pick = g;
        soonest = std::min(soonest, t);
      }
      if (pick == n) {
        free = soonest;
        continue;
      }
      const Group& g = groups_[pick];
      const std::vector<u64>& f0 = first[fr[pick]];
      if (line[pick] + 1 < g.rows) {  // the next line fills the buffer's 2 + L spare beats
        const u64 room = ready(pick, line[pick] + 1, f0) + wait[pick] - (W_ - 1) * group_g(pick) +
                         (2 + L_) * group_g(pick);
        if (room < free) wait[pick] += free - room;
      }
      free += W_;
      rr = (pick + 1) % n;
      if (line[pick] == g.last_core) done[fr[pick]] = std::max(done[fr[pick]], free);
      if (++line[pick] == g.rows) {
        for (std::size_t c : g.chains) holds[fr[pick]][c] = wait[pick];
        wait[pick] = 0;
        line[pick] = 0;
        if (++fr[pick] == F) --left;
      }
    }
    return done;
  }

 private:
  struct Group {
    std::vector<std::size_t> chains;
    u64 rows = 0, last_core = 0;
  };
  u64 group_g(std::size_t g) const { return ch_[groups_[g].chains.front()].G; }
  /// When line j of group g is in its line buffer: its last pixel's SSAD slot (column W - 1 + r
  /// of SSAD row j + r) on its slowest chain, then the min-finder and the FIFOs.
  u64 ready(std::size_t g, u64 j, const std::vector<u64>& first) const {
    u64 t = 0;
    for (std::size_t c : groups_[g].chains) {
      const ChainModel& m = ch_[c];
      const u64 y = j + m.r, x = m.W - 1 + m.r;
      const u64 pos = m.r * m.W + (y - m.r) * (m.W + m.r) + x;
      t = std::max(t, first[c] + pos * m.G + m.G - 1);
    }
    return t + kSsadToMerge + 2 * L_;
  }
  const std::vector<ChainModel>& ch_;
  std::vector<Group> groups_;
  u64 W_, L_;
};

}  // namespace

std::vector<std::uint64_t> analytic_frame_ends(const Board& b, int frames) {
  const u64 W = u64(b.width), H = u64(b.height), R = u64(b.params.log_size / 2);
  const u64 L = u64(b.link_latency);
  const double ratio = b.clock_mhz / b.pixel_clock_mhz;
  const u64 cam = u64(std::ceil(double(b.camera_frame_clocks()) * ratio - 1e-9));
  // the digitizer's last pixel of a frame, from the frame's start
  const u64 last_pixel =
      u64(std::floor(double((H - 1) * (W + u64(b.h_blank)) + (W - 1)) * ratio + 1e-9));
  // the gc can issue once the front's last code is stored: R W + R codes follow the last pixel
  const u64 stored = last_pixel + R * W + R + 2 * L + kStoreCycles;
  const std::vector<ChainModel> ch = chain_models(b);
  std::vector<std::vector<ChainModel>> sched;  // per schedule entry (one chain, no merge)
  for (const FrameConfig& fc : b.schedule) sched.push_back(chain_models(b, &fc));
  const auto chains_of = [&](std::size_t f) -> const std::vector<ChainModel>& {
    return sched.empty() ? ch : sched[f % sched.size()];
  };
  const std::size_t C = ch.size(), F = std::size_t(std::max(frames, 0));
  const bool live = b.camera_mode == "live";
  LineMerge merge(b, ch);
  std::vector<std::vector<u64>> first(F, std::vector<u64>(C, 0));
  std::vector<std::vector<u64>> holds(F, std::vector<u64>(C, 0));
  // the recurrence with the chains held for the merge by `holds`
  const auto recur = [&]() {
    std::vector<u64> done(F, 0), last_issue(C, 0), ssad_end(C, 0);
    std::vector<std::vector<u64>> release(F, std::vector<u64>(C, 0));
    u64 start = 0, tick = 0;
    for (std::size_t f = 0; f < F; ++f) {
      u64 free_at = 0;  // both frame buffers of every gc: frame f - 2's released
      if (f >= 2) {
        for (std::size_t c = 0; c < C; ++c) free_at = std::max(free_at, release[f - 2][c]);
      }
      if (live) {  // the next camera frame that finds a free buffer
        if (f > 0) ++tick;
        tick = std::max(tick, (free_at + cam - 1) / cam);
        start = tick * cam;
      } else {
        start = f == 0 ? 0 : std::max(start + cam, free_at);
      }
      for (std::size_t c = 0; c < C; ++c) {
        const ChainModel& m = chains_of(f)[c];
        const u64 issue0 = f == 0 ? start + stored : std::max(start + stored, last_issue[c] + 1);
        const u64 arrive = issue0 + kIssueToSsad + 2 * L + m.extra;
        first[f][c] = f == 0 ? arrive : std::max(ssad_end[c] + 1, arrive);
        ssad_end[c] = first[f][c] + m.slots - 1;
        last_issue[c] = issue0 + m.beats - 1;
        if (m.beats > m.ahead) {  // the gc waits for the SSAD to take its beats
          last_issue[c] =
              std::max(last_issue[c], first[f][c] + m.slot_of(m.beats - 1 - m.ahead) + 1);
        }
        release[f][c] = last_issue[c] + m.extra;
        done[f] = std::max(done[f], ssad_end[c]);
      }
      for (std::size_t c = 0; c < C; ++c) {  // the chains wait for the merge's line grants
        ssad_end[c] += holds[f][c];
        last_issue[c] += holds[f][c];
        release[f][c] += holds[f][c];
      }
    }
    return done;
  };
  std::vector<u64> done = recur();
  if (!merge.striped()) return done;
  // the merge's waits from the chains' timing, the timing again with them, until they settle
  for (int round = 0; round < 12; ++round) {
    std::vector<std::vector<u64>> next = holds;
    done = merge.arbitrate(first, next);
    if (next == holds) break;
    holds = next;
    recur();
  }
  return done;
}

namespace {

/// The terms: every part's own cycles per frame.
std::vector<AnalyticTerm> analytic_terms(const Board& b, std::vector<std::string>& not_modelled) {
  std::vector<AnalyticTerm> t;
  const u64 W = u64(b.width), H = u64(b.height), r = u64(window_radius(b));
  const double ratio = b.clock_mhz / b.pixel_clock_mhz;
  const u64 cam = u64(std::ceil(double(b.camera_frame_clocks()) * ratio - 1e-9));
  t.push_back({"camera", cam,
               fmt("ceil((%g + %g) x (%g + %g) pixel clocks x %g MHz", double(W), b.h_blank,
                   double(H), b.v_blank, b.clock_mhz) +
                   fmt(" / %g MHz)", b.pixel_clock_mhz)});
  t.push_back({"front", W * H, fmt("%g x %g beats", double(W), double(H))});
  u64 merge_rows = 0;
  std::vector<std::pair<int, int>> stripes;
  bool merge = false;
  for (const Slot& s : b.slots) {
    merge = merge || s.kind == Kind::Merge;
    const bool matching = s.kind == Kind::Gc || s.kind == Kind::Ssad;
    const u64 rows = matching ? u64(matching_rows(b, s)) : 0;
    const u64 G = matching ? u64(lane_groups(s)) : 0;
    if (s.kind == Kind::Ssad && !b.schedule.empty()) {  // one chain: the schedule's mean
      u64 sum = 0;
      for (const FrameConfig& fc : b.schedule) {
        const u64 g = u64(lane_groups(fc.planes, s.lanes)), w = u64(fc.width);
        const u64 h = u64(fc.height);
        sum += g * (w * h + r * (w + h));
      }
      const u64 n = u64(b.schedule.size());
      t.push_back({s.name, (sum + n - 1) / n,
                   fmt("mean over the schedule's %g frames of ceil(planes / %g) x (w h + %g (w + "
                       "h)) slots",
                       double(n), s.lanes, double(r))});
    } else if (s.kind == Kind::Ssad) {
      t.push_back({s.name, G * (W * rows + r * (W + rows)),
                   fmt("ceil(%g / %g) = %g groups x (%g x %g", s.d1 - s.d0, s.lanes, double(G),
                       double(W), double(rows)) +
                       fmt(" + %g x (%g + %g)) slots", double(r), double(W), double(rows))});
      if (std::find(stripes.begin(), stripes.end(), std::make_pair(s.y0, s.y1)) == stripes.end()) {
        stripes.push_back({s.y0, s.y1});
        merge_rows += rows;
      }
    }
    if (s.kind == Kind::Gc && s.table_ports > 0) {
      const u64 reads = 1 + u64(s.lanes) * u64(b.cameras - 1);
      const u64 ii = (reads + u64(s.table_ports) - 1) / u64(s.table_ports);
      if (ii > 1) {
        t.push_back({s.name, W * rows * G * ii,
                     fmt("%g x %g rows x %g groups x ceil(%g reads / %g ports)", double(W),
                         double(rows), double(G), double(reads), s.table_ports)});
        not_modelled.push_back(s.name + ".table_ports = " + std::to_string(s.table_ports));
      }
    }
    if (s.kind == Kind::Gc && s.memory) {
      const double beat = gc_beat_table_bytes(b, s), clk = b.clock_mhz * 1e6;
      const double per_s = std::min(s.memory->mbytes_s * 1e6 / beat, clk);
      t.push_back({s.name + " memory", u64(std::ceil(double(W * rows * G) * clk / per_s - 1e-9)),
                   fmt("%g beats x %g MHz / min(%g MB/s / %g bytes per beat, clock)",
                       double(W * rows * G), b.clock_mhz, s.memory->mbytes_s, beat)});
      not_modelled.push_back(s.name + " memory bandwidth");
    }
    if (s.kind == Kind::DspLink && s.link_mbytes_s > 0) {
      const double bytes = (beat_bits(Stream::MinFind, b.cameras, 1, false) + 7) / 8;
      const double per_cycle = std::min(1.0, s.link_mbytes_s / (bytes * b.clock_mhz));
      t.push_back({"link", u64(std::ceil(double(W * H) / per_cycle - 1e-9)),
                   fmt("%g x %g results / (%g MB/s / (%g bytes x clock))", double(W), double(H),
                       s.link_mbytes_s, bytes)});
      not_modelled.push_back(s.name + ".link_mbytes_s = " + fmt("%g", s.link_mbytes_s));
    }
  }
  if (merge)
    t.push_back({"merge", W * merge_rows, fmt("%g x %g beats", double(W), double(merge_rows))});
  return t;
}

}  // namespace

Analytic analytic_frame(const Board& b) {
  if (b.frames < 2)
    throw std::invalid_argument("board.frames = " + std::to_string(b.frames) +
                                ": a frame rate needs at least 2 frames");
  Analytic a;
  a.terms = analytic_terms(b, a.not_modelled);
  for (const Slot& s : b.slots) {
    if (s.kind != Kind::Digitizer && s.fifo_depth + b.link_latency < b.link_latency + 2) {
      a.not_modelled.push_back(s.name + " input FIFO depth " + std::to_string(s.fifo_depth) +
                               " (below 2 a FIFO cannot pass a beat every cycle)");
    }
  }
  const auto top = std::max_element(
      a.terms.begin(), a.terms.end(),
      [](const AnalyticTerm& x, const AnalyticTerm& y) { return x.cycles < y.cycles; });
  a.largest_term = top->cycles;
  a.limit = top->name;
  const int f0 = steady_first_frame(b, b.frames);
  if (f0 < 0) {
    throw std::invalid_argument("board.frames = " + std::to_string(b.frames) +
                                ": a rate over a schedule of " + std::to_string(b.schedule.size()) +
                                " frames needs at least " + std::to_string(b.schedule.size() + 1) +
                                " frames");
  }
  const std::vector<u64> ends = analytic_frame_ends(b, b.frames);
  a.cycles_per_frame = double(ends.back() - ends[std::size_t(f0)]) / double(b.frames - 1 - f0);
  if (a.cycles_per_frame < double(a.largest_term) && !a.not_modelled.empty()) {
    a.cycles_per_frame = double(a.largest_term);
  } else if (a.cycles_per_frame > double(a.largest_term)) {
    a.limit = "frame buffers";
  }
  a.fps = b.clock_mhz * 1e6 / a.cycles_per_frame;
  double pd = double(b.width) * b.height * b.params.disparities;
  if (!b.schedule.empty()) {  // the schedule's mean point-disparities per frame
    pd = 0;
    for (const FrameConfig& fc : b.schedule) pd += double(fc.width) * fc.height * fc.planes;
    pd /= double(b.schedule.size());
  }
  a.mpds = pd * a.fps / 1e6;
  return a;
}

CostReport analytic_cost(const Board& b, const Analytic& a) {
  Report r;  // what board_cost reads: frames, frame rate, FIFOs, module names (no activity)
  r.frames = b.frames;
  r.fps = a.fps;
  std::vector<std::pair<int, int>> stripes;
  for (const Slot& s : b.slots) {
    if (s.kind == Kind::MinFind &&
        std::find(stripes.begin(), stripes.end(), std::make_pair(s.y0, s.y1)) == stripes.end()) {
      stripes.push_back({s.y0, s.y1});
    }
    ModuleReport m;
    m.name = s.name;
    r.modules.push_back(m);
  }
  for (const Route& rt : b.routes) {  // as BoardSim builds its FIFOs
    const Slot& from = b.slot(rt.from_slot);
    const int bits =
        beat_bits(output_ports(from.kind).front().second, b.cameras,
                  from.lanes > 0 ? from.lanes : 1, b.split() && from.kind == Kind::MinFind);
    for (const auto& [to, port] : rt.to) {
      const Slot& d = b.slot(to);
      int depth = d.fifo_depth > 0 ? d.fifo_depth : b.fifo_depth;
      if (d.kind == Kind::Merge && stripes.size() > 1) depth = std::max(depth, b.width + 2);
      FifoReport f;
      f.name = rt.from_slot + "." + rt.from_port + "->" + to + "." + port;
      f.depth = unsigned(depth + b.link_latency);
      f.bits = bits;
      r.fifos.push_back(f);
    }
  }
  CostReport c = board_cost(b, r);
  c.total.energy_mj = c.static_mj = c.power_w = 0;
  for (SlotCost& s : c.slots) s.energy_mj = 0;
  return c;
}

}  // namespace sm::board
