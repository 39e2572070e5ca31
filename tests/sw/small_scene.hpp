// SPDX-License-Identifier: MIT
// The small exact highway scene of the scene tests.
#pragma once

#include "sm/sw/highway.hpp"

namespace sm::test {

/// 160 x 120 px on the 6.4 mm sensor, so f = 35 * 160 / 6.4 = 875 px, cx = 79.5, cy = 59.5; one
/// ray per pixel, no noise, no pitch.
inline highway::SceneSpec small_scene() {
  highway::SceneSpec s;
  s.rig.width = 160;
  s.rig.height = 120;
  s.rig.supersample = 1;
  s.rig.noise_sigma = 0;
  s.pitch_jitter_deg = 0;
  return s;
}

}  // namespace sm::test
