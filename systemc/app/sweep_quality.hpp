// SPDX-License-Identifier: MIT
// The quality axis of a sweep (`--quality`, docs/formats.md "Quality data sets"): each point's
// pipeline fields scored by the golden model on a data set with ground truth, once per distinct
// set of fields.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sm/board/config.hpp"
#include "sm/sw/quality.hpp"

namespace sm::sweep {

/// The columns the quality axis adds: bad1, bad2, density (fractions), mae_px, quality (the data
/// set, or why the point has no scores).
std::vector<std::string> quality_columns();

/// The point's quality values in `row` (bad1 ... null and the reason in `quality` when the data
/// set cannot score the point, e.g. more cameras than it has).
void add_quality(nlohmann::json& row, quality::Evaluator& ev, const board::Board& b);

}  // namespace sm::sweep
