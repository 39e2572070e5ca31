// SPDX-License-Identifier: MIT
// Random table sources and code images for the golden fast-path tests: shifts (some far beyond the
// image), compact tables whose expansion stays around the image, and 4-bit code images.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "random.hpp"
#include "sm/golden/compact.hpp"
#include "sm/golden/table_source.hpp"

namespace sm::test {

/// Random shifts, some far beyond the image (every sample on an edge) and some inside.
inline sm::ShiftSource random_shifts(int w, int h, int cameras, int nd, std::mt19937& g) {
  std::uniform_int_distribution<int> near(-16 * (w + 3), 16 * (w + 3));
  std::uniform_int_distribution<int> far(-(1 << 20), 1 << 20);
  std::uniform_int_distribution<int> pick(0, 9);
  std::vector<std::int32_t> dx, dy;
  for (int i = 0; i < (cameras - 1) * nd; ++i) {
    dx.push_back(pick(g) == 0 ? far(g) : near(g));
    dy.push_back(pick(g) == 0 ? far(g) : near(g) * h / std::max(w, 1) / 2);
  }
  return sm::ShiftSource(w, h, cameras, nd, dx, dy);
}

/// A random compact table whose expansion stays around the image (steps of a few px).
inline sm::compact::CompactTable random_compact(int w, int h, int cameras, int nd,
                                                std::mt19937& g) {
  std::uniform_int_distribution<int> grid(sm::compact::kMinGridShift, 4);
  std::uniform_int_distribution<int> seg(0, 3);
  sm::compact::CompactTable t(w, h, cameras, nd, grid(g), seg(g));
  std::uniform_int_distribution<std::int32_t> pos(-(4 << 16), (w + 4) << 16);
  std::uniform_int_distribution<std::int32_t> posy(-(4 << 16), (h + 4) << 16);
  std::uniform_int_distribution<std::int32_t> step(-(3 << 16), 3 << 16);
  for (int c = 0; c < cameras; ++c) {
    for (int s = 0; s < t.segments_of(c); ++s) {
      for (int j = 0; j < t.grid_h(); ++j) {
        for (int i = 0; i < t.grid_w(); ++i) {
          sm::compact::Node& n = t.node(c, s, i, j);
          n = sm::compact::Node{pos(g), posy(g), c == 0 ? 0 : step(g), c == 0 ? 0 : step(g) / 4};
        }
      }
    }
  }
  return t;
}

inline std::vector<sm::GreyImage> random_codes(int w, int h, int cameras, std::mt19937& g) {
  std::vector<sm::GreyImage> codes;
  for (int c = 0; c < cameras; ++c) {
    codes.push_back(sm::test::random_image<std::uint8_t>(w, h, 0, 15, g));
  }
  return codes;
}

}  // namespace sm::test
