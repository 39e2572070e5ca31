// SPDX-License-Identifier: MIT
// Small board configurations for the tests (tiny frames so the suite stays fast).
#pragma once

#include <string>

namespace sm::board::test {

/// One chain, explicit slots and routes; placeholders are plain text edits in the tests.
inline std::string small_board(int width = 40, int height = 24, int disparities = 16, int lanes = 4,
                               int cams = 3) {
  return "name: small\n"
         "board: {clock_mhz: 100, frames: 2}\n"
         "cameras: {count: " +
         std::to_string(cams) + ", width: " + std::to_string(width) +
         ", height: " + std::to_string(height) +
         ", pixel_clock_mhz: 100, h_blank: 4, v_blank: 2}\n"
         "pipeline: {disparities: " +
         std::to_string(disparities) +
         ", window: 5}\n"
         "fifo_depth: 4\n"
         "crossbar:\n"
         "  link_width: 512\n"
         "  latency: 1\n"
         "  routes:\n"
         "    - {from: dig.out, to: front.in}\n"
         "    - {from: front.out, to: gc0.in}\n"
         "    - {from: gc0.out, to: sad0.in}\n"
         "    - {from: sad0.out, to: ssad0.in}\n"
         "    - {from: ssad0.out, to: mf0.in}\n"
         "    - {from: mf0.out, to: link.in}\n"
         "slots:\n"
         "  - {name: dig, module: digitizer}\n"
         "  - {name: front, module: front}\n"
         "  - {name: gc0, module: gc, lanes: " +
         std::to_string(lanes) +
         "}\n"
         "  - {name: sad0, module: sad}\n"
         "  - {name: ssad0, module: ssad}\n"
         "  - {name: mf0, module: min_find}\n"
         "  - {name: link, module: dsp_link}\n";
}

/// small_board() whose host stops reading after `stall_after` beats, watchdog_cycles set.
inline std::string stuck_board(int stall_after, int watchdog_cycles) {
  std::string t = small_board();
  t.replace(t.find("{name: link, module: dsp_link}"), 30,
            "{name: link, module: dsp_link, stall_after: " + std::to_string(stall_after) + "}");
  t.replace(t.find("frames: 2}"), 10,
            "frames: 2, watchdog_cycles: " + std::to_string(watchdog_cycles) + "}");
  return t;
}

/// The matching shorthand with `chains` chains split by `split`.
inline std::string chains_board(int chains, const std::string& split, int width = 40,
                                int height = 24, int disparities = 16, int lanes = 4) {
  return "name: chains\n"
         "board: {clock_mhz: 100, frames: 3}\n"
         "cameras: {count: 3, width: " +
         std::to_string(width) + ", height: " + std::to_string(height) +
         ", pixel_clock_mhz: 100, h_blank: 4, v_blank: 2}\n"
         "pipeline: {disparities: " +
         std::to_string(disparities) +
         ", window: 5}\n"
         "fifo_depth: 4\n"
         "crossbar: {link_width: 512, latency: 1}\n"
         "matching: {chains: " +
         std::to_string(chains) + ", split: " + split + ", lanes: " + std::to_string(lanes) + "}\n";
}

}  // namespace sm::board::test
