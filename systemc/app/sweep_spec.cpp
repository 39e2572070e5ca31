// SPDX-License-Identifier: MIT
// --set axes, the grid and random samples of them, --require constraints (sweep_spec.hpp).
#include "sweep_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <sstream>

#include "command.hpp"

namespace sm::sweep {
namespace {

using cli::InputError;

/// A number of a range end, or nothing.
std::optional<double> number(const std::string& t) {
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string real_text(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

Axis parse_axis(const std::string& set) {
  const auto eq = set.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == set.size()) {
    throw InputError("--set = '" + set + "' is not key=v1,v2,... or key=a..b");
  }
  Axis a;
  a.key = set.substr(0, eq);
  const std::string spec = set.substr(eq + 1);
  const auto dots = spec.find("..");
  if (dots != std::string::npos && spec.find(',') == std::string::npos) {
    const std::string x = spec.substr(0, dots), y = spec.substr(dots + 2);
    const std::optional<double> lo = number(x), hi = number(y);
    if (!lo || !hi || *hi < *lo) {
      throw InputError("--set " + a.key + " = '" + spec +
                       "' is not a range a..b of two finite numbers with a <= b");
    }
    a.lo = *lo;
    a.hi = *hi;
    const bool real = (x + y).find_first_of(".eE") != std::string::npos;
    if (real) {
      a.real_range = true;
      return a;
    }
    if (*hi - *lo > 1e6) {
      throw InputError("--set " + a.key + " = '" + spec + "' has more than 10^6 values");
    }
    for (long v = long(*lo); v <= long(*hi); ++v) a.values.push_back(std::to_string(v));
    return a;
  }
  std::stringstream ss(spec);
  std::string v;
  while (std::getline(ss, v, ',')) {
    if (v.empty()) throw InputError("--set " + a.key + " = '" + spec + "' has an empty value");
    a.values.push_back(v);
  }
  return a;
}

std::vector<Draw> grid(const std::vector<Axis>& axes) {
  std::size_t total = 1;
  for (const Axis& ax : axes) {
    if (ax.real_range) {
      throw InputError("--set " + ax.key + " = " + real_text(ax.lo) + ".." + real_text(ax.hi) +
                       " is a range of reals: it needs --sample N (a grid needs a list)");
    }
    total *= ax.values.size();
    if (total > 1000000) throw InputError("--set: the grid has more than 10^6 points");
  }
  std::vector<Draw> out;
  for (std::size_t i = 0; i < total; ++i) {
    Draw d;
    std::size_t rest = i;
    std::vector<std::size_t> idx(axes.size());
    for (std::size_t a = axes.size(); a-- > 0;) {
      idx[a] = rest % axes[a].values.size();
      rest /= axes[a].values.size();
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      d.kv.push_back({axes[a].key, axes[a].values[idx[a]]});
      d.label += (a ? "/" : "") + axes[a].values[idx[a]];
    }
    out.push_back(d);
  }
  return out;
}

std::vector<Draw> sample(const std::vector<Axis>& axes, int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Draw> out;
  std::set<std::string> seen;
  for (long tries = 0; int(out.size()) < n && tries < 100L * n; ++tries) {
    Draw d;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const Axis& ax = axes[a];
      std::string v;
      if (ax.real_range) {
        v = real_text(std::uniform_real_distribution<double>(ax.lo, ax.hi)(rng));
      } else {
        v = ax.values[std::uniform_int_distribution<std::size_t>(0, ax.values.size() - 1)(rng)];
      }
      d.kv.push_back({ax.key, v});
      d.label += (a ? "/" : "") + v;
    }
    if (seen.insert(d.label).second) out.push_back(d);
  }
  return out;
}

Require parse_require(const std::string& spec, const std::vector<std::string>& columns) {
  Require r;
  r.spec = spec;
  const auto at = spec.find_first_of("<>=!");
  if (at == std::string::npos || at == 0) {
    throw InputError("--require = '" + spec + "' is not COLUMN OP VALUE (OP: >=, <=, >, <, ==)");
  }
  auto trim = [](std::string t) {
    t.erase(0, t.find_first_not_of(' '));
    t.erase(t.find_last_not_of(' ') + 1);
    return t;
  };
  r.column = trim(spec.substr(0, at));
  std::size_t end = at;
  while (end < spec.size() && std::string("<>=!").find(spec[end]) != std::string::npos) ++end;
  r.op = spec.substr(at, end - at);
  const std::string value = trim(spec.substr(end));
  if (std::find(columns.begin(), columns.end(), r.column) == columns.end()) {
    std::string known;
    for (const auto& c : columns) known += (known.empty() ? "" : ", ") + c;
    throw InputError("--require '" + spec + "': column = '" + r.column +
                     "' is not a column of the sweep (" + known + ")");
  }
  if (r.op != ">=" && r.op != "<=" && r.op != ">" && r.op != "<" && r.op != "==") {
    throw InputError("--require '" + spec + "': operator = '" + r.op +
                     "' is not one of >=, <=, >, <, ==");
  }
  if (value.empty()) throw InputError("--require '" + spec + "': value = '' is empty");
  r.number = number(value);
  if (!r.number && r.op != "==") {
    throw InputError("--require '" + spec + "': value = '" + value + "' is not a number (" + r.op +
                     " compares numbers; == also compares text)");
  }
  r.text = value;
  return r;
}

bool meets(const Require& r, const nlohmann::json& row) {
  if (!row.contains(r.column) || row[r.column].is_null()) return false;
  const nlohmann::json& v = row[r.column];
  if (!v.is_number()) {
    if (v.is_boolean()) return r.op == "==" && (v.get<bool>() ? "true" : "false") == r.text;
    return r.op == "==" && v.is_string() && v.get<std::string>() == r.text;
  }
  if (!r.number) return false;
  const double x = v.get<double>(), y = *r.number;
  if (r.op == ">=") return x >= y;
  if (r.op == "<=") return x <= y;
  if (r.op == ">") return x > y;
  if (r.op == "<") return x < y;
  return x == y;
}

}  // namespace sm::sweep
