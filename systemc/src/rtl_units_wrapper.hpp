// SPDX-License-Identifier: MIT
// What the Verilated wrappers of rtl_units_match.cpp and rtl_units_front.cpp share (see
// rtl_units.hpp): the clocked valid/ready wrapper of a model and the stream position of its output.
// Bit packing of the beats: sm/golden/bit_pack.hpp, their layouts: sm/golden/beats.hpp.
#pragma once

#include <memory>
#include <string>

#include "sm/board/board.hpp"
#include "sm/board/rtl_units.hpp"
#include "sm/golden/bit_pack.hpp"
#include "verilated.h"

namespace sm::board::rtl_detail {

using sm::bits::clear;
using sm::bits::get;
using sm::bits::get_match_hdr;
using sm::bits::Marks;
using sm::bits::put;
using sm::bits::put_match_hdr;
namespace beats = sm::beats;
namespace limits = sm::limits;

/// What every wrapper shares: model M in its own context, its reset, and the cycle of the
/// valid/ready handshake between the In/Out ports and the model's pins. A derived wrapper sets its
/// configuration pins, calls reset() and supplies the pins of its unit through the hooks.
template <typename M>
class RtlWrapper : public Unit {
 public:
  ~RtlWrapper() override { m_->final(); }

  /// Drive valid/data from the input FIFO and ready from the output FIFO, settle the model (clk
  /// low), transfer on valid && ready, raise the clock.
  void tick(std::uint64_t) override {
    const bool valid = in.Valid();
    const bool oready = out.Ready();
    drive(valid, oready);
    m_->clk_i = 0;
    m_->eval();
    const bool iready = in_ready();  // always read: the front checks its cameras' lock step
    const bool fire_in = valid && iready;
    const bool fire_out = out_valid() && oready;
    const bool is_busy = busy(fire_in, fire_out), is_stalled = stalled(valid, fire_in);
    if (fire_out) out.PushNB(take_output());
    if (fire_in) accepted(in.Pop());
    m_->clk_i = 1;
    m_->eval();
    mark(is_busy, is_stalled);
  }

 protected:
  RtlWrapper(const std::string& name, Kind kind)
      : Unit(name, kind),
        ctx_(std::make_unique<VerilatedContext>()),
        m_(std::make_unique<M>(ctx_.get(), name.c_str())) {
    ins_ = {{"in", &in}};
    out_ = &out;
  }
  /// Three cycles in reset, one to leave it.
  void reset() { rtl_reset(*m_, 3); }

  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<M> m_;

 private:
  /// The input pins: the data of in.Peek() when valid, the valid and the output ready pins.
  virtual void drive(bool valid, bool oready) = 0;
  /// The handshake pins after the model settled.
  virtual bool in_ready() = 0;
  virtual bool out_valid() = 0;
  /// The output beat of a transfer.
  virtual Beat take_output() = 0;
  /// The input beat of a transfer.
  virtual void accepted(const Beat&) {}
  /// What counts as a busy and as a stalled cycle (as in the unit's cycle model; read with the
  /// model settled, before the clock edge): an input transfer, and an input beat that waits.
  virtual bool busy(bool fire_in, bool /*fire_out*/) const { return fire_in; }
  virtual bool stalled(bool valid, bool fire_in) const { return valid && !fire_in; }

 public:
  BeatIn in;
  BeatOut out;
};

/// The position of the next output beat in stream order: the groups of a pixel, then columns, rows
/// and frames.
struct StreamPos {
  int x = 0, y = 0, g = 0;
  std::uint32_t frame = 0;
  /// On to the next beat of a W x H frame with `groups` beats a pixel.
  void advance(int groups, int W, int H) {
    if (g != groups - 1) {
      ++g;
      return;
    }
    g = 0;
    if (++x == W) {
      x = 0;
      if (++y == H) {
        y = 0;
        ++frame;
      }
    }
  }
};

/// The wrapper of a sad, ssad or min_find slot (rtl_units_match.cpp).
std::unique_ptr<Unit> make_match_unit(const Board& b, const Slot& s, const FrameData& data,
                                      int rows, int y_offset);
/// The wrapper of a front slot (rtl_units_front.cpp).
std::unique_ptr<Unit> make_front_unit(const Board& b, const Slot& s, const FrameData& data);

}  // namespace sm::board::rtl_detail
