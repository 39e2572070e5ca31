// SPDX-License-Identifier: MIT
// The stereomachine command line: a run on the built-in scene writes its three files; bad input
// gives exit code 2, an error naming the field and value, and writes nothing.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_run.hpp"

namespace fs = std::filesystem;

namespace {

using Result = sm::test::CliResult;

Result run(const std::string& args) { return sm::test::run_cli(args); }

/// A fresh scratch directory with two 32x24 images and one 30x24 image.
fs::path scratch() {
  const fs::path dir = sm::test::fresh_dir("sm_cli_");
  cv::Mat a(24, 32, CV_8UC3), b(24, 30, CV_8UC3);
  cv::randu(a, 0, 255);
  cv::randu(b, 0, 255);
  cv::imwrite((dir / "a.png").string(), a);
  cv::imwrite((dir / "a2.png").string(), a);
  cv::imwrite((dir / "b.png").string(), b);
  cv::Mat b_grey;
  cv::extractChannel(b, b_grey, 0);
  cv::imwrite((dir / "b_grey.png").string(), b_grey);
  return dir;
}

}  // namespace

TEST_CASE("run on the built-in scene writes disparity PNGs and a report", "[cli][sw]") {
  const fs::path dir = scratch();
  const Result r = run("run -o " + (dir / "out").string());
  INFO(r.output);
  REQUIRE(r.code == 0);
  for (const char* f : {"run_disparity16.png", "run_disparity_color.png", "run_report.json"}) {
    CHECK(fs::exists(dir / "out" / f));
  }
  const cv::Mat d =
      cv::imread((dir / "out" / "run_disparity16.png").string(), cv::IMREAD_UNCHANGED);
  CHECK(d.type() == CV_16UC1);
  CHECK(d.cols == 384);
  std::ifstream rep(dir / "out" / "run_report.json");
  std::stringstream ss;
  ss << rep.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("\"bad1\"") && Catch::Contains("\"timings_ms\""));
  fs::remove_all(dir);
}

TEST_CASE("bad input exits with 2, names the field and writes nothing", "[cli][sw]") {
  const fs::path dir = scratch();
  const std::string a = (dir / "a.png").string(), a2 = (dir / "a2.png").string(),
                    b = (dir / "b.png").string(), b_grey = (dir / "b_grey.png").string(),
                    out = (dir / "out").string();
  const std::vector<sm::test::Refusal> cases{
      {"unreadable image", "run " + a + " " + (dir / "missing.png").string() + " -b 1,0",
       "cannot read image"},
      {"images of different sizes", "run " + a + " " + b + " -b 1,0", "camera 1 is 30x24"},
      {"a window of 14", "run " + a + " " + a2 + " -b 1,0 -w 14", "window = 14"},
      {"7 cameras",
       "run " + a + " " + a2 + " " + a2 + " " + a2 + " " + a2 + " " + a2 + " " + a2 +
           " -b 1,0 -b 2,0 -b 3,0 -b 4,0 -b 5,0 -b 6,0",
       "cameras = 7"},
      {"a disparity count of 0", "run " + a + " " + a2 + " -b 1,0 -d 0", "disparities = 0"},
      {"a missing baseline", "run " + a + " " + a2 + " " + a2 + " -b 1,0",
       "--baseline: expected 2"},
      {"a malformed baseline", "run " + a + " " + a2 + " -b 1x0", "--baseline #1 = '1x0'"},
      {"an unknown option", "run " + a + " " + a2 + " -b 1,0 --windw 3", "windw"},
      {"mismatched ground truth", "run " + a + " " + a2 + " -b 1,0 --ground-truth " + b_grey,
       "ground truth is 30x24"},
      {"colour ground truth", "run " + a + " " + a2 + " -b 1,0 --ground-truth " + b,
       "is 8-bit with 3 channels: ground truth is one 8- or 16-bit channel"},
  };
  sm::test::check_refused(cases, out);
  fs::remove_all(dir);
}
