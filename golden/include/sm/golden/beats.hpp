// SPDX-License-Identifier: MIT
// Every stream beat of the pipeline: field names, widths and order (most significant first, as in a
// SystemVerilog packed struct), and the buffer depths the cycle models share with the RTL. The one
// table the RTL, the Verilated wrappers, the testbenches and the board follow: rtl/pkg/sm_pkg.sv is
// generated from this header by rtl/tools/gen_sm_pkg.cpp (checked by `rtl_sm_pkg_up_to_date`);
// docs/rtl.md draws each layout. To add a field: add it here, regenerate the package, then pack
// and unpack it where the unit is driven (sm/golden/bit_pack.hpp does the bit work).
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string_view>

#include "sm/golden/limits.hpp"

namespace sm::beats {

/// One field of a beat. `type` names a nested beat type (its width must be that type's bits()).
struct Field {
  std::string_view name;
  int width = 0;
  bool is_signed = false;
  std::string_view type = {};
  std::string_view doc = {};
};

/// A beat: its SystemVerilog type name, a doc line and its fields, most significant first.
template <std::size_t N>
struct Layout {
  std::string_view name;
  std::string_view doc;
  std::array<Field, N> fields;

  constexpr int bits() const {
    int b = 0;
    for (const Field& f : fields) b += f.width;
    return b;
  }
  /// Index of field `f`; throws (a compile error in a constant expression) if there is none.
  constexpr std::size_t index(std::string_view f) const {
    for (std::size_t i = 0; i < N; ++i) {
      if (fields[i].name == f) return i;
    }
    throw std::invalid_argument("no such beat field");
  }
  constexpr int width(std::string_view f) const { return fields[index(f)].width; }
  /// Bit position of the least significant bit of field `f`.
  constexpr int lsb(std::string_view f) const {
    int b = 0;
    for (std::size_t i = index(f) + 1; i < N; ++i) b += fields[i].width;
    return b;
  }
};

namespace l = sm::limits;

/// In-band frame markers of every stream.
inline constexpr Layout<2> kMark{"mark_t",
                                 "In-band frame markers of every stream: sof on the first beat of "
                                 "a frame, eol on the last beat\nof each line (for the matching "
                                 "streams: the last beat of the last pixel of a line).",
                                 {{{"sof", 1}, {"eol", 1}}}};
inline constexpr int kMarkBits = kMark.bits();

inline constexpr Layout<2> kRgbBeat{"rgb_beat_t",
                                    "Camera pixel: R [23:16], G [15:8], B [7:0].",
                                    {{{"m", kMarkBits, false, "mark_t"}, {"rgb", 24}}}};
inline constexpr Layout<2> kGreyBeat{
    "grey_beat_t", "", {{{"m", kMarkBits, false, "mark_t"}, {"grey", l::kGreyBits}}}};
inline constexpr Layout<2> kRespBeat{
    "resp_beat_t", "", {{{"m", kMarkBits, false, "mark_t"}, {"resp", l::kLogRespBits, true}}}};
inline constexpr Layout<2> kCodeBeat{
    "code_beat_t", "", {{{"m", kMarkBits, false, "mark_t"}, {"code", l::kCodeBits}}}};

inline constexpr Layout<6> kMfBeat{"mf_beat_t",
                                   "Min-finder output, one beat per pixel (docs/pipeline.md "
                                   "\"Min-finder\").",
                                   {{{"m", kMarkBits, false, "mark_t"},
                                     {"disp", l::kDispBits},
                                     {"best", l::kSsadBits},
                                     {"left", l::kSsadBits},
                                     {"right", l::kSsadBits},
                                     {"second", l::kSsadBits}}}};

/// Header of the matching streams (GC -> SAD -> SSAD -> min-finder), the top bits of a flat
/// vector: one beat per pixel and group of P disparities; eop on the last group of a pixel.
inline constexpr Layout<3> kMatchHdr{"", "", {{{"sof", 1}, {"eol", 1}, {"eop", 1}}}};
inline constexpr int kMatchHdrBits = kMatchHdr.bits();

/// GC beat: header, base sample, then P lanes of N-1 samples (lane l, camera c at bits
/// (l (N-1) + c - 1) SampleBits).
constexpr int gc_bits(int lanes, int cameras) {
  return kMatchHdrBits + l::kSampleBits + l::kSampleBits * lanes * (cameras - 1);
}
/// SAD beat: header, then P SADs (lane l at bits l SadBits).
constexpr int sad_bits(int lanes) { return kMatchHdrBits + l::kSadBits * lanes; }
/// SSAD beat: header, then P window sums (lane l at bits l SsadBits).
constexpr int ssad_bits(int lanes) { return kMatchHdrBits + l::kSsadBits * lanes; }
/// Camera streams side by side (camera c's beat at bits c beat.bits()), as one marker pair and
/// the payloads: the width the board charges for N cameras of `beat`.
template <std::size_t N>
constexpr int joint_bits(const Layout<N>& beat, int cameras) {
  return kMarkBits + (beat.bits() - kMarkBits) * cameras;
}

// ---- buffer depths of the RTL that the cycle models mirror (generated into sm_pkg as well)
/// sm_gc's output FIFO with full tables: the credits of the 4 stages in flight, the FIFO and the
/// pop (compact mode adds its Extra stages).
inline constexpr int kGcFifoDepth = 6;
/// sm_log_conv's output FIFO holds R + kLogFifoSlack beats (R: kernel radius).
inline constexpr int kLogFifoSlack = 8;

}  // namespace sm::beats
