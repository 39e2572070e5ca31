// SPDX-License-Identifier: MIT
// A sweep beyond one machine (docs/board.md "Sweeps on many machines"): --emit-jobs DIR writes
// one self-contained job per point (its board file and a command line) with DIR/jobs.txt for
// GNU parallel and DIR/slurm.sh for a Slurm array; --collect DIR reads the jobs' results back.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_common.hpp"

namespace sm::sweep {

/// The options of `stereomachine sweep`.
struct Options {
  std::vector<std::string> boards, sets;
  std::optional<int> frames;  ///< --frames (not given: each board's own board.frames)
  std::string engine = "systemc-fused";
  unsigned quantum = sm::board::app::kDefaultQuantum;
  bool quantum_given = false;  ///< --quantum on the command line
  std::string out_dir = "out/sweep";
  std::string mode = "simulate";  ///< simulate or analytic (docs/board.md "Analytic mode")
  unsigned seed = 1;              ///< --sample's draws and the points an analytic sweep checks
  std::optional<int> sample;      ///< --sample N (not given: the grid)
  std::vector<std::string>
  requires;
  std::string pareto;     ///< --pareto objectives ("" not given)
  int jobs = 1;           ///< -j N
  std::string emit_jobs;  ///< --emit-jobs DIR ("" not given)
  std::string collect;    ///< --collect DIR ("" not given)
  std::string quality;    ///< --quality data set ("" not given; docs/formats.md)
};

/// One point as a job: its label, its board file and the --set overrides on it.
struct Job {
  std::string label, board;
  std::vector<std::pair<std::string, std::string>> kv;
};

/// Writes DIR/points/NNNN/board.yaml (the point's board, overrides applied) per job, DIR/jobs.txt
/// (one command line per job), DIR/slurm.sh (an array job over jobs.txt), DIR/jobs.json (what
/// --collect needs) and copies of the boards; all or nothing. Returns the exit code (0).
int emit_jobs(const std::string& dir, const Options& o, const std::vector<Job>& jobs);

/// The options of the sweep that --emit-jobs wrote to DIR, with --require, --pareto, -o and -j
/// from `given` (the --collect command line); InputError if DIR holds no jobs.json.
Options collect_options(const std::string& dir, const Options& given);

/// The report of each of the `n` jobs in DIR, in order; a job without a result is a failed
/// point whose error names the job and its command line.
std::vector<nlohmann::json> collect_reports(const std::string& dir, std::size_t n);

}  // namespace sm::sweep
