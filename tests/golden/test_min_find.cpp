// SPDX-License-Identifier: MIT
// Min-finder: ties, neighbours, second-best away from the minimum, and the streaming form.
#include <catch2/catch.hpp>

#include "../common/random.hpp"
#include "sm/golden/pipeline.hpp"

using sm::limits::kSsadNone;

namespace {
sm::MinFindOut find(std::vector<std::uint32_t> v) {
  return sm::min_find(v.data(), static_cast<int>(v.size()));
}
}  // namespace

TEST_CASE("min-finder worked examples", "[min_find][golden]") {
  SECTION("ties pick the smallest disparity") {
    const auto m = find({5, 3, 3, 7});
    CHECK(m.disp == 1);
    CHECK(m.best == 3);
    CHECK(m.left == 5);
    CHECK(m.right == 3);
    CHECK(m.second == 7);  // only d = 3 is two or more away from d = 1
  }
  SECTION("second best skips the two neighbours") {
    const auto m = find({9, 8, 1, 8, 9, 2});
    CHECK(m.disp == 2);
    CHECK(m.left == 8);
    CHECK(m.right == 8);
    CHECK(m.second == 2);
  }
  SECTION("minimum at the first disparity has no left neighbour") {
    const auto m = find({0, 4, 6, 5});
    CHECK(m.disp == 0);
    CHECK(m.left == kSsadNone);
    CHECK(m.right == 4);
    CHECK(m.second == 5);
  }
  SECTION("minimum at the last disparity has no right neighbour") {
    const auto m = find({4, 6, 5, 1});
    CHECK(m.disp == 3);
    CHECK(m.left == 5);
    CHECK(m.right == kSsadNone);
    CHECK(m.second == 4);
  }
  SECTION("one and two disparities") {
    const auto one = find({42});
    CHECK(one.disp == 0);
    CHECK(one.best == 42);
    CHECK(one.left == kSsadNone);
    CHECK(one.right == kSsadNone);
    CHECK(one.second == kSsadNone);
    const auto two = find({4, 4});
    CHECK(two.disp == 0);
    CHECK(two.right == 4);
    CHECK(two.second == kSsadNone);
  }
  SECTION("a count of 0 is rejected") {
    REQUIRE_THROWS_AS(sm::min_find(nullptr, 0), std::invalid_argument);
  }
}

TEST_CASE("the streaming min-finder equals the definition", "[min_find][golden]") {
  const int count = GENERATE(1, 2, 3, 4, 5, 8, 17, 60, 256);
  const int range = GENERATE(3, 1000, 202800);  // few distinct values force many ties
  auto g = sm::test::rng(static_cast<std::uint32_t>(count * 7 + range));
  std::uniform_int_distribution<std::uint32_t> dist(0, static_cast<std::uint32_t>(range));
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::uint32_t> v(static_cast<std::size_t>(count));
    for (auto& x : v) x = dist(g);
    sm::MinFindStream s;
    for (auto x : v) s.push(x);
    const auto a = s.finish();
    const auto b = sm::min_find(v.data(), count);
    INFO("count " << count << " trial " << trial);
    REQUIRE(a.disp == b.disp);
    REQUIRE(a.best == b.best);
    REQUIRE(a.left == b.left);
    REQUIRE(a.right == b.right);
    REQUIRE(a.second == b.second);
  }
}
