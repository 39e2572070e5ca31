// SPDX-License-Identifier: MIT
// Board construction from a configuration, the plain clock loop, the watchdog and the report.
#include "sm/board/board.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sm/sw/render.hpp"

namespace sm::board {
namespace {

RtlFactory& rtl_factory() {
  static RtlFactory f;
  return f;
}

int stripe_rows(const Board& b, const Slot& s) {
  const int r = b.params.window / 2;
  return std::min(b.height, s.y1 + r) - std::max(0, s.y0 - r);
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
  return PipelineConfig::make(b.params, lut::rectified_table(b.width, b.height, in.baselines,
                                                             b.params.disparities, b.min_disparity));
}

// ------------------------------------------------------------------------------------ board
BeatBuffer* BoardSim::make_buffer(const std::string& name, unsigned depth) {
  const unsigned lat = 1 + static_cast<unsigned>(board_.link_latency);
  buffers_.push_back(std::make_unique<BeatBuffer>(name, depth + lat - 1, lat));
  return buffers_.back().get();
}

BoardSim::BoardSim(const Board& board, const PipelineConfig& config,
                   const std::vector<GreyImage>& grey)
    : board_(board) {
  data_ = std::make_unique<FrameData>(config, grey);
  const Board& b = board_;
  std::map<std::string, Unit*> by_name;
  // merge inputs, from the routes
  std::vector<MergeModel::Input> merge_inputs;
  for (const Route& r : b.routes) {
    for (const auto& [ts, tp] : r.to) {
      if (b.slot(ts).kind == Kind::Merge) {
        const Slot& m = b.slot(r.from_slot);
        merge_inputs.push_back(MergeModel::Input{tp, m.d0, m.d1, m.y0, m.y1});
      }
    }
  }
  for (const Slot& s : b.slots) {
    std::unique_ptr<Unit> u;
    const int r = b.params.window / 2;
    if (s.impl == "rtl") {
      if (!rtl_factory()) {
        throw std::invalid_argument("slots." + s.name + ".impl = 'rtl': this build has no "
                                    "Verilated models (configure with the front and match RTL "
                                    "folders in SM_RTL_UNITS)");
      }
      u = rtl_factory()(b, s, *data_, stripe_rows(b, s), std::max(0, s.y0 - r));
      if (s.kind == Kind::MinFind) data_->want_subrange(s.d0, s.d1);
    } else {
      switch (s.kind) {
        case Kind::Digitizer: {
          auto d = std::make_unique<DigitizerModel>(s.name, b, *data_, &gate_);
          dig_ = d.get();
          u = std::move(d);
          break;
        }
        case Kind::Front: u = std::make_unique<FrontModel>(s.name, b, *data_); break;
        case Kind::Gc: u = std::make_unique<GcModel>(s.name, b, s, &gate_); break;
        case Kind::Sad: u = std::make_unique<SadModel>(s.name, b, s); break;
        case Kind::Ssad:
          u = std::make_unique<SsadModel>(s.name, b, s, stripe_rows(b, s), std::max(0, s.y0 - r));
          break;
        case Kind::MinFind:
          data_->want_subrange(s.d0, s.d1);
          u = std::make_unique<MinFindModel>(s.name, b, s, *data_);
          break;
        case Kind::Merge: u = std::make_unique<MergeModel>(s.name, b, merge_inputs); break;
        case Kind::DspLink: {
          auto d = std::make_unique<DspLinkModel>(s.name, b, s, *data_);
          sink_ = d.get();
          u = std::move(d);
          break;
        }
      }
    }
    by_name[s.name] = u.get();
    units_.push_back(std::move(u));
  }
  // channels: one FIFO per (route, destination), the crossbar latency on top of its register
  const bool split = b.split();
  for (const Route& r : b.routes) {
    Unit* src = by_name.at(r.from_slot);
    const Slot& fs = b.slot(r.from_slot);
    const Stream st = output_ports(fs.kind).front().second;
    const int bits = beat_bits(st, b.cameras, fs.lanes > 0 ? fs.lanes : 1,
                               split && fs.kind == Kind::MinFind);
    for (const auto& [ts, tp] : r.to) {
      const Slot& dsl = b.slot(ts);
      int depth = dsl.fifo_depth > 0 ? dsl.fifo_depth : b.fifo_depth;
      if (dsl.kind == Kind::Merge && static_cast<MergeModel*>(by_name.at(ts))->stripes() > 1) {
        depth = std::max(depth, b.width + 2);  // a line buffer per input of a striped merge
      }
      BeatBuffer* buf = make_buffer(r.from_slot + "." + r.from_port + "->" + ts + "." + tp,
                                    static_cast<unsigned>(depth));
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
  data_->prepare();
  for (auto& u : units_) kernel_.add(u.get());
  for (auto& c : buffers_) kernel_.add(c.get());
  kernel_.add(&gate_);
  const std::uint64_t period = dig_->frame_cycles();
  watchdog_limit_ = b.watchdog_cycles > 0 ? b.watchdog_cycles
                                          : std::max<std::uint64_t>(1000000, 4 * period);
}

BoardSim::~BoardSim() = default;

bool BoardSim::finished() const { return sink_->frames_done() >= board_.frames; }

void BoardSim::watchdog(std::uint64_t now) {
  std::uint64_t moves = dig_->activity().busy;
  for (const auto& c : buffers_) moves += c->pushes();
  if (moves != last_moves_) {
    last_moves_ = moves;
    last_move_cycle_ = now;
    return;
  }
  if (now - last_move_cycle_ < watchdog_limit_) return;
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
    os << ": FIFO '" << c->name() << "' is full (" << c->level() << "/" << c->capacity()
       << ") and its consumer, module '" << u->name() << "', does not take beats: "
       << u->waiting_for();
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
    kernel_.step();
    if (after_edge()) break;
    const std::uint64_t now = kernel_.now();
    if (progress && (now & 65535) == 0) progress(now, sink_->frames_done());
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report("direct", wall);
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
  if (F >= 2) {
    r.cycles_per_frame = double(sink_->frame_done(F - 1) - sink_->frame_done(0)) / double(F - 1);
  } else if (F == 1) {
    r.cycles_per_frame = double(sink_->frame_done(0) - dig_->frame_start(0) + 1);
  }
  const double clk = b.clock_mhz * 1e6;
  r.fps = r.cycles_per_frame > 0 ? clk / r.cycles_per_frame : 0;
  r.mpds = double(b.width) * b.height * b.params.disparities * r.fps / 1e6;
  if (F >= 1) {
    r.latency_cycles = double(sink_->frame_done(0) - dig_->frame_start(0) + 1);
    r.latency_first_cycles = double(sink_->first_beat(0) - dig_->frame_start(0) + 1);
  }
  // ideal bounds
  r.camera_fps = b.pixel_clock_mhz * 1e6 / double(b.camera_frame_clocks());
  double match = 1e300;
  for (const Slot& s : b.slots) {
    if (s.kind != Kind::MinFind) continue;
    ++r.chains;
    const double pds = double(b.width) * (s.y1 - s.y0) * (s.d1 - s.d0);
    match = std::min(match, s.lanes * clk / pds);
  }
  r.matching_bound_fps = match;
  r.ideal_fps = std::min(r.camera_fps, match);
  r.ideal_limit = r.camera_fps <= match ? "camera" : "matching";
  r.ratio = r.ideal_fps > 0 ? r.fps / r.ideal_fps : 0;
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
  {
    std::ostringstream os;
    const double busy = r.cycles > 0 ? double(top->activity().busy) / double(r.cycles) : 0;
    os << "'" << top->name() << "' (" << kind_name(top->kind()) << ") is busy " << std::fixed;
    os.precision(1);
    os << 100 * busy << " % of the cycles";
    if (top->kind() == Kind::Digitizer) {
      os << ": the board is camera-limited (frame period " << top->frame_cycles()
         << " cycles including blanking)";
    } else if (top->kind() == Kind::Merge || top->kind() == Kind::Front) {
      os << "; it handles W x H = " << b.width * b.height << " beats per frame at most one per cycle";
    } else if (top->kind() == Kind::DspLink) {
      os << ": the host link is the limit";
    } else if (top->frame_cycles() > 0) {
      const Slot& s = b.slot(top->name());
      const double ideal = double(b.width) * (s.y1 - s.y0) * (s.d1 - s.d0) / std::max(1, s.lanes);
      os << "; its own work is " << top->frame_cycles() << " cycles per frame vs the ideal "
         << std::llround(ideal) << " (W x rows x D / lanes)";
      const int G = (s.d1 - s.d0 + s.lanes - 1) / s.lanes;
      if (G * s.lanes != s.d1 - s.d0) {
        os << "; lanes do not divide the sub-range (" << s.d1 - s.d0 << " disparities in " << G
           << " groups of " << s.lanes << ")";
      }
      if (top->kind() == Kind::Ssad) {
        os << "; the SSAD flush slots r (W + rows) per group add "
           << (b.params.window / 2) * (b.width + (s.y1 - s.y0)) << " slots per group";
      }
      if (s.y1 - s.y0 < b.height) os << "; its stripe re-reads the window overlap rows";
    }
    r.explanation = os.str();
  }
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
    f.capacity = c.capacity();
    f.high_water = c.high_water();
    f.beats = c.pushes();
    f.full_cycles = c.full_cycles();
    f.bits = buffer_bits_[i];
    f.link_utilisation = r.cycles > 0 ? double(f.beats) * f.bits / (double(r.cycles) * b.link_width)
                                      : 0;
    r.fifos.push_back(f);
  }
  r.mismatches = sink_->mismatches();
  r.bit_exact = r.frames == b.frames && r.mismatches == 0;
  r.first_x = sink_->first_x();
  r.first_y = sink_->first_y();
  r.wall_s = wall_s;
  r.cycles_per_s = wall_s > 0 ? double(r.cycles) / wall_s : 0;
  return r;
}

nlohmann::json Report::to_json() const {
  using nlohmann::json;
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
         {"cycles_per_frame", cycles_per_frame},
         {"fps", fps},
         {"mpds_per_s", mpds},
         {"latency_cycles", latency_cycles},
         {"latency_us", latency_cycles / clock_mhz},
         {"latency_first_result_cycles", latency_first_cycles},
         {"ideal",
          {{"camera_fps", camera_fps},
           {"matching_bound_fps", matching_bound_fps},
           {"ideal_fps", ideal_fps},
           {"limit", ideal_limit},
           {"ratio", ratio}}},
         {"bottleneck", bottleneck},
         {"explanation", explanation},
         {"bit_exact", bit_exact},
         {"mismatches", mismatches},
         {"simulation", {{"wall_s", wall_s}, {"cycles_per_s", cycles_per_s}}}};
  if (mismatches > 0) j["first_mismatch"] = {first_x, first_y};
  json mods = json::array();
  for (const ModuleReport& m : modules) {
    mods.push_back({{"name", m.name},
                    {"kind", m.kind},
                    {"impl", m.impl},
                    {"busy", m.act.busy},
                    {"stall", m.act.stall},
                    {"idle", m.act.idle},
                    {"frame_cycles", m.frame_cycles},
                    {"bound_fps", m.bound_fps}});
  }
  j["modules"] = mods;
  json fs = json::array();
  for (const FifoReport& f : fifos) {
    fs.push_back({{"name", f.name},
                  {"capacity", f.capacity},
                  {"high_water", f.high_water},
                  {"beats", f.beats},
                  {"full_cycles", f.full_cycles},
                  {"beat_bits", f.bits},
                  {"link_utilisation", f.link_utilisation}});
  }
  j["fifos"] = fs;
  return j;
}

std::string Report::to_table() const {
  std::ostringstream os;
  char line[512];
  os << "board '" << board << "' (" << source << "), engine " << engine << "\n";
  std::snprintf(line, sizeof line,
                "  %d cameras %dx%d, %d disparities, window %d, board clock %.3g MHz, pixel clock "
                "%.3g MHz, %d matching chain(s)\n",
                cameras, width, height, disparities, window, clock_mhz, pixel_clock_mhz, chains);
  os << line;
  std::snprintf(line, sizeof line,
                "  frames %d (dropped %d), %llu cycles\n  cycles/frame %.0f   frame rate %.2f "
                "frames/s   %.1f Mpds/s\n",
                frames, frames_dropped, static_cast<unsigned long long>(cycles), cycles_per_frame,
                fps, mpds);
  os << line;
  std::snprintf(line, sizeof line,
                "  ideal: camera %.2f frames/s, matching %.2f frames/s -> %.2f (%s); simulated / "
                "ideal = %.3f\n",
                camera_fps, matching_bound_fps, ideal_fps, ideal_limit.c_str(), ratio);
  os << line;
  std::snprintf(line, sizeof line, "  latency %.0f cycles (%.1f us) camera start to last result, "
                "%.0f to the first\n", latency_cycles, latency_cycles / clock_mhz,
                latency_first_cycles);
  os << line;
  os << "  bottleneck: " << bottleneck << " -- " << explanation << "\n";
  if (bit_exact) {
    os << "  bit-exact: yes (every frame equals the golden model)\n";
  } else {
    os << "  bit-exact: no (" << mismatches << " mismatches";
    if (mismatches > 0) os << ", first at (" << first_x << ", " << first_y << ")";
    os << ")\n";
  }
  std::snprintf(line, sizeof line, "  simulation: %.2f s wall, %.2f M cycles/s\n", wall_s,
                cycles_per_s / 1e6);
  os << line;
  os << "\n  module       kind       impl    busy %  stall %  idle %  own cycles/frame  own bound f/s\n";
  for (const ModuleReport& m : modules) {
    const double t = double(m.act.busy + m.act.stall + m.act.idle);
    std::snprintf(line, sizeof line, "  %-12s %-10s %-6s %7.1f  %7.1f  %6.1f  %16llu  %13.1f%s\n",
                  m.name.c_str(), m.kind.c_str(), m.impl.c_str(), 100 * m.act.busy / t,
                  100 * m.act.stall / t, 100 * m.act.idle / t,
                  static_cast<unsigned long long>(m.frame_cycles), m.bound_fps,
                  m.name == bottleneck ? "  <- bottleneck" : "");
    os << line;
  }
  os << "\n  FIFO / link                          depth  high-water  full cycles  bits  link use %\n";
  for (const FifoReport& f : fifos) {
    std::snprintf(line, sizeof line, "  %-36s %5u  %10u  %11llu  %4d  %9.1f\n", f.name.c_str(),
                  f.capacity, f.high_water, static_cast<unsigned long long>(f.full_cycles), f.bits,
                  100 * f.link_utilisation);
    os << line;
  }
  return os.str();
}

}  // namespace sm::board
