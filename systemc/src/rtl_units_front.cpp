// SPDX-License-Identifier: MIT
// Verilated wrapper of the front (sm_front: LoG and compressor of every camera): see rtl_units.hpp.
#ifdef SM_BOARD_HAVE_FRONT_RTL
#include <sstream>
#include <stdexcept>

#include "Vsm_front_s11.h"
#include "Vsm_front_s3.h"
#include "rtl_units_wrapper.hpp"

namespace sm::board::rtl_detail {
namespace {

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
  /// grey_beat_t of camera c at bits c kGreyBeat; one marker pair above the codes of every camera.
  static constexpr int kGreyBeat = beats::kGreyBeat.bits(),
                       kCodesBits = beats::joint_bits(beats::kCodeBeat, kFrontCams);
  static constexpr int kCoef = limits::kLogCoefBits, kThr = limits::kLogRespBits,
                       kCode = limits::kCodeBits;
  static constexpr unsigned kAll = (1u << kFrontCams) - 1;
  RtlFront(const std::string& name, const Board& b, const FrameData& data)
      : RtlWrapper<M>(name, Kind::Front), data_(data), W_(b.width), H_(b.height), N_(b.cameras) {
    const PipelineConfig& cfg = data.config();
    m_->cfg_width_i = static_cast<std::uint8_t>(W_);
    m_->cfg_height_i = static_cast<std::uint8_t>(H_);
    clear(m_->cfg_coef_i);
    clear(m_->cfg_thr_i);
    for (std::size_t i = 0; i < cfg.kernel.coef.size(); ++i) {
      put(m_->cfg_coef_i, kCoef * static_cast<int>(i), kCoef,
          static_cast<std::uint64_t>(cfg.kernel.coef[i]));
    }
    for (std::size_t k = 0; k < cfg.compress.threshold.size(); ++k) {
      put(m_->cfg_thr_i, kThr * static_cast<int>(k), kThr,
          static_cast<std::uint64_t>(cfg.compress.threshold[k]));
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
        const std::uint64_t g = c < N_ ? data_.grey()[static_cast<std::size_t>(c)].at(b.x, b.y) : 0;
        sm::bits::put_field(m_->grey_data_i, beats::kGreyBeat, "grey", g, c * kGreyBeat);
        sm::bits::put_marks(m_->grey_data_i, beats::kGreyBeat, {b.sof != 0, b.eol != 0},
                            c * kGreyBeat);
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
    const int m = kCodesBits - beats::kMarkBits;
    const std::uint64_t sof = get(p, m + beats::kMark.lsb("sof"), 1),
                        eol = get(p, m + beats::kMark.lsb("eol"), 1);
    if (sof != b.sof || eol != b.eol) {
      mismatch("markers sof/eol", x, y, 0, b.sof * 2u + b.eol, sof * 2 + eol);
    }
    for (int c = 0; c < N_; ++c) {
      const std::uint64_t got = get(p, kCode * c, kCode);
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

}  // namespace

std::unique_ptr<Unit> make_front_unit(const Board& b, const Slot& s, const FrameData& data) {
  const std::string w = "slots." + s.name + ".impl = 'rtl': ";
  if (b.width > kFrontMaxW || b.height > kFrontMaxH || b.cameras > kFrontCams) {
    throw std::invalid_argument(w +
                                "the Verilated sm_front holds at most 64 x 64 px and 6 "
                                "cameras (this board has " +
                                std::to_string(b.width) + " x " + std::to_string(b.height) + ")");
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

}  // namespace sm::board::rtl_detail
#endif  // SM_BOARD_HAVE_FRONT_RTL
