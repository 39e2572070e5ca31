// SPDX-License-Identifier: MIT
// Board construction from a configuration, the plain clock loop, the watchdog and the report.
#include "sm/board/board.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <sys/resource.h>
#include <unistd.h>

#include "sm/board/cost.hpp"
#include "sm/board/kinds.hpp"
#include "sm/sw/render.hpp"

namespace sm::board {
namespace {

RtlFactory& rtl_factory() {
  static RtlFactory f;
  return f;
}

}  // namespace

void set_rtl_factory(RtlFactory f) { rtl_factory() = std::move(f); }

// ------------------------------------------------------------------------------------ input
BoardInput builtin_input(const Board& b) {
  render::Rig rig = render::default_rig();
  rig.width = b.width;
  rig.height = b.height;
  rig.cameras.clear();
  const double bx[5] = {1, -1, 2, -2, 3};
  for (int c = 1; c < b.cameras; ++c) rig.cameras.push_back(lut::Baseline{bx[c - 1], 0});
  // keep the scene's disparities inside the board's range: focal length scales with the width
  rig.focal_px = rig.focal_px * double(b.width) / 384.0;
  render::Rendered r = render::render(render::default_scene(), rig);
  BoardInput in;
  in.cams = std::move(r.images);
  in.baselines = rig.cameras;
  in.description = "built-in scene " + std::to_string(b.width) + "x" + std::to_string(b.height) +
                   ", " + std::to_string(b.cameras) + " cameras";
  return in;
}

PipelineConfig make_config(const Board& b, const BoardInput& in) {
  if (static_cast<int>(in.cams.size()) != b.cameras) {
    throw std::invalid_argument("cameras.count = " + std::to_string(b.cameras) + " but " +
                                std::to_string(in.cams.size()) + " images were given");
  }
  for (std::size_t i = 0; i < in.cams.size(); ++i) {
    if (!in.cams[i].same_size(b.width, b.height)) {
      throw std::invalid_argument("camera " + std::to_string(i) + " image is " +
                                  std::to_string(in.cams[i].width()) + "x" +
                                  std::to_string(in.cams[i].height()) + " but the board has " +
                                  std::to_string(b.width) + "x" + std::to_string(b.height));
    }
  }
  return PipelineConfig::make_front(b.params);
}

std::shared_ptr<const ShiftSource> make_table_source(const Board& b, const BoardInput& in) {
  return std::make_shared<const ShiftSource>(lut::rectified_source(
      b.width, b.height, in.baselines, b.params.disparities, b.min_disparity));
}

std::shared_ptr<FrameData> make_frame_data(const Board& b, const BoardInput& in) {
  auto data =
      std::make_shared<FrameData>(make_config(b, in), make_table_source(b, in), digitize(in.cams));
  std::vector<EpiStep> steps;
  for (const lut::Baseline& bl : in.baselines) {
    steps.push_back({epi_step_of(bl.bx, "baseline bx"), epi_step_of(bl.by, "baseline by")});
  }
  data->set_epi_steps(std::move(steps));
  return data;
}

std::string frame_data_key(const Board& b) {
  // the built-in scene depends on the size and cameras, which params hold too
  return b.params.key() + " from " + std::to_string(b.min_disparity);
}

std::shared_ptr<FrameData> builtin_frame_data(const Board& b) {
  const std::string key = frame_data_key(b);
  // newest first; a point that asks while another computes the same data waits for it
  using Entry = std::pair<std::string, std::shared_future<std::shared_ptr<FrameData>>>;
  static std::mutex mutex;
  static std::deque<Entry> cache;
  constexpr std::size_t kKeep = 2;
  std::promise<std::shared_ptr<FrameData>> mine;
  std::shared_future<std::shared_ptr<FrameData>> data;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it =
        std::find_if(cache.begin(), cache.end(), [&](const Entry& e) { return e.first == key; });
    if (it != cache.end()) {
      const Entry hit = *it;
      cache.erase(it);
      cache.push_front(hit);
      data = hit.second;
    } else {
      cache.push_front({key, mine.get_future().share()});
      if (cache.size() > kKeep) cache.pop_back();
    }
  }
  if (data.valid()) return data.get();  // rethrows what the computing point threw
  try {
    std::shared_ptr<FrameData> d = make_frame_data(b, builtin_input(b));
    mine.set_value(d);
    return d;
  } catch (...) {
    mine.set_exception(std::current_exception());
    const std::lock_guard<std::mutex> lock(mutex);  // not kept: the next point tries again
    cache.erase(
        std::remove_if(cache.begin(), cache.end(), [&](const Entry& e) { return e.first == key; }),
        cache.end());
    throw;
  }
}

namespace {

/// The sub-ranges of the board's min-finders, prepared in `data`.
void prepare_subranges(const Board& b, FrameData& data) {
  for (const Slot& s : b.slots) {
    if (s.kind == Kind::MinFind) data.want_subrange(s.d0, s.d1);
  }
  data.prepare();
}

}  // namespace

std::shared_ptr<FrameData> prepared_frame_data(const Board& b) {
  std::shared_ptr<FrameData> data = builtin_frame_data(b);
  prepare_subranges(b, *data);
  return data;
}

// ------------------------------------------------------------------------------------ memory
std::uint64_t memory_estimate(const Board& b) {
  const std::uint64_t P = std::uint64_t(b.width) * std::uint64_t(b.height);
  const std::uint64_t N = std::uint64_t(b.cameras), D = std::uint64_t(b.params.disparities);
  // the table is computed from the baselines (make_table_source): 8 bytes per plane
  std::uint64_t bytes = (N - 1) * D * 8;
  bytes += P * N * (3 + 1 + 1 + 1 + 1);  // RGB, digitized, FrameData's copy, codes, remapped base
  bytes += P * (sizeof(MinFindOut) + 2 * sizeof(std::uint32_t) + 2);  // golden frame, matcher rows
  bytes += 3 * P * sizeof(MinFindOut);  // a sub-range's matcher results while it is prepared
  std::vector<std::pair<int, int>> subs;
  for (const Slot& s : b.slots) {
    if (s.kind == Kind::MinFind &&
        std::find(subs.begin(), subs.end(), std::make_pair(s.d0, s.d1)) == subs.end()) {
      subs.push_back({s.d0, s.d1});
    }
  }
  bytes += subs.size() * P * sizeof(MfExt);
  if (P * D <= (std::uint64_t{1} << 22)) bytes += P * D * (6 + (N - 1));  // volumes (small)
  bytes += 3 * P * (sizeof(MinFindOut) + 1);  // host link: two frames being assembled, the last
  bytes += P * (2 + 3);                       // disparity and colour pictures
  return bytes;
}

std::uint64_t memory_available() {
  std::uint64_t avail = 0;
  std::ifstream mi("/proc/meminfo");
  std::string key;
  std::uint64_t kb = 0;
  while (mi >> key >> kb) {
    if (key == "MemAvailable:") avail = kb * 1024;
    mi.ignore(64, '\n');
  }
  if (avail == 0) {
    avail = std::uint64_t(sysconf(_SC_AVPHYS_PAGES)) * std::uint64_t(sysconf(_SC_PAGESIZE));
  }
  rlimit lim{};
  if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    std::uint64_t mapped = 0;  // VmSize of /proc/self/status
    std::ifstream st("/proc/self/status");
    while (st >> key >> kb) {
      if (key == "VmSize:") mapped = kb * 1024;
      st.ignore(256, '\n');
    }
    const std::uint64_t cap = lim.rlim_cur > mapped ? lim.rlim_cur - mapped : 0;
    avail = std::min(avail, cap);
  }
  return avail;
}

// ------------------------------------------------------------------------------------ board
BeatBuffer* BoardSim::make_buffer(const std::string& name, unsigned depth, std::string from) {
  const unsigned links = static_cast<unsigned>(board_.link_latency);
  if (links > 0) from += " + " + std::to_string(links) + " link register" + (links > 1 ? "s" : "");
  buffers_.push_back(std::make_unique<BeatBuffer>(name, depth + links, links + 1));
  buffers_.back()->count_pushes_in(&moves_);
  buffer_from_.push_back(std::move(from));
  return buffers_.back().get();
}

Unit* BoardSim::build_unit(const Slot& s) {
  const Board& b = board_;
  std::unique_ptr<Unit> u;
  if (s.impl == "rtl") {
    if (!rtl_factory()) {
      throw std::invalid_argument("slots." + s.name +
                                  ".impl = 'rtl': this build has no "
                                  "Verilated models (configure with the front and match RTL "
                                  "folders in SM_RTL_UNITS)");
    }
    const auto [y0, y1] = matching_span(b, s);
    u = rtl_factory()(b, s, *data_, y1 - y0, y0);
  } else {
    u = kind_info(s.kind).build(BuildContext{b, s, *data_, &gate_});
  }
  if (auto* d = dynamic_cast<DigitizerModel*>(u.get())) dig_ = d;
  if (auto* d = dynamic_cast<DspLinkModel*>(u.get())) sink_ = d;
  units_.push_back(std::move(u));
  return units_.back().get();
}

BoardSim::BoardSim(const Board& board, const PipelineConfig& config,
                   const std::vector<GreyImage>& grey)
    : BoardSim(board, std::make_shared<FrameData>(config, grey)) {}

BoardSim::BoardSim(const Board& board, std::shared_ptr<FrameData> data)
    : board_(board), data_(std::move(data)) {
  const Board& b = board_;
  std::map<std::string, Unit*> by_name;
  for (const Slot& s : b.slots) {
    by_name[s.name] = build_unit(s);
  }
  // channels: one FIFO per (route, destination), the crossbar latency on top of its register
  const bool split = b.split();
  for (const Route& r : b.routes) {
    Unit* src = by_name.at(r.from_slot);
    const Slot& fs = b.slot(r.from_slot);
    const Stream st = output_ports(fs.kind).front().second;
    const int bits =
        beat_bits(st, b.cameras, fs.lanes > 0 ? fs.lanes : 1, split && fs.kind == Kind::MinFind);
    for (const auto& [ts, tp] : r.to) {
      const Slot& dsl = b.slot(ts);
      int depth = dsl.fifo_depth > 0 ? dsl.fifo_depth : b.fifo_depth;
      std::string from = "fifo_depth " + std::to_string(depth);
      if (dsl.kind == Kind::Merge && static_cast<MergeModel*>(by_name.at(ts))->stripes() > 1 &&
          depth < b.width + 2) {
        depth = b.width + 2;  // a line buffer per input of a striped merge
        from = "line buffer W + 2 = " + std::to_string(depth) + " (not fifo_depth)";
      }
      BeatBuffer* buf = make_buffer(r.from_slot + "." + r.from_port + "->" + ts + "." + tp,
                                    static_cast<unsigned>(depth), from);
      buffer_bits_.push_back(bits);
      src->output()->bind(buf);
      bool bound = false;
      for (auto& [port, in] : by_name.at(ts)->inputs()) {
        if (port == tp) {
          in->bind(buf);
          bound = true;
        }
      }
      if (!bound) throw std::logic_error("board: port " + ts + "." + tp + " not found");
    }
  }
  prepare_subranges(b, *data_);
  build_plan();
  for (auto& u : units_) {
    kernel_.add(u.get());
    ticks_.add(u.get());
  }
  for (auto& c : buffers_) {
    kernel_.add(c.get());
    fifos_.push_back(c.get());
  }
  kernel_.add(&gate_);
  const std::uint64_t period = dig_->frame_cycles();
  watchdog_limit_ =
      b.watchdog_cycles > 0 ? b.watchdog_cycles : std::max<std::uint64_t>(1000000, 4 * period);
}

void BoardSim::build_plan() {
  const Board& b = board_;
  if (b.schedule.empty()) return;
  std::vector<std::pair<const FrameConfig*, const FrameData*>> seen;
  for (const FrameConfig& fc : b.schedule) {
    const auto it =
        std::find_if(seen.begin(), seen.end(), [&](const auto& e) { return *e.first == fc; });
    const FrameData* fd = nullptr;
    if (it != seen.end()) {
      fd = it->second;
    } else {
      frame_data_.push_back(std::make_shared<FrameData>(*data_, fc));
      frame_data_.back()->want_subrange(0, fc.planes);
      frame_data_.back()->prepare();
      fd = frame_data_.back().get();
      seen.push_back({&fc, fd});
    }
    plan_.entries.push_back({fc.width, fc.height, fc.planes, fd});
  }
  for (auto& u : units_) u->set_plan(&plan_);
}

BoardSim::~BoardSim() = default;

bool BoardSim::finished() const { return sink_->frames_done() >= board_.frames; }

void BoardSim::stalled(std::uint64_t now) const {
  // the root of the stall: a full FIFO whose consumer is not itself held by a full output
  std::ostringstream os;
  os << "watchdog: no beat moved for " << (now - last_move_cycle_) << " cycles (at cycle " << now
     << ")";
  std::map<const BeatBuffer*, Unit*> consumer;
  for (const auto& u : units_) {
    for (auto& [port, in] : u->inputs()) consumer[in->buffer()] = u.get();
  }
  bool named = false;
  for (const auto& c : buffers_) {
    if (!c->Full()) continue;
    Unit* u = consumer[c.get()];
    const bool held = u->output() != nullptr && u->output()->first_full() != nullptr;
    if (held) continue;
    os << ": FIFO '" << c->name() << "' " << c->full_text() << " and its consumer, module '"
       << u->name() << "', does not take beats: " << u->waiting_for();
    named = true;
    break;
  }
  if (!named) {
    os << " with no FIFO full (a deadlock):";
    for (const auto& u : units_) os << " module '" << u->name() << "' " << u->waiting_for() << ";";
  }
  throw std::runtime_error(os.str());
}

Report BoardSim::run_direct(const std::function<void(std::uint64_t, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    step();
    if (after_edge()) break;
    const std::uint64_t now = kernel_.now();
    if (progress && (now & 65535) == 0) progress(now, sink_->frames_done());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report("direct", wall);
}

// ------------------------------------------------------------------------------------ bounds
namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0, double e = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d, e);
  return buf;
}

/// The gc slot of the chain that ends in min-finder `mf` (same sub-range and stripe).
const Slot* chain_gc(const Board& b, const Slot& mf) {
  for (const Slot& s : b.slots) {
    if (s.kind == Kind::Gc && s.d0 == mf.d0 && s.d1 == mf.d1 && s.y0 == mf.y0 && s.y1 == mf.y1) {
      return &s;
    }
  }
  return nullptr;
}

/// \brief A chain's mean work per frame over the board's schedule.
struct ChainWork {
  double beats = 0, slots = 0, point_disparities = 0;
};
ChainWork schedule_work(const Board& b, const Slot& s) {
  ChainWork w;
  const double r = window_radius(b), n = double(b.schedule.size());
  for (const FrameConfig& fc : b.schedule) {
    const double G = lane_groups(fc.planes, s.lanes), px = double(fc.width) * fc.height;
    w.beats += G * px / n;
    w.slots += G * (px + r * (fc.width + fc.height)) / n;
    w.point_disparities += px * fc.planes / n;
  }
  return w;
}

}  // namespace

const Bound& Bounds::lowest() const {
  return *std::min_element(limits.begin(), limits.end(),
                           [](const Bound& a, const Bound& c) { return a.fps < c.fps; });
}

Bounds board_bounds(const Board& b) {
  Bounds out;
  const double clk = b.clock_mhz * 1e6, W = b.width, H = b.height, r = window_radius(b);
  out.limits.push_back({"camera", b.pixel_clock_mhz * 1e6 / double(b.camera_frame_clocks()),
                        fmt("%g MHz pixel clock / ((%g + %g) x (%g + %g))", b.pixel_clock_mhz, W,
                            b.h_blank, H, b.v_blank)});
  out.limits.push_back(
      {"front", clk / (W * H), fmt("%g MHz / (%g x %g) beats", b.clock_mhz, W, H)});
  Bound table{"table", 1e300, ""};
  double merge_rows = 0;
  std::vector<std::pair<int, int>> stripes;
  out.peak_fps = 1e300;
  for (const Slot& s : b.slots) {
    if (s.kind != Kind::MinFind) continue;
    const double rows = matching_rows(b, s), G = lane_groups(s);
    if (!b.schedule.empty()) {  // one chain (validate): the schedule's mean work per frame
      const ChainWork w = schedule_work(b, s);
      out.chains.push_back(
          {s.name, clk / w.slots,
           fmt("%g MHz / (mean over the schedule's %g frames of ceil(planes / %g) x (w h + %g "
               "(w + h)) = %g SSAD slots)",
               b.clock_mhz, double(b.schedule.size()), s.lanes, r, w.slots)});
      out.peak_fps = s.lanes * clk / w.point_disparities;
    } else {
      const double slots = G * (W * rows + r * (W + rows));
      out.chains.push_back(
          {s.name, clk / slots,
           fmt("%g MHz / (ceil(%g / %g) = %g groups", b.clock_mhz, s.d1 - s.d0, s.lanes, G) +
               fmt(" x (%g x %g + %g x (%g + %g)) SSAD slots)", W, rows, r, W, rows)});
      out.peak_fps = std::min(out.peak_fps, s.lanes * clk / (W * (s.y1 - s.y0) * (s.d1 - s.d0)));
    }
    if (const Slot* gc = chain_gc(b, s); gc != nullptr && gc->table_ports > 0) {
      const int reads = 1 + s.lanes * (b.cameras - 1);
      const int ii = (reads + gc->table_ports - 1) / gc->table_ports;
      const double beats = b.schedule.empty() ? W * rows * G : schedule_work(b, s).beats;
      const double fps = clk / (beats * ii);
      if (ii > 1 && fps < table.fps) {
        table = {"table", fps,
                 fmt("%g MHz / (%g x %g rows x %g groups", b.clock_mhz, W, rows, G) +
                     fmt(" x ceil(%g reads / %g ports) = %g cycles per beat)", reads,
                         gc->table_ports, ii)};
      }
    }
    if (std::find(stripes.begin(), stripes.end(), std::make_pair(s.y0, s.y1)) == stripes.end()) {
      stripes.push_back({s.y0, s.y1});
      merge_rows += rows;
    }
  }
  const Bound& match =
      *std::min_element(out.chains.begin(), out.chains.end(),
                        [](const Bound& a, const Bound& c) { return a.fps < c.fps; });
  out.limits.push_back({"matching", match.fps, match.name + ": " + match.formula});
  if (table.fps < 1e300) out.limits.push_back(table);
  Bound memory{"memory", 1e300, ""};
  for (const Slot& s : b.slots) {  // a gc's table memory bandwidth (docs/cost.md)
    if (s.kind != Kind::Gc || !s.memory) continue;
    const double beat = gc_beat_table_bytes(b, s);
    const double beats =
        b.schedule.empty() ? lane_groups(s) * W * matching_rows(b, s) : schedule_work(b, s).beats;
    const double fps = std::min(s.memory->mbytes_s * 1e6 / beat, clk) / beats;
    if (fps < memory.fps) {
      memory = {"memory", fps,
                fmt("%g MB/s of ", s.memory->mbytes_s) + s.name + "'s " + s.memory->kind +
                    fmt(" table memory / (%g table bytes per beat x %g beats)", beat, beats)};
    }
  }
  if (memory.fps < 1e300) out.limits.push_back(memory);
  bool merge = false;
  for (const Slot& s : b.slots) merge = merge || s.kind == Kind::Merge;
  if (merge) {
    out.limits.push_back({"merge", clk / (W * merge_rows),
                          fmt("%g MHz / (%g x %g beats: the rows of %g stripe(s), overlaps "
                              "included)",
                              b.clock_mhz, W, merge_rows, double(stripes.size()))});
  }
  for (const Slot& s : b.slots) {
    if (s.kind != Kind::DspLink || s.link_mbytes_s <= 0) continue;
    const double bytes = (beat_bits(Stream::MinFind, b.cameras, 1, false) + 7) / 8;
    const double beats_s = std::min(s.link_mbytes_s * 1e6 / bytes, clk);
    out.limits.push_back(
        {"link", beats_s / (W * H),
         fmt("%g MB/s / (%g bytes per result x %g x %g)", s.link_mbytes_s, bytes, W, H)});
  }
  return out;
}

// ------------------------------------------------------------------------------------ report
Report BoardSim::report(const std::string& engine, double wall_s) const {
  const Board& b = board_;
  Report r;
  r.board = b.name;
  r.source = b.source;
  r.engine = engine;
  r.frames = sink_->frames_done();
  r.frames_dropped = dig_->frames_dropped();
  r.cycles = kernel_.now();
  r.clock_mhz = b.clock_mhz;
  r.pixel_clock_mhz = b.pixel_clock_mhz;
  r.cameras = b.cameras;
  r.width = b.width;
  r.height = b.height;
  r.disparities = b.params.disparities;
  r.window = b.params.window;
  const int F = r.frames;
  const double clk = b.clock_mhz * 1e6;
  r.bounds = board_bounds(b);
  r.chains = static_cast<int>(r.bounds.chains.size());
  r.limit = r.bounds.lowest().name;
  r.bound_fps = r.bounds.lowest().fps;
  r.scheduled = !b.schedule.empty();
  const int f0 = steady_first_frame(b, F);
  double pd_window = 0;  // point-disparities of the steady-state window's frames
  const FrameConfig whole = FrameConfig::whole(b.width, b.height, b.params.disparities);
  for (int f = 0; f < F; ++f) {
    FrameTime t;
    t.frame = f;
    t.entry = r.scheduled ? f % static_cast<int>(b.schedule.size()) : 0;
    const FrameConfig& fc = r.scheduled ? b.schedule[static_cast<std::size_t>(t.entry)] : whole;
    t.width = fc.width;
    t.height = fc.height;
    t.planes = fc.planes;
    t.done_cycle = sink_->frame_done(f);
    if (f > 0) {
      t.cycles = double(t.done_cycle - sink_->frame_done(f - 1));
      t.fps = clk / *t.cycles;
      if (f0 >= 0 && f > f0) pd_window += double(fc.width) * fc.height * fc.planes;
    }
    r.per_frame.push_back(t);
  }
  if (f0 >= 0) {
    const double span = double(sink_->frame_done(F - 1) - sink_->frame_done(f0));
    const double cpf = span / double(F - 1 - f0);
    r.cycles_per_frame = cpf;
    r.fps = clk / cpf;
    r.mpds = pd_window * clk / span / 1e6;
    r.ratio = *r.fps / r.bound_fps;
    r.steady_from = f0;
  } else {
    r.steady_note = F < 2 ? "not measured: a frame rate needs at least 2 frames"
                          : "not measured: a rate over a schedule of " +
                                std::to_string(b.schedule.size()) + " frames needs at least " +
                                std::to_string(b.schedule.size() + 1) +
                                " frames (a whole period after the first frame)";
  }
  if (F >= 1) {
    r.latency_cycles = double(sink_->frame_done(0) - dig_->frame_start(0) + 1);
    r.latency_first_cycles = double(sink_->first_beat(0) - dig_->frame_start(0) + 1);
  }
  // modules
  const Unit* top = nullptr;
  for (const auto& u : units_) {
    ModuleReport m;
    m.name = u->name();
    m.kind = kind_name(u->kind());
    m.impl = b.slot(u->name()).impl;
    m.act = u->activity();
    m.frame_cycles = u->frame_cycles();
    m.bound_fps = m.frame_cycles > 0 ? clk / double(m.frame_cycles) : 0;
    r.modules.push_back(m);
    if (top == nullptr || u->activity().busy > top->activity().busy) top = u.get();
  }
  r.bottleneck = top != nullptr ? top->name() : "";
  r.explanation = explain(*top, r.cycles);
  // FIFOs and links (and the conservation of beats: nothing dropped, nothing invented)
  for (std::size_t i = 0; i < buffers_.size(); ++i) {
    const BeatBuffer& c = *buffers_[i];
    if (c.pushes() != c.pops() + c.level()) {
      throw chan::ChannelError("FIFO '" + c.name() + "' lost beats: " + std::to_string(c.pushes()) +
                               " pushed, " + std::to_string(c.pops()) + " popped, " +
                               std::to_string(c.level()) + " stored");
    }
    FifoReport f;
    f.name = c.name();
    f.depth = c.capacity();
    f.depth_from = buffer_from_[i];
    f.high_water = c.high_water();
    f.beats = c.pushes();
    f.full_cycles = c.full_cycles();
    f.bits = buffer_bits_[i];
    f.link_utilisation =
        r.cycles > 0 ? double(f.beats) * f.bits / (double(r.cycles) * b.link_width) : 0;
    r.fifos.push_back(f);
  }
  r.mismatches = sink_->mismatches();
  r.bit_exact = r.frames == b.frames && r.mismatches == 0;
  r.first_x = sink_->first_x();
  r.first_y = sink_->first_y();
  r.wall_s = wall_s;
  r.cycles_per_s = wall_s > 0 ? double(r.cycles) / wall_s : 0;
  r.cost = board_cost(b, r);
  return r;
}

std::string BoardSim::explain(const Unit& top, std::uint64_t cycles) const {
  const Board& b = board_;
  std::ostringstream os;
  const double busy = cycles > 0 ? double(top.activity().busy) / double(cycles) : 0;
  os << "'" << top.name() << "' (" << kind_name(top.kind()) << ") is busy " << std::fixed;
  os.precision(1);
  os << 100 * busy << " % of the cycles";
  os << kind_info(top.kind()).explain(b, b.slot(top.name()), top);
  return os.str();
}

namespace {

nlohmann::json opt(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

}  // namespace

nlohmann::json Report::to_json() const {
  using nlohmann::json;
  json bj{{"camera", nullptr}, {"front", nullptr}, {"matching", nullptr},
          {"table", nullptr},  {"merge", nullptr}, {"link", nullptr}};
  json formulas = json::object(), chain_j = json::array();
  for (const Bound& x : bounds.limits) {
    bj[x.name] = x.fps;
    formulas[x.name] = x.formula;
  }
  for (const Bound& x : bounds.chains) {
    chain_j.push_back({{"min_find", x.name}, {"fps", x.fps}, {"formula", x.formula}});
  }
  json j{{"board", board},
         {"source", source},
         {"engine", engine},
         {"config",
          {{"clock_mhz", clock_mhz},
           {"pixel_clock_mhz", pixel_clock_mhz},
           {"cameras", cameras},
           {"width", width},
           {"height", height},
           {"disparities", disparities},
           {"window", window},
           {"matching_chains", chains}}},
         {"frames", frames},
         {"frames_dropped", frames_dropped},
         {"cycles", cycles},
         {"cycles_per_frame", opt(cycles_per_frame)},
         {"fps", opt(fps)},
         {"mpds_per_s", opt(mpds)},
         {"latency_cycles", latency_cycles},
         {"latency_us", latency_cycles / clock_mhz},
         {"latency_first_result_cycles", latency_first_cycles},
         {"bounds", bj},
         {"bound_formulas", formulas},
         {"matching_per_chain", chain_j},
         {"limit", limit},
         {"bound_fps", bound_fps},
         {"ratio", opt(ratio)},
         {"peak_lanes_x_clock_fps", bounds.peak_fps},
         {"bottleneck", bottleneck},
         {"explanation", explanation},
         {"bit_exact", bit_exact},
         {"mismatches", mismatches},
         {"simulation", {{"wall_s", wall_s}, {"cycles_per_s", cycles_per_s}}}};
  if (!fps) j["steady_state"] = steady_note;
  if (fps && scheduled) j["steady_from_frame"] = steady_from;
  json pf = json::array();
  for (const FrameTime& t : per_frame) {
    pf.push_back({{"frame", t.frame},
                  {"schedule_entry", scheduled ? json(t.entry) : json(nullptr)},
                  {"width", t.width},
                  {"height", t.height},
                  {"planes", t.planes},
                  {"done_cycle", t.done_cycle},
                  {"cycles", opt(t.cycles)},
                  {"fps", opt(t.fps)}});
  }
  j["per_frame"] = pf;
  if (mismatches > 0) j["first_mismatch"] = {first_x, first_y};
  json mods = json::array();
  for (const ModuleReport& m : modules) {
    mods.push_back(
        {{"name", m.name},
         {"kind", m.kind},
         {"impl", m.impl},
         {"busy", m.act.busy},
         {"stall", m.act.stall},
         {"idle", m.act.idle},
         {"frame_cycles", m.frame_cycles},
         // no own work per frame (the DSP link): no bound of its own, not 0 frames/s
         {"bound_fps", m.frame_cycles > 0 ? nlohmann::json(m.bound_fps) : nlohmann::json()}});
  }
  j["modules"] = mods;
  json fs = json::array();
  for (const FifoReport& f : fifos) {
    fs.push_back({{"name", f.name},
                  {"depth", f.depth},
                  {"depth_from", f.depth_from},
                  {"high_water", f.high_water},
                  {"beats", f.beats},
                  {"full_cycles", f.full_cycles},
                  {"beat_bits", f.bits},
                  {"link_utilisation", f.link_utilisation}});
  }
  j["fifos"] = fs;
  j["cost"] = cost.to_json();
  return j;
}

namespace {

/// The board, its frame rate and latency, bounds, bottleneck and bit-exactness (to_table's head).
void summary_lines(const Report& r, std::ostringstream& os) {
  char line[512];
  os << "board '" << r.board << "' (" << r.source << "), engine " << r.engine << "\n";
  std::snprintf(line, sizeof line,
                "  %d cameras %dx%d, %d disparities, window %d, board clock %.3g MHz, pixel clock "
                "%.3g MHz, %d matching chain(s)\n",
                r.cameras, r.width, r.height, r.disparities, r.window, r.clock_mhz,
                r.pixel_clock_mhz, r.chains);
  os << line;
  std::snprintf(line, sizeof line, "  frames %d (dropped %d), %llu cycles\n", r.frames,
                r.frames_dropped, static_cast<unsigned long long>(r.cycles));
  os << line;
  if (r.fps && r.scheduled) {
    std::snprintf(line, sizeof line,
                  "  cycles/frame %.0f   frame rate %.2f frames/s   %.1f Mpds/s (steady state, "
                  "frames %d to %d: whole periods of the schedule)\n",
                  *r.cycles_per_frame, *r.fps, *r.mpds, r.steady_from, r.frames - 1);
  } else if (r.fps) {
    std::snprintf(line, sizeof line,
                  "  cycles/frame %.0f   frame rate %.2f frames/s   %.1f Mpds/s (steady state, "
                  "first to last frame)\n",
                  *r.cycles_per_frame, *r.fps, *r.mpds);
  } else if (r.frames >= 2) {
    std::snprintf(line, sizeof line, "  frame rate: %s; run more frames\n", r.steady_note.c_str());
  } else {
    std::snprintf(line, sizeof line,
                  "  frame rate: not measured -- a rate needs at least 2 frames (the time of one "
                  "frame is its latency, below); run --frames 2 or more\n");
  }
  os << line;
  if (!r.scheduled) return;
  os << "  per-frame schedule (each frame's cycles since the previous frame's last result):\n"
        "    frame  entry  region    planes     cycles  frames/s\n";
  for (const FrameTime& t : r.per_frame) {
    std::snprintf(line, sizeof line, "    %5d  %5d  %4dx%-4d  %6d", t.frame, t.entry, t.width,
                  t.height, t.planes);
    os << line;
    if (t.cycles) {
      std::snprintf(line, sizeof line, "  %9.0f  %8.2f\n", *t.cycles, *t.fps);
    } else {
      std::snprintf(line, sizeof line, "  %9s  %8s  (first frame: its time is the latency)\n", "-",
                    "-");
    }
    os << line;
  }
}

/// Every bound, the limit and the simulated rate against it.
void bound_lines(const Report& r, std::ostringstream& os) {
  char line[512];
  os << "  bounds (frames/s; docs/board.md \"Bounds\"):\n";
  for (const Bound& x : r.bounds.limits) {
    std::snprintf(line, sizeof line, "    %-9s %10.2f  %s%s\n", x.name.c_str(), x.fps,
                  x.formula.c_str(), x.name == r.limit ? "  <- limit" : "");
    os << line;
  }
  if (r.bounds.chains.size() > 1) {
    for (const Bound& x : r.bounds.chains) {
      std::snprintf(line, sizeof line, "      chain %-6s %8.2f  %s\n", x.name.c_str(), x.fps,
                    x.formula.c_str());
      os << line;
    }
  }
  std::snprintf(line, sizeof line,
                "    peak (lanes x clock) %.2f frames/s: no group rounding, flush slots or overlap "
                "rows\n",
                r.bounds.peak_fps);
  os << line;
  if (r.ratio) {
    std::snprintf(line, sizeof line, "  limit: %s %.2f frames/s; simulated / limit = %.4f\n",
                  r.limit.c_str(), r.bound_fps, *r.ratio);
  } else {
    std::snprintf(line, sizeof line,
                  "  limit: %s %.2f frames/s; simulated / limit: not measured "
                  "(1 frame)\n",
                  r.limit.c_str(), r.bound_fps);
  }
  os << line;
}

/// Latency, bottleneck, bit-exactness and the simulation's own speed.
void outcome_lines(const Report& r, std::ostringstream& os) {
  char line[512];
  std::snprintf(line, sizeof line,
                "  latency %.0f cycles (%.1f us) camera start to last result, "
                "%.0f to the first\n",
                r.latency_cycles, r.latency_cycles / r.clock_mhz, r.latency_first_cycles);
  os << line;
  os << "  bottleneck: " << r.bottleneck << " -- " << r.explanation << "\n";
  if (r.bit_exact) {
    os << "  bit-exact: yes (every frame equals the golden model)\n";
  } else {
    os << "  bit-exact: no (" << r.mismatches << " mismatches";
    if (r.mismatches > 0) os << ", first at (" << r.first_x << ", " << r.first_y << ")";
    os << ")\n";
  }
  std::snprintf(line, sizeof line, "  simulation: %.2f s wall, %.2f M cycles/s\n", r.wall_s,
                r.cycles_per_s / 1e6);
  os << line;
}

/// The module and FIFO tables.
void unit_tables(const Report& r, std::ostringstream& os) {
  char line[512];
  os << "\n  module       kind       impl    busy %  stall %  idle %  own cycles/frame  own bound "
        "f/s\n";
  for (const ModuleReport& m : r.modules) {
    const double t = double(m.act.busy + m.act.stall + m.act.idle);
    char own[64] = "               -              -";  // no own work per frame: no bound
    if (m.frame_cycles > 0) {
      std::snprintf(own, sizeof own, "%16llu  %13.1f",
                    static_cast<unsigned long long>(m.frame_cycles), m.bound_fps);
    }
    std::snprintf(line, sizeof line, "  %-12s %-10s %-6s %7.1f  %7.1f  %6.1f  %s%s\n",
                  m.name.c_str(), m.kind.c_str(), m.impl.c_str(), 100 * m.act.busy / t,
                  100 * m.act.stall / t, 100 * m.act.idle / t, own,
                  m.name == r.bottleneck ? "  <- bottleneck" : "");
    os << line;
  }
  os << "\n  FIFO / link                          depth  high-water  full cycles  bits  link use %"
        "  depth is\n";
  for (const FifoReport& f : r.fifos) {
    std::snprintf(line, sizeof line, "  %-36s %5u  %10u  %11llu  %4d  %9.1f  %s\n", f.name.c_str(),
                  f.depth, f.high_water, static_cast<unsigned long long>(f.full_cycles), f.bits,
                  100 * f.link_utilisation, f.depth_from.c_str());
    os << line;
  }
}

}  // namespace

std::string Report::to_table() const {
  std::ostringstream os;
  summary_lines(*this, os);
  bound_lines(*this, os);
  outcome_lines(*this, os);
  unit_tables(*this, os);
  os << cost.to_table();
  return os.str();
}

}  // namespace sm::board
