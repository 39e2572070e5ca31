// SPDX-License-Identifier: MIT
// The per-point results of a sweep as named columns (docs/formats.md "sweep.csv and
// sweep.jsonl"): one row per point, written as CSV with a header and as JSON lines.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace sm::sweep {

/// The columns every sweep has, after label, status and the --set keys: the figures of
/// simulate (or --mode analytic), the lowest bound, the bottleneck, the cost. A part that adds
/// figures (quality: bad1, bad2, density) appends its columns to the list and its values to the
/// rows; nothing else changes.
std::vector<std::string> figure_columns();
/// The unit of a column for plot axes ("" if none).
std::string column_unit(const std::string& column);

/// One point's row: label, status, its --set values (numbers where they read as numbers) and
/// every figure column of its report `r` (null where the point has none, e.g. a failed one).
nlohmann::json make_row(const nlohmann::json& r,
                        const std::vector<std::pair<std::string, std::string>>& kv);

/// sweep.csv: a header naming every column, one line per row (empty fields for null, numbers
/// with 10 significant digits, text quoted when it holds a comma, quote or newline).
std::string to_csv(const std::vector<std::string>& columns,
                   const std::vector<nlohmann::json>& rows);
/// sweep.jsonl: one JSON object per row, its keys in column order.
std::string to_jsonl(const std::vector<std::string>& columns,
                     const std::vector<nlohmann::json>& rows);

}  // namespace sm::sweep
