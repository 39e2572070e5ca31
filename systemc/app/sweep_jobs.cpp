// SPDX-License-Identifier: MIT
// --emit-jobs and --collect (sweep_jobs.hpp).
#include "sweep_jobs.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sm/sw/output.hpp"

namespace sm::sweep {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using cli::InputError;

/// A word for sh: single-quoted, a quote inside as '"'"'.
std::string sh_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\"'\"'") : std::string(1, c);
  return q + "'";
}

std::string job_dir(const fs::path& dir, std::size_t i) {
  char b[32];
  std::snprintf(b, sizeof b, "%04zu", i);
  return (dir / "points" / b).string();
}

/// The command line of job i: a one-board sweep of its own board file.
std::string job_command(const fs::path& dir, std::size_t i, const Options& o) {
  const std::string exe = fs::canonical("/proc/self/exe").string();
  std::string c = sh_quote(exe) + " sweep --board " + sh_quote(job_dir(dir, i) + "/board.yaml") +
                  " --engine " + sh_quote(o.engine);
  if (o.quantum_given) c += " --quantum " + std::to_string(o.quantum);
  if (o.frames) c += " --frames " + std::to_string(*o.frames);
  return c + " -o " + sh_quote(job_dir(dir, i) + "/out");
}

std::string slurm_script(const fs::path& dir, std::size_t n) {
  std::ostringstream s;
  s << "#!/bin/sh\n"
    << "# One array task per line of jobs.txt (written by stereomachine sweep --emit-jobs).\n"
    << "# Submit with: sbatch " << (dir / "slurm.sh").string() << "\n"
    << "#SBATCH --job-name=stereomachine-sweep\n"
    << "#SBATCH --array=1-" << n << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --output=" << (dir / "points" / "slurm-%A_%a.out").string() << "\n"
    << "exec sh -c \"$(sed -n \"${SLURM_ARRAY_TASK_ID}p\" " << sh_quote((dir / "jobs.txt").string())
    << ")\"\n";
  return s.str();
}

}  // namespace

int emit_jobs(const std::string& where, const Options& o, const std::vector<Job>& jobs) {
  if (o.mode == "analytic") {
    throw InputError(
        "--emit-jobs with --mode = 'analytic': analytic points need no jobs (run the "
        "sweep in one process)");
  }
  if (!o.requires.empty() || !o.pareto.empty() || o.jobs > 1) {
    throw InputError(std::string(!o.requires.empty() ? "--require"
                                 : !o.pareto.empty() ? "--pareto"
                                                     : "-j") +
                     " given with --emit-jobs: give it to --collect, which writes the results");
  }
  const fs::path dir = fs::absolute(where);
  sm::io::OutputTransaction out;
  json manifest{{"tool", "stereomachine sweep --emit-jobs"},
                {"sets", o.sets},
                {"seed", o.seed},
                {"engine", o.engine},
                {"quantum", o.quantum},
                {"quantum_given", o.quantum_given},
                {"frames", o.frames ? json(*o.frames) : json()},
                {"sample", o.sample ? json(*o.sample) : json()},
                {"jobs", jobs.size()}};
  json boards = json::array();
  for (std::size_t k = 0; k < o.boards.size(); ++k) {  // copies, under their own names
    const fs::path copy = dir / "boards" / std::to_string(k) / fs::path(o.boards[k]).filename();
    out.add(copy.string(), sm::board::app::read_text(o.boards[k]));
    boards.push_back(copy.string());
  }
  manifest["boards"] = boards;
  std::string lines;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    std::string text = sm::board::app::read_text(jobs[i].board);
    if (!jobs[i].kv.empty()) text = sm::board::apply_overrides(text, jobs[i].kv);
    out.add(job_dir(dir, i) + "/board.yaml", text);
    lines += job_command(dir, i, o) + "\n";
  }
  out.add((dir / "jobs.txt").string(), lines);
  out.add((dir / "slurm.sh").string(), slurm_script(dir, jobs.size()));
  out.add((dir / "jobs.json").string(), manifest.dump(2) + "\n");
  out.commit();
  std::printf(
      "stereomachine sweep: %zu job(s) in %s\n"
      "  run them with GNU parallel:  parallel -j 2 < %s\n"
      "  or across hosts:             parallel --sshloginfile HOSTS < %s\n"
      "  or as a Slurm array:         sbatch %s\n"
      "  then merge the results:      stereomachine sweep --collect %s -o DIR\n",
      jobs.size(), dir.c_str(), (dir / "jobs.txt").c_str(), (dir / "jobs.txt").c_str(),
      (dir / "slurm.sh").c_str(), dir.c_str());
  return 0;
}

Options collect_options(const std::string& where, const Options& given) {
  const fs::path f = fs::path(where) / "jobs.json";
  std::ifstream in(f);
  if (!in) {
    throw InputError("--collect = '" + where +
                     "' holds no jobs.json (write it with sweep --emit-jobs)");
  }
  json m;
  try {
    m = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError("--collect: " + f.string() + " is not JSON: " + e.what());
  }
  Options o = given;
  o.boards = m.at("boards").get<std::vector<std::string>>();
  o.sets = m.at("sets").get<std::vector<std::string>>();
  o.seed = m.at("seed").get<unsigned>();
  o.engine = m.at("engine").get<std::string>();
  o.quantum = m.at("quantum").get<unsigned>();
  o.quantum_given = m.at("quantum_given").get<bool>();
  o.frames = m["frames"].is_null() ? std::nullopt : std::optional<int>(m["frames"].get<int>());
  o.sample = m["sample"].is_null() ? std::nullopt : std::optional<int>(m["sample"].get<int>());
  o.mode = "simulate";
  o.collect.clear();
  return o;
}

std::vector<json> collect_reports(const std::string& where, std::size_t n) {
  const fs::path dir = fs::absolute(where);
  std::vector<json> out;
  std::ifstream lines(dir / "jobs.txt");
  for (std::size_t i = 0; i < n; ++i) {
    std::string cmd;
    std::getline(lines, cmd);
    const fs::path f = fs::path(job_dir(dir, i)) / "out" / "sweep.json";
    std::ifstream in(f);
    json r;
    try {
      r = in ? json::parse(in).at("points").at(0) : json();
    } catch (const json::exception&) {
      r = json();
    }
    if (r.is_null()) {
      r = json{{"error", "no result: job " + std::to_string(i + 1) + " of jobs.txt did not write " +
                             f.string() + " (" + cmd + ")"}};
    }
    r.erase("status");  // set again from its figures
    out.push_back(r);
  }
  return out;
}

}  // namespace sm::sweep
