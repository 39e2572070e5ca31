// SPDX-License-Identifier: MIT
// Table files and rig tables: binary and hex round trips with the layout checked byte by byte,
// files pointing outside the margin rejected, an ideal rig equal to the rectified table, the
// compact form of a rig, and the `lut` / `calibrate` command lines (bad input: exit 2, a message
// naming the field, no output files).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "../common/random.hpp"
#include "cli_run.hpp"
#include "sm/golden/compact.hpp"
#include "sm/sw/compact_report.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/lut_io.hpp"
#include "sm/sw/output.hpp"
#include "sm/sw/rig.hpp"

namespace fs = std::filesystem;

namespace {

sm::GcTable random_table(int w, int h, int cams, int disp, std::uint32_t salt) {
  auto g = sm::test::rng(salt);
  std::uniform_int_distribution<int> xs(-16 * 256, 16 * (w - 1 + 256)),
      ys(-16 * 256, 16 * (h - 1 + 256));
  sm::GcTable t(w, h, cams, disp);
  for (int c = 0; c < cams; ++c) {
    for (int k = 0; k < t.planes_of(c); ++k) {
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          t.at(c, k, x, y) =
              sm::GcEntry{static_cast<std::int16_t>(xs(g)), static_cast<std::int16_t>(ys(g))};
        }
      }
    }
  }
  return t;
}

using Result = sm::test::CliResult;

Result run(const std::string& args) { return sm::test::run_cli(args); }

fs::path scratch(const char* name) { return sm::test::fresh_dir(name); }

void write(const fs::path& p, const std::string& text) {
  std::ofstream os(p, std::ios::binary);
  os << text;
}

/// An ideal rig: identical pinhole cameras, no distortion, parallel axes, centres at baselines.
sm::rig::Rig ideal_rig(int w, int h, const std::vector<Eigen::Vector2d>& baselines) {
  sm::rig::Rig r;
  r.name = "ideal";
  for (std::size_t c = 0; c <= baselines.size(); ++c) {
    sm::rig::Camera cam;
    cam.name = "c" + std::to_string(c);
    cam.width = w;
    cam.height = h;
    cam.K << 300, 0, (w - 1) / 2.0, 0, 300, (h - 1) / 2.0, 0, 0, 1;
    const Eigen::Vector2d b = c == 0 ? Eigen::Vector2d(0, 0) : baselines[c - 1];
    cam.t = -Eigen::Vector3d(0.25 * b.x(), 0.25 * b.y(), 0);  // R = I: t = -C
    r.cameras.push_back(cam);
  }
  return r;
}

std::string rig_text(const std::string& cameras_yaml) {
  return "name: test rig\ncameras:\n" + cameras_yaml;
}

std::string camera_yaml(const std::string& name, double cx_offset, bool with_k = true) {
  std::ostringstream os;
  os << "  - name: " << name << "\n    width: 48\n    height: 32\n";
  if (with_k) os << "    K: [[60, 0, 23.5], [0, 60, 15.5], [0, 0, 1]]\n";
  os << "    distortion: [-0.05, 0.01, 0, 0, 0]\n    R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
     << "    t: [" << -cx_offset << ", 0, 0]\n";
  return os.str();
}

}  // namespace

TEST_CASE("the binary table round-trips and its layout is as documented", "[lut_io][sw]") {
  const sm::GcTable t = random_table(7, 5, 3, 4, 21);
  const std::string b = sm::lut_io::table_bytes(t);
  REQUIRE(b.size() == 32 + (1 + 2 * 4) * 7 * 5 * 4);
  CHECK(b.substr(0, 8) == std::string("SMGCTBL\0", 8));
  CHECK(static_cast<unsigned char>(b[8]) == 1);   // version, little endian
  CHECK(static_cast<unsigned char>(b[12]) == 7);  // width
  CHECK(static_cast<unsigned char>(b[16]) == 5);  // height
  CHECK(static_cast<unsigned char>(b[20]) == 3);  // cameras
  CHECK(static_cast<unsigned char>(b[24]) == 4);  // disparities
  // Camera 2, plane 3, pixel (6, 4): plane index 1 + 4 + 3 = 8.
  const std::size_t at = 32 + 4 * ((8 * 5 + 4) * 7 + 6);
  const sm::GcEntry e = t.at(2, 3, 6, 4);
  CHECK(static_cast<std::int16_t>(static_cast<unsigned char>(b[at]) |
                                  (static_cast<unsigned char>(b[at + 1]) << 8)) == e.x16);
  CHECK(static_cast<std::int16_t>(static_cast<unsigned char>(b[at + 2]) |
                                  (static_cast<unsigned char>(b[at + 3]) << 8)) == e.y16);
  CHECK(sm::lut_io::parse_table(b, "mem") == t);
  REQUIRE_THROWS_WITH(sm::lut_io::parse_table(b.substr(0, b.size() - 1), "f.smgc"),
                      Catch::Contains("f.smgc: file is") && Catch::Contains("bytes, expected"));
  std::string bad = b;
  bad[0] = 'X';
  REQUIRE_THROWS_WITH(sm::lut_io::parse_table(bad, "f.smgc"), Catch::Contains("magic"));
  bad = b;
  bad[8] = 2;
  REQUIRE_THROWS_WITH(sm::lut_io::parse_table(bad, "f.smgc"), Catch::Contains("version = 2"));
}

TEST_CASE("a table file pointing outside the margin is rejected naming the entry", "[lut_io][sw]") {
  sm::GcTable t(8, 6, 2, 3);
  t.at(1, 2, 5, 4).x16 = static_cast<std::int16_t>(16 * (7 + 256) + 1);  // 1/16 px beyond the band
  REQUIRE_THROWS_WITH(sm::lut_io::parse_table(sm::lut_io::table_bytes(t), "bad.smgc"),
                      Catch::Contains("bad.smgc") &&
                          Catch::Contains("camera 1 disparity 2 pixel (5, 4)") &&
                          Catch::Contains("4209"));
  t.at(1, 2, 5, 4).x16 = static_cast<std::int16_t>(16 * (7 + 256));  // on the band: legal
  CHECK_NOTHROW(sm::lut_io::parse_table(sm::lut_io::table_bytes(t), "ok.smgc"));
}

TEST_CASE("hex files hold {y16, x16} words in plane, row, column order", "[lut_io][sw]") {
  sm::GcTable t(3, 2, 2, 2);
  t.at(1, 1, 2, 0) = sm::GcEntry{-1, 2};
  t.at(0, 0, 1, 1) = sm::GcEntry{-4096, -4096};
  const std::string base = sm::lut_io::table_hex(t, 0), disp = sm::lut_io::table_hex(t, 1);
  std::vector<std::string> lines;
  std::istringstream is(disp);
  for (std::string l; std::getline(is, l);) lines.push_back(l);
  REQUIRE(lines.size() == 2u * 2u * 3u);
  CHECK(lines[(1 * 2 + 0) * 3 + 2] == "0002ffff");  // address (plane H + y) W + x
  CHECK(lines[(0 * 2 + 1) * 3 + 0] == "00100000");  // plane 0 (0, 1): x16 = 0, y16 = 16
  CHECK(base.substr(4 * 9, 9) == "f000f000\n");     // base (1, 1)
  CHECK(sm::lut_io::table_hex_name("out/lut", 0) == "out/lut_cam0_base.hex");
  CHECK(sm::lut_io::table_hex_name("out/lut", 3) == "out/lut_cam3_disp.hex");
  const sm::GcTable r = random_table(9, 4, 3, 5, 22);
  sm::GcTable back(9, 4, 3, 5);
  for (int c = 0; c < 3; ++c)
    sm::lut_io::parse_table_hex(sm::lut_io::table_hex(r, c), c, back, "hex");
  CHECK(back == r);
}

TEST_CASE("the compact binary file round-trips", "[lut_io][sw]") {
  const sm::lut::RectifiedMapping m(50, 30, {{1, 0}, {-0.5, 2}}, 9, 2);
  const sm::compact::CompactTable t = sm::compact_report::fit(m, 3, 2);
  const std::string b = sm::lut_io::compact_bytes(t);
  CHECK(b.size() == 40 + t.bytes());
  CHECK(sm::lut_io::parse_compact(b, "c") == t);
  std::string lines = sm::lut_io::compact_hex(t, 1);
  CHECK(static_cast<std::size_t>(std::count(lines.begin(), lines.end(), '\n')) ==
        4 * t.nodes_of(1));
  // A translation is exact in the compact form: it expands to the rectified table.
  CHECK(sm::compact::expand(t) == sm::lut::rectified_table(50, 30, {{1, 0}, {-0.5, 2}}, 9, 2));
}

TEST_CASE("output sets are written all or nothing", "[lut_io][sw]") {
  const fs::path dir = scratch("sm_outset_");
  {
    sm::io::OutputTransaction out;
    out.add((dir / "a.bin").string(), "abc");
    out.add((dir / "b.bin").string(), "def");
  }  // never committed
  CHECK(fs::is_empty(dir));
  {
    sm::io::OutputTransaction out;
    out.add((dir / "a.bin").string(), "abc");
    out.commit();
  }
  CHECK(sm::lut_io::read_file((dir / "a.bin").string()) == "abc");
  fs::remove_all(dir);
}

TEST_CASE("an ideal rig gives the rectified table", "[rig][sw]") {
  // Identical pinhole cameras with parallel axes at baselines (1, 0), (-2, 0), (0, 1): the table is
  // a pure shift by the baseline times the disparity (docs/pipeline.md), bit for bit.
  const sm::rig::Rig line = ideal_rig(40, 30, {{1, 0}, {-2, 0}});
  const sm::rig::RigMapping ml(line, 6, 1);
  CHECK(sm::lut::table_from_mapping(ml) ==
        sm::lut::rectified_table(40, 30, {{1, 0}, {-2, 0}}, 6, 1));
  const sm::rig::Rig ell = ideal_rig(40, 30, {{1, 0}, {0, 1}});
  const sm::rig::RigMapping me(ell, 5);
  CHECK(sm::lut::table_from_mapping(me) == sm::lut::rectified_table(40, 30, {{1, 0}, {0, 1}}, 5));
  // Camera 1 to the left of the base: the rectified x axis still runs left to right.
  const sm::rig::RigMapping mleft(ideal_rig(40, 30, {{-1, 0}}), 4);
  CHECK(sm::lut::table_from_mapping(mleft) == sm::lut::rectified_table(40, 30, {{-1, 0}}, 4));
}

TEST_CASE("rig files: round trip and bad fields", "[rig][sw]") {
  const fs::path dir = scratch("sm_rig_");
  sm::rig::Rig r = ideal_rig(48, 32, {{1, 0}, {0, 1}});
  r.cameras[1].distortion = {-0.1, 0.02, 0.001, -0.002, 0.003};
  r.cameras[2].R =
      Eigen::AngleAxisd(0.01, Eigen::Vector3d(0.3, 1, 0).normalized()).toRotationMatrix();
  write(dir / "r.yaml", sm::rig::to_yaml(r, "a comment\nsecond line"));
  const sm::rig::Rig back = sm::rig::load((dir / "r.yaml").string());
  REQUIRE(back.cameras.size() == 3);
  CHECK(back.cameras[1].distortion == r.cameras[1].distortion);
  CHECK(back.cameras[2].R == r.cameras[2].R);  // 17 significant digits: exact
  CHECK(back.cameras[2].t == r.cameras[2].t);
  CHECK(back.select({"c2", "c0"}).cameras[0].name == "c2");
  REQUIRE_THROWS_WITH(
      back.select({"c0", "nothere"}),
      Catch::Contains("camera 'nothere' is not in the rig 'ideal' (it has: c0, c1, c2)"));
  const std::vector<std::pair<std::string, std::string>> bad{
      {rig_text(camera_yaml("left", 0)), "cameras = 1 is out of range [2, 6]"},
      {rig_text(camera_yaml("left", 0) + camera_yaml("right", 0.1, false)),
       "camera 'right' K is missing"},
      {rig_text(camera_yaml("left", 0) + "  -\n" + camera_yaml("right", 0.1)),
       "camera #1 is missing"},
      {"name: x\n", "cameras is missing"},
      {rig_text(camera_yaml("left", 0) + camera_yaml("left", 0.1)), "name is used twice"},
      {rig_text(camera_yaml("left", 0) + camera_yaml("right", 0)), "the cameras coincide"},
  };
  for (const auto& [text, message] : bad) {
    write(dir / "bad.yaml", text);
    INFO(text);
    REQUIRE_THROWS_WITH(sm::rig::load((dir / "bad.yaml").string()), Catch::Contains(message));
  }
  fs::remove_all(dir);
}

TEST_CASE("lut and calibrate on the command line", "[lut][cli][sw]") {
  const fs::path dir = scratch("sm_lutcli_");
  write(dir / "rig.yaml", rig_text(camera_yaml("left", 0) + camera_yaml("right", 0.1)));
  const std::string out = (dir / "out").string();
  SECTION("a rig gives the table, the compact form, hex files and a report") {
    const Result r = run("lut --rig " + (dir / "rig.yaml").string() +
                         " -d 8 --write table,hex,compact --report -o " + out);
    INFO(r.output);
    REQUIRE(r.code == 0);
    CHECK_THAT(r.output, Catch::Contains("compact form") && Catch::Contains("ratio"));
    for (const char* f :
         {"lut.smgc", "lut.smcpt", "lut_cam0_base.hex", "lut_cam1_disp.hex", "lut_cam0_compact.hex",
          "lut_cam1_compact.hex", "lut_error.png", "lut_fig4.png", "lut_report.json"}) {
      CHECK(fs::exists(dir / "out" / f));
    }
    const sm::GcTable t = sm::lut_io::read_table((dir / "out" / "lut.smgc").string());
    const auto rig = sm::rig::load((dir / "rig.yaml").string());
    CHECK(t == sm::lut::table_from_mapping(sm::rig::RigMapping(rig, 8)));
    const auto c = sm::lut_io::read_compact((dir / "out" / "lut.smcpt").string());
    std::ifstream js(dir / "out" / "lut_report.json");
    const auto rep = nlohmann::json::parse(js);
    CHECK(rep["compact"]["bytes"] == c.bytes());
    CHECK(rep["full_bytes"] == (1 + 8) * 48 * 32 * 4);
    // The written table converts again: the same table, and no compact error beyond tolerance.
    const Result again = run("lut --table " + (dir / "out" / "lut.smgc").string() + " -o " + out +
                             "/again --report");
    INFO(again.output);
    CHECK(again.code == 0);
    CHECK(sm::lut_io::read_table((dir / "out" / "again" / "lut.smgc").string()) == t);
  }
  SECTION("bad input: exit 2, the field named, nothing written") {
    sm::GcTable bad(48, 32, 2, 4);
    bad.at(1, 3, 10, 20).y16 = -16 * 256 - 1;
    write(dir / "bad.smgc", sm::lut_io::table_bytes(bad));
    write(dir / "one.yaml", rig_text(camera_yaml("left", 0)));
    write(dir / "hom.yaml",
          "scheme: planes\nwidth: 48\nheight: 32\nz1: 10\nz2: inf\ncameras:\n"
          "  - H1: [[1, 0, -3], [0, 1, 0], [0, 0, 1]]\n");
    struct Case {
      const char* name;
      std::string args;
      const char* message;
    };
    const std::string rig = (dir / "rig.yaml").string();
    const std::vector<Case> cases{
        {"a missing camera", "lut --rig " + rig + " --cameras left,middle",
         "camera 'middle' is not in the rig"},
        {"a rig of one camera", "lut --rig " + (dir / "one.yaml").string(), "cameras = 1"},
        {"a table outside the margin", "lut --table " + (dir / "bad.smgc").string(),
         "camera 1 disparity 3 pixel (10, 20)"},
        {"no source", "lut -d 8", "exactly one of --rig, --homographies, --table"},
        {"a missing H2", "lut --homographies " + (dir / "hom.yaml").string(),
         "camera #1 H2 is missing"},
        {"257 disparities", "lut --rig " + rig + " -d 257", "disparities = 257"},
        {"three point pairs", "calibrate homography a.png b.png -p 0,0:1,1 -p 9,0:9,1 -p 0,9:1,9",
         "points = 3"},
        {"collinear points",
         "calibrate homography a.png b.png -p 0,0:1,1 -p 9,0:9,1 -p 19,0:1,9 -p 29,0:5,5",
         "source points are collinear"},
        {"a malformed point", "calibrate homography a.png b.png -p 0,0-1,1",
         "--point #1 = '0,0-1,1'"},
    };
    for (const Case& c : cases) {
      const Result r = run(c.args + " -o " + out +
                           (std::string(c.args).rfind("calibrate", 0) == 0 ? "/h.yaml" : ""));
      INFO(c.name << ": " << r.output);
      CHECK(r.code == 2);
      CHECK_THAT(r.output, Catch::Contains(c.message));
      CHECK_FALSE(fs::exists(out));
    }
  }
  fs::remove_all(dir);
}
