// SPDX-License-Identifier: MIT
// The beat description (sm/golden/beats.hpp) and the one bit-packing implementation
// (sm/golden/bit_pack.hpp) shared by the Verilated wrappers and the testbenches: packing agrees
// with a bit-at-a-time reference at every offset and width, layouts tile their beats, and the
// Verilated ports are as wide as the description says.
#include <catch2/catch.hpp>

#include <algorithm>
#include <iterator>
#include <random>
#include <type_traits>

#include "harness.hpp"
#if __has_include("Vsm_sad_p3.h")
#include "Vsm_min_find_p3.h"
#include "Vsm_sad_p3.h"
#include "Vsm_ssad_p3.h"
#define SM_TEST_HAVE_MATCH 1
#endif

namespace {

namespace beats = sm::beats;

/// Bit i of word array w, one bit at a time (the reference).
bool bit(const std::uint32_t* w, int i) { return (w[i / 32] >> (i % 32)) & 1u; }

template <std::size_t N>
void check_layout(const beats::Layout<N>& L) {
  int below = 0;
  for (std::size_t i = N; i-- > 0;) {
    INFO(L.name << "." << L.fields[i].name);
    CHECK(L.lsb(L.fields[i].name) == below);
    CHECK(L.width(L.fields[i].name) == L.fields[i].width);
    below += L.fields[i].width;
  }
  CHECK(below == L.bits());
}

/// Words of a Verilated port: 1 for an integral port, N for VlWide<N>.
template <typename P>
constexpr std::size_t words() {
  if constexpr (std::is_integral_v<P>) {
    return (sizeof(P) + 3) / 4;
  } else {
    return sizeof(P) / sizeof(std::uint32_t);
  }
}
constexpr std::size_t words_of(int bits) { return static_cast<std::size_t>((bits + 31) / 32); }

}  // namespace

TEST_CASE("bit packing writes and reads exactly the bits it names", "[beats]") {
  std::mt19937_64 gen(Catch::rngSeed() + 11);
  for (int lsb = 0; lsb < 70; ++lsb) {
    for (int width = 1; width <= 64; ++width) {
      std::uint32_t w[5];
      for (auto& x : w) x = static_cast<std::uint32_t>(gen());
      std::uint32_t before[5];
      std::copy(std::begin(w), std::end(w), before);
      const std::uint64_t v = gen();
      sm::bits::put_bits(w, lsb, width, v);
      for (int i = 0; i < 160; ++i) {
        const bool inside = i >= lsb && i < lsb + width;
        const bool want = inside ? ((v >> (i - lsb)) & 1u) != 0 : bit(before, i);
        if (bit(w, i) != want) FAIL("lsb " << lsb << " width " << width << ": bit " << i);
      }
      const std::uint64_t mask = width == 64 ? ~0ull : (1ull << width) - 1;
      REQUIRE(sm::bits::get_bits(w, lsb, width) == (v & mask));
    }
  }
  std::uint64_t q = 0;
  sm::bits::put(q, 60, 8, 0xFF);  // an integral port keeps only its own bits
  CHECK(q == 0xF000000000000000ull);
  CHECK(sm::bits::get(q, 62, 2) == 3);
  CHECK(sm::bits::sext(0x80000, 20) == static_cast<std::uint64_t>(-0x80000));
}

TEST_CASE("beat layouts tile their beats, most significant field first", "[beats]") {
  check_layout(beats::kMark);
  check_layout(beats::kRgbBeat);
  check_layout(beats::kGreyBeat);
  check_layout(beats::kRespBeat);
  check_layout(beats::kCodeBeat);
  check_layout(beats::kMfBeat);
  check_layout(beats::kMatchHdr);
  namespace l = sm::limits;
  CHECK(beats::kMfBeat.bits() == beats::kMarkBits + l::kDispBits + 4 * l::kSsadBits);
  CHECK(beats::gc_bits(3, 4) == beats::kMatchHdrBits + l::kSampleBits * (1 + 3 * 3));
  CHECK(beats::joint_bits(beats::kCodeBeat, 6) == beats::kMarkBits + 6 * l::kCodeBits);
}

#ifdef SM_TEST_HAVE_MATCH
TEST_CASE("the Verilated matching ports are as wide as the beat description", "[beats]") {
  // rtl/match/unit.cmake: the p3 models have 4 cameras, 3 lanes
  using Sad = Vsm_sad_p3;
  using Ssad = Vsm_ssad_p3;
  using Mf = Vsm_min_find_p3;
  CHECK(words<std::remove_reference_t<decltype(Sad::gc_data_i)>>() ==
        words_of(beats::gc_bits(3, 4)));
  CHECK(words<std::remove_reference_t<decltype(Sad::sad_data_o)>>() ==
        words_of(beats::sad_bits(3)));
  CHECK(words<std::remove_reference_t<decltype(Ssad::ssad_data_o)>>() ==
        words_of(beats::ssad_bits(3)));
  CHECK(words<std::remove_reference_t<decltype(Mf::mf_data_o)>>() ==
        words_of(beats::kMfBeat.bits()));
}
#endif
