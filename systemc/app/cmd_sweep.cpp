// SPDX-License-Identifier: MIT
// stereomachine sweep: runs a list of boards (--board A --board B ...) or a grid over one base
// board (--board BASE --set key=v1,v2,... [--set ...]) and writes a table, JSON and a PNG plot of
// frame rate and Mpds/s against the swept parameter; with -o DIR also sweep.csv / sweep.jsonl
// (every figure of every point), --sample N over ranges, --require constraints, a --pareto front
// and its scatter plot, --mode analytic, -j N points at once, and --emit-jobs / --collect for
// GNU parallel or Slurm. With the SystemC engines every point runs in a forked child (SystemC
// elaborates once per process); --engine direct runs them in-process (in threads with -j).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <atomic>
#include <mutex>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "sim_common.hpp"
#include "opencv2/core.hpp"
#include "sm/board/analytic.hpp"
#include "sm/board/plot.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/output.hpp"
#include "sweep_jobs.hpp"
#include "sweep_quality.hpp"
#include "sweep_results.hpp"
#include "sweep_spec.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using sm::cli::InputError;

using SweepOptions = sm::sweep::Options;

struct Point {
  std::string label;
  std::string board;
  std::vector<std::pair<std::string, std::string>> kv;
  sm::board::Board loaded;  ///< the board with kv applied, checked once (make_plan)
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

json run_point(const Point& p, const std::string& engine, unsigned quantum) {
  const auto t0 = std::chrono::steady_clock::now();
  const sm::board::Board& b = p.loaded;
  sm::board::BoardSim sim(b, sm::board::builtin_frame_data(b));  // RTL units installed before
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const sm::board::Report r = sm::board::app::run_engine(sim, engine, quantum);
  json j = r.to_json();
  j["setup_s"] = setup;  // the scene, golden data and board (shared data: often none of it)
  return j;
}

/// One point in analytic mode: the report's figures from the frame recurrence, no simulation.
json analytic_point(const Point& p) {
  const sm::board::Board& b = p.loaded;
  const sm::board::Analytic a = sm::board::analytic_frame(b);
  const sm::board::Bound& lowest = sm::board::board_bounds(b).lowest();
  json terms = json::array();
  for (const auto& t : a.terms) {
    terms.push_back({{"name", t.name}, {"cycles", t.cycles}, {"formula", t.formula}});
  }
  json cost = sm::board::analytic_cost(b, a).to_json();
  // no run: no activity, so no energy or power (docs/board.md "Analytic mode")
  for (const char* k : {"energy_mj_per_frame", "power_w"}) cost["total"][k] = nullptr;
  for (json& slot : cost["slots"]) slot["energy_mj_per_frame"] = nullptr;
  cost["estimate"] =
      "resources as docs/cost.md (FIFOs from the routes), no energy: analytic mode "
      "runs nothing";
  return json{{"mode", "analytic"},
              {"cost", cost},
              {"cycles_per_frame", a.cycles_per_frame},
              {"fps", a.fps},
              {"mpds_per_s", a.mpds},
              {"ratio", a.fps / lowest.fps},
              {"bottleneck", a.limit},
              {"analytic_terms", terms},
              {"not_modelled", a.not_modelled}};
}

/// Runs one point in a child process; returns its report (or {"error": ...}). The golden data
/// is computed here first, shared with the other points of the same input and inherited by the
/// child. Forks happen one at a time, never while another thread computes golden data: the child
/// inherits no lock held by another thread.
json run_forked(const Point& p, const std::string& engine, unsigned quantum) {
  static std::mutex fork_mutex;
  std::unique_lock<std::mutex> forking(fork_mutex);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    sm::board::prepared_frame_data(p.loaded);
  } catch (const std::exception& e) {
    return json{{"error", e.what()}};
  }
  const double shared_setup =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("sweep: pipe() failed");
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("sweep: fork() failed");
  forking.unlock();  // (the child's copy of the lock is never used again)
  if (pid == 0) {
    close(fd[0]);
    std::string out;
    try {
      out = run_point(p, engine, quantum).dump();
    } catch (const std::bad_alloc&) {
      const std::uint64_t need = sm::board::memory_estimate(p.loaded);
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
  json r = json::parse(text);
  if (r.contains("setup_s")) r["setup_s"] = r["setup_s"].get<double>() + shared_setup;
  return r;
}

/// The points: the listed boards, the grid of the --set axes over one base board, or --sample N
/// points drawn from them; `keys` gets the axis keys, `xlabel` the first (or "board").
std::vector<Point> sweep_points(const SweepOptions& o, std::vector<std::string>& keys,
                                std::string& xlabel) {
  std::vector<Point> points;
  xlabel = "board";
  if (o.sets.empty()) {
    if (o.sample) throw InputError("--sample = " + std::to_string(*o.sample) + " needs --set axes");
    for (const auto& f : o.boards) points.push_back(Point{fs::path(f).stem().string(), f, {}, {}});
    return points;
  }
  if (o.boards.size() != 1) throw InputError("--set (a grid) takes exactly one --board (the base)");
  std::vector<sm::sweep::Axis> axes;
  for (const auto& s : o.sets) {
    axes.push_back(sm::sweep::parse_axis(s));
    keys.push_back(axes.back().key);
  }
  xlabel = axes[0].key;
  const std::vector<sm::sweep::Draw> draws =
      o.sample ? sm::sweep::sample(axes, *o.sample, o.seed) : sm::sweep::grid(axes);
  for (const auto& d : draws) points.push_back(Point{d.label, o.boards[0], d.kv, {}});
  return points;
}

/// Runs one point: forked for the SystemC engines, in-process for direct; errors become
/// {"error": ...}.
json run_any(const Point& p, const SweepOptions& o) {
  if (o.engine != "direct") return run_forked(p, o.engine, o.quantum);
  try {
    return run_point(p, o.engine, o.quantum);
  } catch (const std::exception& e) {
    return json{{"error", e.what()}};
  }
}

/// The table of a sweep, one row per point with its status.
struct SweepFiles {
  std::ostringstream table;
  int failed = 0;

  explicit SweepFiles(const std::string& xlabel) {
    row(xlabel, "status", "cycles/frame", "frames/s", "Mpds/s", "bound f/s", "limit", "ratio",
        "bit-exact", "bottleneck / error", "", {"LUT", "BRAM36", "mJ/frame", "device"});
  }
  /// The table's cost columns of a report (docs/cost.md).
  static std::vector<std::string> cost_columns(const json& r) {
    if (!r.contains("cost")) return std::vector<std::string>(4);
    const json& t = r["cost"]["total"];
    const json& d = r["cost"]["device"];
    const std::string dev = d.is_null() ? "none" : d.get<std::string>();
    const auto v = [&t](const char* k, const char* f) {
      return t[k].is_null() ? std::string() : num(f, t[k].get<double>());
    };
    return {v("lut", "%.0f"), v("bram36", "%.1f"), v("energy_mj_per_frame", "%.4f"), dev};
  }
  void row(const std::string& a, const std::string& st, const std::string& cpf,
           const std::string& fps, const std::string& mpds, const std::string& bound,
           const std::string& limit, const std::string& ratio, const std::string& exact,
           const std::string& bottleneck, const std::string& error = "",
           std::vector<std::string> cost = {}) {
    const std::string why = error.empty() ? bottleneck : "error: " + error;
    cost.resize(4);
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%-20s %-7s %12s %10s %10s %10s %-9s %7s  %-9s %8s %8s %9s %-9s %s\n", a.c_str(),
                  st.c_str(), cpf.c_str(), fps.c_str(), mpds.c_str(), bound.c_str(), limit.c_str(),
                  ratio.c_str(), exact.c_str(), cost[0].c_str(), cost[1].c_str(), cost[2].c_str(),
                  cost[3].c_str(), why.c_str());
    table << line;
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
struct Plan;
std::vector<json> run_points(const Plan& pl, const SweepOptions& o,
                             const std::vector<std::size_t>& which);
const std::vector<Point>& plan_points(const Plan& pl);

json check_analytic(const Plan& pl, const SweepOptions& o, json& all, std::ostringstream& table) {
  const std::vector<Point>& points = plan_points(pl);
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
  const std::vector<json> reports = run_points(pl, o, idx);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const std::size_t i = idx[k];
    const json& r = reports[k];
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

/// What a sweep runs and keeps, all checked before the first point runs.
struct Plan {
  std::vector<Point> points;
  std::vector<std::string> keys;  ///< the --set keys
  std::string xlabel, board_name;
  std::vector<sm::board::Bound> lowest;  ///< per point, known without running it
  std::vector<std::string> columns;      ///< of sweep.csv / sweep.jsonl
  std::vector<sm::sweep::Require>
  requires;
  std::vector<std::pair<std::string, bool>> objectives;  ///< --pareto: column, maximise
  std::shared_ptr<sm::quality::Evaluator> quality;       ///< --quality (null: not given)
};

/// The --pareto objectives: comma-separated numeric columns, '-' in front to minimise.
std::vector<std::pair<std::string, bool>> parse_pareto(const std::string& spec,
                                                       const std::vector<std::string>& columns) {
  std::vector<std::pair<std::string, bool>> out;
  std::stringstream ss(spec);
  std::string item;
  const std::vector<std::string> text{"label",      "status", "mode",   "limit",  "bit_exact",
                                      "bottleneck", "error",  "device", "quality"};
  while (std::getline(ss, item, ',')) {
    const bool minimise = !item.empty() && item[0] == '-';
    const std::string c = minimise || (!item.empty() && item[0] == '+') ? item.substr(1) : item;
    if (std::find(columns.begin(), columns.end(), c) == columns.end() ||
        std::find(text.begin(), text.end(), c) != text.end()) {
      throw InputError("--pareto '" + spec + "': column = '" + c +
                       "' is not a numeric column of the sweep (e.g. fps, cycles_per_frame, "
                       "lut, bram36, power_w, energy_mj_per_frame, or a --set key)");
    }
    out.push_back({c, !minimise});
  }
  if (out.size() < 2) {
    throw InputError("--pareto = '" + spec + "' names " + std::to_string(out.size()) +
                     " objective(s): a front needs at least 2 (e.g. fps,-lut)");
  }
  return out;
}

Plan make_plan(const SweepOptions& o) {
  if (o.boards.empty()) throw InputError("--board: give at least one board file");
  sm::board::app::check_engine(o.engine, o.quantum, o.quantum_given);
  sm::board::app::check_mode(o.mode);
  Plan pl;
  pl.points = sweep_points(o, pl.keys, pl.xlabel);
  if (pl.points.empty()) throw InputError("sweep: no points");
  std::uint64_t largest = 0;    // the memory of the largest point
  for (Point& p : pl.points) {  // bad input: exit 2 before any point runs
    p.loaded = point_board(p, o.frames);
    const sm::board::Board& b = p.loaded;
    largest = std::max(largest, sm::board::memory_estimate(b));
    pl.board_name = b.name;
    pl.lowest.push_back(sm::board::board_bounds(b).lowest());
    if (o.jobs > 1 && o.engine == "direct") {
      for (const sm::board::Slot& s : b.slots) {
        if (s.impl == "rtl") {
          throw InputError("-j = " + std::to_string(o.jobs) + " with --engine direct: slot " +
                           s.name + " (" + p.label + ") is impl: rtl, and Verilated models " +
                           "share one global context; use a systemc engine (forked points)");
        }
      }
    }
  }
  const std::uint64_t have = sm::board::memory_available();
  if (o.mode != "analytic" && o.jobs > 1 && largest * std::uint64_t(o.jobs) > have) {
    throw InputError("-j = " + std::to_string(o.jobs) + ": " + std::to_string(o.jobs) +
                     " points at once may need " + sm::board::app::gib(largest * o.jobs) +
                     " (the largest point " + sm::board::app::gib(largest) + " each) but only " +
                     sm::board::app::gib(have) + " is available; give a smaller -j");
  }
  if (o.boards.size() > 1) pl.board_name = "list of " + std::to_string(o.boards.size()) + " boards";
  pl.columns = {"label", "status"};
  for (const auto& k : pl.keys) pl.columns.push_back(k);
  for (const auto& c : sm::sweep::figure_columns()) pl.columns.push_back(c);
  if (!o.quality.empty()) {
    try {  // read once, before any point runs
      pl.quality = std::make_shared<sm::quality::Evaluator>(
          sm::quality::load(o.quality),
          static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 256u)));
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    for (const auto& c : sm::sweep::quality_columns()) pl.columns.push_back(c);
  }
  for (const auto& r : o.requires) pl.requires.push_back(sm::sweep::parse_require(r, pl.columns));
  if (!o.pareto.empty()) {
    pl.objectives = parse_pareto(o.pareto, pl.columns);
    pl.columns.push_back("pareto");
  }
  return pl;
}

/// Runs points `which` of the plan, -j at a time (threads; each SystemC point in its own
/// forked child); their reports in the order of `which`.
std::vector<json> run_points(const Plan& pl, const SweepOptions& o,
                             const std::vector<std::size_t>& which) {
  sm::board::install_rtl_units();  // once, before any thread
  std::vector<json> out(which.size());
  // run the points of one input one after the other (each input's golden data is computed once
  // and kept while they run); the reports keep the order of `which`
  std::vector<std::string> keys;
  for (std::size_t i : which) keys.push_back(sm::board::frame_data_key(pl.points[i].loaded));
  std::vector<std::size_t> order(which.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return keys[a] < keys[b]; });
  std::atomic<std::size_t> next{0};
  std::mutex log;
  const auto worker = [&] {
    for (std::size_t n = next++; n < order.size(); n = next++) {
      const std::size_t k = order[n];
      {
        std::lock_guard<std::mutex> lock(log);
        std::fprintf(stderr, "  sweep point %s ...\n", pl.points[which[k]].label.c_str());
      }
      out[k] = run_any(pl.points[which[k]], o);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(o.jobs, int(which.size())); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return out;
}

/// Marks the Pareto front of the kept rows (column "pareto") and returns the scatter plot.
cv::Mat mark_pareto(const Plan& pl, std::vector<json>& rows, std::ostringstream& table) {
  std::vector<std::vector<double>> v;
  std::vector<bool> maximise;
  for (const auto& ob : pl.objectives) maximise.push_back(ob.second);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const json& r : rows) {
    std::vector<double> p;
    for (const auto& ob : pl.objectives) {
      p.push_back(r[ob.first].is_number() ? r[ob.first].get<double>() : nan);
    }
    v.push_back(p);
  }
  const std::vector<bool> front = sm::board::pareto_front(v, maximise);
  std::vector<sm::board::ScatterPoint> pts;
  std::string names;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i]["pareto"] = bool(front[i]);
    pts.push_back({v[i][0], v[i][1], rows[i]["label"].get<std::string>(), bool(front[i])});
    if (front[i]) names += (names.empty() ? "" : ", ") + rows[i]["label"].get<std::string>();
  }
  table << "Pareto front (" << pl.objectives.size()
        << " objectives): " << std::count(front.begin(), front.end(), true) << " of " << rows.size()
        << " point(s): " << names << "\n";
  const auto axis = [](const std::pair<std::string, bool>& ob) {
    const std::string u = sm::sweep::column_unit(ob.first);
    return ob.first + (u.empty() ? "" : " (" + u + ")") +
           (ob.second ? ", higher is better" : ", lower is better");
  };
  std::string title, keys;
  for (const auto& ob : pl.objectives) {
    title += (title.empty() ? "" : ", ") + std::string(ob.second ? "" : "-") + ob.first;
  }
  for (const auto& k : pl.keys) keys += (keys.empty() ? "" : "/") + k.substr(k.rfind('.') + 1);
  if (!keys.empty()) title += "; labels " + keys;
  return sm::board::pareto_plot(pl.board_name, title, axis(pl.objectives[0]),
                                axis(pl.objectives[1]), pts);
}

/// The rows that meet every --require; the others are marked in their reports.
std::vector<std::size_t> kept_points(const Plan& pl, std::vector<json>& rows, json& all,
                                     std::ostringstream& table) {
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::string failed;
    for (const auto& r : pl.requires) {
      if (failed.empty() && !sm::sweep::meets(r, rows[i])) failed = r.spec;
    }
    if (failed.empty()) {
      kept.push_back(i);
    } else {
      all[i]["dropped_by"] = failed;
    }
  }
  if (!pl.requires.empty()) {
    table << rows.size() - kept.size() << " of " << rows.size()
          << " point(s) dropped by --require (not in sweep.csv, sweep.jsonl or the plots)\n";
  }
  return kept;
}

/// Where the points' time went (wall seconds summed over the points, each in its own thread or
/// process): set-up (scene, golden data, board; shared between points with the same input),
/// simulation and quality. Nothing for points without a run (analytic mode, collected jobs).
void time_line(const json& all, const sm::quality::Evaluator* quality, double quality_s,
               std::ostringstream& table) {
  double setup = 0, sim = 0;
  int n = 0;
  for (const json& r : all) {
    if (!r.contains("setup_s") || !r.contains("simulation")) continue;
    setup += r["setup_s"].get<double>();
    sim += r["simulation"]["wall_s"].get<double>();
    ++n;
  }
  if (n == 0) return;
  const double total = setup + sim + quality_s;
  char line[256];
  std::snprintf(line, sizeof line,
                "time summed over %d point(s): set-up %.1f s (%.1f %%), simulation %.1f s", n,
                setup, total > 0 ? 100 * setup / total : 0.0, sim);
  table << line;
  if (quality != nullptr) {
    std::snprintf(line, sizeof line, ", quality %.1f s (%d distinct pipeline(s) scored on %s)",
                  quality_s, quality->computed(), quality->set().name.c_str());
    table << line;
  }
  table << "\n";
}

/// The table, rows, constraints, front and every output file of a run (or collected) sweep.
const std::vector<Point>& plan_points(const Plan& pl) { return pl.points; }

int finish(const Plan& pl, const SweepOptions& o, std::vector<json> reports) {
  json all = json::array();
  SweepFiles files(pl.xlabel);
  std::vector<sm::board::SweepPoint> plot_all;
  for (std::size_t i = 0; i < pl.points.size(); ++i) {
    json& r = reports[i];
    r["label"] = pl.points[i].label;
    sm::board::SweepPoint sp{pl.points[i].label, {}, {}, pl.lowest[i].fps,
                             pl.lowest[i].name,  {}, {}};
    const auto& kv = pl.points[i].kv;
    if (!kv.empty()) sp.x = kv[0].second;
    for (std::size_t k = 1; k < kv.size(); ++k) {
      sp.series +=
          (k > 1 ? " " : "") + kv[k].first.substr(kv[k].first.rfind('.') + 1) + "=" + kv[k].second;
    }
    files.add(r, pl.lowest[i], sp);
    plot_all.push_back(sp);
    all.push_back(r);
  }
  json check;
  if (o.mode == "analytic") check = check_analytic(pl, o, all, files.table);
  if (files.failed > 0) {
    files.table << files.failed << " of " << pl.points.size()
                << " point(s) failed: see the status column\n";
  }
  std::vector<json> rows;
  double quality_s = 0;
  for (std::size_t i = 0; i < pl.points.size(); ++i) {
    rows.push_back(sm::sweep::make_row(all[i], pl.points[i].kv));
    if (pl.quality) {
      const auto t0 = std::chrono::steady_clock::now();
      sm::sweep::add_quality(rows.back(), *pl.quality, pl.points[i].loaded);
      quality_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  }
  time_line(all, pl.quality.get(), quality_s, files.table);
  const std::vector<std::size_t> kept = kept_points(pl, rows, all, files.table);
  std::vector<json> kept_rows;
  std::vector<sm::board::SweepPoint> plot;
  for (std::size_t i : kept) {
    kept_rows.push_back(rows[i]);
    plot.push_back(plot_all[i]);
  }
  const fs::path dir(o.out_dir);
  sm::io::OutputTransaction out;  // all files or none
  std::vector<std::string> wrote{"sweep.txt", "sweep.csv", "sweep.jsonl", "sweep.json"};
  if (!pl.objectives.empty() && !kept_rows.empty()) {
    out.add_png((dir / "sweep_pareto.png").string(), mark_pareto(pl, kept_rows, files.table));
    wrote.push_back("sweep_pareto.png");
  }
  if (!plot.empty()) {
    out.add_png((dir / "sweep.png").string(),
                sm::board::sweep_plot(pl.board_name, pl.xlabel, plot));
    wrote.push_back("sweep.png");
  }
  json summary{
      {"tool", "stereomachine sweep"}, {"board", pl.board_name}, {"x", pl.xlabel}, {"mode", o.mode},
      {"failed", files.failed},        {"points", all}};
  if (o.mode == "analytic") summary["analytic_check"] = check;
  out.add((dir / "sweep.txt").string(), files.table.str());
  out.add((dir / "sweep.csv").string(), sm::sweep::to_csv(pl.columns, kept_rows));
  out.add((dir / "sweep.jsonl").string(), sm::sweep::to_jsonl(pl.columns, kept_rows));
  out.add((dir / "sweep.json").string(), summary.dump(2) + "\n");
  out.commit();
  std::string list;
  for (const auto& w : wrote) list += (list.empty() ? "" : ", ") + (dir / w).string();
  std::printf("%s  wrote %s\n", files.table.str().c_str(), list.c_str());
  return files.failed > 0 ? 1 : 0;
}

int cmd_sweep(const SweepOptions& o) {
  if (!o.collect.empty()) {
    SweepOptions c = sm::sweep::collect_options(o.collect, o);
    const Plan pl = make_plan(c);
    return finish(pl, c, sm::sweep::collect_reports(o.collect, pl.points.size()));
  }
  const Plan pl = make_plan(o);
  if (!o.emit_jobs.empty()) {
    std::vector<sm::sweep::Job> jobs;
    for (const Point& p : pl.points) jobs.push_back({p.label, p.board, p.kv});
    return sm::sweep::emit_jobs(o.emit_jobs, o, jobs);
  }
  std::vector<std::size_t> all(pl.points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<json> reports;
  if (o.mode == "analytic") {
    for (const Point& p : pl.points) reports.push_back(analytic_point(p));
  } else {
    reports = run_points(pl, o, all);
  }
  return finish(pl, o, std::move(reports));
}

/// The options that choose the points and what is kept of them.
void add_point_options(CLI::App& sub, SweepOptions& o) {
  sub.add_option("--set", o.sets,
                 "axis key=v1,v2,... (a list), key=a..b (the integers a to b) or key=x.x..y.y "
                 "(reals, --sample only); repeat for more axes: their grid, or --sample N of it")
      ->type_name("KEY=VALUES");
  sub.add_option("--sample", o.sample,
                 "N points drawn at random from the --set axes (each uniformly from its list or "
                 "range, N distinct ones or every combination if fewer), instead of the grid")
      ->check(sm::cli::in_range(1, 1000000));
  sub.add_option("--seed", o.seed,
                 "seed of --sample and of the points an analytic sweep also simulates")
      ->capture_default_str()
      ->check(sm::cli::in_range(0, 4294967295.0));
  sub.add_option("--require", o.requires,
                 "keep only points with COLUMN OP VALUE, OP one of >=, <=, >, <, == (e.g. "
                 "'fps>=30', 'lut<=63400', 'limit==camera'); any column of sweep.csv; repeat");
  sub.add_option("--pareto", o.pareto,
                 "mark the Pareto front over these numeric columns, '-' to minimise (e.g. "
                 "fps,-lut,-power_w): column pareto in sweep.csv/jsonl and sweep_pareto.png "
                 "(the first two objectives as x and y)");
  sub.add_option("--quality", o.quality,
                 "score each point's pipeline (cameras, disparities, window, LoG, compressor) "
                 "with the golden model on a data set with ground truth: tsukuba=DIR, aloe[=DIR] "
                 "(opencv-doc) or a data-set file (docs/formats.md); columns bad1, bad2, density, "
                 "mae_px, quality");
}

const sm::cli::Registrar kSweep(
    "sweep",
    "Run a list of boards, a grid of one board's fields (--set key=v1,v2,...) or a random sample "
    "of them (--sample N), simulated or analytic, on this machine (-j N) or as jobs for GNU "
    "parallel / Slurm (--emit-jobs, --collect); write a table, sweep.csv, sweep.jsonl, JSON, "
    "a plot of frame rate against the swept parameter and a Pareto plot",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<SweepOptions>();
      sub.add_option("--board", o->boards, "board file(s): a list, or the base of a --set grid");
      add_point_options(sub, *o);
      sub.add_option("--frames", o->frames,
                     "frames per point, 2..1000 (overrides board.frames; a rate needs 2 frames)")
          ->check(sm::cli::in_range(2, 1000));
      CLI::Option* q = sm::board::app::add_engine_options(sub, o->engine, o->quantum);
      sm::board::app::add_mode_option(sub, o->mode);
      sub.add_option("-j,--jobs", o->jobs,
                     "points run at once, 1..256: threads; every engine runs in parallel (the "
                     "SystemC engines each point in its own forked process, as SystemC "
                     "elaborates once per process; direct in threads, cycle models only)")
          ->capture_default_str()
          ->check(sm::cli::in_range(1, 256));
      sub.add_option("--emit-jobs", o->emit_jobs,
                     "write one job per point to DIR (its board file and command line), "
                     "DIR/jobs.txt for GNU parallel and DIR/slurm.sh for sbatch; run nothing")
          ->type_name("DIR");
      sub.add_option("--collect", o->collect,
                     "merge the results of the jobs in DIR (from --emit-jobs) into -o as an "
                     "in-process sweep would write them (--require, --pareto apply here)")
          ->type_name("DIR");
      sub.add_option("-o,--out", o->out_dir, "output directory")
          ->capture_default_str()
          ->check(sm::cli::non_empty());
      return [o, q] {
        o->quantum_given = q->count() > 0;
        if (o->collect.empty() && o->boards.empty()) {
          throw InputError("--board: give at least one board file (or --collect DIR)");
        }
        if (!o->collect.empty() && (!o->boards.empty() || !o->sets.empty())) {
          throw InputError("--collect = '" + o->collect +
                           "' takes its boards and --set axes from the jobs (give neither)");
        }
        return cmd_sweep(*o);
      };
    });

}  // namespace
