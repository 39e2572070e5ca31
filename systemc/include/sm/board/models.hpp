// SPDX-License-Identifier: MIT
// Cycle models of the board's modules (docs/board.md "Cycle models"). Each is a Clocked with one
// tick per cycle and explicit state registers, and follows the handshake and stall rules of its
// RTL unit's header (rtl/*/sm_*.sv) exactly: the front, geometry compensation, SAD, SSAD and
// min-finder models are compared cycle for cycle with the Verilated RTL in tests/sc. Their data is replayed
// from FrameData (the golden model), so a cycle costs a few nanoseconds whatever the lane count.
#pragma once

#include <array>
#include <map>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "sm/board/config.hpp"
#include "sm/board/frame_data.hpp"
#include "sm/chan/chan.hpp"

namespace sm::board {

using BeatIn = chan::In<Beat>;
using BeatOut = chan::Out<Beat>;

/// Beats of a producer that can be in flight at once (an MfRing's length): the largest FIFO its
/// output feeds, plus its output registers and the beat of this cycle, with room to spare.
inline std::size_t in_flight(const BeatOut& out) {
  std::size_t cap = 0;
  for (const auto* b : out.buffers()) cap = std::max<std::size_t>(cap, b->capacity());
  return cap + 8;
}
using BeatBuffer = chan::Buffer<Beat>;

/// Own cycles per frame of a SAD or a min-finder: one input beat per cycle, W x rows x G beats
/// (G = ceil(disparities / lanes) groups per pixel).
std::uint64_t match_frame_cycles(int width, int rows, int groups);
/// Own cycles per frame of an SSAD: its sequencer's (W rows + r (W + rows)) G slots, the r (W +
/// rows) flush slots per group consuming no input (sm_ssad's header).
std::uint64_t ssad_frame_cycles(int width, int rows, int groups, int r);

/// \brief The frames' configurations as the cycle models see them (docs/board.md "Per-frame
/// schedule"): frame f uses entry f mod size(), with its region size, planes and golden data.
struct FramePlan {
  struct Entry {
    int width = 0, height = 0, planes = 0;
    const FrameData* data = nullptr;  ///< the configuration's golden data (FrameData region form)
  };
  std::vector<Entry> entries;
  const Entry& of(std::uint32_t frame) const { return entries[frame % entries.size()]; }
};

/// Cycles a module spent working, stalled by a full output, and waiting for input. What counts
/// as which, per module, is in docs/board.md ("Cycle models and their RTL"); a unit's RTL wrapper
/// counts the same from the RTL's handshake and state.
struct Activity {
  std::uint64_t busy = 0, stall = 0, idle = 0;
};

/// \brief A board module: ports, activity counters and a description of what it waits for.
class Unit : public chan::Clocked {
 public:
  Unit(std::string name, Kind kind) : Clocked(std::move(name)), kind_(kind) {}
  Kind kind() const { return kind_; }
  const Activity& activity() const { return act_; }
  /// Input ports by name ("in", "in0"...), output port "out".
  std::vector<std::pair<std::string, BeatIn*>> inputs() { return ins_; }
  BeatOut* output() { return out_; }
  /// Cycles of work one frame needs on this module alone (its own bound), 0 if not meaningful.
  virtual std::uint64_t frame_cycles() const { return 0; }
  /// What the unit is waiting for right now (watchdog diagnostics).
  virtual std::string waiting_for() const;
  /// This cycle's state, 0 idle, 1 busy, 2 stalled (for waveform tracing).
  const int& state_ref() const { return state_; }
  /// A per-frame schedule (it outlives the unit); units whose frame size follows the schedule
  /// (gc, SSAD, min-finder, DSP link) take each frame's from it. Not called: every frame whole.
  virtual void set_plan(const FramePlan* /*plan*/) {}

 protected:
  void mark(bool busy, bool stalled) {
    if (busy) {
      ++act_.busy;
      state_ = 1;
    } else if (stalled) {
      ++act_.stall;
      state_ = 2;
    } else {
      ++act_.idle;
      state_ = 0;
    }
  }
  /// mark(false, false): a cycle of a unit with nothing to do (its early exit).
  void mark_idle() {
    ++act_.idle;
    state_ = 0;
  }
  Kind kind_;
  int state_ = 0;
  Activity act_;
  std::vector<std::pair<std::string, BeatIn*>> ins_;
  BeatOut* out_ = nullptr;
};

/// \brief The 2-beat output register of every unit (sm_stream_reg: a 2-deep sm_stream_fifo).
struct Reg2 {
  std::array<Beat, 2> m{};
  int rd = 0, cnt = 0;
  bool full() const { return cnt == 2; }
  const Beat& head() const { return m[static_cast<std::size_t>(rd)]; }
  /// Apply one edge: pop (head taken) and/or push, both decided on the state before the edge.
  void apply(bool pop, bool push, const Beat& b) {
    if (push) m[static_cast<std::size_t>((rd + cnt) & 1)] = b;
    if (pop) rd ^= 1;
    cnt += int(push) - int(pop);
  }
  void pop(bool pop) {
    if (pop) rd ^= 1;
    cnt -= int(pop);
  }
  /// Where a push of this edge goes (before apply(pop, true) commits it): the free slot (a
  /// popped head is another slot unless the register is empty).
  Beat& push_slot() { return m[static_cast<std::size_t>((rd + cnt) & 1)]; }
  void apply(bool pop, bool push) {
    if (pop) rd ^= 1;
    cnt += int(push) - int(pop);
  }
};

/// \brief Frame-buffer credits between the digitizer and the geometry-compensation units: a
/// camera frame starts only when every gc has a free frame buffer for it (double buffering). A
/// registered channel like the FIFOs: a credit released in a cycle is seen from the next one.
struct FrameGate : chan::Channel {
  std::vector<int> credits, released;
  int add() {
    credits.push_back(2);
    released.push_back(0);
    return static_cast<int>(credits.size()) - 1;
  }
  bool available() const {
    for (int c : credits) {
      if (c <= 0) return false;
    }
    return true;
  }
  void take() {
    for (int& c : credits) --c;
  }
  void release(int i) {
    ++released[static_cast<std::size_t>(i)];
    any = true;
  }
  void commit(std::uint64_t) final {
    if (!any) return;
    for (std::size_t i = 0; i < credits.size(); ++i) {
      credits[i] += released[i];
      released[i] = 0;
    }
    any = false;
  }
  bool any = false;  ///< a release since the last edge
};

/// \brief Cameras in lock step and the digitizer (sm_digitizer: 1-cycle stream register). Pixel
/// (x, y) of a frame started at cycle S arrives at S + floor((y (W + hb) + x) clk / pixclk).
/// The camera cannot wait: a pixel that finds the output register full is an overflow (thrown).
class DigitizerModel final : public Unit {
 public:
  DigitizerModel(const std::string& name, const Board& b, const FrameData& data, FrameGate* gate);
  void tick(std::uint64_t now) override;
  std::uint64_t frame_cycles() const override { return period_; }
  std::string waiting_for() const override;
  int frames_dropped() const { return dropped_; }
  bool done() const { return frame_ == frames_ && !active_; }
  std::uint64_t frame_start(int f) const { return starts_.at(static_cast<std::size_t>(f)); }
  BeatOut out;

 private:
  const FrameData& data_;
  FrameGate* gate_;
  int W_, H_, hb_, frames_;
  bool live_;
  double ratio_;
  std::uint64_t period_;
  bool active_ = false;
  int frame_ = 0, dropped_ = 0;
  int k_ = 0;  // next pixel of the active frame
  std::uint64_t start_ = 0, next_pixel_ = 0, next_allowed_ = 0, live_next_ = 0;
  std::vector<std::uint64_t> starts_;
  Reg2 reg_;
};

/// \brief LoG convolvers and compressors of all cameras in lock step and their join (sm_front:
/// per camera sm_log_conv -> sm_compress, joined into one codes beat), cycle for cycle: the
/// LoG's 2-beat input register, its c0 vertical control (input and output positions, the
/// one-frame-ahead flag, credits for its R + beats::kLogFifoSlack beat output FIFO), the c1 .. c5 valid pipeline with
/// the c2 horizontal control, the output FIFO, the compressor's 2-beat register and the join's
/// 2-beat register. Without stalls output (x, y) leaves 9 cycles after input
/// (min(x+R, W-1), min(y+R, H-1)) arrived, one beat per cycle; the vertical flush of a frame
/// overlaps the next frame's first rows. Compared with the Verilated sm_front in tests/sc.
class FrontModel final : public Unit {
 public:
  FrontModel(const std::string& name, const Board& b, const FrameData& data);
  void tick(std::uint64_t now) override;
  std::uint64_t frame_cycles() const override;
  BeatIn in;
  BeatOut out;

 private:
  const FrameData& data_;
  int W_, H_, R_, depth_;  // depth_: the LoG output FIFO, R + kLogFifoSlack beats
  int in_cnt_ = 0;         // LoG input register
  int xi_ = 0, ji_ = 0, xo_ = 0, yo_ = 0, inflight_ = 0;  // c0
  bool in_ahead_ = false;
  bool v1_ = false, v3_ = false, v4_ = false, v5_ = false;
  int na_ = 0, hx_ = 0;  // c2: columns of the line in, next output column
  bool h_ahead_ = false;
  int fifo_cnt_ = 0;     // LoG output FIFO
  int comp_cnt_ = 0;     // compressor output register
  int ox_ = 0, oy_ = 0;  // next output
  std::uint32_t frame_ = 0;
  Reg2 reg_;  // join register
};

/// \brief Geometry compensation (sm_gc), cycle for cycle: 2-beat input slice, double-buffered
/// frame store written at 1 beat/cycle, a free-running 4-stage matcher issuing one beat per cycle
/// against a credit counter of its 6-beat output FIFO, a buffer freed 3 cycles after its last
/// beat is issued. Extension (not in the RTL): table_ports limits the table reads per cycle
/// (1 + P (N - 1) per beat), and a stripe issues only its rows plus the SSAD window overlap.
class GcModel final : public Unit {
 public:
  GcModel(const std::string& name, const Board& b, const Slot& s, FrameGate* gate);
  void tick(std::uint64_t now) override;
  std::uint64_t frame_cycles() const override;
  std::string waiting_for() const override;
  int ye0() const { return ye0_; }
  int ye1() const { return ye1_; }
  void set_plan(const FramePlan* plan) override { plan_ = plan; }
  BeatIn in;
  BeatOut out;

 private:
  enum class Buf { Free, Stored, Busy };
  struct Stage {
    bool v = false, last = false;
    int buf = 0;
    Beat b;
  };
  FrameGate* gate_;
  int gate_id_ = -1;
  int W_, H_, G_, ye0_, ye1_;
  int IW_;  ///< pixels per matched row: W_, or the frame's region width (schedule)
  int lanes_;
  std::uint64_t full_cycles_ = 0;    ///< frame_cycles() of the whole frame
  const FramePlan* plan_ = nullptr;  ///< per-frame schedule, or none
  unsigned ii_ = 1;
  std::uint64_t last_issue_ = 0;
  bool issued_once_ = false;
  Reg2 slice_;
  std::array<Buf, 2> st_{Buf::Free, Buf::Free};
  int wsel_ = 0, wx_ = 0, wy_ = 0;
  bool active_ = false;
  int rsel_ = 0, ix_ = 0, iy_ = 0, g_ = 0;
  int cnt_ = 0;
  int extra_ = 0;            ///< compact stages K1..K5 between S0 and S1 (0 with full tables)
  int fifo_depth_ = 0;       ///< beats::kGcFifoDepth + extra_
  std::vector<Stage> pipe_;  ///< a ring: S0, the extra_ compact stages, S1, S2, S3 from head_
  std::size_t head_ = 0;
  /// Table memory bandwidth (docs/cost.md): a beat issues when credit_ >= cost_ (its table
  /// bytes x clock Hz); every cycle adds rate_ (bytes/s). 0: no limit.
  std::uint64_t rate_ = 0, cost_ = 0, credit_ = 0;
  std::array<Beat, 16> fifo_{};
  int frd_ = 0, fcnt_ = 0;
  std::uint32_t frame_no_ = 0;
  /// Between frames: the next frame's region and groups from the schedule.
  void load_frame();
  /// Fills s0, the S0 stage of the slot issued now (pixel ix_, iy_, group g_).
  void issue_stage(Stage& s0, std::uint64_t now, bool last, bool eol, bool eop);
  /// The issue position after a slot: next group, pixel, row, or the next frame's buffer.
  void advance_issue(bool eop, bool last);
};

/// \brief A register stage: each input beat passes into a 2-beat output register (sm_stream_reg),
/// one beat per cycle, latency 1; busy when it takes a beat, stalled when a beat waits for room.
class RegStage : public Unit {
 public:
  RegStage(const std::string& name, Kind kind);
  void tick(std::uint64_t now) override;
  BeatIn in;
  BeatOut out;

 private:
  Reg2 reg_;
};

/// \brief SAD (sm_sad): combinational sum into a 2-beat register; latency 1, 1 beat/cycle.
class SadModel final : public RegStage {
 public:
  SadModel(const std::string& name, const Board& b, const Slot& s);
  std::uint64_t frame_cycles() const override { return beats_; }

 private:
  std::uint64_t beats_;
};

/// \brief SSAD (sm_ssad), cycle for cycle: a sequencer over W h + r (W + h) slots per group
/// (flush slots consume no input), one stage of read-modify-write, a 2-beat output register.
class SsadModel final : public Unit {
 public:
  /// rows: the rows the module sees (its stripe with the window overlap), y_offset: first row.
  SsadModel(const std::string& name, const Board& b, const Slot& s, int rows, int y_offset);
  void tick(std::uint64_t now) override;
  std::uint64_t frame_cycles() const override;
  void set_plan(const FramePlan* plan) override { plan_ = plan; }
  BeatIn in;
  BeatOut out;

 private:
  int W_, H_, G_, r_, yoff_, lanes_;
  std::uint64_t full_cycles_ = 0;
  const FramePlan* plan_ = nullptr;
  bool start_ = true;
  int x_ = 0, y_ = 0, g_ = 0;
  bool v1_ = false, out1_ = false;
  Beat b1_;
  Reg2 reg_;
  std::uint32_t frame_no_ = 0;
};

/// \brief Min-finder (sm_min_find), cycle for cycle: a beat-summary register, the merge with the
/// running state, a 2-beat output register; latency 2, 1 input beat/cycle. Sends MfExt (the
/// sub-range values the merge needs; the RTL sends only its MinFindOut part, docs/board.md).
class MinFindModel final : public Unit {
 public:
  MinFindModel(const std::string& name, const Board& b, const Slot& s, const FrameData& data);
  void tick(std::uint64_t now) override;
  std::uint64_t frame_cycles() const override { return beats_; }
  void set_plan(const FramePlan* plan) override { plan_ = plan; }
  BeatIn in;
  BeatOut out;

 private:
  const FrameData& data_;
  const Image<MfExt>* sub_ = nullptr;  ///< its sub-range's results, looked up once (per frame)
  const FramePlan* plan_ = nullptr;
  std::uint32_t sub_frame_ = 0;  ///< with a schedule: the frame sub_ belongs to
  int d0_, d1_;
  std::uint64_t beats_;
  bool v1_ = false, eop1_ = false;
  Beat b1_;
  Reg2 reg_;
};

/// \brief Merge of sub-range / stripe min-finder streams: per stripe the sub-ranges in ascending
/// order are combined exactly (merge_subranges); rows outside a stripe's core are dropped; the
/// stripes share the output line by line (a grant holds until eol, like sm_stream_xbar), a stripe
/// being granted only when its inputs hold a whole line (the board gives each input of a striped
/// merge a line buffer: FIFO depth >= W + 2).
class MergeModel final : public Unit {
 public:
  struct Input {
    std::string port;
    int d0, d1, y0, y1;
  };
  MergeModel(const std::string& name, const Board& b, std::vector<Input> inputs);
  void tick(std::uint64_t now) override;
  std::uint64_t frame_cycles() const override;
  std::string waiting_for() const override;
  int stripes() const { return static_cast<int>(groups_.size()); }
  std::vector<BeatIn> in;
  BeatOut out;

 private:
  struct Group {
    int y0, y1;
    std::vector<std::size_t> inputs;  // ascending d0
    std::vector<int> n;
  };
  std::vector<Input> inputs_;
  std::vector<Group> groups_;
  std::vector<const MfExt*> parts_;  ///< scratch of tick(): the heads of a group
  MfRing ring_;                      ///< the merged values of its beats in flight
  int W_, H_;
  int locked_ = -1;
  std::size_t rr_ = 0;
  Reg2 reg_;
};

/// \brief The DSP link: records what the host receives, frame by frame, and checks it against the
/// golden model. Optional host bandwidth (MB/s) and a host that stops reading (stall_after).
class DspLinkModel final : public Unit {
 public:
  DspLinkModel(const std::string& name, const Board& b, const Slot& s, const FrameData& data);
  void tick(std::uint64_t now) override;
  std::string waiting_for() const override;
  int frames_done() const { return static_cast<int>(done_.size()); }
  /// Cycle at which the f-th frame (in completion order) was complete.
  std::uint64_t frame_done(int f) const { return done_.at(static_cast<std::size_t>(f)); }
  std::uint64_t first_beat(int f) const { return first_.at(static_cast<std::size_t>(f)); }
  /// The last complete frame as received.
  const Image<MinFindOut>& last_frame() const { return last_; }
  std::uint64_t mismatches() const { return mismatches_; }
  int first_x() const { return first_x_; }
  int first_y() const { return first_y_; }
  std::uint64_t beats() const { return beats_; }
  void set_plan(const FramePlan* plan) override { plan_ = plan; }
  BeatIn in;

 private:
  const FrameData& data_;
  const FramePlan* plan_ = nullptr;
  int W_, H_;
  std::optional<std::int64_t> stall_after_;
  double beats_per_cycle_;  // 0: unlimited
  double tokens_ = 1.0;
  struct Partial {
    Image<MinFindOut> img;
    std::vector<std::uint8_t> seen;
    std::uint64_t count = 0;
    const Image<MinFindOut>* golden = nullptr;  ///< what the frame must equal (set when opened)
  };
  std::map<std::uint32_t, Partial> open_;  // frames being received (stripes may interleave them)
  std::vector<Partial> spare_;             // finished frames' storage, reused
  Image<MinFindOut> last_;
  std::uint64_t beats_ = 0, mismatches_ = 0;
  int first_x_ = -1, first_y_ = -1;
  std::vector<std::uint64_t> done_, first_;
};

/// \brief The units of a board grouped by model class, so that a cycle ticks each class in a
/// loop of direct (inlined) calls instead of one virtual call per unit; units of other classes
/// (the Verilated wrappers) tick through their virtual tick(). Every unit reads only registered
/// state, so the order of the ticks within a cycle does not matter (chan.hpp).
template <typename... Model>
class TickLists {
 public:
  void add(Unit* u) {
    if (!(take<Model>(u) || ...)) other_.push_back(u);
  }
  void tick(std::uint64_t now) {
    (tick_all<Model>(now), ...);
    for (Unit* u : other_) u->tick(now);
  }

 private:
  template <typename M>
  bool take(Unit* u) {
    auto* m = dynamic_cast<M*>(u);
    if (m != nullptr) std::get<std::vector<M*>>(lists_).push_back(m);
    return m != nullptr;
  }
  template <typename M>
  void tick_all(std::uint64_t now) {
    for (M* m : std::get<std::vector<M*>>(lists_)) m->tick(now);  // M is final: a direct call
  }
  std::tuple<std::vector<Model*>...> lists_;
  std::vector<Unit*> other_;
};
/// Every model class of this file.
using ModelTicks = TickLists<DigitizerModel, FrontModel, GcModel, SadModel, SsadModel, MinFindModel,
                             MergeModel, DspLinkModel>;

}  // namespace sm::board
