// SPDX-License-Identifier: MIT
// Verilated wrappers of the matching units sm_sad, sm_ssad and sm_min_find: see rtl_units.hpp.
#ifdef SM_BOARD_HAVE_MATCH_RTL
#include <deque>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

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
#include "rtl_units_wrapper.hpp"

namespace sm::board::rtl_detail {
namespace {

/// The separate models of the three units for one parameter set of rtl/match/unit.cmake (the
/// parameters of sm_match_bench_p<lanes>): a slot evaluates its own unit only.
template <int Lanes>
struct MatchModels;
/// MatchModels<P> for the Verilated models Vsm_{sad,ssad,min_find}_p<P>, built for `cams` cameras.
#define SM_MATCH_MODELS(P, cams)       \
  template <>                          \
  struct MatchModels<P> {              \
    using Sad = Vsm_sad_p##P;          \
    using Ssad = Vsm_ssad_p##P;        \
    using MinFind = Vsm_min_find_p##P; \
    static constexpr int kCams = cams; \
  };
SM_MATCH_MODELS(1, 2)
SM_MATCH_MODELS(3, 4)
SM_MATCH_MODELS(8, 6)
#ifdef SM_HAVE_P16
SM_MATCH_MODELS(16, 3)
#endif
#undef SM_MATCH_MODELS

constexpr int kMaxW = 40, kMaxH = 24, kMaxD = 16;
/// Lane widths of the SAD and SSAD beats (sm::beats::sad_bits, ssad_bits).
constexpr int kSad = limits::kSadBits, kSsad = limits::kSsadBits;

/// Field F of mf_beat_t (sm::beats::kMfBeat), its position found at compile time.
constexpr std::size_t kDisp = beats::kMfBeat.index("disp"), kBest = beats::kMfBeat.index("best"),
                      kLeft = beats::kMfBeat.index("left"), kRight = beats::kMfBeat.index("right"),
                      kSecond = beats::kMfBeat.index("second");
template <std::size_t F, typename T>
std::uint64_t field(const T& port) {
  constexpr int lsb = beats::kMfBeat.lsb(beats::kMfBeat.fields[F].name);
  return get(port, lsb, beats::kMfBeat.fields[F].width);
}

/// What the wrappers of the three matching units share: geometry, the golden-data checks, the
/// output positions and a per-position cache of the input beats' packed payload (every simulated
/// frame has the same input, so the payload of beat (x, y, g) is packed once; the markers are
/// packed per beat from the beat itself).
template <typename M, int P, typename Port>
class RtlMatch : public RtlWrapper<M> {
 protected:
  using RtlWrapper<M>::name;
  RtlMatch(const std::string& name, Kind kind, const Board& b, const Slot& s, const FrameData& data,
           int rows, int y_offset)
      : RtlWrapper<M>(name, kind),
        data_(data),
        W_(b.width),
        H_(rows),
        yoff_(y_offset),
        d0_(s.d0),
        d1_(s.d1),
        N_(b.cameras) {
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

  /// Drives input pin `pin` with beat b of a lane stream: lane l carries value(d, x, y) of its
  /// disparity d (0 from d1 on), the header above the lanes.
  template <typename Value>
  void drive_lanes(Port& pin, const Beat& b, int lane_bits, Value&& value) {
    pin = payload(b, [&](Port& p, const Beat& x) {
      for (int l = 0; l < P; ++l) {
        const int d = d_of(x.g, l);
        put(p, lane_bits * l, lane_bits, d < d1_ ? value(d, x.x, x.y) : 0);
      }
    });
    put_match_hdr(pin, lane_bits * P, marks(b));
  }

  [[noreturn]] void mismatch(const std::string& what, int x, int y, int d, std::uint64_t want,
                             std::uint64_t got) const {
    std::ostringstream os;
    os << "rtl '" << name() << "': " << what << " at (x " << x << ", y " << y << ", d " << d
       << "): expected " << want << ", got " << got;
    throw std::logic_error(os.str());
  }
  void check_marks(const Beat& b, const Marks& m) const {
    if (m.sof != b.sof || m.eol != b.eol || m.eop != b.eop) {
      mismatch("markers sof/eol/eop", b.x, b.y, b.g, b.sof * 4u + b.eol * 2u + b.eop,
               m.sof * 4u + m.eol * 2u + m.eop);
    }
  }
  static Marks marks(const Beat& b) { return {b.sof != 0, b.eol != 0, b.eop != 0}; }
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
  static constexpr int kCams = MatchModels<P>::kCams, kSamp = limits::kSampleBits;
  static constexpr int S = kSamp * P * (kCams - 1);  // the base sample's lsb
  static_assert(beats::gc_bits(P, kCams) == S + kSamp + beats::kMatchHdrBits);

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
      put_match_hdr(m_->gc_data_i, S + kSamp, this->marks(b));
    }
    m_->gc_valid_i = valid;
    m_->sad_ready_i = oready;
  }
  template <typename T>
  void fill(T& p, const Beat& b) const {
    put(p, S, kSamp, data_.base_sample(b.x, b.y));
    for (int l = 0; l < P; ++l) {
      const int d = this->d_of(b.g, l);
      for (int c = 1; c < kCams; ++c) {
        const std::uint64_t v = (d < d1_ && c < N_) ? data_.sample(c, d, b.x, b.y) : 0;
        put(p, kSamp * (l * (kCams - 1) + c - 1), kSamp, v);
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
    this->check_marks(b, get_match_hdr(p, kSad * P));
    for (int l = 0; l < P; ++l) {
      const int d = this->d_of(b.g, l);
      if (d >= d1_) continue;
      const std::uint64_t got = get(p, kSad * l, kSad);
      if (got != data_.sad(d, b.x, b.y))
        this->mismatch("SAD", b.x, b.y, d, data_.sad(d, b.x, b.y), got);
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
      this->drive_lanes(m_->sad_data_i, b, kSad,
                        [this](int d, int x, int y) { return data_.sad(d, x, y); });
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
    this->check_marks(b, get_match_hdr(p, kSsad * P));
    // rows of a stripe's overlap see the stripe-clipped window: checked only in the core
    if (!this->full()) return b;
    for (int l = 0; l < P; ++l) {
      const int d = this->d_of(b.g, l);
      if (d >= d1_) continue;
      const std::uint64_t got = get(p, kSsad * l, kSsad);
      if (got != data_.ssad(d, b.x, b.y))
        this->mismatch("SSAD", b.x, b.y, d, data_.ssad(d, b.x, b.y), got);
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
  MfRing ring_;  ///< the MfExt of its beats in flight (the RTL's MinFindOut, golden extras)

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
      this->drive_lanes(m_->ssad_data_i, b, kSsad,
                        [this](int d, int x, int y) { return data_.ssad(d, x, y); });
    }
    m_->ssad_valid_i = valid;
    m_->mf_ready_i = oready;
  }
  bool in_ready() override { return m_->ssad_ready_o; }
  bool out_valid() override { return m_->mf_valid_o; }
  Beat take_output() override {
    Beat b = this->next_position(false);
    const auto& p = m_->mf_data_o;
    const Marks marks = sm::bits::get_marks(p, beats::kMfBeat);
    b.sof = static_cast<std::uint8_t>(marks.sof);
    b.eol = static_cast<std::uint8_t>(marks.eol);
    MinFindOut mf;
    mf.disp = static_cast<std::uint16_t>(field<kDisp>(p));
    mf.best = static_cast<std::uint32_t>(field<kBest>(p));
    mf.left = static_cast<std::uint32_t>(field<kLeft>(p));
    mf.right = static_cast<std::uint32_t>(field<kRight>(p));
    mf.second = static_cast<std::uint32_t>(field<kSecond>(p));
    // the sub-range values the merge needs are not RTL outputs yet: from the golden model
    MfExt e = data_.sub(d0_, d1_, b.x, b.y);
    if (this->full() && mf != e.mf) {
      this->mismatch("min-finder disp/best/left/right/second", b.x, b.y, mf.disp, e.mf.disp,
                     mf.disp);
    }
    e.mf = mf;
    if (!ring_.ready()) ring_.reserve(in_flight(this->out));
    b.mf = ring_.put(e);
    return b;
  }
};

template <int P>
std::unique_ptr<Unit> make(const Board& b, const Slot& s, const FrameData& data, int rows,
                           int yoff) {
  switch (s.kind) {
    case Kind::Sad: return std::make_unique<RtlSad<P>>(s.name, b, s, data, rows, yoff);
    case Kind::Ssad: return std::make_unique<RtlSsad<P>>(s.name, b, s, data, rows, yoff);
    default: return std::make_unique<RtlMinFind<P>>(s.name, b, s, data, rows, yoff);
  }
}

}  // namespace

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
    throw std::invalid_argument(
        w + "no SAD model for " + std::to_string(b.cameras) + " cameras and " +
        std::to_string(s.lanes) +
        " lanes (models: 2 cameras 1 lane, 4 cameras 3 lanes, 6 cameras 8 lanes)");
  }
  if (s.lanes == 1) return make<1>(b, s, data, rows, y_offset);
  if (s.lanes == 3) return make<3>(b, s, data, rows, y_offset);
  if (s.lanes == 8) return make<8>(b, s, data, rows, y_offset);
  throw std::invalid_argument(w + "no model for " + std::to_string(s.lanes) +
                              " lanes (models: 1, 3, 8 lanes)");
}

}  // namespace sm::board::rtl_detail
#endif  // SM_BOARD_HAVE_MATCH_RTL
