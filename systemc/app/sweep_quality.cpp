// SPDX-License-Identifier: MIT
// The quality columns of a sweep.
#include "sweep_quality.hpp"

namespace sm::sweep {

std::vector<std::string> quality_columns() {
  return {"bad1", "bad2", "density", "mae_px", "quality"};
}

void add_quality(nlohmann::json& row, quality::Evaluator& ev, const board::Board& b) {
  quality::Point p;
  p.params = b.params;
  p.min_disparity = b.min_disparity;
  const quality::Result r = ev.evaluate(p);
  for (const char* k : {"bad1", "bad2", "density", "mae_px"}) row[k] = nullptr;
  if (!r.ok) {
    row["quality"] = r.reason;
    return;
  }
  row["bad1"] = r.scores.bad1;
  row["bad2"] = r.scores.bad2;
  row["density"] = r.scores.density;
  row["mae_px"] = r.scores.mae;
  row["quality"] = ev.set().name + " (" + std::to_string(r.frames) + " frame" +
                   (r.frames == 1 ? "" : "s") + ", " + std::to_string(ev.set().width()) + "x" +
                   std::to_string(ev.set().height()) + ")";
}

}  // namespace sm::sweep
