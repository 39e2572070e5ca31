// SPDX-License-Identifier: MIT
// Bounded tables and sequences: the rectified rig's shift source gives the full table's outputs
// byte for byte (saturated entries included); `run --sequence` in its three forms writes the same
// disparities as single runs, and bad input in a sequence stops with an error naming the frame,
// exit 2, the frames before it complete and nothing of the bad frame; the overlapped reader,
// computer and writer keep the order, stay bounded and stop at the first failure of any stage.
#include <catch2/catch.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "../common/random.hpp"
#include "../common/units.hpp"
#include "cli_run.hpp"
#include "sm/golden/table_source.hpp"
#include "sm/sw/io.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/render.hpp"
#include "sm/sw/sequence.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

/// A small rendered scene (base first) with the default rig's two baselines.
sm::render::Rendered small_scene(int w, int h) {
  sm::render::Rig rig = sm::render::default_rig();
  rig.width = w;
  rig.height = h;
  rig.focal_px = 400.0 * w / 384.0;
  rig.supersample = 1;
  return sm::render::render(sm::render::default_scene(), rig);
}

/// Writes cam0..cam2 (and gt) PNGs of a small scene into dir, as `frames` numbered copies too.
void write_scene(const fs::path& dir, int w, int h, int frames) {
  const sm::render::Rendered s = small_scene(w, h);
  for (int c = 0; c < 3; ++c) {
    const cv::Mat m = sm::io::to_mat(s.images[static_cast<std::size_t>(c)]);
    cv::imwrite((dir / ("cam" + std::to_string(c) + ".png")).string(), m);
    for (int f = 0; f < frames; ++f) {
      char name[64];
      std::snprintf(name, sizeof name, "c%d_%03d.png", c, f);
      cv::imwrite((dir / name).string(), m);
    }
  }
  cv::imwrite((dir / "gt.png").string(), sm::io::to_mat(s.gt16));
}

std::string bytes_of(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(is), {});
}

std::vector<std::string> pngs_in(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

const char* kRig = " -b 1,0 -b -1,0 -d 12 -w 5 --no-progress";

}  // namespace

TEST_CASE("the rectified shift source gives the full table's disparities byte for byte",
          "[sequence][lut]") {
  const int w = 48, h = 32;
  const sm::render::Rendered s = small_scene(w, h);
  const std::vector<sm::lut::Baseline> rig = {{1, 0}, {-1, 0}};
  // min_disparity 300 puts every plane of both cameras beyond the 256 px band: saturated entries.
  const int min_d = GENERATE(0, 5, 300);
  const int nd = 9;
  const sm::PipelineParams p = sm::test::match_params(w, h, 3, nd, 5);
  const sm::GcTable full = sm::lut::rectified_table(w, h, rig, nd, min_d);
  // The table's rule, written out: 16 x - round(16 bx d), saturated into the band.
  const int m = 16 * sm::limits::kGcMargin;
  for (int k = 0; k < nd; ++k) {
    const long dx = std::lround(-1.0 * 16 * (min_d + k));
    for (int x : {0, w / 2, w - 1}) {
      REQUIRE(full.at(2, k, x, 3).x16 == std::clamp<long>(16 * x - dx, -m, 16 * (w - 1) + m));
      REQUIRE(full.at(2, k, x, 3).y16 == 48);
    }
  }
  const sm::PipelineConfig front = sm::PipelineConfig::make_front(p);
  const sm::ShiftSource bounded = sm::lut::rectified_source(w, h, rig, nd, min_d);
  CHECK(bounded.bytes() < 200);
  const auto a = sm::run_pipeline(front, bounded, s.images, 2);
  const auto b = sm::run_pipeline(sm::PipelineConfig::make(p, full), s.images);
  REQUIRE(a.pixels() == b.pixels());
}

TEST_CASE("run --sequence: a list file, patterns and --table full give the single runs' outputs",
          "[sequence][cli]") {
  const fs::path dir = sm::test::fresh_dir("sm_seq_ok_");
  write_scene(dir, 40, 30, 3);
  const std::string d = dir.string() + "/";
  {
    std::ofstream list(dir / "frames.txt");
    list << "# base first\ncam0.png cam1.png cam2.png\n\ncam0.png cam1.png cam2.png\n";
  }
  const auto single = sm::test::run_cli("run " + d + "cam0.png " + d + "cam1.png " + d +
                                        "cam2.png" + kRig + " -o " + d + "one");
  REQUIRE(single.code == 0);
  const auto list =
      sm::test::run_cli("run --sequence " + d + "frames.txt" + kRig + " --threads 2 -o " + d + "l");
  INFO(list.output);
  REQUIRE(list.code == 0);
  const auto pattern = sm::test::run_cli("run --sequence " + d + "c0_%03d.png --sequence " + d +
                                         "c1_%03d.png --sequence " + d + "c2_%03d.png" + kRig +
                                         " --table full -o " + d + "p");
  INFO(pattern.output);
  REQUIRE(pattern.code == 0);
  const std::string expect = bytes_of(dir / "one" / "run_disparity16.png");
  for (const char* f : {"l/run_000000_disparity16.png", "l/run_000001_disparity16.png",
                        "p/run_000000_disparity16.png", "p/run_000002_disparity16.png"}) {
    INFO(f);
    CHECK(bytes_of(dir / f) == expect);
  }
  CHECK(pngs_in(dir / "l").size() == 5);  // 2 frames x 2 PNGs + the report
  CHECK(pngs_in(dir / "p").size() == 7);
  std::ifstream is(dir / "p" / "run_report.json");
  const json r = json::parse(is);
  CHECK(r["total"]["frames"] == 3);
  CHECK(r["frames"].size() == 3);
  CHECK(r["execution"]["table"] == "full");
  CHECK(r["frames"][2]["inputs"][1] == d + "c1_002.png");
  fs::remove_all(dir);
}

TEST_CASE("run --sequence scores every frame against a ground-truth pattern", "[sequence][cli]") {
  const fs::path dir = sm::test::fresh_dir("sm_seq_gt_");
  write_scene(dir, 64, 48, 2);  // the scores leave an 18 px border out
  const std::string d = dir.string() + "/";
  fs::copy(dir / "gt.png", dir / "gt_0.png");
  fs::copy(dir / "gt.png", dir / "gt_1.png");
  const auto r = sm::test::run_cli(
      "run --sequence " + d + "c0_%03d.png --sequence " + d + "c1_%03d.png --sequence " + d +
      "c2_%03d.png" + kRig + " --ground-truth " + d + "gt_%d.png --gt-scale 16 -o " + d + "o");
  INFO(r.output);
  REQUIRE(r.code == 0);
  std::ifstream is(dir / "o" / "run_report.json");
  const json j = json::parse(is);
  CHECK(j["frames"][1]["ground_truth"] == d + "gt_1.png");
  CHECK(j["frames"][1]["scores"]["known_pixels"].get<int>() > 0);
  fs::remove_all(dir);
}

TEST_CASE("bad input in a sequence names the frame, exits 2 and keeps only complete frames",
          "[sequence][cli]") {
  const fs::path dir = sm::test::fresh_dir("sm_seq_bad_");
  write_scene(dir, 40, 30, 0);
  const std::string d = dir.string() + "/";
  cv::imwrite(d + "other.png", cv::Mat(20, 40, CV_8UC3, cv::Scalar(9, 9, 9)));
  {
    std::ofstream(dir / "missing.txt") << "cam0.png cam1.png cam2.png\ncam0.png cam1.png cam2.png\n"
                                          "cam0.png gone.png cam2.png\n";
    std::ofstream(dir / "size.txt") << "cam0.png cam1.png cam2.png\ncam0.png cam1.png other.png\n";
    std::ofstream(dir / "junk.avi") << "not a video";
  }
  SECTION("a missing frame") {
    const auto r =
        sm::test::run_cli("run --sequence " + d + "missing.txt" + kRig + " -o " + d + "m");
    CHECK(r.code == 2);
    CHECK_THAT(r.output,
               Catch::Contains("error: camera 1 frame 2 = '" + d + "gone.png' is missing"));
    CHECK(pngs_in(dir / "m") ==
          std::vector<std::string>{"run_000000_disparity16.png", "run_000000_disparity_color.png",
                                   "run_000001_disparity16.png", "run_000001_disparity_color.png"});
    CHECK(bytes_of(dir / "m" / "run_000001_disparity16.png") ==
          bytes_of(dir / "m" / "run_000000_disparity16.png"));
  }
  SECTION("a frame of another size") {
    const auto r = sm::test::run_cli("run --sequence " + d + "size.txt" + kRig + " -o " + d + "s");
    CHECK(r.code == 2);
    CHECK_THAT(r.output, Catch::Contains("error: camera 2 frame 1 = '" + d +
                                         "other.png' is 40x20 but frame 0 of camera 0 is 40x30"));
    CHECK(pngs_in(dir / "s") ==
          std::vector<std::string>{"run_000000_disparity16.png", "run_000000_disparity_color.png"});
  }
  SECTION("an unreadable video") {
    const auto r = sm::test::run_cli("run --sequence " + d + "junk.avi --sequence " + d +
                                     "junk.avi -b 1,0 -o " + d + "v");
    CHECK(r.code == 2);
    CHECK_THAT(r.output,
               Catch::Contains("error: --sequence = '" + d + "junk.avi' is not a video OpenCV"));
    CHECK_FALSE(fs::exists(dir / "v"));
  }
  SECTION("a pattern without its first frame, and images beside --sequence") {
    auto r = sm::test::run_cli("run --sequence " + d + "x_%02d.png --sequence " + d +
                               "y_%02d.png -b 1,0 -o " + d + "x");
    CHECK(r.code == 2);
    CHECK_THAT(r.output, Catch::Contains("error: --sequence = '" + d + "x_%02d.png': neither"));
    r = sm::test::run_cli("run " + d + "cam0.png " + d + "cam1.png --sequence " + d +
                          "missing.txt -b 1,0 -o " + d + "x");
    CHECK(r.code == 2);
    CHECK_THAT(r.output, Catch::Contains("--sequence given with camera images"));
    CHECK_FALSE(fs::exists(dir / "x"));
  }
  SECTION("--threads and --table out of range") {
    auto r = sm::test::run_cli("run --threads 0 -o " + d + "t");
    CHECK(r.code == 2);
    CHECK_THAT(r.output, Catch::Contains("error: --threads = 0 is out of range [1, 256]"));
    r = sm::test::run_cli("run --table half -o " + d + "t");
    CHECK(r.code == 2);
    CHECK_THAT(r.output, Catch::Contains("--table"));
    CHECK_FALSE(fs::exists(dir / "t"));
  }
  fs::remove_all(dir);
}

TEST_CASE("run --sequence reads videos, one per camera", "[sequence][cli]") {
  const fs::path dir = sm::test::fresh_dir("sm_seq_video_");
  const sm::render::Rendered s = small_scene(48, 32);
  const std::string d = dir.string() + "/";
  for (int c = 0; c < 3; ++c) {
    cv::VideoWriter v(d + "cam" + std::to_string(c) + ".avi",
                      cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(48, 32));
    if (!v.isOpened()) {
      WARN("SKIPPED: this OpenCV cannot write MJPG .avi files");
      return;
    }
    for (int f = 0; f < 2; ++f) v.write(sm::io::to_mat(s.images[static_cast<std::size_t>(c)]));
  }
  const auto r =
      sm::test::run_cli("run --sequence " + d + "cam0.avi --sequence " + d +
                        "cam1.avi --sequence " + d + "cam2.avi" + kRig + " -o " + d + "o");
  INFO(r.output);
  REQUIRE(r.code == 0);
  CHECK(pngs_in(dir / "o").size() == 5);
  fs::remove_all(dir);
}

namespace {

/// \brief A run of run_overlapped over items 0..n-1: read k fails when k == bad_read, compute
/// when k == bad_compute, write when k == bad_write; records what each stage saw.
struct Overlapped {
  int n = 40, bad_read = -1, bad_compute = -1, bad_write = -1;
  std::size_t ahead = 2;
  std::atomic<int> reads{0}, computed{0};
  std::vector<int> written;
  int most_ahead = 0;  ///< the largest reads - written seen by the reader

  std::string run() {
    try {
      sm::seq::run_overlapped(
          [&]() -> std::optional<int> {
            const int k = reads.load();
            most_ahead = std::max(most_ahead, k - static_cast<int>(written_count.load()));
            if (k == n) return std::nullopt;
            if (k == bad_read) throw std::runtime_error("read " + std::to_string(k));
            ++reads;
            return k;
          },
          [&](int& k) {
            if (k == bad_compute) throw std::runtime_error("compute " + std::to_string(k));
            ++computed;
            return 10 * k;
          },
          [&](int& v) {
            if (v == 10 * bad_write) throw std::runtime_error("write " + std::to_string(v / 10));
            written.push_back(v / 10);
            ++written_count;
          },
          ahead);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  std::vector<int> first(int k) const {
    std::vector<int> v(static_cast<std::size_t>(k));
    for (int i = 0; i < k; ++i) v[static_cast<std::size_t>(i)] = i;
    return v;
  }

 private:
  std::atomic<int> written_count{0};
};

}  // namespace

TEST_CASE("overlapped reading, computing and writing keep the order and stop at a failure",
          "[sequence]") {
  Overlapped o;
  SECTION("every item, in order, the reader at most a few items ahead") {
    o.ahead = GENERATE(1, 2, 5);
    CHECK(o.run().empty());
    CHECK(o.written == o.first(40));
    // One item in each queue place, one being computed, one being written, one being read.
    CHECK(o.most_ahead <= 2 * static_cast<int>(o.ahead) + 3);
  }
  SECTION("a failure to read item k: items before it written, nothing after") {
    o.bad_read = GENERATE(0, 1, 7, 39);
    CHECK(o.run() == "read " + std::to_string(o.bad_read));
    CHECK(o.written == o.first(o.bad_read));
  }
  SECTION("a failure to compute item k: items before it written, the reader stopped") {
    o.bad_compute = GENERATE(0, 5, 39);
    CHECK(o.run() == "compute " + std::to_string(o.bad_compute));
    CHECK(o.written == o.first(o.bad_compute));
    CHECK(o.reads.load() <= o.bad_compute + 2 * static_cast<int>(o.ahead) + 3);
  }
  SECTION("a failure to write item k: the writing stops there") {
    o.bad_write = GENERATE(0, 3, 39);
    CHECK(o.run() == "write " + std::to_string(o.bad_write));
    CHECK(o.written == o.first(o.bad_write));
    CHECK(o.computed.load() <= o.bad_write + 2 * static_cast<int>(o.ahead) + 3);
  }
}

TEST_CASE("a long sequence with a bad frame late keeps every frame before it complete",
          "[sequence][cli]") {
  // The reader runs ahead of the computing: the bad frame is read while earlier frames are still
  // computed and written; they are all written, complete, and nothing of the bad frame or after.
  const fs::path dir = sm::test::fresh_dir("sm_seq_late_");
  write_scene(dir, 40, 30, 0);
  const std::string d = dir.string() + "/";
  const bool truth = GENERATE(false, true);
  {
    std::ofstream list(dir / "frames.txt");
    for (int f = 0; f < 9; ++f) list << "cam0.png cam1.png cam2.png\n";
    list << (truth ? "cam0.png cam1.png cam2.png\n" : "cam0.png cam1.png nothing.png\n");
    list << "cam0.png cam1.png cam2.png\n";
    std::ofstream gt(dir / "gt.txt");
    for (int f = 0; f < 9; ++f) gt << "gt.png\n";
    gt << "gone_gt.png\n";
  }
  const auto r = sm::test::run_cli("run --sequence " + d + "frames.txt" + kRig +
                                   (truth ? " --ground-truth " + d + "gt.txt --gt-scale 16" : "") +
                                   " -o " + d + "o");
  CHECK(r.code == 2);
  CHECK_THAT(r.output, Catch::Contains(truth ? "error: ground truth frame 9"
                                             : "error: camera 2 frame 9 = '" + d +
                                                   "nothing.png' is missing"));
  std::vector<std::string> expect;
  for (int f = 0; f < 9; ++f) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "run_%06d", f);
    expect.push_back(std::string(stem) + "_disparity16.png");
    expect.push_back(std::string(stem) + "_disparity_color.png");
  }
  CHECK(pngs_in(dir / "o") == expect);
  const std::string first = bytes_of(dir / "o" / "run_000000_disparity16.png");
  CHECK_FALSE(first.empty());
  CHECK(bytes_of(dir / "o" / "run_000008_disparity16.png") == first);
  fs::remove_all(dir);
}

TEST_CASE("camera PNGs decoded once read as OpenCV's IMREAD_COLOR reads them", "[sequence][io]") {
  // A grey or colour PNG without EXIF data is decoded once (no orientation to apply, grey
  // replicated into B, G, R): the same pixels as IMREAD_COLOR's second decode.
  const fs::path dir = sm::test::fresh_dir("sm_seq_png_");
  auto g = sm::test::rng(61);
  const sm::GreyImage r = sm::test::random_image<std::uint8_t>(37, 23, 0, 255, g);
  const sm::GreyImage gr = sm::test::random_image<std::uint8_t>(37, 23, 0, 255, g);
  const sm::GreyImage b = sm::test::random_image<std::uint8_t>(37, 23, 0, 255, g);
  cv::Mat colour(23, 37, CV_8UC3);
  for (int y = 0; y < 23; ++y) {
    for (int x = 0; x < 37; ++x) colour.at<cv::Vec3b>(y, x) = {b.at(x, y), gr.at(x, y), r.at(x, y)};
  }
  cv::imwrite((dir / "colour.png").string(), colour);
  cv::imwrite((dir / "grey.png").string(), sm::io::to_mat(r));
  for (const char* f : {"colour.png", "grey.png"}) {
    INFO(f);
    const std::string path = (dir / f).string();
    const cv::Mat got = sm::io::read_image8(path, "camera 0");
    const cv::Mat expect = cv::imread(path, cv::IMREAD_COLOR);
    REQUIRE(got.type() == CV_8UC3);
    REQUIRE(got.size() == expect.size());
    CHECK(cv::norm(got, expect, cv::NORM_INF) == 0);
  }
  fs::remove_all(dir);
}
