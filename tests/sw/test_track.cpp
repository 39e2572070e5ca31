// SPDX-License-Identifier: MIT
// The tracking mode: the tracker's next frame configuration (region, plane range) from a
// detection, the loss and the periodic full frames, and `detect --track` on the highway scene:
// tracking frames vouch for no free space, every frame's configuration runs on the board, the
// narrowed frames raise its simulated frame rate, and the refused options.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.hpp"
#include "sm/sw/track.hpp"

namespace fs = std::filesystem;
namespace ob = sm::obstacle;

namespace {

/// A 200 x 100 frame whose disparity is 20 px everywhere, one or two detections with their pixels
/// labelled: an off-path one nearer (lateral 5 m) and, when `in_path`, one in the path.
struct Frame {
  ob::Detection det;
  sm::Image<float> disp{200, 100, 20.0f};
  std::vector<std::int32_t> base16 = std::vector<std::int32_t>(100, 0);
};

Frame frame(bool in_path) {
  Frame f;
  f.det.labels = sm::Image<std::int32_t>(200, 100, 0);
  auto add = [&](int x0, int y0, int x1, int y1, double lateral, float d) {
    ob::Obstacle o;
    o.x0 = x0, o.y0 = y0, o.x1 = x1, o.y1 = y1, o.lateral_m = lateral;
    f.det.obstacles.push_back(o);
    const auto label = static_cast<std::int32_t>(f.det.obstacles.size());
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        f.det.labels.at(x, y) = label;
        f.disp.at(x, y) = d;
      }
    }
  };
  add(5, 5, 9, 9, 5.0, 30.0f);  // nearest, but beside the road
  if (in_path) add(100, 50, 109, 57, 0.2, 24.0f);
  for (int y = 0; y < 100; ++y) f.base16[static_cast<std::size_t>(y)] = 16 * (y / 10);
  return f;
}

}  // namespace

TEST_CASE("the tracker narrows to the obstacle in the path and widens when it is lost",
          "[track][sw]") {
  sm::track::Options opt;
  opt.margin_px = 10;
  opt.grow = 0.5;
  opt.plane_margin = 2;
  opt.full_every = 3;
  sm::track::Tracker t(200, 100, 48, opt);
  CHECK(t.next().is_whole(200, 100, 48));
  Frame f = frame(true);
  REQUIRE(t.update(f.det, f.disp, f.base16) == sm::track::Mode::kTracking);
  const sm::FrameConfig& fc = t.next();
  // box 100..109 x 50..57 grown by 10 + 5 (x) and 10 + 4 (y)
  CHECK(fc.x0 == 85);
  CHECK(fc.width == 110 + 15 - 85);
  CHECK(fc.y0 == 36);
  CHECK(fc.height == 57 + 14 - 36 + 1);
  // disparity 24 +- 2 px over rows 36..71, whose plane 0 lies at 3..7 px: planes 15..23
  CHECK(fc.first == 24 - 2 - 7);
  CHECK(fc.first + fc.planes - 1 == 24 + 2 - 3);
  CHECK(t.reason().find("planes 15..23") != std::string::npos);
  // the next frame, processed with that configuration (row base now + 16 first)
  Frame g = frame(true);
  for (auto& b : g.base16) b += 16 * fc.first;
  REQUIRE(t.update(g.det, g.disp, g.base16) == sm::track::Mode::kTracking);
  CHECK(t.next().first == 15);
  // the third frame since the last full one is full again
  REQUIRE(t.update(g.det, g.disp, g.base16) == sm::track::Mode::kFull);
  CHECK(t.next().is_whole(200, 100, 48));
  CHECK(t.reason() == "a whole frame every 3 frames");
  // only the off-path detection: nothing to track
  Frame off = frame(false);
  REQUIRE(t.update(off.det, off.disp, off.base16) == sm::track::Mode::kFull);
  CHECK(t.reason() == "no obstacle in the path");
  REQUIRE(t.update(f.det, f.disp, f.base16) == sm::track::Mode::kTracking);
  REQUIRE(t.update(off.det, off.disp, off.base16) == sm::track::Mode::kFull);
  CHECK(t.reason().find("lost") == 0);
  sm::track::Options bad;
  bad.max_lateral_m = 0;
  REQUIRE_THROWS_WITH(bad.validate(), Catch::Contains("max_lateral_m = 0"));
}

TEST_CASE("detect --track: tracking frames, no free space claimed, the board's frame rate",
          "[track][sw][cli]") {
  const fs::path dir = fs::temp_directory_path() / ("sm_track_" + std::to_string(::getpid()));
  const std::string board = std::string(SM_CONFIGS) + "/highway.yaml";
  const std::string common = "detect --scene highway --frames 4 --board " + board + " -o ";
  const sm::test::CliResult plain = sm::test::run_cli(common + (dir / "plain").string());
  if (plain.code == 2 && plain.output.find("no board models") != std::string::npos) {
    WARN("skipped: this build has no board models (SystemC off)");
    return;
  }
  REQUIRE(plain.code == 0);
  const sm::test::CliResult tr = sm::test::run_cli(common + (dir / "track").string() + " --track");
  INFO(tr.output);
  REQUIRE(tr.code == 0);
  auto load = [&](const char* sub) {
    return nlohmann::json::parse(sm::test::slurp(dir / sub / "detect_obstacles.json"));
  };
  const nlohmann::json a = load("plain"), b = load("track");
  CHECK(a["summary"]["tracking_frames"] == 0);
  CHECK(b["summary"]["tracking_frames"] == 3);
  CHECK(b["summary"]["detection_rate"] == a["summary"]["detection_rate"]);
  for (int f = 1; f < 4; ++f) {
    const nlohmann::json& fj = b["frames"][f];
    CHECK(fj["status"] == "tracking");
    CHECK(fj["tracking"]["mode"] == "tracking");
    CHECK(fj["tracking"]["region"][2].get<int>() < 640);
    for (const auto& r : fj["free_range_m"]) CHECK(r.is_null());
    CHECK(fj["simulated_fps"].get<double>() > 0);
  }
  CHECK(b["frames"][0]["simulated_fps"].is_null());
  CHECK(b["simulated"]["bit_exact"] == true);
  // the narrowed frames run faster on the same board (its cameras allow 249.9 frames/s)
  CHECK(b["summary"]["mean_simulated_fps"].get<double>() >
        3 * a["summary"]["mean_simulated_fps"].get<double>());
  CHECK(a["simulated"]["limit"] == "matching");
  fs::remove_all(dir);
}

TEST_CASE("detect refuses tracking options without --track and a board of another machine",
          "[track][sw][cli]") {
  const fs::path dir = fs::temp_directory_path() / ("sm_track_bad_" + std::to_string(::getpid()));
  const std::string base = "detect --scene highway --frames 2 -o " + dir.string() + " ";
  auto refused = [&](const std::string& args, const std::string& what) {
    const sm::test::CliResult r = sm::test::run_cli(base + args);
    INFO(args << "\n" << r.output);
    if (r.output.find("no board models") != std::string::npos) return;  // SystemC off
    CHECK(r.code == 2);
    CHECK(r.output.find(what) != std::string::npos);
    CHECK(!fs::exists(dir / "detect_obstacles.json"));
  };
  refused("--track-margin 8", "--track-margin");
  refused("--track --track-lateral 0", "--track-lateral");
  refused("--board " + std::string(SM_CONFIGS) + "/default.yaml",
          "cameras.width = 384 but detect runs 640");
  refused("--board /nonexistent.yaml", "/nonexistent.yaml");
  fs::remove_all(dir);
}
