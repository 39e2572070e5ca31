// SPDX-License-Identifier: MIT
// The channel library: registered FIFO semantics (sm_stream_fifo), latency, high-water mark,
// and the assertion that no beat is ever dropped.
#include <catch2/catch.hpp>

#include <vector>

#include "sm/chan/chan.hpp"

using sm::chan::Buffer;
using sm::chan::ChannelError;

TEST_CASE("Buffer: registered push and pop, capacity, high-water mark", "[sc][chan]") {
  Buffer<int> b("b", 2);
  CHECK_FALSE(b.Valid());
  CHECK(b.PushNB(1));
  CHECK_FALSE(b.Valid());  // seen only after the edge
  b.commit(0);
  CHECK(b.Valid());
  CHECK(b.PushNB(2));
  int v = 0;
  CHECK(b.PopNB(v));
  CHECK(v == 1);
  b.commit(1);
  CHECK(b.level() == 1);
  CHECK(b.PushNB(3));
  b.commit(2);
  CHECK(b.Full());
  CHECK_FALSE(b.PushNB(4));  // full: back-pressure, not a drop
  CHECK(b.Pop() == 2);
  CHECK_FALSE(b.PushNB(4));  // a pop frees room only at the edge
  b.commit(3);
  CHECK(b.high_water() == 2);
  CHECK(b.full_cycles() == 1);
  CHECK(b.Pop() == 3);
}

TEST_CASE("Buffer: link latency", "[sc][chan]") {
  Buffer<int> b("l", 4, 3);
  b.PushNB(7);
  b.commit(0);
  CHECK_FALSE(b.Valid());
  b.commit(1);
  CHECK_FALSE(b.Valid());
  b.commit(2);
  CHECK(b.Valid());
}

TEST_CASE("Buffer: every link latency, back-to-back beats, each visible on its own cycle",
          "[sc][chan]") {
  // latencies up to 64 keep the pushes in a bit mask, longer ones in a delay line
  for (const unsigned lat : {1u, 2u, 5u, 63u, 64u, 65u, 66u, 200u}) {
    CAPTURE(lat);
    Buffer<int> b("l", 4, lat);
    std::vector<std::uint64_t> seen;  // cycle at which each beat was popped
    for (std::uint64_t t = 0; t < lat + 20; ++t) {
      if (t < 3) REQUIRE(b.PushNB(int(t)));  // beats 0, 1, 2 pushed in cycles 0, 1, 2
      if (b.Valid()) {
        CHECK(b.Pop() == int(seen.size()));
        seen.push_back(t);
      }
      b.commit(t);
    }
    REQUIRE(seen.size() == 3);
    for (std::uint64_t k = 0; k < 3; ++k)
      CHECK(seen[k] == k + lat);  // pushed at k, popped at k + lat
    CHECK(b.pushes() == 3);
    CHECK(b.pops() == 3);
  }
}

TEST_CASE("Buffer: no beat is ever dropped (asserted)", "[sc][chan]") {
  Buffer<int> b("fifo_x", 1);
  b.PushNB(1);
  REQUIRE_THROWS_AS(b.PushNB(2), ChannelError);  // two pushes in a cycle
  b.commit(0);
  REQUIRE_THROWS_WITH(b.Push(3, "camera"), Catch::Contains("overflow: FIFO 'fifo_x' is full") &&
                                               Catch::Contains("'camera' cannot wait"));
  b.Pop();
  REQUIRE_THROWS_AS(b.Pop(), ChannelError);  // two pops in a cycle
}
