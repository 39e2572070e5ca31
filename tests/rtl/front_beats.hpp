// SPDX-License-Identifier: MIT
// Front-end testbench helpers: packing of the rgb/grey/resp/code beats (docs/rtl.md layouts),
// golden images to raster beat streams with sof/eol, and a generic one-in/one-out stream driver
// that counts cycles from the first input transfer to the last output transfer.
#pragma once

#include <cstdint>
#include <deque>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "harness.hpp"
#include "sm/golden/image.hpp"

namespace sm::rtl::front {

inline constexpr int kRespBits = beats::kRespBeat.width("resp");
inline constexpr std::uint32_t kRespMask = (1u << kRespBits) - 1;

/// Markers of raster position (x, y) in a w-wide frame.
inline std::uint32_t marks(int x, int y, int w) {
  return (x == 0 && y == 0 ? 2u : 0u) | (x == w - 1 ? 1u : 0u);
}

/// A beat of layout L (beats.hpp): markers m ({sof, eol}) in field "m", v in field `field`.
template <typename Layout>
std::uint32_t beat_of(const Layout& L, std::string_view field, std::uint32_t m, std::uint64_t v) {
  std::uint32_t b = 0;
  sm::bits::put(b, L.lsb("m"), beats::kMarkBits, m);
  sm::bits::put(b, L.lsb(field), L.width(field), v);
  return b;
}
/// rgb_beat_t: sof, eol, R, G, B (26 bits).
inline std::uint32_t rgb_beat(std::uint32_t m, Rgb p) {
  return beat_of(beats::kRgbBeat, "rgb", m,
                 std::uint32_t{p.r} << 16 | std::uint32_t{p.g} << 8 | p.b);
}
/// grey_beat_t: sof, eol, grey (10 bits).
inline std::uint32_t grey_beat(std::uint32_t m, std::uint32_t g) {
  return beat_of(beats::kGreyBeat, "grey", m, g);
}
/// resp_beat_t: sof, eol, resp (signed 20 bits, two's complement low bits of v).
inline std::uint32_t resp_beat(std::uint32_t m, std::int32_t v) {
  return beat_of(beats::kRespBeat, "resp", m, static_cast<std::uint32_t>(v));
}
/// code_beat_t: sof, eol, code (6 bits).
inline std::uint32_t code_beat(std::uint32_t m, std::uint32_t c) {
  return beat_of(beats::kCodeBeat, "code", m, c);
}

/// Raster beats of an image, pack(marks, pixel) per pixel.
template <typename T, typename Pack>
void append_frame(std::deque<std::uint32_t>& beats, const Image<T>& img, Pack pack) {
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x)
      beats.push_back(pack(marks(x, y, img.width()), img.at(x, y)));
  }
}
template <typename T, typename Pack>
void append_frame(std::vector<std::uint32_t>& beats, const Image<T>& img, Pack pack) {
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x)
      beats.push_back(pack(marks(x, y, img.width()), img.at(x, y)));
  }
}

/// "frame f (x, y)" of beat i in a stream of w x h frames.
inline std::string where_in_frames(std::size_t i, int w, int h) {
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::ostringstream os;
  os << "frame " << i / n << " (x " << (i % n) % static_cast<std::size_t>(w) << ", y "
     << (i % n) / static_cast<std::size_t>(w) << ")";
  return os.str();
}

/// "sof s eol e <field> v" of a beat whose payload is the low bits below the two markers.
inline std::string show_beat(std::uint32_t beat, int payload_bits, bool is_signed,
                             const char* field) {
  std::ostringstream os;
  const std::uint64_t payload = beat & ((1u << payload_bits) - 1);
  os << "sof " << ((beat >> (payload_bits + 1)) & 1) << " eol " << ((beat >> payload_bits) & 1)
     << " " << field << " "
     << (is_signed ? static_cast<std::int64_t>(sext(payload, payload_bits))
                   : static_cast<std::int64_t>(payload));
  return os.str();
}

/// \brief What one run of the driver saw.
struct Run {
  std::vector<std::uint32_t> got;
  std::uint64_t cycles = 0;    ///< cycles simulated
  std::int64_t first_in = -1;  ///< cycle of the first input transfer
  std::int64_t last_out = -1;  ///< cycle of the last output transfer
  /// First input transfer to last output transfer, both cycles included.
  std::uint64_t span() const { return static_cast<std::uint64_t>(last_out - first_in + 1); }
};

/// Drives a one-in/one-out unit (ports valid_i/ready_o/data_i, valid_o/ready_i/data_o) with the
/// beats under random input gaps (p_in) and output back-pressure (p_out) until `expect` outputs
/// arrived, or only for `stop_after` cycles (for a reset in mid-frame). The model is not reset.
template <typename Model>
Run drive(Model& m, const std::deque<std::uint32_t>& beats, std::size_t expect, double p_in,
          double p_out, std::uint32_t salt, std::uint64_t stop_after = ~std::uint64_t{0}) {
  Source<std::uint32_t> src(beats, Pacer(salt, p_in));
  Sink<std::uint32_t> sink(Pacer(salt + 7919u, p_out));
  Watchdog dog(20000);
  Run r;
  while (r.got.size() < expect && r.cycles < stop_after) {
    m.valid_i = src.valid();
    m.data_i = src.done() ? 0 : src.data();
    m.ready_i = sink.ready();
    settle(m);
    const bool in_fire = m.valid_i && m.ready_o;
    const bool out_fire = m.valid_o && m.ready_i;
    if (out_fire) {
      r.got.push_back(static_cast<std::uint32_t>(m.data_o));
      r.last_out = static_cast<std::int64_t>(r.cycles);
    }
    if (in_fire && r.first_in < 0) r.first_in = static_cast<std::int64_t>(r.cycles);
    rise(m);
    src.taken(in_fire);
    ++r.cycles;
    if (in_fire || out_fire) dog.kick();
    dog.tick("no transfer on either stream");
  }
  m.valid_i = 0;
  m.ready_i = 0;
  settle(m);
  return r;
}

}  // namespace sm::rtl::front
