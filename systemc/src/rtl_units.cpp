// SPDX-License-Identifier: MIT
// Verilated wrappers of the matching units: see rtl_units.hpp.
#include "sm/board/rtl_units.hpp"

#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "Vsm_match_bench_p1.h"
#include "Vsm_match_bench_p3.h"
#include "Vsm_match_bench_p8.h"
#if __has_include("Vsm_match_bench_p16.h")
#include "Vsm_match_bench_p16.h"
#define SM_HAVE_P16 1
#endif
#include "sm/board/board.hpp"
#include "verilated.h"

namespace sm::board {
namespace {

// ---- bit packing for integral ports and VlWide ports (32-bit words, LSB first)
void put_words(std::uint32_t* w, int lsb, int width, std::uint64_t v) {
  for (int i = 0; i < width; ++i) {
    const int b = lsb + i;
    const std::uint32_t bit = static_cast<std::uint32_t>((v >> i) & 1u);
    w[b / 32] = (w[b / 32] & ~(1u << (b % 32))) | (bit << (b % 32));
  }
}
std::uint64_t get_words(const std::uint32_t* w, int lsb, int width) {
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i) {
    const int b = lsb + i;
    v |= static_cast<std::uint64_t>((w[b / 32] >> (b % 32)) & 1u) << i;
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

template <typename M>
struct Cfg;
template <>
struct Cfg<Vsm_match_bench_p1> {
  static constexpr int kLanes = 1, kCams = 2;
};
template <>
struct Cfg<Vsm_match_bench_p3> {
  static constexpr int kLanes = 3, kCams = 4;
};
template <>
struct Cfg<Vsm_match_bench_p8> {
  static constexpr int kLanes = 8, kCams = 6;
};
#ifdef SM_HAVE_P16
template <>
struct Cfg<Vsm_match_bench_p16> {
  static constexpr int kLanes = 16, kCams = 3;
};
#endif

constexpr int kMaxW = 40, kMaxH = 24, kMaxD = 16;

/// One unit of a bench model (the other two stay idle).
template <typename M>
class RtlUnit : public Unit {
 public:
  static constexpr int P = Cfg<M>::kLanes;
  RtlUnit(const std::string& name, Kind kind, const Board& b, const Slot& s, const FrameData& data,
          int rows, int y_offset)
      : Unit(name, kind), data_(data), W_(b.width), H_(rows), yoff_(y_offset), d0_(s.d0),
        d1_(s.d1), N_(b.cameras), r_(b.params.window / 2), ctx_(std::make_unique<VerilatedContext>()) {
    m_ = std::make_unique<M>(ctx_.get(), name.c_str());
    G_ = (d1_ - d0_ + P - 1) / P;
    m_->ssad_cfg_width_i = static_cast<std::uint8_t>(W_);
    m_->ssad_cfg_height_i = static_cast<std::uint8_t>(H_);
    m_->ssad_cfg_disp_i = static_cast<std::uint8_t>(d1_ - d0_);
    m_->ssad_cfg_window_i = static_cast<std::uint8_t>(b.params.window);
    m_->mf_cfg_disp_i = static_cast<std::uint8_t>(d1_ - d0_);
    m_->sad_in_valid_i = m_->ssad_in_valid_i = m_->mf_in_valid_i = 0;
    m_->sad_out_ready_i = m_->ssad_out_ready_i = m_->mf_out_ready_i = 0;
    clear(m_->sad_in_data_i);
    clear(m_->ssad_in_data_i);
    clear(m_->mf_in_data_i);
    m_->rst_ni = 0;
    for (int i = 0; i < 3; ++i) edge();
    m_->rst_ni = 1;
    edge();  // leave reset: ready rises at the first edge after reset
    ins_ = {{"in", &in}};
    out_ = &out;
  }
  ~RtlUnit() override { m_->final(); }

  void tick(std::uint64_t) override {
    const bool valid = in.Valid();
    const bool oready = out.Ready();
    if (valid) pack_input(in.Peek());
    std::uint8_t *iv, *ir, *ov, *orr;
    ports(iv, ir, ov, orr);
    *iv = valid;
    *orr = oready;
    m_->clk_i = 0;
    m_->eval();
    const bool fire_in = valid && *ir;
    const bool fire_out = *ov && oready;
    if (fire_out) out.PushNB(take_output());
    if (fire_in) {
      Beat b;
      in.PopNB(b);
      if (kind() == Kind::Sad) pending_.push_back(b);
    }
    m_->clk_i = 1;
    m_->eval();
    mark(fire_in, valid && !fire_in);
  }

 private:
  void edge() {
    m_->clk_i = 0;
    m_->eval();
    m_->clk_i = 1;
    m_->eval();
  }
  void ports(std::uint8_t*& iv, std::uint8_t*& ir, std::uint8_t*& ov, std::uint8_t*& orr) {
    switch (kind()) {
      case Kind::Sad:
        iv = &m_->sad_in_valid_i, ir = &m_->sad_in_ready_o, ov = &m_->sad_out_valid_o,
        orr = &m_->sad_out_ready_i;
        break;
      case Kind::Ssad:
        iv = &m_->ssad_in_valid_i, ir = &m_->ssad_in_ready_o, ov = &m_->ssad_out_valid_o,
        orr = &m_->ssad_out_ready_i;
        break;
      default:
        iv = &m_->mf_in_valid_i, ir = &m_->mf_in_ready_o, ov = &m_->mf_out_valid_o,
        orr = &m_->mf_out_ready_i;
        break;
    }
  }
  int d_of(int g, int l) const { return d0_ + g * P + l; }
  bool core(int y) const { return y - yoff_ >= 0 && y - yoff_ < H_; }

  void pack_input(const Beat& b) {
    switch (kind()) {
      case Kind::Sad: {
        constexpr int S = 8 * P * (Cfg<M>::kCams - 1);
        auto& p = m_->sad_in_data_i;
        put(p, S + 8 + 2, 1, b.sof);
        put(p, S + 8 + 1, 1, b.eol);
        put(p, S + 8, 1, b.eop);
        put(p, S, 8, data_.base_sample(b.x, b.y));
        for (int l = 0; l < P; ++l) {
          const int d = d_of(b.g, l);
          for (int c = 1; c < Cfg<M>::kCams; ++c) {
            const std::uint64_t v = (d < d1_ && c < N_) ? data_.sample(c, d, b.x, b.y) : 0;
            put(p, 8 * (l * (Cfg<M>::kCams - 1) + c - 1), 8, v);
          }
        }
        break;
      }
      case Kind::Ssad: {
        auto& p = m_->ssad_in_data_i;
        put(p, 11 * P + 2, 1, b.sof);
        put(p, 11 * P + 1, 1, b.eol);
        put(p, 11 * P, 1, b.eop);
        for (int l = 0; l < P; ++l) {
          const int d = d_of(b.g, l);
          put(p, 11 * l, 11, d < d1_ ? data_.sad(d, b.x, b.y) : 0);
        }
        break;
      }
      default: {
        auto& p = m_->mf_in_data_i;
        put(p, 18 * P + 2, 1, b.sof);
        put(p, 18 * P + 1, 1, b.eol);
        put(p, 18 * P, 1, b.eop);
        for (int l = 0; l < P; ++l) {
          const int d = d_of(b.g, l);
          put(p, 18 * l, 18, d < d1_ ? data_.ssad(d, b.x, b.y) : 0);
        }
        break;
      }
    }
  }

  [[noreturn]] void mismatch(const std::string& what, int x, int y, int d, std::uint64_t want,
                             std::uint64_t got) const {
    std::ostringstream os;
    os << "rtl '" << name() << "': " << what << " at (x " << x << ", y " << y << ", d " << d
       << "): expected " << want << ", got " << got;
    throw std::logic_error(os.str());
  }

  /// The output beat: its position in stream order, its data checked against the golden model.
  Beat take_output() {
    Beat b;
    switch (kind()) {
      case Kind::Sad: {
        b = pending_.front();
        pending_.pop_front();
        const auto& p = m_->sad_out_data_o;
        check_marks(b, get(p, 11 * P + 2, 1), get(p, 11 * P + 1, 1), get(p, 11 * P, 1));
        for (int l = 0; l < P; ++l) {
          const int d = d_of(b.g, l);
          if (d >= d1_) continue;
          const std::uint64_t got = get(p, 11 * l, 11);
          if (got != data_.sad(d, b.x, b.y)) mismatch("SAD", b.x, b.y, d, data_.sad(d, b.x, b.y), got);
        }
        return b;
      }
      case Kind::Ssad: {
        b = next_position(true);
        const auto& p = m_->ssad_out_data_o;
        check_marks(b, get(p, 18 * P + 2, 1), get(p, 18 * P + 1, 1), get(p, 18 * P, 1));
        // rows of a stripe's overlap see the stripe-clipped window: checked only in the core
        const bool full = yoff_ == 0 && H_ == data_.height();
        for (int l = 0; l < P && full; ++l) {
          const int d = d_of(b.g, l);
          if (d >= d1_) continue;
          const std::uint64_t got = get(p, 18 * l, 18);
          if (got != data_.ssad(d, b.x, b.y)) mismatch("SSAD", b.x, b.y, d, data_.ssad(d, b.x, b.y), got);
        }
        return b;
      }
      default: {
        b = next_position(false);
        const auto& p = m_->mf_out_data_o;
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
        if (yoff_ == 0 && H_ == data_.height() && mf != b.mf.mf) {
          mismatch("min-finder disp/best/left/right/second", b.x, b.y, mf.disp, b.mf.mf.disp, mf.disp);
        }
        b.mf.mf = mf;
        return b;
      }
    }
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
    b.frame = frame_;
    b.x = static_cast<std::uint16_t>(ox_);
    b.y = static_cast<std::uint16_t>(oy_ + yoff_);
    b.g = static_cast<std::uint16_t>(groups ? og_ : 0);
    const bool last_g = !groups || og_ == G_ - 1;
    b.sof = ox_ == 0 && oy_ == 0 && (!groups || og_ == 0);
    b.eop = groups && last_g;
    b.eol = last_g && ox_ == W_ - 1;
    if (!last_g) {
      ++og_;
    } else {
      og_ = 0;
      if (++ox_ == W_) {
        ox_ = 0;
        if (++oy_ == H_) {
          oy_ = 0;
          ++frame_;
        }
      }
    }
    return b;
  }

  const FrameData& data_;
  int W_, H_, yoff_, d0_, d1_, N_, r_, G_ = 1;
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<M> m_;
  std::deque<Beat> pending_;
  int ox_ = 0, oy_ = 0, og_ = 0;
  std::uint32_t frame_ = 0;

 public:
  BeatIn in;
  BeatOut out;
};

template <typename M>
std::unique_ptr<Unit> make(const Board& b, const Slot& s, const FrameData& data, int rows, int yoff) {
  return std::make_unique<RtlUnit<M>>(s.name, s.kind, b, s, data, rows, yoff);
}

}  // namespace

std::unique_ptr<Unit> make_rtl_unit(const Board& b, const Slot& s, const FrameData& data, int rows,
                                    int y_offset) {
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
    return make<Vsm_match_bench_p16>(b, s, data, rows, y_offset);
  }
#endif
  if (s.kind == Kind::Sad) {
    if (s.lanes == 1 && b.cameras == 2) return make<Vsm_match_bench_p1>(b, s, data, rows, y_offset);
    if (s.lanes == 3 && b.cameras == 4) return make<Vsm_match_bench_p3>(b, s, data, rows, y_offset);
    if (s.lanes == 8 && b.cameras == 6) return make<Vsm_match_bench_p8>(b, s, data, rows, y_offset);
    throw std::invalid_argument(w + "no SAD model for " + std::to_string(b.cameras) +
                                " cameras and " + std::to_string(s.lanes) +
                                " lanes (models: 2 cameras 1 lane, 4 cameras 3 lanes, 6 cameras 8 lanes)");
  }
  if (s.lanes == 1) return make<Vsm_match_bench_p1>(b, s, data, rows, y_offset);
  if (s.lanes == 3) return make<Vsm_match_bench_p3>(b, s, data, rows, y_offset);
  if (s.lanes == 8) return make<Vsm_match_bench_p8>(b, s, data, rows, y_offset);
  throw std::invalid_argument(w + "no model for " + std::to_string(s.lanes) +
                              " lanes (models: 1, 3, 8 lanes)");
}

bool install_rtl_units() {
  set_rtl_factory(make_rtl_unit);
  return true;
}

}  // namespace sm::board
