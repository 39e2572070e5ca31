// SPDX-License-Identifier: MIT
// The match stage by composition of the unit functions (gc_remap, sad, ssad, min_find): the
// specification the fused and bounded match stages are compared with.
#pragma once

#include <catch2/catch.hpp>

#include "sm/golden/pipeline.hpp"

namespace sm::test {

/// Pipeline parameters of a match test (the rest at their defaults).
inline sm::PipelineParams match_params(int w, int h, int cameras, int disparities, int window) {
  sm::PipelineParams p;
  p.num_cameras = cameras;
  p.width = w;
  p.height = h;
  p.disparities = disparities;
  p.window = window;
  return p;
}

/// The match stage by composition of the unit functions: the specification.
inline sm::Image<sm::MinFindOut> match_by_units(const sm::PipelineParams& p,
                                                const sm::GcTable& table,
                                                const std::vector<sm::GreyImage>& codes) {
  const sm::GreyImage base = sm::gc_remap(codes[0], table, 0, 0);
  std::vector<std::vector<sm::GreyImage>> others(static_cast<std::size_t>(p.disparities));
  for (int d = 0; d < p.disparities; ++d) {
    for (int c = 1; c < p.num_cameras; ++c) {
      others[static_cast<std::size_t>(d)].push_back(
          sm::gc_remap(codes[static_cast<std::size_t>(c)], table, c, d));
    }
  }
  return sm::compose_match(base, others, p.window);
}

inline void require_equal(const sm::Image<sm::MinFindOut>& expect,
                          const sm::Image<sm::MinFindOut>& got) {
  REQUIRE(expect.same_size(got));
  std::size_t count = 0;
  int fx = -1, fy = -1;
  for (int y = 0; y < got.height(); ++y) {
    for (int x = 0; x < got.width(); ++x) {
      if (expect.at(x, y) != got.at(x, y)) {
        if (count++ == 0) {
          fx = x;
          fy = y;
        }
      }
    }
  }
  if (count > 0) {
    const auto& e = expect.at(fx, fy);
    const auto& a = got.at(fx, fy);
    FAIL(count << " mismatches, first at (" << fx << ", " << fy << "): expected d " << e.disp
               << " C1 " << e.best << " L " << e.left << " R " << e.right << " C2 " << e.second
               << ", got d " << a.disp << " C1 " << a.best << " L " << a.left << " R " << a.right
               << " C2 " << a.second);
  }
}

inline sm::Image<sm::MinFindOut> match_by_units(const sm::PipelineConfig& cfg,
                                                const std::vector<sm::GreyImage>& codes) {
  return match_by_units(cfg.params, cfg.table, codes);
}

}  // namespace sm::test
