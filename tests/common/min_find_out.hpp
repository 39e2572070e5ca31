// SPDX-License-Identifier: MIT
// A min-finder output written out by hand: disparity index d, SSAD left / best / right of it and
// the second minimum (kSsadNone: none).
#pragma once

#include <cstdint>

#include "sm/golden/pipeline.hpp"

namespace sm::test {

inline MinFindOut min_find_out(std::uint16_t d, std::uint32_t left, std::uint32_t best,
                               std::uint32_t right, std::uint32_t second = limits::kSsadNone) {
  return MinFindOut{d, best, left, right, second};  // MinFindOut's member order
}

}  // namespace sm::test
