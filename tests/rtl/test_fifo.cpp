// SPDX-License-Identifier: MIT
// sm_stream_fifo: order and content under random gaps and back-pressure, full throughput with no
// stalls, level, reset in the middle of a stream, the watchdog.
#include <catch2/catch.hpp>

#include "Vsm_stream_fifo_d1.h"
#include "Vsm_stream_fifo_d2.h"
#include "Vsm_stream_fifo_d5.h"
#include "harness.hpp"

using namespace sm::rtl;

namespace {

struct Result {
  std::vector<std::uint32_t> got;
  std::uint64_t cycles = 0;
  unsigned max_level = 0;
};

template <typename Model>
Result stream(Model& m, int n, double p_in, double p_out, std::uint32_t salt, int depth) {
  std::deque<std::uint32_t> beats;
  for (int i = 0; i < n; ++i) beats.push_back(static_cast<std::uint32_t>((i * 37 + 5) & 0x3FF));
  Source<std::uint32_t> src(beats, Pacer(salt, p_in));
  Sink<std::uint32_t> sink(Pacer(salt + 1, p_out));
  Watchdog dog(1000);
  Result r;
  m.clr_i = 0;
  reset(m);
  while (sink.got().size() < static_cast<std::size_t>(n)) {
    m.valid_i = src.valid();
    m.data_i = src.done() ? 0 : src.data();
    m.ready_i = sink.ready();
    settle(m);
    const bool in_fire = m.valid_i && m.ready_o;
    const bool out_fire = m.valid_o && m.ready_i;
    if (out_fire) sink.take(m.data_o);
    REQUIRE(m.level_o <= static_cast<unsigned>(depth));
    r.max_level = std::max<unsigned>(r.max_level, m.level_o);
    rise(m);
    src.taken(in_fire);
    ++r.cycles;
    if (in_fire || out_fire) dog.kick();
    dog.tick("sm_stream_fifo output stalled");
  }
  r.got = sink.got();
  std::vector<std::uint32_t> expect(beats.begin(), beats.end());
  require_same<std::uint32_t>(
      expect, r.got, [](std::size_t i) { return "beat " + std::to_string(i); },
      [](const std::uint32_t& v) { return std::to_string(v); });
  return r;
}

}  // namespace

TEST_CASE("sm_stream_fifo keeps order under random stalls", "[rtl][fifo]") {
  const double p_in = GENERATE(1.0, 0.7, 0.3);
  const double p_out = GENERATE(1.0, 0.6, 0.2);
  INFO("p_in " << p_in << " p_out " << p_out);
  Vsm_stream_fifo_d1 d1;
  Vsm_stream_fifo_d2 d2;
  Vsm_stream_fifo_d5 d5;
  stream(d1, 500, p_in, p_out, 1, 1);
  stream(d2, 500, p_in, p_out, 2, 2);
  const Result r5 = stream(d5, 500, p_in, p_out, 3, 5);
  if (p_in == 1.0 && p_out < 0.5) CHECK(r5.max_level == 5);  // back-pressure fills it
}

TEST_CASE("sm_stream_fifo throughput with no stalls", "[rtl][fifo]") {
  // Counted from reset release: ready_o rises after the first edge (1 cycle), then Depth >= 2
  // moves n beats in n + 1 cycles (1 cycle latency); Depth 1 takes one beat every 2 cycles.
  Vsm_stream_fifo_d2 d2;
  CHECK(stream(d2, 1000, 1.0, 1.0, 4, 2).cycles == 1 + 1000 + 1);
  Vsm_stream_fifo_d5 d5;
  CHECK(stream(d5, 1000, 1.0, 1.0, 5, 5).cycles == 1 + 1000 + 1);
  Vsm_stream_fifo_d1 d1;
  CHECK(stream(d1, 1000, 1.0, 1.0, 6, 1).cycles == 1 + 2 * 1000);
}

TEST_CASE("sm_stream_fifo reset in mid-stream empties it and holds ready low", "[rtl][fifo]") {
  Vsm_stream_fifo_d5 m;
  m.clr_i = 0;
  reset(m);
  m.ready_i = 0;
  int pushed = 0;
  while (pushed < 3) {  // data changes only after a transfer, as the protocol demands
    m.valid_i = 1;
    m.data_i = 100 + pushed;
    settle(m);
    pushed += m.ready_o;
    rise(m);
  }
  REQUIRE(m.level_o == 3);
  m.valid_i = 0;
  m.rst_ni = 0;
  settle(m);
  CHECK(m.valid_o == 0);
  CHECK(m.ready_o == 0);
  rise(m);
  CHECK(m.ready_o == 0);
  m.rst_ni = 1;
  settle(m);
  rise(m);
  settle(m);
  CHECK(m.level_o == 0);
  CHECK(m.ready_o == 1);
  // The stream restarts cleanly after the reset.
  stream(m, 50, 0.5, 0.5, 7, 5);
}

TEST_CASE("the watchdog names a stalled stream", "[rtl][fifo]") {
  Vsm_stream_fifo_d2 m;
  m.clr_i = 0;
  reset(m);
  Watchdog dog(50);
  m.valid_i = 1;
  m.ready_i = 0;
  REQUIRE_THROWS_WITH(
      [&] {
        for (;;) {
          settle(m);
          rise(m);
          dog.tick("sm_stream_fifo output stalled");
        }
      }(),
      Catch::Contains("sm_stream_fifo output stalled"));
}

TEST_CASE("the stream-stability assertion fires on a dropped beat", "[rtl][fifo]") {
  Vsm_stream_fifo_d1 m;
  m.clr_i = 0;
  reset(m);
  m.ready_i = 0;
  m.valid_i = 1;
  m.data_i = 1;
  settle(m);
  rise(m);  // the beat is stored; the FIFO (depth 1) is now full
  settle(m);
  rise(m);  // the next beat waits: valid && !ready
  settle(m);
  rise(m);  // still waiting
  Verilated::fatalOnError(false);
  m.valid_i = 0;  // illegal: the stalled beat is withdrawn
  settle(m);
  rise(m);
  const bool fired = Verilated::gotError();
  Verilated::gotError(false);
  Verilated::fatalOnError(true);
  CHECK(fired);
}
