// SPDX-License-Identifier: MIT
// Seeded random test inputs: the seed comes from Catch2 (--rng-seed) and is printed on failure.
#pragma once

#include <cstdint>
#include <random>

#include <catch2/catch.hpp>

#include "sm/golden/image.hpp"

namespace sm::test {

/// A generator seeded from Catch2's seed and a per-use salt.
inline std::mt19937 rng(std::uint32_t salt) {
  const std::uint32_t seed = Catch::rngSeed() * 2654435761u + salt;
  UNSCOPED_INFO("rng seed " << Catch::rngSeed() << " salt " << salt);
  return std::mt19937(seed);
}

template <typename T>
Image<T> random_image(int w, int h, int lo, int hi, std::mt19937& g) {
  std::uniform_int_distribution<int> dist(lo, hi);
  Image<T> img(w, h);
  for (T& v : img.pixels()) v = static_cast<T>(dist(g));
  return img;
}

}  // namespace sm::test
