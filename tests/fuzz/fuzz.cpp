// SPDX-License-Identifier: MIT
// The harness of the bad-input regression guard (fuzz.hpp).
#include "fuzz.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace sm::fuzz {

namespace {

/// Seconds a case may run before it counts as a hang (a sanitizer build is several times slower
/// than a release build; a healthy case takes well under a second there).
constexpr int kTimeoutSeconds = 120;

/// Output that no command may print, whatever its input.
const std::vector<std::string> kForbidden{"internal error", "[ WARN", "[ERROR", "Sanitizer",
                                          "runtime error:"};

std::string quote(const std::string& arg) {
  if (!arg.empty() && arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                            "0123456789_-+=.,/:@") == std::string::npos) {
    return arg;
  }
  std::string q = "'";
  for (char ch : arg) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

/// Runs `shell` with /bin/sh; returns the exit code (-1 when a signal ended it).
int shell_status(const std::string& shell) {
  const int status = std::system(shell.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);) out.push_back(l);
  return out;
}

/// The files left anywhere under `dir` (relative paths).
std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    out.push_back(fs::relative(e.path(), dir).string() + (e.is_directory() ? "/" : ""));
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// What is wrong with a case that ended with `code` and printed `output` (empty: nothing).
std::vector<std::string> problems(const Case& c, int code, const std::string& output,
                                  const fs::path& dir) {
  std::vector<std::string> p;
  if (code == 124 || code == 137) {
    p.push_back("did not finish within " + std::to_string(kTimeoutSeconds) + " s");
  } else if (code != 0 && code != 2) {
    p.push_back("exit code " + std::to_string(code) + " (only 0 or 2 are allowed)");
  }
  if (c.expect == Expect::kTwo && code == 0) p.push_back("accepted (exit 0): must be refused");
  for (const std::string& f : kForbidden) {
    if (output.find(f) != std::string::npos) p.push_back("prints '" + f + "'");
  }
  if (code != 2) return p;
  bool error_line = false, named = c.field.empty();
  for (const std::string& l : lines_of(output)) {
    if (l.rfind("error: ", 0) != 0) continue;
    error_line = true;
    for (const char sep : {'-', '_', ' '}) {  // --log-sigma may be named log_sigma
      std::string f = c.field;
      std::replace(f.begin(), f.end(), '-', sep);
      named = named || l.find(f) != std::string::npos;
    }
  }
  if (!error_line) p.push_back("exit 2 without an 'error: ' line");
  if (error_line && !named) p.push_back("the error does not name '" + c.field + "'");
  const std::vector<std::string> left = files_under(dir);
  if (!left.empty()) {
    std::string list;
    for (const std::string& f : left) list += " " + f;
    p.push_back("exit 2 but wrote" + list);
  }
  return p;
}

/// The first `n` lines of `text`, indented, with a note of how many were left out.
std::string head(const std::string& text, std::size_t n) {
  const std::vector<std::string> l = lines_of(text);
  std::string out;
  for (std::size_t i = 0; i < std::min(n, l.size()); ++i) out += "    | " + l[i] + "\n";
  if (l.size() > n) out += "    | ... (" + std::to_string(l.size() - n) + " more lines)\n";
  return out;
}

}  // namespace

std::uint32_t seed() {
  const char* env = std::getenv("SM_FUZZ_SEED");
  return env && *env ? static_cast<std::uint32_t>(std::strtoul(env, nullptr, 10)) : 20261222u;
}

std::size_t scaled(std::size_t n) {
  const char* env = std::getenv("SM_FUZZ_SCALE");
  const double scale = env && *env ? std::strtod(env, nullptr) : 1.0;
  REQUIRE(scale > 0);
  REQUIRE(scale <= 1);
  return std::max<std::size_t>(1, static_cast<std::size_t>(static_cast<double>(n) * scale + 0.5));
}

std::string command_line(const std::vector<std::string>& args) {
  std::string cmd = quote(SM_CLI);
  for (const std::string& a : args) cmd += " " + quote(a);
  return cmd;
}

Runner::Runner(fs::path root, std::string label)
    : root_(std::move(root)), label_(std::move(label)) {
  fs::create_directories(root_);
}

int Runner::run(const Case& c) {
  const fs::path dir = root_ / ("case" + std::to_string(cases_++));
  const fs::path log = root_ / "output.txt";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cmd = command_line(c.args);
  const auto t0 = std::chrono::steady_clock::now();
  const int code = shell_status("cd " + quote(dir.string()) + " && timeout -k 5 " +
                                std::to_string(kTimeoutSeconds) + " " + cmd + " > " +
                                quote(log.string()) + " 2>&1 < /dev/null");
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string output = read_text(log);
  const std::vector<std::string> p = problems(c, code, output, dir);
  if (!p.empty()) {
    const std::string repro =
        "mkdir -p " + quote(dir.string()) + " && cd " + quote(dir.string()) + " && " + cmd;
    std::string verdict = "exit " + std::to_string(code) + ":";
    for (const std::string& s : p) verdict += " " + s + ";";
    const std::vector<std::string> l = lines_of(output);
    const std::string first = l.empty() ? std::string("(none)") : l.front();
    failures_.push_back("[" + label_ + "] " + c.what + "\n  $ " + repro + "\n  " + verdict + "\n" +
                        head(output, 8));
    findings_.push_back("[" + label_ + "] " + c.what + " | " + verdict + " | first line: " + first +
                        " | $ " + cmd);
  }
  fs::remove_all(dir);
  return code;
}

void Runner::require_ok(const std::vector<std::string>& args) {
  const fs::path log = root_ / "output.txt";
  const std::string cmd = command_line(args);
  const fs::path dir = root_ / "base";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int code = shell_status("cd " + quote(dir.string()) + " && " + cmd + " > " +
                                quote(log.string()) + " 2>&1 < /dev/null");
  INFO("the harness's own base command line must run: cd " << dir.string() << " && " << cmd << "\n"
                                                           << read_text(log));
  REQUIRE(code == 0);
  fs::remove_all(dir);
}

std::string Runner::summary() const {
  std::ostringstream os;
  os << "fuzz " << label_ << ": " << cases_ << " cases (scale " << scaled(1000) / 1000.0 << "), "
     << failures_.size() << " failing, seed " << seed() << ", " << static_cast<int>(seconds_ + 0.5)
     << " s";
  return os.str();
}

void report(const Runner& r, const fs::path& inputs) {
  std::cout << r.summary() << std::endl;
  if (r.failures().empty()) {
    fs::remove_all(inputs);
  } else {
    std::cout << "  the inputs of the failing cases are kept in " << inputs.string() << std::endl;
  }
  const char* findings = std::getenv("SM_FUZZ_FINDINGS");
  if (findings && *findings && !r.failures().empty()) {
    std::ofstream os(findings, std::ios::app);
    for (const std::string& f : r.findings()) os << f << "\n";
  }
  for (const std::string& f : r.failures()) FAIL_CHECK(f);
  CHECK(r.failures().empty());
}

std::vector<std::string> subcommands(const std::vector<std::string>& path) {
  std::vector<std::string> args = path;
  args.push_back("--help");
  const fs::path log = fs::temp_directory_path() / ("sm_fuzz_help_" + std::to_string(getpid()));
  shell_status(command_line(args) + " > " + quote(log.string()) + " 2>&1");
  std::vector<std::string> out;
  bool in = false;
  for (const std::string& l : lines_of(read_text(log))) {
    if (!l.empty() && l[0] != ' ') in = l == "Subcommands:";
    if (in && l.size() > 2 && l.rfind("  ", 0) == 0 && l[2] != ' ') {
      out.push_back(l.substr(2, l.find(' ', 2) - 2));
    }
  }
  fs::remove(log);
  return out;
}

/// One option line of CLI11's help (`  -d,--disparities INT:[1, 256]=32  planes ...`); `next` is
/// the line after it, which holds the description when the names and type fill the column.
HelpOption parse_option(const std::string& l, const std::string& next) {
  static const std::regex form(R"(^  (\S+)(?: ([A-Z]+)(?::\[([^,\]]+), ([^\]]+)\])?\S*)?(.*)$)");
  HelpOption o;
  std::smatch m;
  if (!std::regex_match(l, m, form)) return o;
  const std::string names = m[1].str();
  const std::size_t long_at = names.find("--");
  o.name = long_at == std::string::npos ? names.substr(0, names.find(',')) : names.substr(long_at);
  o.type = m[2].str();
  if (m[3].matched) {
    o.lo = std::strtod(m[3].str().c_str(), nullptr);
    o.hi = std::strtod(m[4].str().c_str(), nullptr);
  }
  const std::size_t text = l.size() > 30 && l[29] == ' ' ? 30 : std::string::npos;
  const bool wrapped = text == std::string::npos && next.rfind(std::string(30, ' '), 0) == 0;
  o.help = wrapped ? next.substr(30) : text == std::string::npos ? "" : l.substr(text);
  return o;
}

std::vector<HelpOption> options(const std::vector<std::string>& path) {
  std::vector<std::string> args = path;
  args.push_back("--help");
  const fs::path log = fs::temp_directory_path() / ("sm_fuzz_help_" + std::to_string(getpid()));
  shell_status(command_line(args) + " > " + quote(log.string()) + " 2>&1");
  const std::vector<std::string> lines = lines_of(read_text(log));
  fs::remove(log);
  std::vector<HelpOption> out;
  bool in = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (!l.empty() && l[0] != ' ') in = l == "Options:";
    if (!in || l.rfind("  -", 0) != 0) continue;
    HelpOption o = parse_option(l, i + 1 < lines.size() ? lines[i + 1] : "");
    if (!o.name.empty() && o.name != "--help") out.push_back(o);
  }
  return out;
}

bool numeric(const std::string& type) {
  for (const char* t : {"INT", "UINT", "FLOAT", "NUMBER", "DOUBLE", "FLOAT:POSITIVE"}) {
    if (type == t) return true;
  }
  return false;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sm_fuzz_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_texture(const fs::path& file, int w, int h, int shift, std::uint32_t salt) {
  REQUIRE(shift >= 0);
  REQUIRE(shift <= 16);
  cv::RNG g(seed() * 2654435761u + salt);
  cv::Mat wide(h, w + 16, CV_8UC3);
  g.fill(wide, cv::RNG::UNIFORM, 0, 256);
  cv::imwrite(file.string(), wide(cv::Rect(shift, 0, w, h)).clone());
}

std::string shrink_rig(const std::string& text, int f) {
  std::istringstream is(text);
  std::string out;
  const std::regex size(R"(^(\s*(?:- )?(?:width|height): )(\d+)(.*)$)");
  const std::regex k(R"(^(\s*K: )\[\[(.*)\], \[(.*)\], \[(.*)\]\](.*)$)");
  auto scaled_row = [f](const std::string& row) {
    std::istringstream rs(row);
    std::string v, res;
    for (char sep = 0; std::getline(rs, v, ','); sep = ',') {
      std::ostringstream os;
      os.precision(17);
      os << std::stod(v) / f;
      res += (sep ? ", " : "") + os.str();
    }
    return "[" + res + "]";
  };
  for (std::string l; std::getline(is, l);) {
    std::smatch m;
    if (std::regex_match(l, m, size)) {
      l = m[1].str() + std::to_string(std::stoi(m[2].str()) / f) + m[3].str();
    } else if (std::regex_match(l, m, k)) {
      l = m[1].str() + "[" + scaled_row(m[2].str()) + ", " + scaled_row(m[3].str()) + ", [" +
          m[4].str() + "]]" + m[5].str();
    }
    out += l + "\n";
  }
  return out;
}

std::string read_text(const fs::path& file) {
  std::ifstream is(file, std::ios::binary);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream os(file, std::ios::binary);
  os << text;
}

}  // namespace sm::fuzz
