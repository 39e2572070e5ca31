// SPDX-License-Identifier: MIT
// stereomachine sweep: runs a list of boards (--board A --board B ...) or a grid over one base
// board (--board BASE --set key=v1,v2,... [--set ...]) and writes a table, JSON and a PNG plot of
// frame rate and Mpds/s against the swept parameter. With the SystemC engine every point runs in
// a forked child (SystemC elaborates once per process); --engine direct runs them in-process.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "sim_common.hpp"
#include "sm/board/analytic.hpp"
#include "sm/board/plot.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/output.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using sm::cli::InputError;

struct SweepOptions {
  std::vector<std::string> boards, sets;
  std::optional<int> frames;  ///< --frames (not given: each board's own board.frames)
  std::string engine = "systemc-fused";
  unsigned quantum = sm::board::app::kDefaultQuantum;
  bool quantum_given = false;  ///< --quantum on the command line
  std::string out_dir = "out/sweep";
  std::string mode = "simulate";  ///< simulate or analytic (docs/board.md "Analytic mode")
  unsigned seed = 1;              ///< picks the points an analytic sweep also simulates
};

struct Point {
  std::string label;
  std::string board;
  std::vector<std::pair<std::string, std::string>> kv;
};

/// The board of a point, checked (fields, frames, memory).
sm::board::Board point_board(const Point& p, std::optional<int> frames) {
  sm::board::Board b = sm::board::app::load(p.board, p.kv, frames);
  if (b.frames < 2) {
    throw InputError("board.frames = " + std::to_string(b.frames) + " (" + p.label +
                     "): a sweep measures frame rates, which need at least 2 frames");
  }
  sm::board::app::check_memory(b);
  return b;
}

/// A CSV field, quoted when it holds a comma, quote or newline.
std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

json run_point(const Point& p, std::optional<int> frames, const std::string& engine,
               unsigned quantum) {
  const sm::board::Board b = point_board(p, frames);
  const sm::board::BoardInput in = sm::board::builtin_input(b);
  const sm::PipelineConfig config = sm::board::make_config(b, in);
  sm::board::install_rtl_units();
  sm::board::BoardSim sim(b, config, sm::digitize(in.cams));
  const sm::board::Report r = sm::board::app::run_engine(sim, engine, quantum);
  return r.to_json();
}

/// One point in analytic mode: the report's figures from the frame recurrence, no simulation.
json analytic_point(const Point& p, std::optional<int> frames) {
  const sm::board::Board b = point_board(p, frames);
  const sm::board::Analytic a = sm::board::analytic_frame(b);
  const sm::board::Bound& lowest = sm::board::board_bounds(b).lowest();
  json terms = json::array();
  for (const auto& t : a.terms) {
    terms.push_back({{"name", t.name}, {"cycles", t.cycles}, {"formula", t.formula}});
  }
  return json{{"mode", "analytic"},
              {"cycles_per_frame", a.cycles_per_frame},
              {"fps", a.fps},
              {"mpds_per_s", a.mpds},
              {"ratio", a.fps / lowest.fps},
              {"bottleneck", a.limit},
              {"analytic_terms", terms},
              {"not_modelled", a.not_modelled}};
}

/// Runs one point in a child process; returns its report (or {"error": ...}).
json run_forked(const Point& p, std::optional<int> frames, const std::string& engine,
                unsigned quantum) {
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("sweep: pipe() failed");
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("sweep: fork() failed");
  if (pid == 0) {
    close(fd[0]);
    std::string out;
    try {
      out = run_point(p, frames, engine, quantum).dump();
    } catch (const std::bad_alloc&) {
      const std::uint64_t need = sm::board::memory_estimate(point_board(p, frames));
      out = json{{"error", "out of memory (estimated " + sm::board::app::gib(need) + ")"}}.dump();
    } catch (const std::exception& e) {
      out = json{{"error", e.what()}}.dump();
    }
    std::size_t off = 0;
    while (off < out.size()) {
      const ssize_t n = write(fd[1], out.data() + off, out.size() - off);
      if (n <= 0) break;
      off += static_cast<std::size_t>(n);
    }
    close(fd[1]);
    _exit(0);
  }
  close(fd[1]);
  std::string text;
  char buf[65536];
  ssize_t n;
  while ((n = read(fd[0], buf, sizeof buf)) > 0) text.append(buf, static_cast<std::size_t>(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (text.empty()) {
    std::string why = "the simulation process died";
    if (WIFSIGNALED(status)) why += " (signal " + std::to_string(WTERMSIG(status)) + ")";
    return json{{"error", why}};
  }
  return json::parse(text);
}

/// The points: the listed boards, or the cartesian grid of every --set key=v1,v2,... over one
/// base board; `xlabel` becomes the first key (or "board").
std::vector<Point> sweep_points(const SweepOptions& o, std::string& xlabel) {
  std::vector<Point> points;
  xlabel = "board";
  if (o.sets.empty()) {
    for (const auto& f : o.boards) points.push_back(Point{fs::path(f).stem().string(), f, {}});
    return points;
  }
  if (o.boards.size() != 1) throw InputError("--set (a grid) takes exactly one --board (the base)");
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
  for (const auto& s : o.sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("--set '" + s + "' is not key=v1,v2,...");
    }
    std::vector<std::string> vals;
    std::stringstream ss(s.substr(eq + 1));
    std::string v;
    while (std::getline(ss, v, ',')) vals.push_back(v);
    if (vals.empty()) throw InputError("--set '" + s + "' has no values");
    axes.push_back({s.substr(0, eq), vals});
  }
  xlabel = axes[0].first;
  std::size_t total = 1;
  for (const auto& ax : axes) total *= ax.second.size();
  for (std::size_t i = 0; i < total; ++i) {
    Point p{"", o.boards[0], {}};
    std::size_t rest = i;
    std::vector<std::size_t> idx(axes.size());
    for (std::size_t a = axes.size(); a-- > 0;) {
      idx[a] = rest % axes[a].second.size();
      rest /= axes[a].second.size();
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      p.kv.push_back({axes[a].first, axes[a].second[idx[a]]});
      p.label += (a ? "/" : "") + axes[a].second[idx[a]];
    }
    points.push_back(p);
  }
  return points;
}

/// Runs one point: forked for the SystemC engines, in-process for direct; errors become
/// {"error": ...}.
json run_any(const Point& p, const SweepOptions& o) {
  if (o.engine != "direct") return run_forked(p, o.frames, o.engine, o.quantum);
  try {
    return run_point(p, o.frames, o.engine, o.quantum);
  } catch (const std::exception& e) {
    return json{{"error", e.what()}};
  }
}

/// The table and CSV of a sweep, one row per point with its status.
struct SweepFiles {
  std::ostringstream table, csv;
  int failed = 0;

  explicit SweepFiles(const std::string& xlabel) {
    row(xlabel, "status", "cycles/frame", "frames/s", "Mpds/s", "bound f/s", "limit", "ratio",
        "bit-exact", "bottleneck / error", "", {"LUT", "BRAM36", "mJ/frame", "device"});
    csv << "label,status,cycles_per_frame,fps,mpds_per_s,bound_fps,limit,ratio,bit_exact,"
           "bottleneck,error,lut,ff,bram36,dsp,onchip_bits,table_bytes,bandwidth_bytes_s,"
           "energy_mj_per_frame,power_w,device\n";
  }
  /// The cost columns of a report (docs/cost.md): the table's four, then the CSV's ten.
  static std::vector<std::string> cost_columns(const json& r) {
    if (!r.contains("cost")) return std::vector<std::string>(14);
    const json& t = r["cost"]["total"];
    const json& d = r["cost"]["device"];
    const std::string dev = d.is_null() ? "none" : d.get<std::string>();
    const auto v = [&t](const char* k, const char* f) {
      return t[k].is_null() ? std::string() : num(f, t[k].get<double>());
    };
    return {v("lut", "%.0f"),
            v("bram36", "%.1f"),
            v("energy_mj_per_frame", "%.4f"),
            dev,
            v("lut", "%.0f"),
            v("ff", "%.0f"),
            v("bram36", "%.1f"),
            v("dsp", "%.0f"),
            v("onchip_bits", "%.0f"),
            v("table_bytes", "%.0f"),
            v("bandwidth_bytes_s", "%.6g"),
            v("energy_mj_per_frame", "%.6g"),
            v("power_w", "%.6g"),
            dev};
  }
  void row(const std::string& a, const std::string& st, const std::string& cpf,
           const std::string& fps, const std::string& mpds, const std::string& bound,
           const std::string& limit, const std::string& ratio, const std::string& exact,
           const std::string& bottleneck, const std::string& error = "",
           std::vector<std::string> cost = {}) {
    const std::string why = error.empty() ? bottleneck : "error: " + error;
    cost.resize(14);
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%-20s %-7s %12s %10s %10s %10s %-9s %7s  %-9s %8s %8s %9s %-9s %s\n", a.c_str(),
                  st.c_str(), cpf.c_str(), fps.c_str(), mpds.c_str(), bound.c_str(), limit.c_str(),
                  ratio.c_str(), exact.c_str(), cost[0].c_str(), cost[1].c_str(), cost[2].c_str(),
                  cost[3].c_str(), why.c_str());
    table << line;
    if (st == "status") return;  // the header
    csv << csv_field(a) << "," << st << "," << cpf << "," << fps << "," << mpds << "," << bound
        << "," << limit << "," << ratio << "," << exact << "," << csv_field(bottleneck) << ","
        << csv_field(error);
    for (std::size_t k = 4; k < cost.size(); ++k) csv << "," << csv_field(cost[k]);
    csv << "\n";
  }
  /// Records point `r` (its status and, for a failed one, its error) and fills `sp` for the plot.
  void add(json& r, const sm::board::Bound& lowest, sm::board::SweepPoint& sp) {
    const bool analytic = r.value("mode", "") == "analytic";
    const bool ok = !r.contains("error") && (analytic || r["bit_exact"].get<bool>());
    r["status"] = ok ? "ok" : "failed";
    r["bound_fps"] = lowest.fps;
    r["limit"] = lowest.name;
    const std::string bound = num("%.2f", lowest.fps), label = r["label"].get<std::string>();
    if (!ok) ++failed;
    if (r.contains("error")) {
      const std::string err = r["error"].get<std::string>();
      row(label, "failed", "", "", "", bound, lowest.name, "", "", "", err);
      return;
    }
    if (!ok) {
      r["error"] =
          "not bit-exact: " + std::to_string(r["mismatches"].get<std::uint64_t>()) + " mismatches";
    }
    sp.fps = r["fps"].get<double>();
    sp.mpds = r["mpds_per_s"].get<double>();
    row(label, r["status"], num("%.0f", r["cycles_per_frame"].get<double>()), num("%.2f", *sp.fps),
        num("%.1f", *sp.mpds), bound, lowest.name, num("%.4f", r["ratio"].get<double>()),
        analytic                     ? "-"
        : r["bit_exact"].get<bool>() ? "yes"
                                     : "no",
        r["bottleneck"].get<std::string>(), ok ? "" : r["error"].get<std::string>(),
        cost_columns(r));
  }
  static std::string num(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
  }
};

/// An analytic sweep simulates a random 5 % of its points (at least 2, --seed picks them) and
/// records each difference and the largest in the points, the table and the summary.
json check_analytic(const std::vector<Point>& points, const SweepOptions& o, json& all,
                    std::ostringstream& table) {
  std::vector<std::size_t> idx(points.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::mt19937 rng(o.seed);
  std::shuffle(idx.begin(), idx.end(), rng);
  const std::size_t n =
      std::min(points.size(), std::max<std::size_t>(2, (points.size() * 5 + 99) / 100));
  idx.resize(n);
  std::sort(idx.begin(), idx.end());
  double worst = 0;
  std::string worst_label;
  json checked = json::array();
  for (std::size_t i : idx) {
    std::fprintf(stderr, "  simulating analytic point %s ...\n", points[i].label.c_str());
    const json r = run_any(points[i], o);
    json& a = all[i];
    if (r.contains("error")) {
      a["simulated_error"] = r["error"];
      checked.push_back({{"label", points[i].label}, {"error", r["error"]}});
      continue;
    }
    const double sim = r["cycles_per_frame"].get<double>();
    const double diff = (a["cycles_per_frame"].get<double>() - sim) / sim;
    a["simulated_cycles_per_frame"] = sim;
    a["analytic_minus_simulated"] = diff;
    checked.push_back({{"label", points[i].label},
                       {"simulated_cycles_per_frame", sim},
                       {"analytic_minus_simulated", diff}});
    if (worst_label.empty() || std::abs(diff) > std::abs(worst)) {
      worst = diff;
      worst_label = points[i].label;
    }
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "analytic check: %zu of %zu point(s) simulated (--seed %u); largest difference "
                "%+.4f %% (analytic vs simulated cycles/frame) at %s\n",
                n, points.size(), o.seed, 100 * worst,
                worst_label.empty() ? "-" : worst_label.c_str());
  table << line;
  return json{{"simulated", checked},
              {"largest_difference", worst},
              {"largest_at", worst_label},
              {"seed", o.seed}};
}

int cmd_sweep(const SweepOptions& o) {
  if (o.boards.empty()) throw InputError("--board: give at least one board file");
  sm::board::app::check_engine(o.engine, o.quantum, o.quantum_given);
  sm::board::app::check_mode(o.mode);
  std::string xlabel;
  const std::vector<Point> points = sweep_points(o, xlabel);
  // check every point before running any (bad input: exit 2, nothing written)
  std::string board_name;
  std::vector<sm::board::Bound> lowest;  // per point, known without running it
  for (const Point& p : points) {
    const sm::board::Board b = point_board(p, o.frames);
    board_name = b.name;
    lowest.push_back(sm::board::board_bounds(b).lowest());
  }
  if (o.boards.size() > 1) board_name = "list of " + std::to_string(o.boards.size()) + " boards";
  json all = json::array();
  std::vector<sm::board::SweepPoint> plot;
  SweepFiles files(xlabel);
  const bool analytic = o.mode == "analytic";
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!analytic) std::fprintf(stderr, "  sweep point %s ...\n", points[i].label.c_str());
    json r = analytic ? analytic_point(points[i], o.frames) : run_any(points[i], o);
    r["label"] = points[i].label;
    sm::board::SweepPoint sp{points[i].label, {}, {}, lowest[i].fps, lowest[i].name};
    files.add(r, lowest[i], sp);
    plot.push_back(sp);
    all.push_back(r);
  }
  json check;
  if (analytic) check = check_analytic(points, o, all, files.table);
  if (files.failed > 0) {
    files.table << files.failed << " of " << points.size()
                << " point(s) failed: see the status column\n";
  }
  const fs::path dir(o.out_dir);
  json summary{
      {"tool", "stereomachine sweep"}, {"board", board_name}, {"x", xlabel}, {"mode", o.mode},
      {"failed", files.failed},        {"points", all}};
  if (analytic) summary["analytic_check"] = check;
  sm::io::OutputTransaction out;  // all files or none
  out.add((dir / "sweep.txt").string(), files.table.str());
  out.add((dir / "sweep.csv").string(), files.csv.str());
  out.add((dir / "sweep.json").string(), summary.dump(2) + "\n");
  out.add_png((dir / "sweep.png").string(), sm::board::sweep_plot(board_name, xlabel, plot));
  out.commit();
  std::printf("%s  wrote %s, %s, %s, %s\n", files.table.str().c_str(), (dir / "sweep.txt").c_str(),
              (dir / "sweep.csv").c_str(), (dir / "sweep.json").c_str(),
              (dir / "sweep.png").c_str());
  return files.failed > 0 ? 1 : 0;
}

const sm::cli::Registrar kSweep(
    "sweep",
    "Run a list of boards or a grid of one board's fields (--set key=v1,v2,...) and write a table, "
    "JSON and a PNG plot of frame rate and Mpds/s against the swept parameter",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<SweepOptions>();
      sub.add_option("--board", o->boards, "board file(s): a list, or the base of a --set grid")
          ->required();
      sub.add_option("--set", o->sets, "grid axis key=v1,v2,... (e.g. matching.chains=1,2,4)");
      sub.add_option("--frames", o->frames,
                     "frames per point, 2..1000 (overrides board.frames; a rate needs 2 frames)")
          ->check(sm::cli::in_range(2, 1000));
      CLI::Option* q = sm::board::app::add_engine_options(sub, o->engine, o->quantum);
      sm::board::app::add_mode_option(sub, o->mode);
      sub.add_option("--seed", o->seed,
                     "seed of the random choices: the points an analytic sweep also simulates")
          ->capture_default_str();
      sub.add_option("-o,--out", o->out_dir, "output directory")
          ->capture_default_str()
          ->check(sm::cli::non_empty());
      return [o, q] {
        o->quantum_given = q->count() > 0;
        return cmd_sweep(*o);
      };
    });

}  // namespace
