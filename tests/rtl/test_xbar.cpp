// SPDX-License-Identifier: MIT
// sm_stream_xbar: random packet traffic on every input with random gaps and per-output
// back-pressure over unicast, multicast and contended route tables; per output it checks packet
// integrity (no interleaving inside a packet), per input and output the order, and overall no
// loss and no duplication; round-robin fairness, full throughput (measured cycles), reset in
// mid-stream, and the route assertions.
//
// Payload (Width 12): bit 11 eol (the LockBit of the packet models), bits 10:9 the source input,
// bits 8:0 a per-input sequence number.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "Vsm_xbar_1x3.h"
#include "Vsm_xbar_3x1.h"
#include "Vsm_xbar_3x2_beat.h"
#include "Vsm_xbar_4x4.h"
#include "harness.hpp"

using namespace sm::rtl;

namespace {

constexpr int kWidth = 12;
constexpr std::uint32_t kMask = (1u << kWidth) - 1;
constexpr std::uint32_t kEol = 1u << 11;

std::uint32_t make_beat(int src, std::uint32_t seq, bool eol) {
  return (eol ? kEol : 0u) | (static_cast<std::uint32_t>(src) << 9) | (seq & 0x1FFu);
}
int source_of(std::uint32_t b) { return static_cast<int>((b >> 9) & 3u); }

template <typename T>
void put(T& port, std::uint64_t v) {
  port = static_cast<T>(v);
}

/// Model geometry: inputs, outputs, whether a grant holds for a packet (LockBit = eol), latency.
struct Geo {
  int ni;
  int no;
  bool locked;
  int latency;
};

/// Packets of 1..max_len beats from input src; eol on the last beat of each.
std::vector<std::uint32_t> make_packets(int src, int n_packets, int max_len, std::mt19937& gen,
                                        std::uint32_t& seq) {
  std::uniform_int_distribution<int> len(1, max_len);
  std::vector<std::uint32_t> v;
  for (int p = 0; p < n_packets; ++p) {
    const int n = len(gen);
    for (int b = 0; b < n; ++b) v.push_back(make_beat(src, seq++, b == n - 1));
  }
  return v;
}

struct Outcome {
  bool finished = false;
  std::uint64_t cycles = 0;
  std::int64_t first_in = -1;  // cycle of the first input transfer
  std::int64_t last_out = -1;  // cycle of the last output transfer
  /// Per output: the source input of each packet (packet models) or of each beat.
  std::vector<std::vector<int>> order;
  std::int64_t span() const { return last_out - first_in + 1; }
};

/// Drives one route table (the crossbar must be idle) with the given beats per input until every
/// expected beat arrived (or stop_after cycles passed), checking every output beat.
template <typename M>
Outcome run(M& m, const Geo& g, const std::vector<unsigned>& route,
            const std::vector<std::vector<std::uint32_t>>& beats, double p_in, double p_out,
            std::uint32_t salt, std::uint64_t stop_after = 0) {
  std::uint64_t rv = 0;
  for (int i = 0; i < g.ni; ++i) rv |= static_cast<std::uint64_t>(route[i]) << (i * g.no);
  put(m.route_i, rv);
  std::vector<Source<std::uint32_t>> src;
  std::vector<std::vector<std::deque<std::uint32_t>>> expect(
      g.ni, std::vector<std::deque<std::uint32_t>>(g.no));
  std::size_t remaining = 0;
  for (int i = 0; i < g.ni; ++i) {
    src.emplace_back(std::deque<std::uint32_t>(beats[i].begin(), beats[i].end()),
                     Pacer(salt + 17u * static_cast<std::uint32_t>(i), p_in));
    for (int j = 0; j < g.no; ++j) {
      if ((route[i] >> j) & 1u) {
        expect[i][j].assign(beats[i].begin(), beats[i].end());
        remaining += beats[i].size();
      }
    }
  }
  std::vector<Pacer> sink;
  for (int j = 0; j < g.no; ++j) sink.emplace_back(salt + 1000u + 31u * j, p_out);

  Outcome r;
  r.order.resize(g.no);
  std::vector<int> cur(g.no, -1);  // packet in progress on output j: its source
  std::vector<bool> stalled(g.no, false);
  std::vector<std::uint32_t> stalled_data(g.no, 0);
  std::size_t errors = 0;
  std::string first_error;
  auto error = [&](const std::string& what) {
    if (errors++ == 0) first_error = "cycle " + std::to_string(r.cycles) + ": " + what;
  };
  Watchdog dog(2000);
  while (remaining > 0 && !(stop_after && r.cycles >= stop_after)) {
    std::uint64_t v = 0, d = 0, rdy = 0;
    for (int i = 0; i < g.ni; ++i) {
      if (src[i].valid()) {
        v |= 1ull << i;
        d |= static_cast<std::uint64_t>(src[i].data()) << (i * kWidth);
      }
    }
    for (int j = 0; j < g.no; ++j) rdy |= static_cast<std::uint64_t>(sink[j].go()) << j;
    put(m.inp_valid_i, v);
    put(m.inp_data_i, d);
    put(m.out_ready_i, rdy);
    settle(m);
    const std::uint64_t in_ready = m.inp_ready_o;
    const std::uint64_t out_valid = m.out_valid_o;
    const std::uint64_t out_data = m.out_data_o;
    bool progress = false;
    for (int j = 0; j < g.no; ++j) {
      const bool valid = (out_valid >> j) & 1u;
      const bool ready = (rdy >> j) & 1u;
      const auto b = static_cast<std::uint32_t>(out_data >> (j * kWidth)) & kMask;
      const std::string at = "output " + std::to_string(j) + ": ";
      if (stalled[j] && (!valid || b != stalled_data[j])) {
        error(at + "a stalled beat was withdrawn or changed");
      }
      stalled[j] = valid && !ready;
      stalled_data[j] = b;
      if (!(valid && ready)) continue;
      progress = true;
      r.last_out = static_cast<std::int64_t>(r.cycles);
      const int s = source_of(b);
      if (s >= g.ni || !((route[s] >> j) & 1u)) {
        error(at + "beat " + std::to_string(b) + " from input " + std::to_string(s) +
              ", which is not routed there");
        continue;
      }
      auto& q = expect[s][j];
      if (q.empty() || q.front() != b) {
        error(at + "beat " + std::to_string(b) + " from input " + std::to_string(s) +
              ", expected " + (q.empty() ? std::string("none") : std::to_string(q.front())) +
              " (order, loss or duplication)");
        continue;
      }
      q.pop_front();
      --remaining;
      if (g.locked) {
        if (cur[j] >= 0 && cur[j] != s) {
          error(at + "a beat of input " + std::to_string(s) + " inside a packet of input " +
                std::to_string(cur[j]));
        }
        if (b & kEol) {
          r.order[j].push_back(s);
          cur[j] = -1;
        } else {
          cur[j] = s;
        }
      } else {
        r.order[j].push_back(s);
      }
    }
    std::vector<bool> fire(g.ni);
    for (int i = 0; i < g.ni; ++i) {
      fire[i] = ((v >> i) & 1u) && ((in_ready >> i) & 1u);
      if (fire[i] && r.first_in < 0) r.first_in = static_cast<std::int64_t>(r.cycles);
      progress = progress || fire[i];
    }
    rise(m);
    for (int i = 0; i < g.ni; ++i) src[i].taken(fire[i]);
    ++r.cycles;
    if (progress) dog.kick();
    if (errors > 20) break;
    dog.tick("sm_stream_xbar: " + std::to_string(remaining) + " beats still expected");
  }
  put(m.inp_valid_i, 0);
  settle(m);
  r.finished = remaining == 0;
  if (errors > 0) FAIL(errors << " errors, first at " << first_error);
  if (r.finished) {
    for (int i = 0; i < g.ni; ++i) REQUIRE(src[i].done());
    CHECK(m.idle_o == 1);
  }
  return r;
}

/// Random beats for a route table: inputs with an empty mask send nothing.
std::vector<std::vector<std::uint32_t>> traffic(const Geo& g, const std::vector<unsigned>& route,
                                                int n_packets, int max_len, std::mt19937& gen,
                                                std::vector<std::uint32_t>& seq) {
  std::vector<std::vector<std::uint32_t>> beats(g.ni);
  for (int i = 0; i < g.ni; ++i) {
    if (route[i] != 0) beats[i] = make_packets(i, n_packets, max_len, gen, seq[i]);
  }
  return beats;
}

/// Beats of fixed-length packets (for the cycle formulas).
std::vector<std::uint32_t> fixed_packets(int src, int n_beats, int len) {
  std::vector<std::uint32_t> v;
  for (int b = 0; b < n_beats; ++b) {
    const bool eol = (b % len) == len - 1 || b == n_beats - 1;
    v.push_back(make_beat(src, static_cast<std::uint32_t>(b), eol));
  }
  return v;
}

std::vector<int> round_robin(const std::vector<int>& inputs, std::size_t n) {
  std::vector<int> v;
  for (std::size_t k = 0; k < n; ++k) v.push_back(inputs[k % inputs.size()]);
  return v;
}

template <typename M>
void start(M& m) {
  put(m.inp_valid_i, 0);
  put(m.out_ready_i, 0);
  put(m.route_i, 0);
  reset(m);
}

}  // namespace

TEST_CASE("sm_stream_xbar 4x4: random traffic over many route tables", "[rtl][xbar]") {
  const double p_in = GENERATE(1.0, 0.5, 0.2);
  const double p_out = GENERATE(1.0, 0.6, 0.25);
  INFO("p_in " << p_in << " p_out " << p_out << " seed " << Catch::rngSeed());
  const Geo g{4, 4, true, 2};
  Vsm_xbar_4x4 m;
  start(m);
  std::mt19937 gen(Catch::rngSeed() + 11u);
  std::vector<std::uint32_t> seq(g.ni, 0);
  // Fixed tables: permutation, all to one, broadcast from all, overlapping multicast (a deadlock
  // trap for independent arbiters), silent inputs; then random tables (empty masks included).
  std::vector<std::vector<unsigned>> tables = {
      {0x2, 0x4, 0x8, 0x1}, {0x1, 0x1, 0x1, 0x1}, {0xF, 0xF, 0xF, 0xF}, {0x3, 0x3, 0x6, 0x9},
      {0x5, 0x0, 0xA, 0x0}, {0x8, 0xC, 0xE, 0xF}, {0x6, 0x3, 0x0, 0x1}};
  std::uniform_int_distribution<unsigned> mask(0, 15);
  for (int t = 0; t < 12; ++t) tables.push_back({mask(gen), mask(gen), mask(gen), mask(gen)});
  std::uint32_t salt = 100;
  for (const auto& route : tables) {
    INFO("route " << route[0] << " " << route[1] << " " << route[2] << " " << route[3]);
    const auto beats = traffic(g, route, 10, 4, gen, seq);
    REQUIRE(run(m, g, route, beats, p_in, p_out, salt += 7).finished);
  }
}

TEST_CASE("sm_stream_xbar 1x3: multicast delivers every beat once to each destination",
          "[rtl][xbar]") {
  const double p_in = GENERATE(1.0, 0.4);
  const double p_out = GENERATE(1.0, 0.7, 0.3);
  INFO("p_in " << p_in << " p_out " << p_out << " seed " << Catch::rngSeed());
  const Geo g{1, 3, true, 2};
  Vsm_xbar_1x3 m;
  start(m);
  std::mt19937 gen(Catch::rngSeed() + 12u);
  std::vector<std::uint32_t> seq(1, 0);
  std::uint32_t salt = 200;
  for (unsigned mask : {0x7u, 0x5u, 0x2u, 0x3u, 0x6u, 0x1u, 0x4u, 0x7u}) {
    INFO("route " << mask);
    const auto beats = traffic(g, {mask}, 12, 5, gen, seq);
    REQUIRE(run(m, g, {mask}, beats, p_in, p_out, salt += 7).finished);
  }
}

TEST_CASE("sm_stream_xbar 3x1: saturated inputs alternate packets, no bubble", "[rtl][xbar]") {
  const Geo g{3, 1, true, 2};
  Vsm_xbar_3x1 m;
  std::mt19937 gen(Catch::rngSeed() + 13u);
  std::vector<std::uint32_t> seq(3, 0);
  SECTION("three inputs, random packet lengths and back-pressure") {
    const double p_out = GENERATE(1.0, 0.5, 0.2);
    INFO("p_out " << p_out);
    start(m);
    const std::vector<unsigned> route = {1, 1, 1};
    const auto beats = traffic(g, route, 10, 6, gen, seq);
    const Outcome r = run(m, g, route, beats, 1.0, p_out, 300);
    CHECK(r.order[0] == round_robin({0, 1, 2}, 30));
  }
  SECTION("two inputs, the third silent") {
    start(m);
    const std::vector<unsigned> route = {1, 0, 1};
    const auto beats = traffic(g, route, 12, 4, gen, seq);
    const Outcome r = run(m, g, route, beats, 1.0, 0.6, 310);
    CHECK(r.order[0] == round_robin({0, 2}, 24));
  }
  SECTION("the output is busy every cycle: B beats take B + latency cycles") {
    start(m);
    const std::vector<unsigned> route = {1, 1, 1};
    std::vector<std::vector<std::uint32_t>> beats = {
        fixed_packets(0, 60, 3), fixed_packets(1, 40, 1), fixed_packets(2, 50, 5)};
    const Outcome r = run(m, g, route, beats, 1.0, 1.0, 320);
    CHECK(r.span() == 150 + g.latency);
  }
  SECTION("random gaps on the inputs") {
    const double p_in = GENERATE(0.7, 0.3);
    start(m);
    const std::vector<unsigned> route = {1, 1, 1};
    const auto beats = traffic(g, route, 15, 5, gen, seq);
    run(m, g, route, beats, p_in, 0.5, 330);
  }
}

TEST_CASE("sm_stream_xbar throughput: n beats on routes that share no output take n + latency",
          "[rtl][xbar]") {
  const int n = 300;
  SECTION("4x4 permutation") {
    const Geo g{4, 4, true, 2};
    Vsm_xbar_4x4 m;
    start(m);
    std::vector<std::vector<std::uint32_t>> beats;
    for (int i = 0; i < 4; ++i) beats.push_back(fixed_packets(i, n, 1 + i));
    const Outcome r = run(m, g, {0x2, 0x4, 0x8, 0x1}, beats, 1.0, 1.0, 400);
    CHECK(r.span() == n + g.latency);
  }
  SECTION("4x4 two multicast inputs to disjoint output pairs") {
    const Geo g{4, 4, true, 2};
    Vsm_xbar_4x4 m;
    start(m);
    std::vector<std::vector<std::uint32_t>> beats = {
        fixed_packets(0, n, 7), fixed_packets(1, n, 2), {}, {}};
    const Outcome r = run(m, g, {0x3, 0xC, 0x0, 0x0}, beats, 1.0, 1.0, 410);
    CHECK(r.span() == n + g.latency);
  }
  SECTION("4x4 broadcast from one input") {
    const Geo g{4, 4, true, 2};
    Vsm_xbar_4x4 m;
    start(m);
    std::vector<std::vector<std::uint32_t>> beats = {{}, {}, fixed_packets(2, n, 4), {}};
    const Outcome r = run(m, g, {0x0, 0x0, 0xF, 0x0}, beats, 1.0, 1.0, 420);
    CHECK(r.span() == n + g.latency);
  }
  SECTION("1x3 broadcast") {
    const Geo g{1, 3, true, 2};
    Vsm_xbar_1x3 m;
    start(m);
    const Outcome r = run(m, g, {0x7}, {fixed_packets(0, n, 3)}, 1.0, 1.0, 430);
    CHECK(r.span() == n + g.latency);
  }
  SECTION("3x2 per beat, unregistered outputs (latency 1)") {
    const Geo g{3, 2, false, 1};
    Vsm_xbar_3x2_beat m;
    start(m);
    std::vector<std::vector<std::uint32_t>> beats = {
        fixed_packets(0, n, 1), {}, fixed_packets(2, n, 1)};
    const Outcome r = run(m, g, {0x2, 0x0, 0x1}, beats, 1.0, 1.0, 440);
    CHECK(r.span() == n + g.latency);
  }
}

TEST_CASE("sm_stream_xbar 3x2 per beat with unregistered outputs", "[rtl][xbar]") {
  const Geo g{3, 2, false, 1};
  Vsm_xbar_3x2_beat m;
  std::mt19937 gen(Catch::rngSeed() + 14u);
  std::vector<std::uint32_t> seq(3, 0);
  SECTION("random traffic") {
    const double p_in = GENERATE(1.0, 0.5);
    const double p_out = GENERATE(1.0, 0.5, 0.2);
    INFO("p_in " << p_in << " p_out " << p_out);
    start(m);
    std::uniform_int_distribution<unsigned> mask(0, 3);
    std::vector<std::vector<unsigned>> tables = {{1, 1, 1}, {3, 3, 3}, {3, 1, 2}, {2, 0, 3}};
    for (int t = 0; t < 4; ++t) tables.push_back({mask(gen), mask(gen), mask(gen)});
    std::uint32_t salt = 500;
    for (const auto& route : tables) {
      INFO("route " << route[0] << " " << route[1] << " " << route[2]);
      REQUIRE(run(m, g, route, traffic(g, route, 8, 4, gen, seq), p_in, p_out, salt += 7).finished);
    }
  }
  SECTION("saturated inputs to one output alternate beats, also inside packets") {
    start(m);
    const std::vector<unsigned> route = {1, 1, 1};
    const auto beats = traffic(g, route, 6, 4, gen, seq);
    const std::size_t total = beats[0].size() + beats[1].size() + beats[2].size();
    const Outcome r = run(m, g, route, beats, 1.0, 0.5, 510);
    // Round robin until the input with the fewest beats runs out.
    const std::size_t n = 3 * std::min({beats[0].size(), beats[1].size(), beats[2].size()});
    REQUIRE(r.order[0].size() == total);
    const std::vector<int> head(r.order[0].begin(),
                                r.order[0].begin() + static_cast<std::ptrdiff_t>(n));
    CHECK(head == round_robin({0, 1, 2}, n));
  }
}

TEST_CASE("sm_stream_xbar reset in mid-stream empties it, the next traffic is exact",
          "[rtl][xbar]") {
  const Geo g{4, 4, true, 2};
  Vsm_xbar_4x4 m;
  start(m);
  std::mt19937 gen(Catch::rngSeed() + 15u);
  std::vector<std::uint32_t> seq(4, 0);
  const std::vector<unsigned> route = {0x3, 0x1, 0xC, 0x6};
  const std::uint64_t stop = GENERATE(5u, 17u, 40u);
  INFO("reset after " << stop << " cycles");
  const Outcome part = run(m, g, route, traffic(g, route, 10, 5, gen, seq), 0.8, 0.5, 600, stop);
  REQUIRE_FALSE(part.finished);
  m.rst_ni = 0;
  settle(m);
  CHECK(m.out_valid_o == 0);
  CHECK(m.inp_ready_o == 0);
  reset(m);
  CHECK(m.idle_o == 1);
  CHECK(m.out_valid_o == 0);
  // The beats lost in the reset are forgotten; new traffic, with the same and another table.
  const std::vector<unsigned> route2 = {0x1, 0x1, 0xE, 0x8};
  const auto beats = traffic(g, route2, 10, 5, gen, seq);
  REQUIRE(run(m, g, route2, beats, 0.8, 0.5, 610).finished);
  REQUIRE(run(m, g, route, traffic(g, route, 10, 5, gen, seq), 0.5, 0.8, 620).finished);
}

TEST_CASE("sm_stream_xbar asserts on a route to nowhere and on a route change while busy",
          "[rtl][xbar]") {
  Vsm_xbar_4x4 m;
  start(m);
  Verilated::fatalOnError(false);
  SECTION("an input with an empty mask sends") {
    put(m.route_i, 0x1110);  // inputs 1 ... 3 to output 0, input 0 nowhere
    put(m.inp_valid_i, 0x1);
    put(m.inp_data_i, make_beat(0, 0, true));
    put(m.out_ready_i, 0xF);
    settle(m);
    rise(m);
  }
  SECTION("the route changes inside a packet") {
    put(m.route_i, 0x1111);
    put(m.out_ready_i, 0xF);
    put(m.inp_valid_i, 0x1);
    put(m.inp_data_i, make_beat(0, 0, false));  // a packet starts on input 0
    for (bool taken = false; !taken;) {
      settle(m);
      taken = m.inp_ready_o & 1u;
      rise(m);
    }
    put(m.inp_valid_i, 0x0);
    settle(m);
    rise(m);  // the beat is in the fabric; output 0 is held by the packet
    settle(m);
    REQUIRE(m.idle_o == 0);
    rise(m);
    put(m.route_i, 0x1112);  // illegal: input 0 moves to output 1 in mid-packet
    settle(m);
    rise(m);
    settle(m);
    rise(m);
  }
  const bool fired = Verilated::gotError();
  Verilated::gotError(false);
  Verilated::fatalOnError(true);
  CHECK(fired);
}

TEST_CASE("sm_stream_xbar accepts legal route changes while idle", "[rtl][xbar]") {
  // Back-to-back tables with no idle cycle beyond the one the drain leaves: no assertion fires.
  const Geo g{4, 4, true, 2};
  Vsm_xbar_4x4 m;
  start(m);
  std::mt19937 gen(Catch::rngSeed() + 16u);
  std::vector<std::uint32_t> seq(4, 0);
  Verilated::fatalOnError(false);
  for (unsigned t = 0; t < 8; ++t) {
    const std::vector<unsigned> route = {1u << (t % 4), 1u << ((t + 1) % 4), 0xFu, 0u};
    run(m, g, route, traffic(g, route, 3, 3, gen, seq), 1.0, 1.0, 700 + t);
  }
  const bool fired = Verilated::gotError();
  Verilated::gotError(false);
  Verilated::fatalOnError(true);
  CHECK_FALSE(fired);
}
