// SPDX-License-Identifier: MIT
// Rig files and tables that must be refused: unknown, mistyped and repeated keys, null values,
// cameras that coincide, lenses that fold over, points behind a camera, entries beyond the table
// margin; the compact report names what it cannot represent; the rectified x axis is stable.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <catch2/catch.hpp>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "rig_text.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/lut_io.hpp"
#include "sm/sw/rig.hpp"

namespace fs = std::filesystem;
using sm::test::two_camera_rig;

namespace {

const char* kT1 = "[-0.1, 0, 0]";  // camera 1 0.1 units to the right of the base

sm::rig::Rig load_text(const std::string& text) {
  const fs::path p =
      fs::temp_directory_path() / ("sm_refuse_rig_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << text;
  return sm::rig::load(p.string());
}

/// Replaces the first occurrence of from in s by to.
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("rig files refuse unknown, mistyped, repeated and null keys", "[rig][refuse][sw]") {
  CHECK_NOTHROW(load_text(two_camera_rig(kT1)));
  CHECK_THROWS_WITH(load_text(two_camera_rig(kT1, "    focal: 600\n")),
                    Catch::Contains("camera 'other' focal is not a known key"));
  CHECK_THROWS_WITH(load_text("rectified: {focal: 50, cx: 20}\n" + two_camera_rig(kT1)),
                    Catch::Contains("rectified.focal is not a known key"));
  CHECK_THROWS_WITH(load_text(two_camera_rig(kT1, "    width: 64\n")),
                    Catch::Contains("camera 'other' width is given twice"));
  CHECK_THROWS_WITH(load_text("name: again\n" + two_camera_rig(kT1)),
                    Catch::Contains("name is given twice"));
  CHECK_THROWS_WITH(load_text(replaced(two_camera_rig(kT1), "name: test rig", "name: ~")),
                    Catch::Contains("name = '' is not a non-empty text"));
  CHECK_THROWS_WITH(load_text(replaced(two_camera_rig(kT1), "width: 48", "width: ~")),
                    Catch::Contains("width is missing"));
  CHECK_THROWS_WITH(load_text(replaced(two_camera_rig(kT1), "[-0.1, 0, 0]", "[.nan, 0, 0]")),
                    Catch::Contains("t = '.nan' is not a finite number"));
}

TEST_CASE("the rectified view is optional, not spelled as a value, and range-checked",
          "[rig][refuse][sw]") {
  const sm::rig::Rig plain = load_text(two_camera_rig(kT1));
  CHECK_FALSE(plain.rectified.cx.has_value());
  // cx: -1 was "not given" (the default centre) before; now it is a value, and out of range.
  CHECK_THROWS_WITH(load_text("rectified: {cx: -1}\n" + two_camera_rig(kT1)),
                    Catch::Contains("rectified.cx = -1 is out of range [0, 47]"));
  CHECK_THROWS_WITH(load_text("rectified: {focal_px: 0}\n" + two_camera_rig(kT1)),
                    Catch::Contains("rectified.focal_px = 0 is out of range"));
  const sm::rig::Rig given = load_text("rectified: {cx: 0}\n" + two_camera_rig(kT1));
  CHECK(sm::rig::rectify(given).K(0, 2) == 0.0);
  const fs::path p =
      fs::temp_directory_path() / ("sm_refuse_rig_round_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << sm::rig::to_yaml(given);
  CHECK(sm::rig::load(p.string()).rectified.cx == 0.0);
}

TEST_CASE("cameras that coincide are refused with the documented threshold", "[rig][refuse][sw]") {
  // The same images for both cameras calibrate to |t| ~ 1.5e-12.
  CHECK_THROWS_WITH(load_text(two_camera_rig("[1.5e-12, 0, 0]")),
                    Catch::Contains("the cameras coincide") &&
                        Catch::Contains("camera 1 'other' baseline |C - C_base| = 1.5e-12"));
  CHECK_THROWS_WITH(load_text(two_camera_rig("[9e-7, 0, 0]")), Catch::Contains("coincide"));
  CHECK_NOTHROW(load_text(two_camera_rig("[1.1e-6, 0, 0]")));  // 1.1 micrometre in metres
}

TEST_CASE("a lens whose distortion folds over inside the used area is refused",
          "[rig][refuse][sw]") {
  const sm::rig::Rig folded = load_text(two_camera_rig(kT1, "", "[-2, 0, 0, 0, 0]"));
  // 1 + 3 k1 r^2 = 0 at r = 0.408; the 48x32 view at f = 60 reaches r = 0.48 in its corners.
  CHECK_THROWS_WITH(sm::rig::RigMapping(folded, 8),
                    Catch::Contains("camera 'other' distortion (k1 = -2") &&
                        Catch::Contains("folds over") &&
                        Catch::Contains("stops growing at r = 0.40"));
  const sm::rig::Rig mild = load_text(two_camera_rig(kT1, "", "[-0.3, 0, 0, 0, 0]"));
  CHECK_NOTHROW(sm::rig::RigMapping(mild, 8));
}

TEST_CASE("the rectified x axis does not flip with a small roll; a diagonal baseline warns",
          "[rig][sw]") {
  // A vertical pair (camera 1 below the base): the baseline is along the base's y axis, and a
  // 0.4 degree roll either way used to flip x (its sign followed x . base x = +-sin 0.4 deg).
  for (double roll : {-0.4, 0.4}) {
    sm::rig::Rig rig = load_text(two_camera_rig("[0, -0.1, 0]"));
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(roll * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (auto& cam : rig.cameras) {
      const Eigen::Vector3d c = cam.centre();
      cam.R = r;
      cam.t = -r * c;
    }
    const sm::rig::Rectification rect = sm::rig::rectify(rig);
    INFO("roll " << roll);
    CHECK(rect.R.row(0).dot(rig.cameras[0].R.row(1)) > 0.99);  // along the base's +y
    CHECK_FALSE(rect.ambiguous_x);
  }
  const sm::rig::Rig diagonal = load_text(two_camera_rig("[-0.1, -0.1, 0]"));
  const sm::rig::Rectification rd = sm::rig::rectify(diagonal);
  CHECK(rd.ambiguous_x);
  CHECK_THAT(sm::rig::x_axis_warning(diagonal, rd),
             Catch::Contains("camera 1 'other' baseline runs at 45.0 degrees"));
  CHECK_FALSE(sm::rig::rectify(load_text(two_camera_rig("[-0.1, -0.05, 0]"))).ambiguous_x);
}

TEST_CASE("lut refuses points behind a camera and entries beyond the margin unless allowed",
          "[cli][lut][refuse][sw]") {
  const fs::path dir = sm::test::fresh_dir("sm_refuse_lut_");
  const std::string rig = (dir / "rig.yaml").string(), out = (dir / "out").string();
  // Camera 1 0.1 to the right, turned 150 degrees about y: the points in front of the base lie
  // behind it.
  std::ofstream(rig) << two_camera_rig("[0.08660254037844387, 0, 0.05]", "", "[0, 0, 0, 0, 0]",
                                       "[[-0.8660254037844387, 0, 0.5], [0, 1, 0], "
                                       "[-0.5, 0, -0.8660254037844387]]");
  sm::test::CliResult r = sm::test::run_cli("lut --rig " + rig + " -d 4 -o " + out);
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK_THAT(r.output, Catch::Contains("error: table entries behind a camera = ") &&
                           Catch::Contains("of 7680 (first: camera 1 'other' plane 0"));
  CHECK_FALSE(fs::exists(out));
  // Disparities 300..303 move camera 1's points 300 px left: beyond the 256 px margin.
  std::ofstream(rig) << two_camera_rig(kT1);
  r = sm::test::run_cli("lut --rig " + rig + " -d 4 --min-disparity 300 -o " + out);
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK_THAT(r.output, Catch::Contains("error: table entries beyond the 256 px margin = ") &&
                           Catch::Contains("--allow-outside"));
  CHECK_FALSE(fs::exists(out));
  // Allowed: written, the counts printed without --report, and the compact report says which
  // entries it cannot represent instead of a worst error of 0.
  r = sm::test::run_cli("lut --rig " + rig +
                        " -d 4 --min-disparity 300 --allow-outside --report "
                        "-o " +
                        out);
  INFO(r.output);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.output, Catch::Contains("beyond the 256 px margin") &&
                           Catch::Contains("not representable (not measured): "));
  std::ifstream js(dir / "out" / "lut_report.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  const auto& cam1 = j["compact"]["cameras"][1];
  CHECK(cam1["not_representable"]["beyond_margin"].get<int>() > 0);
  CHECK(j["table_entries"]["saturated"].get<int>() > 0);
  // Without --report the entry counts are printed too.
  r = sm::test::run_cli("lut --rig " + rig + " -d 4 -o " + (dir / "plain").string());
  CHECK(r.code == 0);
  CHECK_THAT(r.output, Catch::Contains("table entries outside the image"));
  fs::remove_all(dir);
}

TEST_CASE("table files with another header version or reserved word are refused",
          "[lut_io][refuse][sw]") {
  const sm::GcTable t(4, 3, 2, 2);
  std::string b = sm::lut_io::table_bytes(t);
  b[8] = 0;  // an older version
  CHECK_THROWS_WITH(sm::lut_io::parse_table(b, "old.smgc"),
                    Catch::Contains("old.smgc: version = 0 is not supported"));
  b = sm::lut_io::table_bytes(t);
  b[28] = 1;
  CHECK_THROWS_WITH(sm::lut_io::parse_table(b, "r.smgc"),
                    Catch::Contains("r.smgc: reserved header word = 1 must be 0"));
}

TEST_CASE("homography files refuse unknown and repeated keys and non-finite numbers",
          "[cli][lut][refuse][sw]") {
  const fs::path dir = sm::test::fresh_dir("sm_refuse_hom_");
  const std::string good =
      "scheme: planes\nwidth: 48\nheight: 32\nz1: 10\nz2: inf\ncameras:\n"
      "  - H1: [[1, 0, -3], [0, 1, 0], [0, 0, 1]]\n"
      "    H2: [[1, 0, -0.3], [0, 1, 0], [0, 0, 1]]\n";
  const std::string file = (dir / "hom.yaml").string(), out = (dir / "out").string();
  struct Case {
    std::string text;
    std::string message;
  };
  const Case cases[] = {
      {replaced(good, "z1: 10", "z_1: 10"), "z_1 is not a known key"},
      {good + "width: 64\n", "width is given twice"},
      {replaced(good, "    H2:", "    H3:"), "camera #1 H3 is not a known key"},
      {replaced(good, "-0.3", ".nan"), "camera #1 H2 has nan: not finite"},
      {replaced(good, "z1: 10", "z1: -1"), "z1 = '-1' is not a distance > 0"},
  };
  for (const Case& c : cases) {
    std::ofstream(file) << c.text;
    const sm::test::CliResult r =
        sm::test::run_cli("lut --homographies " + file + " -d 4 -o " + out);
    INFO(c.text << r.output);
    CHECK(r.code == 2);
    CHECK_THAT(r.output, Catch::StartsWith("error: ") && Catch::Contains(c.message));
    CHECK_FALSE(fs::exists(out));
  }
  std::ofstream(file) << good;
  CHECK(sm::test::run_cli("lut --homographies " + file + " -d 4 -o " + out).code == 0);
  fs::remove_all(dir);
}
