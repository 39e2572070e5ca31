// SPDX-License-Identifier: MIT
// stereomachine render: the built-in synthetic scene as camera images plus exact ground truth.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sm/golden/limits.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/output.hpp"
#include "sm/sw/render.hpp"

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

int cmd_render(const std::string& out_dir, int width, int height) {
  sm::render::Rig rig = sm::render::default_rig();
  rig.width = width;
  rig.height = height;
  const sm::render::Rendered r = sm::render::render(sm::render::default_scene(), rig);
  const fs::path dir(out_dir);
  sm::io::OutputTransaction out;
  json cams = json::array();
  for (std::size_t i = 0; i < r.images.size(); ++i) {
    const fs::path f = dir / ("cam" + std::to_string(i) + ".png");
    out.add_png(f.string(), sm::io::to_mat(r.images[i]));
    const sm::lut::Baseline b = i == 0 ? sm::lut::Baseline{} : rig.cameras[i - 1];
    cams.push_back({{"file", f.string()}, {"baseline", {b.bx, b.by}}});
  }
  out.add_png((dir / "gt_disparity16.png").string(), sm::io::to_mat(r.gt16));
  const json scene{{"tool", "stereomachine render"},
                   {"width", rig.width},
                   {"height", rig.height},
                   {"focal_px", rig.focal_px},
                   {"baseline_m", rig.baseline_m},
                   {"cameras", cams},
                   {"ground_truth", (dir / "gt_disparity16.png").string()},
                   {"gt_scale", sm::limits::kSubpix},
                   {"max_disparity_px", r.max_disparity}};
  out.add((dir / "scene.json").string(), scene.dump(2) + "\n");
  out.commit();
  std::printf(
      "wrote %zu camera images, gt_disparity16.png (1/16 px, 0 = unknown) and scene.json "
      "to %s (max disparity %.1f px)\n",
      r.images.size(), dir.c_str(), r.max_disparity);
  std::printf(
      "try: stereomachine run %s/cam0.png %s/cam1.png %s/cam2.png --baseline 1,0 "
      "--baseline -1,0 --disparities 32 --ground-truth %s/gt_disparity16.png "
      "--gt-scale 16\n",
      dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str());
  return 0;
}

struct RenderOptions {
  std::string out = "out/scene";
  int width = 384;
  int height = 288;
};

const sm::cli::Registrar kRender(
    "render", "Render the built-in synthetic scene: camN.png, gt_disparity16.png, scene.json",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<RenderOptions>();
      sub.add_option("-o,--out", o->out, "output directory")
          ->check(sm::cli::non_empty())
          ->capture_default_str();
      sub.add_option("--width", o->width, "image width, px, 1..2048")
          ->check(sm::cli::in_range(1, sm::limits::kMaxWidth))
          ->capture_default_str();
      sub.add_option("--height", o->height, "image height, px, 1..2048")
          ->check(sm::cli::in_range(1, sm::limits::kMaxHeight))
          ->capture_default_str();
      return [o] { return cmd_render(o->out, o->width, o->height); };
    });

}  // namespace
