// SPDX-License-Identifier: MIT
// Small rig files for the tests: two 48x32 pinhole cameras (f = 60 px, R = I unless given), the
// base at the origin; the caller gives camera 1's t and may replace any line.
#pragma once

#include <string>

namespace sm::test {

/// A rig file text; `t1` is camera 1's t, `extra1` more lines for camera 1 (4-space indented),
/// `distortion1` its distortion and `r1` its rotation.
inline std::string two_camera_rig(const std::string& t1, const std::string& extra1 = "",
                                  const std::string& distortion1 = "[-0.05, 0.01, 0, 0, 0]",
                                  const std::string& r1 = "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]") {
  const std::string common =
      "    width: 48\n    height: 32\n"
      "    K: [[60, 0, 23.5], [0, 60, 15.5], [0, 0, 1]]\n";
  return "name: test rig\ncameras:\n"
         "  - name: base\n" +
         common +
         "    distortion: [0, 0, 0, 0, 0]\n    R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
         "    t: [0, 0, 0]\n"
         "  - name: other\n" +
         common + "    distortion: " + distortion1 + "\n    R: " + r1 + "\n    t: " + t1 + "\n" +
         extra1;
}

}  // namespace sm::test
