// SPDX-License-Identifier: MIT
// What a sweep varies and keeps (docs/board.md "Sweeps"): --set axes (lists, integer and real
// ranges), the grid or a random sample of them, and the --require constraints on its columns.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace sm::sweep {

/// One --set axis: key=v1,v2,... (a list), key=a..b (integers a to b) or key=x..y with a decimal
/// point in x or y (reals, --sample only).
struct Axis {
  std::string key;
  std::vector<std::string> values;  ///< a list (or the integers of an integer range)
  bool real_range = false;          ///< x..y of reals: drawn uniformly, never gridded
  double lo = 0, hi = 0;            ///< the range's ends (real or integer)
};
/// Parses one --set; InputError naming the option and value when it is not one of the forms.
Axis parse_axis(const std::string& set);

/// One point of a sweep: the base board with these overrides, labelled by its values.
struct Draw {
  std::vector<std::pair<std::string, std::string>> kv;
  std::string label;  ///< the values joined by '/'
};
/// Every combination of the axes (the first axis varies slowest).
std::vector<Draw> grid(const std::vector<Axis>& axes);
/// `n` distinct points drawn at random (seeded): each axis independently, uniformly from its
/// list or range; fewer when the axes have fewer than `n` distinct combinations.
std::vector<Draw> sample(const std::vector<Axis>& axes, int n, std::uint32_t seed);

/// One --require COLUMN OP VALUE (OP: >=, <=, >, <, ==); VALUE a number, or text for ==.
struct Require {
  std::string spec, column, op;
  std::optional<double> number;
  std::string text;
};
/// Parses one --require against the column names a point has; InputError naming the column or
/// the operator that is not known.
Require parse_require(const std::string& spec, const std::vector<std::string>& columns);
/// Whether row (one point's columns) meets r; a missing or null value does not.
bool meets(const Require& r, const nlohmann::json& row);

}  // namespace sm::sweep
