// SPDX-License-Identifier: MIT
// stereomachine sweep's design-space options: --sample, --require, sweep.csv / sweep.jsonl, the
// Pareto front, --mode analytic's check, -j, --emit-jobs / --collect through GNU parallel.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "../common/quality_set.hpp"
#include "board_text.hpp"
#include "sm/board/config.hpp"
#include "sm/board/plot.hpp"
#include "sm/sw/quality.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// One CLI run: its exit code and everything it printed.
struct Run {
  int code = -1;
  std::string out;
};

/// stereomachine COMMAND ARGS (stdout and stderr together).
Run cli(const std::string& command, const std::string& args) {
  Run r;
  const std::string cmd = std::string(SM_CLI) + " " + command + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

Run sweep(const std::string& args) { return cli("sweep", args); }

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A scratch directory of this test (removed first) and the small 1-chain board in it.
struct Scratch {
  fs::path dir, board;
  explicit Scratch(const std::string& name)
      : dir(fs::path(SM_TEST_TMP) / ("sweep_" + name)), board(dir / "board.yaml") {
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(board) << sm::board::test::chains_board(1, "disparity");
  }
  std::string out(const std::string& sub) const { return (dir / sub).string(); }
  /// sweep --board BOARD ARGS -o DIR/SUB, which must exit 0.
  Run ok(const std::string& args, const std::string& sub) const {
    Run r = sweep("--board " + board.string() + " " + args + " -o " + out(sub));
    INFO(r.out);
    REQUIRE(r.code == 0);
    return r;
  }
};

std::vector<json> jsonl(const fs::path& f) {
  std::vector<json> rows;
  std::istringstream is(slurp(f));
  std::string line;
  while (std::getline(is, line)) rows.push_back(json::parse(line));
  return rows;
}

/// The 2-objective front by another method than pareto_front's pairwise test: sort by the
/// first objective (best first, ties by the second) and keep each point better in the second
/// than every point before it (equal points are kept together).
std::vector<bool> staircase(const std::vector<std::vector<double>>& v, bool max0, bool max1) {
  std::vector<std::size_t> idx(v.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  const auto g = [](double x, bool mx) { return mx ? x : -x; };
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    if (g(v[a][0], max0) != g(v[b][0], max0)) return g(v[a][0], max0) > g(v[b][0], max0);
    return g(v[a][1], max1) > g(v[b][1], max1);
  });
  std::vector<bool> front(v.size(), false);
  double best = -std::numeric_limits<double>::infinity();
  std::vector<double> last;
  for (std::size_t i : idx) {
    const double y = g(v[i][1], max1);
    if (y > best || (y == best && v[i] == last)) front[i] = true;
    if (y > best) {
      best = y;
      last = v[i];
    }
  }
  return front;
}

}  // namespace

TEST_CASE("pareto: a hand-checked set", "[sweep][pareto]") {
  // maximise fps, minimise lut: A (10, 100), B (20, 200), C (15, 300) is beaten by B and D,
  // D (20, 150) beats B, E (5, 50), F (5, 60) is beaten by E, G = D again (ties: both stay),
  // H has no fps (never on the front)
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::vector<double>> v{{10, 100}, {20, 200}, {15, 300}, {20, 150},
                                           {5, 50},   {5, 60},   {20, 150}, {nan, 1}};
  const std::vector<bool> front = sm::board::pareto_front(v, {true, false});
  const std::vector<bool> by_hand{true, false, false, true, true, false, true, false};
  CHECK(front == by_hand);
}

TEST_CASE("pareto: random sets against the staircase method", "[sweep][pareto]") {
  std::mt19937 rng(5);
  for (int t = 0; t < 200; ++t) {
    std::vector<std::vector<double>> v;
    const int n = std::uniform_int_distribution<int>(1, 30)(rng);
    for (int i = 0; i < n; ++i) {  // few values: many ties
      v.push_back({double(rng() % 8), double(rng() % 8)});
    }
    const bool max0 = rng() % 2 == 0, max1 = rng() % 2 == 0;
    CHECK(sm::board::pareto_front(v, {max0, max1}) == staircase(v, max0, max1));
  }
}

TEST_CASE("plot: a grid over two axes draws a line per value of the second axis", "[sweep][plot]") {
  std::vector<sm::board::SweepPoint> pts;
  for (int lanes : {2, 4, 8}) {
    for (int chains : {1, 2, 4, 8}) {
      const double fps = 10.0 * chains * lanes;
      pts.push_back({std::to_string(chains) + "/" + std::to_string(lanes), fps, fps, fps * 1.2,
                     "matching", std::to_string(chains), "lanes=" + std::to_string(lanes)});
    }
  }
  const cv::Mat img = sm::board::sweep_plot("b", "matching.chains", pts);
  // the series palette's first three colours, each a line (a single line has none in orange)
  auto count = [&img](int r, int g, int b) {
    int n = 0;
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        n += std::abs(p[2] - r) < 40 && std::abs(p[1] - g) < 40 && std::abs(p[0] - b) < 40;
      }
    }
    return n;
  };
  CHECK(count(20, 70, 200) > 300);
  CHECK(count(0, 150, 0) > 300);
  CHECK(count(230, 120, 0) > 300);
  CHECK(sm::board::sweep_axis(pts).log2);  // the chains 1, 2, 4, 8 on a log2 axis
  for (int k = 0; k < 12; ++k)
    pts.push_back({"x", 5.0, 5.0, 6.0, "camera", "3", std::to_string(k)});
  CHECK_NOTHROW(sm::board::sweep_plot("b", "matching.chains", pts));  // > 8 series: markers
}

TEST_CASE("sweep: --sample draws distinct points from ranges and lists, seeded", "[sweep][cli]") {
  const Scratch s("sample");
  const std::string base = "--board " + s.board.string() +
                           " --set matching.lanes=1..8 --set pipeline.window=3,5,7 --engine "
                           "direct --mode analytic --sample 6 ";
  const Run a = sweep(base + "--seed 9 -o " + s.out("a"));
  REQUIRE(a.code == 0);
  INFO(a.out);
  const std::vector<json> rows = jsonl(s.dir / "a/sweep.jsonl");
  REQUIRE(rows.size() == 6);
  std::set<std::string> labels;
  for (const json& r : rows) {
    labels.insert(r["label"].get<std::string>());
    const int lanes = r["matching.lanes"].get<int>(), window = r["pipeline.window"].get<int>();
    CHECK((lanes >= 1 && lanes <= 8));
    CHECK((window == 3 || window == 5 || window == 7));
    CHECK(r["label"] == std::to_string(lanes) + "/" + std::to_string(window));
  }
  CHECK(labels.size() == 6);
  REQUIRE(sweep(base + "--seed 9 -o " + s.out("b")).code == 0);
  CHECK(slurp(s.dir / "a/sweep.csv") == slurp(s.dir / "b/sweep.csv"));  // same seed, same draw
  REQUIRE(sweep(base + "--seed 10 -o " + s.out("c")).code == 0);
  CHECK(slurp(s.dir / "a/sweep.csv") != slurp(s.dir / "c/sweep.csv"));
}

TEST_CASE("sweep: --require drops points; a bad column or operator is refused", "[sweep][cli]") {
  const Scratch s("require");
  const std::string base = "--board " + s.board.string() +
                           " --set matching.lanes=1,2,4,8 --engine direct --mode analytic ";
  REQUIRE(sweep(base + "-o " + s.out("all")).code == 0);
  const std::vector<json> all = jsonl(s.dir / "all/sweep.jsonl");
  REQUIRE(all.size() == 4);
  const double cut = all[1]["fps"].get<double>();  // 2 lanes
  const Run r = sweep(base + "--require 'fps>=" + std::to_string(cut * 0.999) +
                      "' --require 'matching.lanes<8' -o " + s.out("kept"));
  REQUIRE(r.code == 0);
  const std::vector<json> kept = jsonl(s.dir / "kept/sweep.jsonl");
  std::vector<std::string> labels;
  for (const json& k : kept) labels.push_back(k["label"]);
  CHECK(labels == std::vector<std::string>{"2", "4"});
  CHECK(r.out.find("2 of 4 point(s) dropped by --require") != std::string::npos);
  Run bad = sweep(base + "--require 'fsp>=30' -o " + s.out("bad"));
  CHECK(bad.code == 2);
  CHECK(bad.out.find("error: --require 'fsp>=30': column = 'fsp'") != std::string::npos);
  bad = sweep(base + "--require 'fps=>30' -o " + s.out("bad"));
  CHECK(bad.code == 2);
  CHECK(bad.out.find("operator = '=>'") != std::string::npos);
  bad = sweep(base + "--require 'fps>=fast' -o " + s.out("bad"));
  CHECK(bad.code == 2);
  bad = sweep(base + "--pareto fps,-lutt -o " + s.out("bad"));
  CHECK(bad.code == 2);
  CHECK(bad.out.find("column = 'lutt'") != std::string::npos);
  bad = sweep(base + "--mode fast -o " + s.out("bad"));
  CHECK(bad.code == 2);
  CHECK_FALSE(fs::exists(s.dir / "bad"));
}

TEST_CASE("sweep: sweep.csv and sweep.jsonl carry every figure; the front is marked",
          "[sweep][cli]") {
  const Scratch s("files");
  s.ok("--set matching.lanes=2,4 --set matching.chains=1,2 --engine direct --pareto fps,-lut", "o");
  const std::string csv = slurp(s.dir / "o/sweep.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* c :
       {"label", "status", "matching.lanes", "matching.chains", "cycles_per_frame", "fps",
        "mpds_per_s", "bound_fps", "limit", "ratio", "bit_exact", "bottleneck", "lut", "bram36",
        "energy_mj_per_frame", "power_w", "device", "pareto"}) {
    CHECK(("," + header + ",").find(std::string(",") + c + ",") != std::string::npos);
  }
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 5);  // header + 4 points
  const std::vector<json> rows = jsonl(s.dir / "o/sweep.jsonl");
  REQUIRE(rows.size() == 4);
  std::vector<std::vector<double>> v;
  for (const json& x : rows) {
    CHECK(x["status"] == "ok");
    CHECK(x["bit_exact"] == true);
    v.push_back({x["fps"].get<double>(), x["lut"].get<double>()});
  }
  const std::vector<bool> expect = staircase(v, true, false);
  for (std::size_t i = 0; i < rows.size(); ++i) CHECK(rows[i]["pareto"].get<bool>() == expect[i]);
  CHECK(fs::exists(s.dir / "o/sweep_pareto.png"));
}

TEST_CASE(
    "sweep --mode analytic: simulates 5 % of the points (at least 2), records the largest "
    "difference",
    "[sweep][cli]") {
  const Scratch s("analytic");
  const Run r = s.ok(
      "--set matching.lanes=1..8 --set matching.chains=1,2 --engine direct --mode analytic", "o");
  const json j = json::parse(slurp(s.dir / "o/sweep.json"));
  const json& check = j["analytic_check"];
  REQUIRE(check["simulated"].size() == 2);  // 16 points: 5 % is 0.8, at least 2
  double worst = 0;
  int rows_with_sim = 0;
  for (const json& row : jsonl(s.dir / "o/sweep.jsonl")) {
    if (row["simulated_cycles_per_frame"].is_null()) continue;
    ++rows_with_sim;
    const double d =
        (row["cycles_per_frame"].get<double>() - row["simulated_cycles_per_frame"].get<double>()) /
        row["simulated_cycles_per_frame"].get<double>();
    CHECK(row["analytic_minus_simulated"].get<double>() == Approx(d));
    worst = std::max(worst, std::abs(d));
  }
  CHECK(rows_with_sim == 2);
  CHECK(std::abs(check["largest_difference"].get<double>()) == Approx(worst));
  CHECK(r.out.find("analytic check: 2 of 16 point(s) simulated") != std::string::npos);
  // the checked points' simulated figures are a simulation's: the same sweep simulated, and on
  // this board without stripes the recurrence is exact (docs/board.md "Analytic mode")
  s.ok("--set matching.lanes=1..8 --set matching.chains=1,2 --engine direct", "sim");
  std::map<std::string, double> simulated;
  for (const json& row : jsonl(s.dir / "sim/sweep.jsonl")) {
    simulated[row["label"].get<std::string>()] = row["cycles_per_frame"].get<double>();
  }
  for (const json& row : jsonl(s.dir / "o/sweep.jsonl")) {
    if (row["simulated_cycles_per_frame"].is_null()) continue;
    INFO(row["label"]);
    CHECK(row["simulated_cycles_per_frame"].get<double>() == simulated.at(row["label"]));
    CHECK(row["analytic_minus_simulated"].get<double>() == 0);
  }
}

TEST_CASE("sweep -j 2 writes what -j 1 writes", "[sweep][cli]") {
  const Scratch s("jobs");
  const std::string base =
      "--board " + s.board.string() + " --set matching.lanes=2,4,8 --set matching.chains=1,2 ";
  for (const char* engine : {"direct", "systemc-fused"}) {
    INFO(engine);
    REQUIRE(sweep(base + "--engine " + engine + " -j 1 -o " + s.out("one")).code == 0);
    REQUIRE(sweep(base + "--engine " + engine + " -j 2 -o " + s.out("two")).code == 0);
    CHECK(slurp(s.dir / "one/sweep.csv") == slurp(s.dir / "two/sweep.csv"));
  }
}

TEST_CASE("sweep --emit-jobs through GNU parallel, then --collect, gives the in-process CSV",
          "[sweep][cli]") {
  if (std::system("parallel --version > /dev/null 2>&1") != 0) {
    SUCCEED("SKIPPED: GNU parallel is not installed (Debian package parallel)");
    return;
  }
  const Scratch s("emit");
  const std::string axes = "--board " + s.board.string() +
                           " --set matching.lanes=2,4 --set matching.chains=1,2 --engine direct";
  REQUIRE(sweep(axes + " -o " + s.out("in")).code == 0);
  const Run e = sweep(axes + " --emit-jobs " + s.out("jobs"));
  REQUIRE(e.code == 0);
  CHECK(std::count(std::istreambuf_iterator<char>(std::ifstream(s.dir / "jobs/jobs.txt").rdbuf()),
                   {}, '\n') == 4);
  CHECK(fs::exists(s.dir / "jobs/slurm.sh"));
  CHECK(fs::exists(s.dir / "jobs/points/0003/board.yaml"));
  REQUIRE(std::system(
              ("parallel -j 2 < " + s.out("jobs") + "/jobs.txt > /dev/null 2>&1").c_str()) == 0);
  const Run c = sweep("--collect " + s.out("jobs") + " -o " + s.out("col"));
  REQUIRE(c.code == 0);
  CHECK(slurp(s.dir / "in/sweep.csv") == slurp(s.dir / "col/sweep.csv"));
  CHECK(slurp(s.dir / "in/sweep.jsonl") == slurp(s.dir / "col/sweep.jsonl"));
  // a job that did not run: its point fails, naming the job
  fs::remove_all(s.dir / "jobs/points/0001/out");
  const Run m = sweep("--collect " + s.out("jobs") + " -o " + s.out("col2"));
  CHECK(m.code == 1);
  CHECK(slurp(s.dir / "col2/sweep.csv").find("no result: job 2 of jobs.txt") != std::string::npos);
}

TEST_CASE("simulate --mode analytic: the simulated cycles per frame, without a run",
          "[sweep][cli]") {
  const Scratch s("simulate");
  const std::string board = "--board " + s.board.string() + " --engine direct";
  REQUIRE(cli("simulate", board + " -o " + s.out("sim")).code == 0);
  const Run a =
      cli("simulate", "--board " + s.board.string() + " --mode analytic -o " + s.out("an"));
  REQUIRE(a.code == 0);
  CHECK(a.out.find("cycles/frame") != std::string::npos);
  const json sim = json::parse(slurp(s.dir / "sim/sim_report.json"));
  const json an = json::parse(slurp(s.dir / "an/sim_analytic.json"));
  CHECK(an["cycles_per_frame"].get<double>() == sim["cycles_per_frame"].get<double>());
  CHECK(an["limit"] == "ssad0");
  const Run bad = cli("simulate", "--board " + s.board.string() + " --mode analytic --trace " +
                                      s.out("bad") + "/w.fst -o " + s.out("bad"));
  CHECK(bad.code == 2);
  CHECK(bad.out.find("error: --trace given with --mode analytic") != std::string::npos);
  CHECK_FALSE(fs::exists(s.dir / "bad"));
}

TEST_CASE("sweep --quality: each point's scores from the golden model, as columns", "[sc][sweep]") {
  const Scratch s("quality");
  const std::string set = sm::test::write_quality_set(s.dir, sm::test::quality_scene());
  // windows 5 and 13 on the 3-camera board, and a 4-camera point the set cannot score
  const Run r =
      s.ok("--engine direct --set pipeline.window=5,13 --set cameras.count=3,4 --quality " + set +
               " --pareto fps,-bad1",
           "q");
  CHECK_THAT(r.out, Catch::Contains("quality") && Catch::Contains("distinct pipeline(s) scored"));
  const std::vector<json> rows = jsonl(s.dir / "q" / "sweep.jsonl");
  REQUIRE(rows.size() == 4);
  sm::quality::Evaluator ev(sm::quality::load(set));
  const sm::board::Board b = sm::board::parse_board(sm::board::test::chains_board(1, "disparity"));
  for (const json& row : rows) {
    INFO(row.dump());
    sm::quality::Point p;
    p.params = b.params;
    p.params.window = row["pipeline.window"].get<int>();
    p.params.num_cameras = row["cameras.count"].get<int>();
    const sm::quality::Result q = ev.evaluate(p);
    if (p.params.num_cameras == 4) {
      CHECK(row["bad1"].is_null());
      CHECK(row["quality"] == "scene has 3 cameras, the point 4");
      continue;
    }
    REQUIRE(q.ok);
    CHECK(row["bad1"].get<double>() == q.scores.bad1);
    CHECK(row["bad2"].get<double>() == q.scores.bad2);
    CHECK(row["density"].get<double>() == q.scores.density);
  }
  const std::string csv = slurp(s.dir / "q" / "sweep.csv");
  CHECK_THAT(csv.substr(0, csv.find('\n')), Catch::Contains(",bad1,bad2,density,mae_px,quality"));
  // a data set that cannot be read: exit 2, nothing written
  const Run bad = sweep("--board " + s.board.string() + " --quality tsukuba=" + s.out("none") +
                        " -o " + s.out("bad"));
  CHECK(bad.code == 2);
  CHECK_THAT(bad.out, Catch::StartsWith("error: quality = 'tsukuba=") &&
                          Catch::Contains("scene1.row3.col3.ppm not found"));
  CHECK_FALSE(fs::exists(s.out("bad")));
}
