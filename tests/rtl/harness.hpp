// SPDX-License-Identifier: MIT
// Testbench harness for Verilated units: seeded pacers for random input gaps and output
// back-pressure, a clock step that samples handshakes before the edge, bit packing for wide
// payloads, a watchdog, and whole-output comparison that reports count, first index, expected and
// actual.
//
// Cycle protocol (every testbench follows it):
//   1. drive inputs for this cycle (valid/data from a Source, ready from a Sink)
//   2. clk = 0, eval: combinational outputs settle; read valid/ready/data as the edge will see them
//   3. a transfer happens on every stream with valid && ready
//   4. clk = 1, eval: the rising edge
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <verilated.h>

#include "sm/golden/beats.hpp"
#include "sm/golden/bit_pack.hpp"

namespace sm::rtl {

/// Seeded source of "go" decisions: go with probability p (p = 1: never stall).
class Pacer {
 public:
  Pacer(std::uint32_t salt, double p_go)
      : gen_(Catch::rngSeed() * 2654435761u + salt), dist_(p_go) {}
  bool go() { return p_one() || dist_(gen_); }

 private:
  bool p_one() const { return dist_.p() >= 1.0; }
  std::mt19937 gen_;
  std::bernoulli_distribution dist_;
};

/// A stream source that keeps valid high and data stable until the beat is taken.
template <typename Beat>
class Source {
 public:
  Source(std::deque<Beat> beats, Pacer pacer) : beats_(std::move(beats)), pacer_(pacer) {}
  /// Call once per cycle before the edge: whether a beat is offered, and which.
  bool valid() {
    if (!offering_ && !beats_.empty()) offering_ = pacer_.go();
    return offering_;
  }
  const Beat& data() const { return beats_.front(); }
  /// Call after the edge with whether the beat was taken (valid && ready before the edge).
  void taken(bool fire) {
    if (fire) {
      beats_.pop_front();
      offering_ = false;
      ++sent_;
    }
  }
  bool done() const { return beats_.empty(); }
  std::size_t sent() const { return sent_; }
  void push(const Beat& b) { beats_.push_back(b); }

 private:
  std::deque<Beat> beats_;
  Pacer pacer_;
  bool offering_ = false;
  std::size_t sent_ = 0;
};

/// A stream sink with random back-pressure that records what it receives.
template <typename Beat>
class Sink {
 public:
  explicit Sink(Pacer pacer) : pacer_(pacer) {}
  /// Call once per cycle before the edge.
  bool ready() {
    ready_ = pacer_.go();
    return ready_;
  }
  bool last_ready() const { return ready_; }
  void take(const Beat& b) { got_.push_back(b); }
  const std::vector<Beat>& got() const { return got_; }
  std::vector<Beat>& got() { return got_; }

 private:
  Pacer pacer_;
  bool ready_ = false;
  std::vector<Beat> got_;
};

/// Rising edge of a model with a clk_i port (step 4 of the protocol; step 2 is settle()).
template <typename Model>
void settle(Model& m) {
  m.clk_i = 0;
  m.eval();
}
template <typename Model>
void rise(Model& m) {
  m.clk_i = 1;
  m.eval();
}

/// Asynchronous active-low reset for a few cycles.
template <typename Model>
void reset(Model& m, int cycles = 3) {
  m.rst_ni = 0;
  for (int i = 0; i < cycles; ++i) {
    settle(m);
    rise(m);
  }
  m.rst_ni = 1;
  settle(m);
}

/// Ends a stuck simulation with a message naming what stalled.
class Watchdog {
 public:
  explicit Watchdog(std::uint64_t limit) : limit_(limit) {}
  void kick() { idle_ = 0; }
  void tick(const std::string& what) {
    if (++idle_ > limit_) {
      throw std::runtime_error("watchdog: no progress for " + std::to_string(limit_) +
                               " cycles: " + what);
    }
  }

 private:
  std::uint64_t limit_;
  std::uint64_t idle_ = 0;
};

// ---- bit packing (the one implementation the Verilated wrappers use too) and the beat layouts
using sm::bits::get_bits;
using sm::bits::put_bits;
using sm::bits::sext;
namespace beats = sm::beats;

/// Compares whole outputs; on mismatch FAILs with the count, the first index (described by
/// where(i), e.g. "(x, y, d)"), expected and actual (printed by show).
template <typename T>
void require_same(const std::vector<T>& expect, const std::vector<T>& got,
                  const std::function<std::string(std::size_t)>& where,
                  const std::function<std::string(const T&)>& show) {
  std::size_t count = 0, first = 0;
  const std::size_t n = std::min(expect.size(), got.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!(expect[i] == got[i])) {
      if (count++ == 0) first = i;
    }
  }
  if (expect.size() != got.size()) {
    FAIL("output has " << got.size() << " beats, expected " << expect.size() << "; " << count
                       << " mismatches in the common part"
                       << (count ? ", first at " + where(first) : std::string()));
  }
  if (count > 0) {
    FAIL(count << " mismatches, first at " << where(first) << ": expected " << show(expect[first])
               << ", got " << show(got[first]));
  }
}

}  // namespace sm::rtl
