// SPDX-License-Identifier: MIT
// Verilated wrappers of the front and the matching units: see rtl_units.hpp.
#include "sm/board/rtl_units.hpp"

#include <algorithm>
#include <deque>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

#ifdef SM_BOARD_HAVE_MATCH_RTL
#include "Vsm_min_find_p1.h"
#include "Vsm_min_find_p3.h"
#include "Vsm_min_find_p8.h"
#include "Vsm_sad_p1.h"
#include "Vsm_sad_p3.h"
#include "Vsm_sad_p8.h"
#include "Vsm_ssad_p1.h"
#include "Vsm_ssad_p1___024root.h"  // the sequencer's fire / en (the SSAD's activity counters)
#include "Vsm_ssad_p3.h"
#include "Vsm_ssad_p3___024root.h"
#include "Vsm_ssad_p8.h"
#include "Vsm_ssad_p8___024root.h"
#if __has_include("Vsm_sad_p16.h")
#include "Vsm_min_find_p16.h"
#include "Vsm_sad_p16.h"
#include "Vsm_ssad_p16.h"
#include "Vsm_ssad_p16___024root.h"
#define SM_HAVE_P16 1
#endif
#endif
#ifdef SM_BOARD_HAVE_FRONT_RTL
#include "Vsm_front_s11.h"
#include "Vsm_front_s3.h"
#endif
#include "sm/board/board.hpp"
#include "verilated.h"

namespace sm::board {
namespace {

// ---- bit packing for integral ports and VlWide ports (32-bit words, LSB first), a word at a time
void put_words(std::uint32_t* w, int lsb, int width, std::uint64_t v) {
  if (width < 64) v &= (1ull << width) - 1;
  int i = lsb / 32, s = lsb % 32;
  while (width > 0) {
    const int n = std::min(width, 32 - s);
    const std::uint32_t m = (n == 32 ? ~0u : ((1u << n) - 1)) << s;
    w[i] = (w[i] & ~m) | ((static_cast<std::uint32_t>(v) << s) & m);
    v >>= n;
    width -= n;
    ++i;
    s = 0;
  }
}
std::uint64_t get_words(const std::uint32_t* w, int lsb, int width) {
  std::uint64_t v = 0;
  int i = lsb / 32, s = lsb % 32, done = 0;
  while (done < width) {
    const int n = std::min(width - done, 32 - s);
    const std::uint32_t m = n == 32 ? ~0u : ((1u << n) - 1);
    v |= static_cast<std::uint64_t>((w[i] >> s) & m) << done;
    done += n;
    ++i;
    s = 0;
  }
  return v;
}
template <typename T>
void put(T& port, int lsb, int width, std::uint64_t v) {
  if constexpr (std::is_integral_v<T>) {
    const std::uint64_t mask = (width >= 64 ? ~0ull : ((1ull << width) - 1)) << lsb;
    port = static_cast<T>((static_cast<std::uint64_t>(port) & ~mask) | ((v << lsb) & mask));
  } else {
    put_words(port.data(), lsb, width, v);
  }
}
template <typename T>
std::uint64_t get(const T& port, int lsb, int width) {
  if constexpr (std::is_integral_v<T>) {
    return (static_cast<std::uint64_t>(port) >> lsb) & (width >= 64 ? ~0ull : ((1ull << width) - 1));
  } else {
    return get_words(const_cast<T&>(port).data(), lsb, width);
  }
}
template <typename T>
void clear(T& port) {
  if constexpr (std::is_integral_v<T>) {
    port = 0;
  } else {
    for (auto& w : port.m_storage) w = 0;
  }
}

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
      : Unit(name, kind), ctx_(std::make_unique<VerilatedContext>()),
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

#ifdef SM_BOARD_HAVE_MATCH_RTL
/// The separate models of the three units for one parameter set of rtl/match/unit.cmake (the
/// parameters of sm_match_bench_p<lanes>): a slot evaluates its own unit only.
template <int Lanes>
struct MatchModels;
template <>
struct MatchModels<1> {
  using Sad = Vsm_sad_p1;
  using Ssad = Vsm_ssad_p1;
  using MinFind = Vsm_min_find_p1;
  static constexpr int kCams = 2;
};
template <>
struct MatchModels<3> {
  using Sad = Vsm_sad_p3;
  using Ssad = Vsm_ssad_p3;
  using MinFind = Vsm_min_find_p3;
  static constexpr int kCams = 4;
};
template <>
struct MatchModels<8> {
  using Sad = Vsm_sad_p8;
  using Ssad = Vsm_ssad_p8;
  using MinFind = Vsm_min_find_p8;
  static constexpr int kCams = 6;
};
#ifdef SM_HAVE_P16
template <>
struct MatchModels<16> {
  using Sad = Vsm_sad_p16;
  using Ssad = Vsm_ssad_p16;
  using MinFind = Vsm_min_find_p16;
  static constexpr int kCams = 3;
};
#endif

constexpr int kMaxW = 40, kMaxH = 24, kMaxD = 16;

/// What the wrappers of the three matching units share: geometry, the golden-data checks, the
/// output positions and a per-position cache of the input beats' packed payload (every simulated
/// frame has the same input, so the payload of beat (x, y, g) is packed once; the markers are
/// packed per beat from the beat itself).
template <typename M, int P, typename Port>
class RtlMatch : public RtlWrapper<M> {
 protected:
  using RtlWrapper<M>::name;
  RtlMatch(const std::string& name, Kind kind, const Board& b, const Slot& s,
           const FrameData& data, int rows, int y_offset)
      : RtlWrapper<M>(name, kind), data_(data), W_(b.width), H_(rows), yoff_(y_offset), d0_(s.d0),
        d1_(s.d1), N_(b.cameras) {
    G_ = (d1_ - d0_ + P - 1) / P;
    cache_.resize(std::size_t(data_.width()) * std::size_t(data_.height()) * std::size_t(G_));
    cached_.assign(cache_.size(), 0);
  }

  int d_of(int g, int l) const { return d0_ + g * P + l; }

 public:
  /// As SadModel and MinFindModel: one input beat per cycle.
  std::uint64_t frame_cycles() const override { return match_frame_cycles(W_, H_, G_); }

 protected:

  /// The packed payload of input beat b (markers clear), computed by fill(port, b) once per
  /// position.
  template <typename Fill>
  const Port& payload(const Beat& b, Fill&& fill) {
    const std::size_t i =
        (std::size_t(b.y) * std::size_t(data_.width()) + b.x) * std::size_t(G_) + b.g;
    if (!cached_.at(i)) {
      clear(cache_[i]);
      fill(cache_[i], b);
      cached_[i] = 1;
    }
    return cache_[i];
  }

  [[noreturn]] void mismatch(const std::string& what, int x, int y, int d, std::uint64_t want,
                             std::uint64_t got) const {
    std::ostringstream os;
    os << "rtl '" << name() << "': " << what << " at (x " << x << ", y " << y << ", d " << d
       << "): expected " << want << ", got " << got;
    throw std::logic_error(os.str());
  }
  void check_marks(const Beat& b, std::uint64_t sof, std::uint64_t eol, std::uint64_t eop) const {
    if (sof != b.sof || eol != b.eol || eop != b.eop) {
      mismatch("markers sof/eol/eop", b.x, b.y, b.g, b.sof * 4u + b.eol * 2u + b.eop,
               sof * 4 + eol * 2 + eop);
    }
  }
  /// Output order: output rows yoff .. yoff + H - 1, columns, then groups (ssad) or pixels (mf).
  Beat next_position(bool groups) {
    Beat b;
    b.frame = pos_.frame;
    b.x = static_cast<std::uint16_t>(pos_.x);
    b.y = static_cast<std::uint16_t>(pos_.y + yoff_);
    b.g = static_cast<std::uint16_t>(groups ? pos_.g : 0);
    const bool last_g = !groups || pos_.g == G_ - 1;
    b.sof = pos_.x == 0 && pos_.y == 0 && (!groups || pos_.g == 0);
    b.eop = groups && last_g;
    b.eol = last_g && pos_.x == W_ - 1;
    pos_.advance(groups ? G_ : 1, W_, H_);
    return b;
  }
  /// Whether the slot sees the whole frame (stripe overlaps see clipped windows: unchecked).
  bool full() const { return yoff_ == 0 && H_ == data_.height(); }

  const FrameData& data_;
  int W_, H_, yoff_, d0_, d1_, N_, G_ = 1;
  StreamPos pos_;

 private:
  std::vector<Port> cache_;
  std::vector<std::uint8_t> cached_;
};

/// sm_sad: input GC beats (base sample and P x (cameras - 1) samples), output SAD beats.
template <int P>
class RtlSad : public RtlMatch<typename MatchModels<P>::Sad, P,
                               std::remove_reference_t<decltype(MatchModels<P>::Sad::gc_data_i)>> {
  using M = typename MatchModels<P>::Sad;
  using Base = RtlMatch<M, P, std::remove_reference_t<decltype(M::gc_data_i)>>;
  using Base::m_, Base::in, Base::data_, Base::d1_, Base::N_;
  static constexpr int kCams = MatchModels<P>::kCams, S = 8 * P * (kCams - 1);

 public:
  RtlSad(const std::string& name, const Board& b, const Slot& s, const FrameData& data, int rows,
         int y_offset)
      : Base(name, Kind::Sad, b, s, data, rows, y_offset) {
    m_->gc_valid_i = 0;
    m_->sad_ready_i = 0;
    clear(m_->gc_data_i);
    this->reset();
  }

 private:
  void drive(bool valid, bool oready) override {
    if (valid) {
      const Beat& b = in.Peek();
      m_->gc_data_i = this->payload(b, [this](auto& p, const Beat& x) { fill(p, x); });
      put(m_->gc_data_i, S + 8, 3, std::uint64_t{b.sof} << 2 | std::uint64_t{b.eol} << 1 | b.eop);
    }
    m_->gc_valid_i = valid;
    m_->sad_ready_i = oready;
  }
  template <typename T>
  void fill(T& p, const Beat& b) const {
    put(p, S, 8, data_.base_sample(b.x, b.y));
    for (int l = 0; l < P; ++l) {
      const int d = this->d_of(b.g, l);
      for (int c = 1; c < kCams; ++c) {
        const std::uint64_t v = (d < d1_ && c < N_) ? data_.sample(c, d, b.x, b.y) : 0;
        put(p, 8 * (l * (kCams - 1) + c - 1), 8, v);
      }
    }
  }
  bool in_ready() override { return m_->gc_ready_o; }
  bool out_valid() override { return m_->sad_valid_o; }
  void accepted(const Beat& b) override { pending_.push_back(b); }
  Beat take_output() override {
    Beat b = pending_.front();
    pending_.pop_front();
    const auto& p = m_->sad_data_o;
    this->check_marks(b, get(p, 11 * P + 2, 1), get(p, 11 * P + 1, 1), get(p, 11 * P, 1));
    for (int l = 0; l < P; ++l) {
      const int d = this->d_of(b.g, l);
      if (d >= d1_) continue;
      const std::uint64_t got = get(p, 11 * l, 11);
      if (got != data_.sad(d, b.x, b.y)) this->mismatch("SAD", b.x, b.y, d, data_.sad(d, b.x, b.y), got);
    }
    return b;
  }

  std::deque<Beat> pending_;
};

/// sm_ssad: input SAD beats, output SSAD beats.
template <int P>
class RtlSsad
    : public RtlMatch<typename MatchModels<P>::Ssad, P,
                      std::remove_reference_t<decltype(MatchModels<P>::Ssad::sad_data_i)>> {
  using M = typename MatchModels<P>::Ssad;
  using Base = RtlMatch<M, P, std::remove_reference_t<decltype(M::sad_data_i)>>;
  using Base::m_, Base::in, Base::data_, Base::d1_, Base::W_, Base::H_;

 public:
  RtlSsad(const std::string& name, const Board& b, const Slot& s, const FrameData& data, int rows,
          int y_offset)
      : Base(name, Kind::Ssad, b, s, data, rows, y_offset), r_(b.params.window / 2) {
    m_->cfg_width_i = static_cast<std::uint8_t>(W_);
    m_->cfg_height_i = static_cast<std::uint8_t>(H_);
    m_->cfg_disp_i = static_cast<std::uint8_t>(s.d1 - s.d0);
    m_->cfg_window_i = static_cast<std::uint8_t>(b.params.window);
    m_->sad_valid_i = 0;
    m_->ssad_ready_i = 0;
    clear(m_->sad_data_i);
    this->reset();
  }
  /// As SsadModel: the sequencer's slots, flush slots included.
  std::uint64_t frame_cycles() const override { return ssad_frame_cycles(W_, H_, this->G_, r_); }

 private:
  void drive(bool valid, bool oready) override {
    if (valid) {
      const Beat& b = in.Peek();
      m_->sad_data_i = this->payload(b, [this](auto& p, const Beat& x) {
        for (int l = 0; l < P; ++l) {
          const int d = this->d_of(x.g, l);
          put(p, 11 * l, 11, d < d1_ ? data_.sad(d, x.x, x.y) : 0);
        }
      });
      put(m_->sad_data_i, 11 * P, 3, std::uint64_t{b.sof} << 2 | std::uint64_t{b.eol} << 1 | b.eop);
    }
    m_->sad_valid_i = valid;
    m_->ssad_ready_i = oready;
  }
  bool in_ready() override { return m_->sad_ready_o; }
  bool out_valid() override { return m_->ssad_valid_o; }
  /// As SsadModel, from sm_ssad's sequencer: busy when a slot fires (an input transfer or a flush
  /// slot, which takes no input), stalled when the pipeline is held by the full output register.
  bool busy(bool, bool) const override { return m_->rootp->sm_ssad__DOT__fire; }
  bool stalled(bool, bool) const override { return !m_->rootp->sm_ssad__DOT__en; }
  Beat take_output() override {
    const Beat b = this->next_position(true);
    const auto& p = m_->ssad_data_o;
    this->check_marks(b, get(p, 18 * P + 2, 1), get(p, 18 * P + 1, 1), get(p, 18 * P, 1));
    // rows of a stripe's overlap see the stripe-clipped window: checked only in the core
    if (!this->full()) return b;
    for (int l = 0; l < P; ++l) {
      const int d = this->d_of(b.g, l);
      if (d >= d1_) continue;
      const std::uint64_t got = get(p, 18 * l, 18);
      if (got != data_.ssad(d, b.x, b.y)) this->mismatch("SSAD", b.x, b.y, d, data_.ssad(d, b.x, b.y), got);
    }
    return b;
  }

  int r_;  // window radius
};

/// sm_min_find: input SSAD beats, output min-finder beats.
template <int P>
class RtlMinFind
    : public RtlMatch<typename MatchModels<P>::MinFind, P,
                      std::remove_reference_t<decltype(MatchModels<P>::MinFind::ssad_data_i)>> {
  using M = typename MatchModels<P>::MinFind;
  using Base = RtlMatch<M, P, std::remove_reference_t<decltype(M::ssad_data_i)>>;
  using Base::m_, Base::in, Base::data_, Base::d0_, Base::d1_;

 public:
  RtlMinFind(const std::string& name, const Board& b, const Slot& s, const FrameData& data,
             int rows, int y_offset)
      : Base(name, Kind::MinFind, b, s, data, rows, y_offset) {
    m_->cfg_disp_i = static_cast<std::uint8_t>(s.d1 - s.d0);
    m_->ssad_valid_i = 0;
    m_->mf_ready_i = 0;
    clear(m_->ssad_data_i);
    this->reset();
  }

 private:
  void drive(bool valid, bool oready) override {
    if (valid) {
      const Beat& b = in.Peek();
      m_->ssad_data_i = this->payload(b, [this](auto& p, const Beat& x) {
        for (int l = 0; l < P; ++l) {
          const int d = this->d_of(x.g, l);
          put(p, 18 * l, 18, d < d1_ ? data_.ssad(d, x.x, x.y) : 0);
        }
      });
      put(m_->ssad_data_i, 18 * P, 3, std::uint64_t{b.sof} << 2 | std::uint64_t{b.eol} << 1 | b.eop);
    }
    m_->ssad_valid_i = valid;
    m_->mf_ready_i = oready;
  }
  bool in_ready() override { return m_->ssad_ready_o; }
  bool out_valid() override { return m_->mf_valid_o; }
  Beat take_output() override {
    Beat b = this->next_position(false);
    const auto& p = m_->mf_data_o;
    b.sof = static_cast<std::uint8_t>(get(p, 81, 1));
    b.eol = static_cast<std::uint8_t>(get(p, 80, 1));
    MinFindOut mf;
    mf.disp = static_cast<std::uint16_t>(get(p, 72, 8));
    mf.best = static_cast<std::uint32_t>(get(p, 54, 18));
    mf.left = static_cast<std::uint32_t>(get(p, 36, 18));
    mf.right = static_cast<std::uint32_t>(get(p, 18, 18));
    mf.second = static_cast<std::uint32_t>(get(p, 0, 18));
    // the sub-range values the merge needs are not RTL outputs yet: from the golden model
    b.mf = data_.sub(d0_, d1_, b.x, b.y);
    if (this->full() && mf != b.mf.mf) {
      this->mismatch("min-finder disp/best/left/right/second", b.x, b.y, mf.disp, b.mf.mf.disp, mf.disp);
    }
    b.mf.mf = mf;
    return b;
  }
};

template <int P>
std::unique_ptr<Unit> make(const Board& b, const Slot& s, const FrameData& data, int rows, int yoff) {
  switch (s.kind) {
    case Kind::Sad:
      return std::make_unique<RtlSad<P>>(s.name, b, s, data, rows, yoff);
    case Kind::Ssad:
      return std::make_unique<RtlSsad<P>>(s.name, b, s, data, rows, yoff);
    default:
      return std::make_unique<RtlMinFind<P>>(s.name, b, s, data, rows, yoff);
  }
}

std::unique_ptr<Unit> make_match_unit(const Board& b, const Slot& s, const FrameData& data,
                                      int rows, int y_offset) {
  const std::string w = "slots." + s.name + ".impl = 'rtl': ";
  const int max_d = s.lanes == 16 ? 40 : kMaxD;
  if (b.width > kMaxW || rows > kMaxH || s.d1 - s.d0 > max_d) {
    throw std::invalid_argument(w + "the Verilated models hold at most 40 x 24 px and " +
                                std::to_string(max_d) + " disparities (this slot needs " +
                                std::to_string(b.width) + " x " + std::to_string(rows) + ", " +
                                std::to_string(s.d1 - s.d0) + ")");
  }
#ifdef SM_HAVE_P16
  if (s.lanes == 16 && (s.kind != Kind::Sad || b.cameras == 3)) {
    return make<16>(b, s, data, rows, y_offset);
  }
#endif
  if (s.kind == Kind::Sad) {
    if (s.lanes == 1 && b.cameras == 2) return make<1>(b, s, data, rows, y_offset);
    if (s.lanes == 3 && b.cameras == 4) return make<3>(b, s, data, rows, y_offset);
    if (s.lanes == 8 && b.cameras == 6) return make<8>(b, s, data, rows, y_offset);
    throw std::invalid_argument(w + "no SAD model for " + std::to_string(b.cameras) +
                                " cameras and " + std::to_string(s.lanes) +
                                " lanes (models: 2 cameras 1 lane, 4 cameras 3 lanes, 6 cameras 8 lanes)");
  }
  if (s.lanes == 1) return make<1>(b, s, data, rows, y_offset);
  if (s.lanes == 3) return make<3>(b, s, data, rows, y_offset);
  if (s.lanes == 8) return make<8>(b, s, data, rows, y_offset);
  throw std::invalid_argument(w + "no model for " + std::to_string(s.lanes) +
                              " lanes (models: 1, 3, 8 lanes)");
}
#endif  // SM_BOARD_HAVE_MATCH_RTL

#ifdef SM_BOARD_HAVE_FRONT_RTL
template <typename M>
struct FrontCfg;
template <>
struct FrontCfg<Vsm_front_s3> {
  static constexpr int kLogSize = 3;
};
template <>
struct FrontCfg<Vsm_front_s11> {
  static constexpr int kLogSize = 11;
};

constexpr int kFrontCams = 6, kFrontMaxW = 64, kFrontMaxH = 64;

/// sm_front (rtl/front, 6 cameras, frames up to 64 x 64): every camera gets the slot's input
/// handshake, cameras beyond the board's get zero pixels and their codes are ignored.
template <typename M>
class RtlFront : public RtlWrapper<M> {
  using RtlWrapper<M>::m_, RtlWrapper<M>::in, RtlWrapper<M>::name;

 public:
  static constexpr int kGreyBeat = 10, kCodesBits = 2 + 4 * kFrontCams;
  static constexpr unsigned kAll = (1u << kFrontCams) - 1;
  RtlFront(const std::string& name, const Board& b, const FrameData& data)
      : RtlWrapper<M>(name, Kind::Front), data_(data), W_(b.width), H_(b.height), N_(b.cameras) {
    const PipelineConfig& cfg = data.config();
    m_->cfg_width_i = static_cast<std::uint8_t>(W_);
    m_->cfg_height_i = static_cast<std::uint8_t>(H_);
    clear(m_->cfg_coef_i);
    clear(m_->cfg_thr_i);
    for (std::size_t i = 0; i < cfg.kernel.coef.size(); ++i) {
      put(m_->cfg_coef_i, 12 * static_cast<int>(i), 12,
          static_cast<std::uint64_t>(cfg.kernel.coef[i]) & 0xFFFu);
    }
    for (std::size_t k = 0; k < cfg.compress.threshold.size(); ++k) {
      put(m_->cfg_thr_i, 20 * static_cast<int>(k), 20,
          static_cast<std::uint64_t>(cfg.compress.threshold[k]) & 0xFFFFFu);
    }
    m_->grey_valid_i = 0;
    m_->codes_ready_i = 0;
    clear(m_->grey_data_i);
    this->reset();
  }
  /// As FrontModel: one beat per pixel.
  std::uint64_t frame_cycles() const override { return std::uint64_t(W_) * std::uint64_t(H_); }

 private:
  void drive(bool valid, bool oready) override {
    if (valid) {
      const Beat& b = in.Peek();
      for (int c = 0; c < kFrontCams; ++c) {
        const std::uint64_t g =
            c < N_ ? data_.grey()[static_cast<std::size_t>(c)].at(b.x, b.y) : 0;
        put(m_->grey_data_i, c * kGreyBeat, kGreyBeat,
            std::uint64_t{b.sof} << 9 | std::uint64_t{b.eol} << 8 | g);
      }
    }
    m_->grey_valid_i = valid ? kAll : 0;
    m_->codes_ready_i = oready;
  }
  bool in_ready() override {
    const unsigned ready = m_->grey_ready_o & kAll;
    if (ready != 0 && ready != kAll) {
      throw std::logic_error("rtl '" + name() + "': cameras out of lock step (grey_ready_o " +
                             std::to_string(ready) + ")");
    }
    return ready == kAll;
  }
  bool out_valid() override { return m_->codes_valid_o; }
  /// As FrontModel: a cycle with an input or an output transfer is busy.
  bool busy(bool fire_in, bool fire_out) const override { return fire_in || fire_out; }
  [[noreturn]] void mismatch(const std::string& what, int x, int y, int c, std::uint64_t want,
                             std::uint64_t got) const {
    std::ostringstream os;
    os << "rtl '" << name() << "': " << what << " at (x " << x << ", y " << y << ", camera " << c
       << ") of frame " << pos_.frame << ": expected " << want << ", got " << got;
    throw std::logic_error(os.str());
  }
  /// The output beat at the next raster position, its markers and codes checked against golden.
  Beat take_output() override {
    const auto& p = m_->codes_data_o;
    const int x = pos_.x, y = pos_.y;
    Beat b;
    b.frame = pos_.frame;
    b.x = static_cast<std::uint16_t>(x);
    b.y = static_cast<std::uint16_t>(y);
    b.sof = x == 0 && y == 0;
    b.eol = x == W_ - 1;
    const std::uint64_t sof = get(p, kCodesBits - 1, 1), eol = get(p, kCodesBits - 2, 1);
    if (sof != b.sof || eol != b.eol) {
      mismatch("markers sof/eol", x, y, 0, b.sof * 2u + b.eol, sof * 2 + eol);
    }
    for (int c = 0; c < N_; ++c) {
      const std::uint64_t got = get(p, 4 * c, 4);
      const std::uint64_t want = data_.codes()[static_cast<std::size_t>(c)].at(x, y);
      if (got != want) mismatch("code", x, y, c, want, got);
      b.v[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(got);
    }
    pos_.advance(1, W_, H_);
    return b;
  }

  const FrameData& data_;
  int W_, H_, N_;
  StreamPos pos_;
};

std::unique_ptr<Unit> make_front_unit(const Board& b, const Slot& s, const FrameData& data) {
  const std::string w = "slots." + s.name + ".impl = 'rtl': ";
  if (b.width > kFrontMaxW || b.height > kFrontMaxH || b.cameras > kFrontCams) {
    throw std::invalid_argument(w + "the Verilated sm_front holds at most 64 x 64 px and 6 "
                                "cameras (this board has " + std::to_string(b.width) + " x " +
                                std::to_string(b.height) + ")");
  }
  const int size = data.config().kernel.size;
  if (size == FrontCfg<Vsm_front_s11>::kLogSize) {
    return std::make_unique<RtlFront<Vsm_front_s11>>(s.name, b, data);
  }
  if (size == FrontCfg<Vsm_front_s3>::kLogSize) {
    return std::make_unique<RtlFront<Vsm_front_s3>>(s.name, b, data);
  }
  throw std::invalid_argument(w + "no sm_front model for log_size " + std::to_string(size) +
                              " (models: 3, 11)");
}
#endif  // SM_BOARD_HAVE_FRONT_RTL

}  // namespace

std::unique_ptr<Unit> make_rtl_unit(const Board& b, const Slot& s, const FrameData& data, int rows,
                                    int y_offset) {
  const std::string w = "slots." + s.name + ".impl = 'rtl': ";
  if (s.kind == Kind::Front) {
#ifdef SM_BOARD_HAVE_FRONT_RTL
    return make_front_unit(b, s, data);
#else
    throw std::invalid_argument(w + "this build has no Verilated sm_front (SM_RTL_UNITS)");
#endif
  }
  if (s.kind != Kind::Sad && s.kind != Kind::Ssad && s.kind != Kind::MinFind) {
    throw std::invalid_argument(w + "only front, sad, ssad and min_find have an RTL wrapper");
  }
#ifdef SM_BOARD_HAVE_MATCH_RTL
  return make_match_unit(b, s, data, rows, y_offset);
#else
  (void)rows;
  (void)y_offset;
  throw std::invalid_argument(w + "this build has no Verilated matching units (SM_RTL_UNITS)");
#endif
}

bool install_rtl_units() {
  set_rtl_factory(make_rtl_unit);
  return true;
}

}  // namespace sm::board
