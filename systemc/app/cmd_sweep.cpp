// SPDX-License-Identifier: MIT
// stereomachine sweep: runs a list of boards (--board A --board B ...) or a grid over one base
// board (--board BASE --set key=v1,v2,... [--set ...]) and writes a table, JSON and a PNG plot of
// frame rate and Mpds/s against the swept parameter. With the SystemC engine every point runs in
// a forked child (SystemC elaborates once per process); --engine direct runs them in-process.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "sim_common.hpp"
#include "sm/board/plot.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/sw/output.hpp"
#include "sm/sw/plot.hpp"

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

/// Runs one point in a child process; returns its report (or {"error": ...}).
json run_forked(const Point& p, std::optional<int> frames, const std::string& engine, unsigned quantum) {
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
      out = json{{"error", "out of memory (the estimate is " +
                               sm::board::app::gib(sm::board::memory_estimate(point_board(p, frames))) +
                               ")"}}.dump();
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

int cmd_sweep(const SweepOptions& o) {
  if (o.boards.empty()) throw InputError("--board: give at least one board file");
  if (o.frames && *o.frames < 2) {
    throw InputError("--frames = " + std::to_string(*o.frames) +
                     " is below 2: a sweep measures frame rates, which need at least 2 frames");
  }
  sm::board::app::check_engine(o.engine, o.quantum, o.quantum_given);
  std::vector<Point> points;
  std::string xlabel = "board";
  if (o.sets.empty()) {
    for (const auto& f : o.boards) {
      points.push_back(Point{fs::path(f).stem().string(), f, {}});
    }
  } else {
    if (o.boards.size() != 1) throw InputError("--set (a grid) takes exactly one --board (the base)");
    // cartesian grid over every --set key=v1,v2,...
    std::vector<std::pair<std::string, std::vector<std::string>>> axes;
    for (const auto& s : o.sets) {
      const auto eq = s.find('=');
      if (eq == std::string::npos || eq == 0) throw InputError("--set '" + s + "' is not key=v1,v2,...");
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
  }
  // check every point before running any (bad input: exit 2, nothing written)
  std::string board_name;
  std::vector<sm::board::Bound> lowest;  // per point, known without running it
  for (const Point& p : points) {
    const sm::board::Board b = point_board(p, o.frames);
    board_name = b.name;
    lowest.push_back(sm::board::board_bounds(b).lowest());
  }
  if (o.boards.size() > 1) board_name = "list of " + std::to_string(o.boards.size()) + " boards";
  const fs::path dir(o.out_dir);
  json all = json::array();
  std::vector<sm::board::SweepPoint> plot;
  std::ostringstream table, csv;
  char line[1024];
  std::snprintf(line, sizeof line, "%-20s %-7s %12s %10s %10s %10s %-9s %7s  %-9s %s\n",
                xlabel.c_str(), "status", "cycles/frame", "frames/s", "Mpds/s", "bound f/s",
                "limit", "ratio", "bit-exact", "bottleneck / error");
  table << line;
  csv << "label,status,cycles_per_frame,fps,mpds_per_s,bound_fps,limit,ratio,bit_exact,"
         "bottleneck,error\n";
  int failed = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    std::fprintf(stderr, "  sweep point %s ...\n", p.label.c_str());
    json r;
    if (o.engine != "direct") {
      r = run_forked(p, o.frames, o.engine, o.quantum);
    } else {
      try {
        r = run_point(p, o.frames, o.engine, o.quantum);
      } catch (const std::exception& e) {
        r = json{{"error", e.what()}};
      }
    }
    r["label"] = p.label;
    sm::board::SweepPoint sp{p.label, {}, {}, lowest[i].fps, lowest[i].name};
    const bool ok = !r.contains("error") && r["bit_exact"].get<bool>();
    r["status"] = ok ? "ok" : "failed";
    if (r.contains("error")) {
      ++failed;
      r["bound_fps"] = lowest[i].fps;
      r["limit"] = lowest[i].name;
      const std::string err = r["error"].get<std::string>();
      std::snprintf(line, sizeof line, "%-20s %-7s %12s %10s %10s %10.2f %-9s %7s  %-9s error: %s\n",
                    p.label.c_str(), "failed", "-", "-", "-", lowest[i].fps,
                    lowest[i].name.c_str(), "-", "-", err.c_str());
      csv << csv_field(p.label) << ",failed,,,," << lowest[i].fps << "," << lowest[i].name
          << ",,,," << csv_field(err) << "\n";
    } else {
      if (!ok) {
        ++failed;
        r["error"] = "not bit-exact: " + std::to_string(r["mismatches"].get<std::uint64_t>()) +
                     " mismatches";
      }
      sp.fps = r["fps"].get<double>();
      sp.mpds = r["mpds_per_s"].get<double>();
      const double cpf = r["cycles_per_frame"].get<double>(), ratio = r["ratio"].get<double>();
      const std::string bn = r["bottleneck"].get<std::string>();
      const std::string err = ok ? "" : r["error"].get<std::string>();
      std::snprintf(line, sizeof line, "%-20s %-7s %12.0f %10.2f %10.1f %10.2f %-9s %7.3f  %-9s %s\n",
                    p.label.c_str(), ok ? "ok" : "failed", cpf, *sp.fps, *sp.mpds, *sp.bound_fps,
                    sp.limit.c_str(), ratio, r["bit_exact"].get<bool>() ? "yes" : "no",
                    ok ? bn.c_str() : err.c_str());
      csv << csv_field(p.label) << "," << (ok ? "ok" : "failed") << "," << cpf << "," << *sp.fps
          << "," << *sp.mpds << "," << *sp.bound_fps << "," << sp.limit << "," << ratio << ","
          << (r["bit_exact"].get<bool>() ? "yes" : "no") << "," << csv_field(bn) << ","
          << csv_field(err) << "\n";
    }
    table << line;
    plot.push_back(sp);
    all.push_back(r);
  }
  if (failed > 0) {
    table << failed << " of " << points.size() << " point(s) failed: see the status column\n";
  }
  fs::create_directories(dir);
  const json summary{{"tool", "stereomachine sweep"}, {"board", board_name}, {"x", xlabel},
                     {"failed", failed}, {"points", all}};
  sm::io::OutputTransaction out;  // all files or none
  out.add((dir / "sweep.txt").string(), table.str());
  out.add((dir / "sweep.csv").string(), csv.str());
  out.add((dir / "sweep.json").string(), summary.dump(2) + "\n");
  out.add((dir / "sweep.png").string(),
          sm::plot::png_bytes(sm::board::sweep_plot(board_name, xlabel, plot)));
  out.commit();
  std::printf("%s  wrote %s, %s, %s, %s\n", table.str().c_str(), (dir / "sweep.txt").c_str(),
              (dir / "sweep.csv").c_str(), (dir / "sweep.json").c_str(),
              (dir / "sweep.png").c_str());
  return failed > 0 ? 1 : 0;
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
                     "frames per point, >= 2 (overrides board.frames; a rate needs 2 frames)");
      CLI::Option* q = sm::board::app::add_engine_options(sub, o->engine, o->quantum);
      sub.add_option("-o,--out", o->out_dir, "output directory")->capture_default_str();
      return [o, q] {
        o->quantum_given = q->count() > 0;
        return cmd_sweep(*o);
      };
    });

}  // namespace
