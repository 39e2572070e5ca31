// SPDX-License-Identifier: MIT
// stereomachine sweep: runs a list of boards (--board A --board B ...) or a grid over one base
// board (--board BASE --set key=v1,v2,... [--set ...]) and writes a table, JSON and a PNG plot of
// frame rate and Mpds/s against the swept parameter. With the SystemC engine every point runs in
// a forked child (SystemC elaborates once per process); --engine direct runs them in-process.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "sim_common.hpp"
#include "sm/board/plot.hpp"
#include "sm/golden/pipeline.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using sm::cli::InputError;

struct SweepOptions {
  std::vector<std::string> boards, sets;
  int frames = 0;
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

json run_point(const Point& p, int frames, const std::string& engine, unsigned quantum) {
  sm::board::Board b = sm::board::app::load(p.board, p.kv);
  if (frames != 0) {
    b.frames = frames;
    sm::board::validate(b);
  }
  const sm::board::BoardInput in = sm::board::builtin_input(b);
  const sm::PipelineConfig config = sm::board::make_config(b, in);
  sm::board::install_rtl_units();
  sm::board::BoardSim sim(b, config, sm::digitize(in.cams));
  const sm::board::Report r = sm::board::app::run_engine(sim, engine, quantum);
  return r.to_json();
}

/// Runs one point in a child process; returns its report (or {"error": ...}).
json run_forked(const Point& p, int frames, const std::string& engine, unsigned quantum) {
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
  if (text.empty()) return json{{"error", "the simulation process died"}};
  return json::parse(text);
}

int cmd_sweep(const SweepOptions& o) {
  if (o.boards.empty()) throw InputError("--board: give at least one board file");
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
  // validate every point before running any (bad input: exit 2, nothing written)
  for (const Point& p : points) {
    sm::board::Board b = sm::board::app::load(p.board, p.kv);
    (void)b;
  }
  json all = json::array();
  std::vector<sm::board::SweepPoint> plot;
  std::ostringstream table;
  char line[512];
  std::snprintf(line, sizeof line, "%-20s %12s %10s %10s %10s %8s  %-10s %s\n", xlabel.c_str(),
                "cycles/frame", "frames/s", "Mpds/s", "ideal f/s", "ratio", "bit-exact",
                "bottleneck");
  table << line;
  for (const Point& p : points) {
    std::fprintf(stderr, "  sweep point %s ...\n", p.label.c_str());
    json r = o.engine != "direct" ? run_forked(p, o.frames, o.engine, o.quantum)
                                   : run_point(p, o.frames, o.engine, o.quantum);
    r["label"] = p.label;
    if (r.contains("error")) {
      std::snprintf(line, sizeof line, "%-20s error: %s\n", p.label.c_str(),
                    r["error"].get<std::string>().c_str());
    } else {
      std::snprintf(line, sizeof line, "%-20s %12.0f %10.2f %10.1f %10.2f %8.3f  %-10s %s\n",
                    p.label.c_str(), r["cycles_per_frame"].get<double>(), r["fps"].get<double>(),
                    r["mpds_per_s"].get<double>(), r["ideal"]["ideal_fps"].get<double>(),
                    r["ideal"]["ratio"].get<double>(), r["bit_exact"].get<bool>() ? "yes" : "no",
                    r["bottleneck"].get<std::string>().c_str());
      plot.push_back({p.label, r["fps"].get<double>(), r["mpds_per_s"].get<double>(),
                      r["ideal"]["ideal_fps"].get<double>()});
    }
    table << line;
    all.push_back(r);
  }
  const fs::path dir(o.out_dir);
  fs::create_directories(dir);
  sm::io::write_text_atomic((dir / "sweep.txt").string(), table.str());
  sm::io::write_text_atomic((dir / "sweep.json").string(), json{{"tool", "stereomachine sweep"}, {"x", xlabel}, {"points", all}}.dump(2) + "\n");
  sm::board::write_sweep_plot((dir / "sweep.png").string(), "stereomachine sweep", xlabel, plot);
  std::printf("%s  wrote %s, %s, %s\n", table.str().c_str(), (dir / "sweep.txt").c_str(),
              (dir / "sweep.json").c_str(), (dir / "sweep.png").c_str());
  for (const auto& r : all) {
    if (r.contains("error")) return 1;
  }
  return 0;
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
      sub.add_option("--frames", o->frames, "frames per point (overrides board.frames)");
      CLI::Option* q = sm::board::app::add_engine_options(sub, o->engine, o->quantum);
      sub.add_option("-o,--out", o->out_dir, "output directory")->capture_default_str();
      return [o, q] {
        o->quantum_given = q->count() > 0;
        return cmd_sweep(*o);
      };
    });

}  // namespace
