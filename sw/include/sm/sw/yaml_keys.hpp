// SPDX-License-Identifier: MIT
// Strict YAML maps for the input files of sw/ (rig files, homography schemes): unknown and
// repeated keys are errors, not silently ignored.
#pragma once

#include <algorithm>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace sm::yaml {

/// Throws std::invalid_argument "<where><key> is not a known key (known: ...)" for a key of map n
/// that is not in allowed (a typo such as `focal:` next to `cx:` would be ignored), and
/// "<where><key> is given twice" for a repeated key (yaml-cpp keeps the first one silently).
inline void check_keys(const YAML::Node& n, std::initializer_list<const char*> allowed,
                       const std::string& where) {
  std::vector<std::string> seen;
  for (const auto& kv : n) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
      throw std::invalid_argument(where + key + " is given twice");
    }
    seen.push_back(key);
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw std::invalid_argument(where + key + " is not a known key (known: " + list + ")");
    }
  }
}

}  // namespace sm::yaml
