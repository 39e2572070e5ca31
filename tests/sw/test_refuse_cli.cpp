// SPDX-License-Identifier: MIT
// Inputs the host tools must refuse (exit 2, "error: <field> = <value> ...", nothing written): bad
// option values of run, lut, calibrate and render; images that are not 8-bit, are transparent,
// truncated or beyond the decoder's limits; outputs that cannot all be written.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_run.hpp"
#include "rig_text.hpp"

namespace fs = std::filesystem;
using sm::test::run_cli;

namespace {

std::string bytes_of(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(is), {});
}

/// Scratch images: a.png, a2.png (32x24 RGB), tiny.png (6x5), and the bad ones.
fs::path images() {
  const fs::path dir = sm::test::fresh_dir("sm_refuse_");
  cv::Mat a(24, 32, CV_8UC3), tiny(5, 6, CV_8UC3);
  cv::randu(a, 0, 255);
  cv::randu(tiny, 0, 255);
  cv::imwrite((dir / "a.png").string(), a);
  cv::imwrite((dir / "a2.png").string(), a);
  cv::imwrite((dir / "tiny.png").string(), tiny);
  cv::Mat a16;
  a.convertTo(a16, CV_16UC3, 200);
  cv::imwrite((dir / "deep.png").string(), a16);
  cv::Mat af;
  a.convertTo(af, CV_32FC3, 1.0 / 255);
  cv::imwrite((dir / "float.tiff").string(), af);
  cv::Mat rgba(24, 32, CV_8UC4, cv::Scalar(10, 20, 30, 255));
  cv::imwrite((dir / "opaque.png").string(), rgba);
  rgba.at<cv::Vec4b>(3, 4)[3] = 10;
  cv::imwrite((dir / "transparent.png").string(), rgba);
  cv::Mat big(48, 64, CV_8UC3);
  cv::randu(big, 0, 255);
  cv::imwrite((dir / "whole.jpg").string(), big);
  cv::imwrite((dir / "whole2.jpg").string(), big);
  const std::string jpg = bytes_of(dir / "whole.jpg");
  std::ofstream((dir / "cut.jpg").string(), std::ios::binary) << jpg.substr(0, jpg.size() / 2);
  // Damaged but complete: 40 bytes in the middle of the scan overwritten, the end marker kept.
  std::string damaged = jpg;
  const std::size_t sos = damaged.rfind("\xFF\xDA");
  damaged.replace(sos + (damaged.size() - sos) / 2, 40, std::string(40, '\x13'));
  std::ofstream((dir / "damaged.jpg").string(), std::ios::binary) << damaged;
  cv::Mat png(96, 128, CV_8UC3);
  cv::randu(png, 0, 255);
  cv::imwrite((dir / "whole.png").string(), png);
  const std::string pb = bytes_of(dir / "whole.png");
  std::ofstream((dir / "cut.png").string(), std::ios::binary) << pb.substr(0, pb.size() / 2);
  std::ofstream((dir / "cut.pgm").string(), std::ios::binary) << "P5\n4 4\n255\n";
  // A PPM header beyond OpenCV's decoder limits (2^30 pixels).
  std::ofstream((dir / "huge.ppm").string(), std::ios::binary) << "P6\n60000 60000\n255\n"
                                                               << std::string(64, 'x');
  return dir;
}

/// The shared refusal check (cli_run.hpp) with out as a path.
void check_refused(const std::vector<sm::test::Refusal>& cases, const fs::path& out) {
  sm::test::check_refused(cases, out.string());
}

}  // namespace

TEST_CASE("run refuses empty, NaN, infinite and out-of-range option values", "[cli][refuse][sw]") {
  const fs::path dir = images();
  const std::string ab = "run " + (dir / "a.png").string() + " " + (dir / "a2.png").string();
  const std::string tiny = "run " + (dir / "tiny.png").string() + " " + (dir / "tiny.png").string();
  check_refused(
      {
          {"infinite gt scale", ab + " -b 1,0 --gt-scale inf", "--gt-scale = inf is not a finite"},
          {"NaN LoG sigma", ab + " -b 1,0 --log-sigma nan", "--log-sigma = nan is not a finite"},
          {"empty window", ab + " -b 1,0 -w ''", "--window = '' is empty"},
          {"text window", ab + " -b 1,0 -w abc", "--window = abc is not an integer"},
          {"zero baseline", ab + " -b 0,0", "--baseline #1 = 0,0 is shorter than 1/16"},
          {"absurd baseline", ab + " -b -1e9,0", "--baseline #1 = -1e9,0: -1000000000 is out of"},
          {"NaN baseline", ab + " -b nan,1", "--baseline #1 = nan,1: nan is not a finite"},
          {"negative uniqueness", ab + " -b 1,0 --uniqueness -1", "--uniqueness = -1 is out of"},
          {"min disparity 2000", ab + " -b 1,0 --min-disparity 2000", "--min-disparity = 2000"},
          {"empty prefix", ab + " -b 1,0 --prefix ''", "--prefix = '' is empty"},
          {"empty ground truth", ab + " -b 1,0 --ground-truth ''", "--ground-truth = '' is empty"},
          {"downscale beyond the image", tiny + " -b 1,0 --downscale 8",
           "downscale = 8 is larger than the 6x5 image"},
      },
      dir / "out");
  check_refused({{"empty output directory", ab + " -b 1,0 --downscale 9", "--downscale = 9"}},
                dir / "out2");
  const sm::test::CliResult r = run_cli(ab + " -b 1,0 -o ''");
  CHECK(r.code == 2);
  CHECK_THAT(r.output, Catch::Contains("error: --out = '' is empty"));
  fs::remove_all(dir);
}

TEST_CASE("lut, calibrate and render refuse bad option values", "[cli][refuse][sw]") {
  const fs::path dir = images();
  const std::string a = (dir / "a.png").string(), rig = (dir / "rig.yaml").string();
  std::ofstream(rig) << sm::test::two_camera_rig("[-0.1, 0, 0]");
  check_refused(
      {
          {"grid shift -1", "lut --rig " + rig + " --grid-shift -1", "--grid-shift = -1 is out"},
          {"NaN segment shift", "lut --rig " + rig + " --segment-shift nan",
           "--segment-shift = nan is not a finite"},
          {"zero tolerance", "lut --rig " + rig + " --tolerance 0", "--tolerance = 0 is out"},
          {"infinite tolerance", "lut --rig " + rig + " --tolerance inf", "--tolerance = inf"},
          {"negative plot column", "lut --rig " + rig + " --plot-column -1", "--plot-column = -1"},
          {"empty rig", "lut --rig ''", "--rig = '' is empty"},
          {"sigma 0", "calibrate homography " + a + " " + a + " --sigma 0",
           "--sigma = 0 is out of range [0.1, 20]"},
          {"NaN sigma", "calibrate homography " + a + " " + a + " --sigma nan",
           "--sigma = nan is not a finite"},
          {"zero square", "calibrate chessboard " + a + " " + a + " --square 0", "--square = 0"},
          {"7 cameras", "calibrate chessboard " + a + " --cameras 7", "--cameras = 7 is out"},
          {"zero width", "render --width 0", "--width = 0 is out of range [1, 2048]"},
          {"NaN height", "render --height nan", "--height = nan is not a finite"},
      },
      dir / "out");
  fs::remove_all(dir);
}

TEST_CASE("images that are not 8-bit, transparent, truncated or too large are refused",
          "[cli][refuse][sw]") {
  const fs::path dir = images();
  const std::string a = (dir / "a.png").string();
  const auto pair = [&](const char* other) {
    return "run " + a + " " + (dir / other).string() + " -b 1,0";
  };
  check_refused(
      {
          {"16-bit", pair("deep.png"),
           "image '" + (dir / "deep.png").string() + "' (camera 1) is 16-bit"},
          {"float", pair("float.tiff"), "is 32-bit float"},
          {"transparent", pair("transparent.png"), "has transparent pixels (alpha down to 10)"},
          {"truncated JPEG",
           "run " + (dir / "whole.jpg").string() + " " + (dir / "cut.jpg").string() + " -b 1,0",
           "is a truncated JPEG"},
          {"damaged JPEG",
           "run " + (dir / "whole.jpg").string() + " " + (dir / "damaged.jpg").string() + " -b 1,0",
           "' (camera 1) is damaged (the decoder says: Corrupt JPEG data"},
          {"header beyond the decoder's limits", pair("huge.ppm"), "OpenCV refused it"},
          {"truncated PNG", pair("cut.png"),
           "cannot read image '" + (dir / "cut.png").string() +
               "' (camera 1) (not an image OpenCV decodes: "
               "libpng error: PNG input buffer is incomplete"},
          {"truncated PGM", pair("cut.pgm"),
           "cannot read image '" + (dir / "cut.pgm").string() +
               "' (camera 1) (not an image OpenCV decodes: "
               "Unexpected end of input stream)"},
          {"truncated JPEG for a homography",
           "calibrate homography " + (dir / "whole.jpg").string() + " " +
               (dir / "cut.jpg").string() +
               " -p 0,0:0,0 -p 9,0:9,0 -p 0,9:0,9 -p 9,9:9,9 "
               "--region 0,0,20,20",
           "is a truncated JPEG"},
      },
      dir / "out");
  // A whole JPEG and an opaque alpha channel are fine; the alpha channel is dropped with a note.
  const sm::test::CliResult j =
      run_cli("run " + (dir / "whole.jpg").string() + " " + (dir / "whole2.jpg").string() +
              " -b 1,0 -d 4 -o " + (dir / "j").string());
  INFO(j.output);
  CHECK(j.code == 0);
  const sm::test::CliResult o = run_cli(pair("opaque.png") + " -d 4 -o " + (dir / "o").string());
  INFO(o.output);
  CHECK(o.code == 0);
  CHECK_THAT(o.output, Catch::Contains("note: image '" + (dir / "opaque.png").string() +
                                       "' (camera 1) has an opaque alpha channel: ignored"));
  fs::remove_all(dir);
}

TEST_CASE("a command that fails writes none of its outputs and no temporaries",
          "[cli][refuse][output][sw]") {
  const fs::path dir = images();
  const fs::path out = dir / "out";
  // The report cannot be written (its name is taken by a directory): the PNGs must not appear.
  fs::create_directories(out / "run_report.json");
  const sm::test::CliResult r = run_cli("run -o " + out.string());
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK_THAT(r.output, Catch::Contains("error: output = '" + (out / "run_report.json").string() +
                                       "' is a directory"));
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(out)) left.push_back(e.path().filename());
  CHECK(left == std::vector<std::string>{"run_report.json"});
  // calibrate homography -o DIR: refused before any work, no DIR.tmp.
  const std::string a = (dir / "a.png").string();
  const sm::test::CliResult h =
      run_cli("calibrate homography " + a + " " + a +
              " -p 0,0:0,0 -p 9,0:9,0 -p 0,9:0,9 -p 9,9:9,9 -o " + out.string());
  INFO(h.output);
  CHECK(h.code == 2);
  CHECK_THAT(h.output, Catch::Contains("is a directory"));
  CHECK_FALSE(fs::exists(out.string() + ".tmp"));
  CHECK_FALSE(fs::exists(dir / ".out.part"));
  // A successful run leaves only its final files.
  const sm::test::CliResult ok = run_cli("run -o " + (dir / "ok").string());
  REQUIRE(ok.code == 0);
  for (const auto& e : fs::directory_iterator(dir / "ok")) {
    const std::string n = e.path().filename();
    INFO(n);
    CHECK(n.find(".tmp") == std::string::npos);
    CHECK(n.find(".part") == std::string::npos);
  }
  fs::remove_all(dir);
}

TEST_CASE("running out of memory is a clear error, exit 2, nothing written", "[cli][refuse][sw]") {
#if defined(__SANITIZE_ADDRESS__)
  WARN("SKIPPED: AddressSanitizer reserves more address space than the limit allows");
  return;  // Catch2 2.13 has no SKIP
#endif
  const fs::path dir = sm::test::fresh_dir("sm_refuse_oom_");
  const fs::path out = dir / "out";
  // 2048 x 2048 x (1 + 64) entries of 4 bytes: 1.1 GB, above a 600 MB address-space limit.
  std::string rig = sm::test::two_camera_rig("[-0.1, 0, 0]");
  for (const char* from : {"width: 48", "height: 32"}) {
    for (auto at = rig.find(from); at != std::string::npos; at = rig.find(from)) {
      rig.replace(at, std::string(from).size(),
                  std::string(from).substr(0, 7) == "width: " ? "width: 2048" : "height: 2048");
    }
  }
  std::ofstream((dir / "rig.yaml").string()) << rig;
  const sm::test::CliResult r = run_cli(
      "lut --rig " + (dir / "rig.yaml").string() + " -d 64 -o " + out.string(), "ulimit -v 600000");
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK_THAT(r.output, Catch::StartsWith("error: out of memory: "));
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}
