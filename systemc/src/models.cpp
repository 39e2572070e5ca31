// SPDX-License-Identifier: MIT
// Cycle models of the board's modules; see models.hpp and the RTL unit headers they follow.
#include "sm/board/models.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "sm/board/cost.hpp"
#include "sm/golden/beats.hpp"

namespace sm::board {
namespace {

/// Steps x along a line of w pixels; true when it wraps to 0.
bool step_line(int& x, int w) {
  if (++x < w) return false;
  x = 0;
  return true;
}

/// Steps (x, y) in raster order over a w x h frame; true when it wraps to (0, 0).
bool step_raster(int& x, int& y, int w, int h) { return step_line(x, w) && step_line(y, h); }

}  // namespace

std::uint64_t match_frame_cycles(int width, int rows, int groups) {
  return std::uint64_t(width) * std::uint64_t(rows) * std::uint64_t(groups);
}

std::uint64_t ssad_frame_cycles(int width, int rows, int groups, int r) {
  const std::uint64_t flush = std::uint64_t(r) * std::uint64_t(width + rows);
  return (std::uint64_t(width) * std::uint64_t(rows) + flush) * std::uint64_t(groups);
}

std::string Unit::waiting_for() const {
  if (out_ != nullptr) {
    if (const BeatBuffer* f = out_->first_full()) {
      return "stalled: its output FIFO '" + f->name() + "' " + f->full_text();
    }
  }
  for (const auto& [port, in] : ins_) {
    if (!in->Valid()) return "waiting for input on FIFO '" + in->buffer()->name() + "' (empty)";
  }
  return "running";
}

// ------------------------------------------------------------------------------------ digitizer
DigitizerModel::DigitizerModel(const std::string& name, const Board& b, const FrameData& data,
                               FrameGate* gate)
    : Unit(name, Kind::Digitizer),
      data_(data),
      gate_(gate),
      W_(b.width),
      H_(b.height),
      hb_(b.h_blank),
      frames_(b.frames),
      live_(b.camera_mode == "live"),
      ratio_(b.clock_mhz / b.pixel_clock_mhz) {
  period_ = static_cast<std::uint64_t>(std::ceil(double(b.camera_frame_clocks()) * ratio_ - 1e-9));
  out_ = &out;
}

void DigitizerModel::tick(std::uint64_t now) {
  // output register -> FIFO
  const bool out_fire = reg_.cnt > 0 && out.Ready();
  if (out_fire) out.PushNB(reg_.head());
  bool push = false;
  Beat b;
  bool waiting = false;
  if (!active_ && frame_ < frames_) {
    if (live_) {
      if (now >= live_next_) {  // a camera frame begins
        live_next_ += period_;
        if (gate_->available()) {
          gate_->take();
          active_ = true;
        } else {
          ++dropped_;
        }
      }
    } else if (now >= next_allowed_) {
      if (gate_->available()) {
        gate_->take();
        active_ = true;
      } else {
        waiting = true;
      }
    }
    if (active_) {
      start_ = now;
      starts_.push_back(now);
      k_ = 0;
      next_pixel_ = now;
      next_allowed_ = now + period_;
    }
  }
  if (active_ && now >= next_pixel_) {
    const int x = k_ % W_, y = k_ / W_;
    b.frame = static_cast<std::uint32_t>(frame_);
    b.x = static_cast<std::uint16_t>(x);
    b.y = static_cast<std::uint16_t>(y);
    b.sof = k_ == 0;
    b.eol = x == W_ - 1;
    for (int c = 0; c < data_.cameras(); ++c) {
      b.v[static_cast<std::size_t>(c)] = data_.grey()[static_cast<std::size_t>(c)].at(x, y);
    }
    if (reg_.full()) {
      throw chan::ChannelError("overflow: camera pixel (" + std::to_string(x) + ", " +
                               std::to_string(y) + ") of frame " + std::to_string(frame_) +
                               " lost: digitizer '" + name() + "' output register is full: FIFO '" +
                               out.buffers().front()->name() + "' (depth " +
                               std::to_string(out.buffers().front()->capacity()) +
                               " beats) did not take its beats (it holds " +
                               std::to_string(out.buffers().front()->level()) + ")");
    }
    push = true;
    ++k_;
    if (k_ == W_ * H_) {
      active_ = false;
      ++frame_;
    } else {
      const std::uint64_t t =
          std::uint64_t(k_ / W_) * std::uint64_t(W_ + hb_) + std::uint64_t(k_ % W_);
      next_pixel_ = start_ + static_cast<std::uint64_t>(std::floor(double(t) * ratio_ + 1e-9));
    }
  }
  reg_.apply(out_fire, push, b);
  const bool in_frame = !starts_.empty() && now < starts_.back() + period_;
  mark(in_frame || active_, waiting);
}

std::string DigitizerModel::waiting_for() const {
  if (!active_ && frame_ < frames_ && !gate_->available()) {
    return "waiting for a free frame buffer in every gc (frame " + std::to_string(frame_) + ")";
  }
  return Unit::waiting_for();
}

// ---------------------------------------------------------------------------------------- front
// sm_front = per camera sm_log_conv -> sm_compress, then the join register. Every camera sees the
// same handshakes, so one camera's control stands for all; the signal names are those of the RTL.
FrontModel::FrontModel(const std::string& name, const Board& b, const FrameData& data)
    : Unit(name, Kind::Front),
      data_(data),
      W_(b.width),
      H_(b.height),
      R_(b.params.log_size / 2),
      depth_(b.params.log_size / 2 + beats::kLogFifoSlack) {
  ins_ = {{"in", &in}};
  out_ = &out;
}

std::uint64_t FrontModel::frame_cycles() const { return std::uint64_t(W_) * std::uint64_t(H_); }

void FrontModel::tick(std::uint64_t) {
  const int w_last = W_ - 1, h_last = H_ - 1;
  // ---- combinational decisions from the registered state
  // join register -> output FIFO; compressor register -> join; LoG output FIFO -> compressor
  const bool out_fire = reg_.cnt > 0 && out.Ready();
  const bool join_push = comp_cnt_ > 0 && !reg_.full();
  const bool comp_push = fifo_cnt_ > 0 && comp_cnt_ < 2;
  // c0: emit the column vector (xo, yo) once input (xo, min(yo + R, H - 1)) is stored or arriving
  const bool in_valid = in_cnt_ > 0;
  const int row_b = std::min(yo_ + R_, h_last);
  const bool in_gt_req = ji_ > row_b || (ji_ == row_b && xi_ > xo_);
  const bool in_eq_req = ji_ == row_b && xi_ == xo_;
  const bool emit_free = in_ahead_ || in_gt_req;
  const bool emit_byp_ok = !in_ahead_ && in_eq_req;
  const bool credit = inflight_ + fifo_cnt_ < depth_;
  const bool emit = credit && (emit_free || (emit_byp_ok && in_valid));
  // c0: store input (xi, ji) once the output is past (xi, ji - R) (or emitting it now)
  const int tgt_row = ji_ + (in_ahead_ ? H_ : 0);
  const int yo_plus_r = yo_ + R_;
  const bool out_gt_tgt = yo_plus_r > tgt_row || (yo_plus_r == tgt_row && xo_ > xi_);
  const bool out_eq_tgt = yo_plus_r == tgt_row && xo_ == xi_;
  const bool last_in = xi_ == w_last && ji_ == h_last;
  const bool last_out = xo_ == w_last && yo_ == h_last;
  const bool accept = in_valid && (out_gt_tgt || (out_eq_tgt && emit)) &&
                      !(in_ahead_ && last_in && !(emit && last_out));
  // c2: output column hx_ once column min(hx_ + R, W - 1) of its line is in
  const bool h_emit = h_ahead_ || na_ > hx_ + R_;
  // LoG input register
  const bool in_take = in.Valid() && in_cnt_ < 2;
  if (v5_ && fifo_cnt_ == depth_ && !comp_push) {
    throw chan::ChannelError("front '" + name() + "': LoG output FIFO overflow (credit error)");
  }
  // ---- outputs
  if (out_fire) out.PushNB(reg_.head());
  if (in_take) in.Take();
  Beat b;
  if (join_push) {
    b.frame = frame_;
    b.x = static_cast<std::uint16_t>(ox_);
    b.y = static_cast<std::uint16_t>(oy_);
    b.sof = ox_ == 0 && oy_ == 0;
    b.eol = ox_ == w_last;
    for (int c = 0; c < data_.cameras(); ++c) {
      b.v[static_cast<std::size_t>(c)] = data_.codes()[static_cast<std::size_t>(c)].at(ox_, oy_);
    }
    if (step_raster(ox_, oy_, W_, H_)) ++frame_;
  }
  // ---- next state
  bool in_done = false, out_done = false;
  if (accept) in_done = step_raster(xi_, ji_, W_, H_);
  if (emit) out_done = step_raster(xo_, yo_, W_, H_);
  in_ahead_ = in_ahead_ != (in_done != out_done);
  bool line_in_done = false, line_out_done = false;
  if (v1_) line_in_done = step_line(na_, W_);
  if (h_emit) line_out_done = step_line(hx_, W_);
  h_ahead_ = h_ahead_ != (line_in_done != line_out_done);
  inflight_ += int(emit) - int(v5_);
  fifo_cnt_ += int(v5_) - int(comp_push);
  comp_cnt_ += int(comp_push) - int(join_push);
  in_cnt_ += int(in_take) - int(accept);
  v5_ = v4_;
  v4_ = v3_;
  v3_ = h_emit;
  v1_ = emit;
  reg_.apply(out_fire, join_push, b);
  mark(in_take || out_fire, in.Valid() && !in_take);
}

// ------------------------------------------------------------------------------------------- gc
GcModel::GcModel(const std::string& name, const Board& b, const Slot& s, FrameGate* gate)
    : Unit(name, Kind::Gc),
      gate_(gate),
      W_(b.width),
      H_(b.height),
      G_(lane_groups(s)),
      IW_(b.width),
      lanes_(s.lanes) {
  std::tie(ye0_, ye1_) = matching_span(b, s);
  iy_ = ye0_;
  extra_ = s.compact ? 5 : 0;
  fifo_depth_ = beats::kGcFifoDepth + extra_;
  pipe_.resize(std::size_t(4 + extra_));
  if (s.memory) {
    rate_ = static_cast<std::uint64_t>(std::llround(s.memory->mbytes_s * 1e6));
    cost_ = static_cast<std::uint64_t>(
        std::llround(gc_beat_table_bytes(b, s) * double(std::llround(b.clock_mhz * 1e6))));
    if (rate_ >= cost_) rate_ = cost_ = 0;  // one beat per cycle: no limit
    credit_ = cost_;
  }
  if (s.table_ports > 0) {
    const int reads = 1 + s.lanes * (b.cameras - 1);
    ii_ = static_cast<unsigned>((reads + s.table_ports - 1) / s.table_ports);
  }
  if (gate_ != nullptr) gate_id_ = gate_->add();
  ins_ = {{"in", &in}};
  out_ = &out;
  full_cycles_ = std::uint64_t(W_) * std::uint64_t(ye1_ - ye0_) * std::uint64_t(G_) * ii_;
}

std::uint64_t GcModel::frame_cycles() const { return full_cycles_; }

void GcModel::load_frame() {
  const FramePlan::Entry& e = plan_->of(frame_no_);  // frame_no_: frames issued so far
  IW_ = e.width;
  ye0_ = 0;
  ye1_ = e.height;
  G_ = lane_groups(e.planes, lanes_);
}

void GcModel::issue_stage(Stage& s0, std::uint64_t now, bool last, bool eol, bool eop) {
  const bool sof = ix_ == 0 && iy_ == ye0_ && g_ == 0;
  if (!active_ && sof) ++frame_no_;
  s0.v = true;
  s0.last = last;
  s0.buf = rsel_;
  s0.b.frame = frame_no_ - 1;
  s0.b.x = static_cast<std::uint16_t>(ix_);
  s0.b.y = static_cast<std::uint16_t>(iy_);
  s0.b.g = static_cast<std::uint16_t>(g_);
  s0.b.sof = sof;
  s0.b.eol = eol;
  s0.b.eop = eop;
  last_issue_ = now;
  issued_once_ = true;
}

void GcModel::advance_issue(bool eop, bool last) {
  active_ = true;
  if (eop) {
    g_ = 0;
    if (ix_ == IW_ - 1) {
      ix_ = 0;
      iy_ = last ? ye0_ : iy_ + 1;
    } else {
      ++ix_;
    }
  } else {
    ++g_;
  }
  if (last) {
    active_ = false;
    rsel_ ^= 1;
  }
}

void GcModel::tick(std::uint64_t now) {
  const int depth = fifo_depth_;  // sm_gc: GcFifoDepth + Extra
  // sm_gc samples the frame configuration when it issues a frame's first beat
  if (plan_ != nullptr && !active_) load_frame();
  // ---- combinational decisions from the registered state
  const bool in_take = in.Valid() && !slice_.full();
  const bool in_pop = slice_.cnt > 0 && st_[static_cast<std::size_t>(wsel_)] == Buf::Free;
  const bool wr_done = in_pop && wx_ == W_ - 1 && wy_ == H_ - 1;
  const bool go = active_ || st_[static_cast<std::size_t>(rsel_)] == Buf::Stored;
  const bool port_ok = ii_ == 1 || !issued_once_ || now - last_issue_ >= ii_;
  const bool ready = go && cnt_ != depth && port_ok;
  const bool issue = ready && credit_ >= cost_;
  // waiting for the table memory's bandwidth: the gc is busy reading its table
  const bool mem_wait = ready && !issue;
  if (cost_ > 0) credit_ = std::min(credit_ - (issue ? cost_ : 0) + rate_, cost_ + rate_);
  const bool out_pop = fcnt_ > 0 && out.Ready();
  const bool eop = g_ == G_ - 1;
  const bool eol = eop && ix_ == IW_ - 1;
  const bool last = eol && iy_ == ye1_ - 1;
  // ---- outputs
  if (out_pop) out.PushNB(fifo_[static_cast<std::size_t>(frd_)]);
  // ---- next state: the pipe is a ring, S_k at pipe_[(head_ + k) % size]
  const std::size_t L = pipe_.size();
  const std::size_t i3 = head_ == 0 ? L - 1 : head_ - 1;  // (head_ + L - 1) % L, no division
  const Stage& s3 = pipe_[i3];
  const Stage& s2 = pipe_[i3 == 0 ? L - 1 : i3 - 1];
  std::array<Buf, 2> st = st_;
  if (wr_done) {
    st[static_cast<std::size_t>(wsel_)] = Buf::Stored;
  }
  if (issue && !active_) st[static_cast<std::size_t>(rsel_)] = Buf::Busy;
  if (s2.v && s2.last) {
    st[static_cast<std::size_t>(s2.buf)] = Buf::Free;
    if (gate_ != nullptr) gate_->release(gate_id_);
  }
  // writer
  if (in_pop) step_raster(wx_, wy_, W_, H_);
  if (wr_done) wsel_ ^= 1;
  // output FIFO: push the beat leaving S3, pop the head
  if (s3.v) {
    if (fcnt_ == depth) throw chan::ChannelError("gc '" + name() + "': output FIFO overflow");
    fifo_[static_cast<std::size_t>((frd_ + fcnt_) & 15)] = s3.b;
  }
  if (out_pop) frd_ = (frd_ + 1) & 15;
  fcnt_ += int(s3.v) - int(out_pop);
  cnt_ += int(issue) - int(out_pop);
  // shift: S3's slot becomes the new S0
  head_ = i3;
  Stage& s0 = pipe_[head_];
  s0.v = false;
  if (issue) {
    issue_stage(s0, now, last, eol, eop);
    advance_issue(eop, last);
  }
  st_ = st;
  // input slice
  if (in_take) {
    slice_.apply(in_pop, true, in.Take());
  } else {
    slice_.pop(in_pop);
  }
  mark(issue || mem_wait, go && !issue && !mem_wait);
}

std::string GcModel::waiting_for() const {
  if (active_ || st_[static_cast<std::size_t>(rsel_)] == Buf::Stored) return Unit::waiting_for();
  return "waiting for a complete frame in its frame store; " + Unit::waiting_for();
}

// ------------------------------------------------------------------------------------------ sad
RegStage::RegStage(const std::string& name, Kind kind) : Unit(name, kind) {
  ins_ = {{"in", &in}};
  out_ = &out;
}

void RegStage::tick(std::uint64_t) {
  if (reg_.cnt == 0 && !in.Valid()) return mark_idle();  // nothing to move, nothing changes
  const bool out_fire = reg_.cnt > 0 && out.Ready();
  if (out_fire) out.PushNB(reg_.head());
  const bool valid = in.Valid();
  const bool fire = valid && !reg_.full();
  if (fire) {
    reg_.apply(out_fire, true, in.Take());
  } else {
    reg_.pop(out_fire);
  }
  mark(fire, valid && !fire);
}

SadModel::SadModel(const std::string& name, const Board& b, const Slot& s)
    : RegStage(name, Kind::Sad),
      beats_(match_frame_cycles(b.width, matching_rows(b, s), lane_groups(s))) {}

// ----------------------------------------------------------------------------------------- ssad
SsadModel::SsadModel(const std::string& name, const Board& b, const Slot& s, int rows, int y_offset)
    : Unit(name, Kind::Ssad),
      W_(b.width),
      H_(rows),
      G_(lane_groups(s)),
      r_(window_radius(b)),
      yoff_(y_offset),
      lanes_(s.lanes),
      full_cycles_(ssad_frame_cycles(W_, H_, G_, r_)) {
  ins_ = {{"in", &in}};
  out_ = &out;
}

std::uint64_t SsadModel::frame_cycles() const { return full_cycles_; }

void SsadModel::tick(std::uint64_t) {
  const bool needs_input = start_ || (y_ < H_ && x_ < W_);
  const bool valid = in.Valid();
  // waiting for input with its stage and register empty: nothing changes
  if (reg_.cnt == 0 && !v1_ && needs_input && !valid) return mark_idle();
  const bool out_fire = reg_.cnt > 0 && out.Ready();
  if (out_fire) out.PushNB(reg_.head());
  const bool ff_ready = !reg_.full();
  const bool en = !(v1_ && out1_) || ff_ready;
  const bool fire = en && (!needs_input || valid);
  const bool push = v1_ && out1_ && ff_ready;
  reg_.apply(out_fire, push, b1_);  // b1_ as it is before this edge
  const Beat* ib = fire && needs_input ? &in.Take() : nullptr;
  if (en) v1_ = fire;
  if (fire) {
    if (start_ && ib != nullptr) {
      frame_no_ = ib->frame;
      if (plan_ != nullptr) {  // sm_ssad samples its cfg_* with a frame's first beat
        const FramePlan::Entry& e = plan_->of(frame_no_);
        W_ = e.width;
        H_ = e.height;
        G_ = lane_groups(e.planes, lanes_);
      }
    }
    const bool last_grp = g_ == G_ - 1;
    const int row_end = y_ < r_ ? W_ - 1 : W_ + r_ - 1;
    const bool last_col = x_ == row_end;
    const bool last_row = y_ == H_ + r_ - 1;
    out1_ = y_ >= r_ && x_ >= r_;
    b1_.frame = frame_no_;
    b1_.x = static_cast<std::uint16_t>(x_ - r_);
    b1_.y = static_cast<std::uint16_t>(y_ - r_ + yoff_);
    b1_.g = static_cast<std::uint16_t>(g_);
    b1_.sof = y_ == r_ && x_ == r_ && g_ == 0;
    b1_.eol = last_grp && last_col;
    b1_.eop = last_grp;
    start_ = false;
    if (!last_grp) {
      ++g_;
    } else {
      g_ = 0;
      if (!last_col) {
        ++x_;
      } else {
        x_ = 0;
        if (!last_row) {
          ++y_;
        } else {
          y_ = 0;
          start_ = true;
        }
      }
    }
  }
  mark(fire, !en);
}

// ------------------------------------------------------------------------------------- min-find
MinFindModel::MinFindModel(const std::string& name, const Board& b, const Slot& s,
                           const FrameData& data)
    : Unit(name, Kind::MinFind),
      data_(data),
      d0_(s.d0),
      d1_(s.d1),
      beats_(match_frame_cycles(b.width, matching_rows(b, s), lane_groups(s))) {
  ins_ = {{"in", &in}};
  out_ = &out;
}

void MinFindModel::tick(std::uint64_t) {
  if (reg_.cnt == 0 && !v1_ && !in.Valid()) return mark_idle();  // nothing changes
  const bool out_fire = reg_.cnt > 0 && out.Ready();
  if (out_fire) out.PushNB(reg_.head());
  const bool ff_ready = !reg_.full();
  const bool s1_take = v1_ && (!eop1_ || ff_ready);
  const bool ready = !v1_ || s1_take;
  const bool valid = in.Valid();
  const bool in_fire = valid && ready;
  const bool push = s1_take && eop1_;
  if (push) {
    Beat& pb = reg_.push_slot();
    pb = b1_;
    pb.eop = 0;
    pb.g = 0;
    if (plan_ != nullptr && (sub_ == nullptr || b1_.frame != sub_frame_)) {
      const FramePlan::Entry& e = plan_->of(b1_.frame);
      sub_ = &e.data->sub_image(0, e.planes);
      sub_frame_ = b1_.frame;
    }
    if (sub_ == nullptr) sub_ = &data_.sub_image(d0_, d1_);
    pb.mf = &sub_->at(b1_.x, b1_.y);
  }
  reg_.apply(out_fire, push);
  if (in_fire) {
    const Beat& ib = in.Take();
    // sof of the pixel's first group, eol of its last group
    if (!v1_ || s1_take) {
      const std::uint8_t sof = ib.g == 0 ? ib.sof : b1_.sof;
      b1_ = ib;
      b1_.sof = sof;
    }
    v1_ = true;
    eop1_ = ib.eop;
  } else if (s1_take) {
    v1_ = false;
  }
  mark(in_fire, valid && !in_fire);
}

// ---------------------------------------------------------------------------------------- merge
MergeModel::MergeModel(const std::string& name, const Board& b, std::vector<Input> inputs)
    : Unit(name, Kind::Merge), inputs_(std::move(inputs)), W_(b.width), H_(b.height) {
  in.resize(inputs_.size());
  for (std::size_t i = 0; i < inputs_.size(); ++i) {
    const Input& p = inputs_[i];
    auto it = std::find_if(groups_.begin(), groups_.end(),
                           [&](const Group& g) { return g.y0 == p.y0 && g.y1 == p.y1; });
    if (it == groups_.end()) {
      groups_.push_back(Group{p.y0, p.y1, {}, {}});
      it = groups_.end() - 1;
    }
    it->inputs.push_back(i);
  }
  for (Group& g : groups_) {
    std::sort(g.inputs.begin(), g.inputs.end(),
              [&](std::size_t a, std::size_t c) { return inputs_[a].d0 < inputs_[c].d0; });
    for (std::size_t i : g.inputs) g.n.push_back(inputs_[i].d1 - inputs_[i].d0);
  }
  std::sort(groups_.begin(), groups_.end(),
            [](const Group& a, const Group& c) { return a.y0 < c.y0; });
  for (std::size_t i = 0; i < inputs_.size(); ++i) ins_.push_back({inputs_[i].port, &in[i]});
  out_ = &out;
}

std::uint64_t MergeModel::frame_cycles() const { return std::uint64_t(W_) * std::uint64_t(H_); }

void MergeModel::tick(std::uint64_t) {
  const bool out_fire = reg_.cnt > 0 && out.Ready();
  if (out_fire) out.PushNB(reg_.head());
  auto all_valid = [&](const Group& g) {
    for (std::size_t i : g.inputs) {
      if (!in[i].Valid()) return false;
    }
    return true;
  };
  // with several stripes a group is granted a whole line at a time, once each of its inputs holds
  // the line (line buffers): a stripe never holds the output while its chain computes the line
  auto line_ready = [&](const Group& g) {
    if (groups_.size() == 1) return all_valid(g);
    for (std::size_t i : g.inputs) {
      if (in[i].buffer()->level() < static_cast<unsigned>(W_) || !in[i].Valid()) return false;
    }
    return true;
  };
  int gi = locked_;
  if (gi < 0) {
    for (std::size_t k = 0; k < groups_.size(); ++k) {
      const std::size_t c = (rr_ + k) % groups_.size();
      if (line_ready(groups_[c])) {
        gi = static_cast<int>(c);
        break;
      }
    }
  }
  bool take = false, push = false, stalled = false;
  if (gi >= 0) {
    const Group& g = groups_[static_cast<std::size_t>(gi)];
    if (all_valid(g)) {
      const Beat& h = in[g.inputs.front()].Peek();
      const bool core = h.y >= g.y0 && h.y < g.y1;
      if (!core || !reg_.full()) {
        parts_.clear();  // the heads, valid until the edge
        for (std::size_t j = 0; j < g.inputs.size(); ++j) {
          const Beat& got = in[g.inputs[j]].Take();
          if (got.x != h.x || got.y != h.y) {
            throw chan::ChannelError("merge '" + name() + "': inputs out of step at (" +
                                     std::to_string(h.x) + ", " + std::to_string(h.y) + ")");
          }
          parts_.push_back(got.mf);
        }
        take = true;
        if (core) {
          Beat& pb = reg_.push_slot();
          pb = h;
          pb.sof = h.x == 0 && h.y == 0;
          if (!ring_.ready()) ring_.reserve(in_flight(out));
          MfExt m;
          m.mf = g.inputs.size() == 1 ? parts_[0]->mf : merge_subranges(parts_, g.n);
          pb.mf = ring_.put(m);
          push = true;
        }
        if (h.eol) {
          locked_ = -1;
          rr_ = static_cast<std::size_t>(gi + 1) % groups_.size();
        } else {
          locked_ = gi;
        }
      } else {
        stalled = true;
      }
    }
  }
  reg_.apply(out_fire, push);
  mark(take, stalled);
}

std::string MergeModel::waiting_for() const {
  if (locked_ >= 0) {
    for (std::size_t i : groups_[static_cast<std::size_t>(locked_)].inputs) {
      if (!in[i].Valid()) {
        return "waiting for input on FIFO '" + in[i].buffer()->name() + "' (empty)";
      }
    }
  }
  return Unit::waiting_for();
}

// ------------------------------------------------------------------------------------- dsp link
DspLinkModel::DspLinkModel(const std::string& name, const Board& b, const Slot& s,
                           const FrameData& data)
    : Unit(name, Kind::DspLink),
      data_(data),
      W_(b.width),
      H_(b.height),
      stall_after_(s.stall_after) {
  beats_per_cycle_ = 0;
  if (s.link_mbytes_s > 0) {
    const double bytes = (beats::kMfBeat.bits() + 7) / 8;
    beats_per_cycle_ = s.link_mbytes_s / (bytes * b.clock_mhz);
  }
  ins_ = {{"in", &in}};
}

void DspLinkModel::tick(std::uint64_t now) {
  bool allowed = !stall_after_ || std::int64_t(beats_) < *stall_after_;
  bool serializing = false;
  if (beats_per_cycle_ > 0) {
    tokens_ = std::min(1.0, tokens_ + beats_per_cycle_);
    serializing = tokens_ < 1.0 - 1e-9;
    allowed = allowed && !serializing;
  }
  const bool valid = in.Valid();
  const bool take = valid && allowed;
  if (take) {
    const Beat& b = in.Take();
    if (beats_per_cycle_ > 0) tokens_ -= 1.0;
    ++beats_;
    auto it = open_.find(b.frame);
    if (it == open_.end()) {
      if (plan_ != nullptr) {  // this frame's region (frames do not interleave with a schedule)
        const FramePlan::Entry& e = plan_->of(b.frame);
        if (e.width != W_ || e.height != H_) spare_.clear();
        W_ = e.width;
        H_ = e.height;
      }
      if (spare_.empty()) {  // every pixel is written before a frame is done: no clearing
        spare_.push_back(Partial{Image<MinFindOut>(W_, H_),
                                 std::vector<std::uint8_t>(std::size_t(W_) * std::size_t(H_), 0),
                                 0});
      }
      it = open_.emplace(b.frame, std::move(spare_.back())).first;
      spare_.pop_back();
      it->second.golden = &(plan_ != nullptr ? *plan_->of(b.frame).data : data_).golden();
      first_.push_back(now);
    }
    Partial& p = it->second;
    const std::size_t i = std::size_t(b.y) * std::size_t(W_) + b.x;
    if (b.x >= W_ || b.y >= H_ || p.seen[i]) {
      throw chan::ChannelError("dsp link '" + name() + "': pixel (" + std::to_string(b.x) + ", " +
                               std::to_string(b.y) + ") of frame " + std::to_string(b.frame) +
                               " received twice or outside the image");
    }
    p.seen[i] = 1;
    p.img.at(b.x, b.y) = b.mf->mf;
    if (b.mf->mf != p.golden->at(b.x, b.y)) {
      if (mismatches_ == 0) first_x_ = b.x, first_y_ = b.y;
      ++mismatches_;
    }
    if (++p.count == std::uint64_t(W_) * std::uint64_t(H_)) {
      done_.push_back(now);
      std::swap(last_, p.img);  // the previous last frame's storage is reused
      if (!p.img.empty() && p.img.same_size(last_)) {
        std::fill(p.seen.begin(), p.seen.end(), std::uint8_t{0});
        p.count = 0;
        spare_.push_back(std::move(p));
      }
      open_.erase(it);
    }
  }
  mark(take || (serializing && beats_ > 0), valid && !take);
}

std::string DspLinkModel::waiting_for() const {
  if (stall_after_ && std::int64_t(beats_) >= *stall_after_) {
    return "stalled: the host stopped reading after " + std::to_string(beats_) +
           " beats (stall_after)";
  }
  return Unit::waiting_for();
}

}  // namespace sm::board
