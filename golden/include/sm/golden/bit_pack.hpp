// SPDX-License-Identifier: MIT
// Bit packing of beats (sm/golden/beats.hpp) into Verilated ports: integral ports (CData .. QData)
// and wide ports (VlWide: 32-bit words, least significant first), a word at a time. The one
// implementation the Verilated wrappers (systemc/src/rtl_units*.cpp) and the testbenches
// (tests/rtl) use; it needs no Verilator header (a wide port is anything with data() and
// m_storage).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string_view>
#include <type_traits>

#include "sm/golden/beats.hpp"

namespace sm::bits {

/// Writes the low `width` bits (<= 64) of v at bit lsb of the words w.
inline void put_bits(std::uint32_t* w, int lsb, int width, std::uint64_t v) {
  if (width < 64) v &= (std::uint64_t{1} << width) - 1;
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
/// The `width` bits (<= 64) at bit lsb of the words w.
inline std::uint64_t get_bits(const std::uint32_t* w, int lsb, int width) {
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
/// v's low `width` bits sign-extended.
inline std::uint64_t sext(std::uint64_t v, int width) {
  const std::uint64_t m = std::uint64_t{1} << (width - 1);
  return (v ^ m) - m;
}

/// Writes v into bits [lsb, lsb + width) of a port.
template <typename T>
void put(T& port, int lsb, int width, std::uint64_t v) {
  if constexpr (std::is_integral_v<T>) {
    const std::uint64_t mask = (width >= 64 ? ~0ull : ((1ull << width) - 1)) << lsb;
    port = static_cast<T>((static_cast<std::uint64_t>(port) & ~mask) | ((v << lsb) & mask));
  } else {
    put_bits(port.data(), lsb, width, v);
  }
}
/// Bits [lsb, lsb + width) of a port.
template <typename T>
std::uint64_t get(const T& port, int lsb, int width) {
  if constexpr (std::is_integral_v<T>) {
    return (static_cast<std::uint64_t>(port) >> lsb) &
           (width >= 64 ? ~0ull : ((1ull << width) - 1));
  } else {
    return get_bits(const_cast<T&>(port).data(), lsb, width);
  }
}
/// All bits of a port to 0.
template <typename T>
void clear(T& port) {
  if constexpr (std::is_integral_v<T>) {
    port = 0;
  } else {
    for (auto& w : port.m_storage) w = 0;
  }
}

/// Field f of a beat layout L (sm/golden/beats.hpp) placed at bit `base` of a port.
template <typename T, typename Layout>
void put_field(T& port, const Layout& L, std::string_view f, std::uint64_t v, int base = 0) {
  put(port, base + L.lsb(f), L.width(f), v);
}
template <typename T, typename Layout>
std::uint64_t get_field(const T& port, const Layout& L, std::string_view f, int base = 0) {
  return get(port, base + L.lsb(f), L.width(f));
}

/// The markers of a beat.
struct Marks {
  bool sof = false, eol = false, eop = false;
};
/// Writes the header {sof, eol, eop} of a matching beat (sm::beats::kMatchHdr) at bit `at` (the
/// payload width: the header is the top of the beat).
template <typename T>
void put_match_hdr(T& port, int at, const Marks& m) {
  namespace b = sm::beats;
  put(port, at + b::kMatchHdr.lsb("sof"), 1, m.sof);
  put(port, at + b::kMatchHdr.lsb("eol"), 1, m.eol);
  put(port, at + b::kMatchHdr.lsb("eop"), 1, m.eop);
}
template <typename T>
Marks get_match_hdr(const T& port, int at) {
  namespace b = sm::beats;
  return {get(port, at + b::kMatchHdr.lsb("sof"), 1) != 0,
          get(port, at + b::kMatchHdr.lsb("eol"), 1) != 0,
          get(port, at + b::kMatchHdr.lsb("eop"), 1) != 0};
}
/// The mark_t {sof, eol} of field "m" of a beat layout L placed at bit `base` (eop stays false).
template <typename T, typename Layout>
Marks get_marks(const T& port, const Layout& L, int base = 0) {
  namespace b = sm::beats;
  const int at = base + L.lsb("m");
  return {get(port, at + b::kMark.lsb("sof"), 1) != 0, get(port, at + b::kMark.lsb("eol"), 1) != 0,
          false};
}
template <typename T, typename Layout>
void put_marks(T& port, const Layout& L, const Marks& m, int base = 0) {
  namespace b = sm::beats;
  const int at = base + L.lsb("m");
  put(port, at + b::kMark.lsb("sof"), 1, m.sof);
  put(port, at + b::kMark.lsb("eol"), 1, m.eol);
}

}  // namespace sm::bits
