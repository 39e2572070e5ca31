// SPDX-License-Identifier: MIT
// The obstacle detection as JSON (layout in docs/formats.md).
#include "sm/sw/obstacle.hpp"

namespace sm::obstacle {

nlohmann::json to_json(const Detection& det) {
  using nlohmann::json;
  json obs = json::array();
  for (const Obstacle& o : det.obstacles) {
    obs.push_back({{"bbox", {o.x0, o.y0, o.x1, o.y1}},
                   {"pixels", o.pixels},
                   {"disparity_px", o.disparity_px},
                   {"range_m", o.range_m},
                   {"height_m", o.height_m},
                   {"lateral_m", o.lateral_m},
                   {"width_m", o.width_m},
                   {"confidence", o.confidence}});
  }
  json free = json::array();
  for (const auto& r : det.free_range_m) free.push_back(r ? json(*r) : json(nullptr));
  json out{{"method", det.method},
           {"status", det.status()},
           {"blind_reason", det.blind() ? json(det.blind_reason) : json(nullptr)},
           {"road_seen", det.road_seen},
           {"road_rows", {det.road.first_row, det.road.last_row}},
           {"obstacles", obs},
           {"free_range_m", free}};
  if (det.method == "plane") {
    out["ground_plane"] = {{"a", det.plane.a},
                           {"b", det.plane.b},
                           {"c", det.plane.c},
                           {"camera_height_m", det.plane.camera_height_m},
                           {"samples", det.plane.samples},
                           {"support", det.plane.support},
                           {"found", det.plane.found}};
  }
  return out;
}

}  // namespace sm::obstacle
