// SPDX-License-Identifier: MIT
// Columns, rows, CSV and JSON lines of a sweep (sweep_results.hpp).
#include "sweep_results.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "command.hpp"

namespace sm::sweep {
namespace {

using json = nlohmann::json;

/// The cost columns and their keys in a report's cost.total (docs/cost.md).
const std::vector<std::string>& cost_keys() {
  static const std::vector<std::string> k{"lut",
                                          "ff",
                                          "bram36",
                                          "dsp",
                                          "onchip_bits",
                                          "table_bytes",
                                          "bandwidth_bytes_s",
                                          "energy_mj_per_frame",
                                          "power_w"};
  return k;
}

std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    char b[64];
    std::snprintf(b, sizeof b, "%.10g", v.get<double>());
    return b;
  }
  if (v.is_string()) return csv_field(v.get<std::string>());
  return csv_field(v.dump());
}

json value_of(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) return text;
  if (v == std::floor(v) && std::abs(v) < 9e15) return static_cast<long long>(v);
  return v;
}

}  // namespace

std::vector<std::string> figure_columns() {
  std::vector<std::string> c{
      "mode",  "cycles_per_frame", "fps",        "mpds_per_s", "bound_fps", "limit",
      "ratio", "bit_exact",        "bottleneck", "error"};
  for (const auto& k : cost_keys()) c.push_back(k);
  c.push_back("device");
  c.push_back("simulated_cycles_per_frame");
  c.push_back("analytic_minus_simulated");
  return c;
}

std::string column_unit(const std::string& column) {
  static const std::map<std::string, std::string> u{{"cycles_per_frame", "cycles"},
                                                    {"simulated_cycles_per_frame", "cycles"},
                                                    {"fps", "frames/s"},
                                                    {"bound_fps", "frames/s"},
                                                    {"mpds_per_s", "Mpds/s"},
                                                    {"lut", "LUTs"},
                                                    {"ff", "flip-flops"},
                                                    {"bram36", "BRAM36 blocks"},
                                                    {"dsp", "DSP slices"},
                                                    {"onchip_bits", "bits"},
                                                    {"table_bytes", "bytes"},
                                                    {"bandwidth_bytes_s", "bytes/s"},
                                                    {"energy_mj_per_frame", "mJ/frame"},
                                                    {"power_w", "W"}};
  const auto it = u.find(column);
  return it == u.end() ? "" : it->second;
}

json make_row(const json& r, const std::vector<std::pair<std::string, std::string>>& kv) {
  json row = json::object();
  row["label"] = r.value("label", "");
  row["status"] = r.value("status", "");
  for (const auto& [k, v] : kv) row[k] = value_of(v);
  auto get = [&r](const char* k) { return r.contains(k) ? r[k] : json(); };
  row["mode"] = r.value("mode", "simulate");
  for (const char* k :
       {"cycles_per_frame", "fps", "mpds_per_s", "bound_fps", "limit", "ratio", "bit_exact",
        "bottleneck", "error", "simulated_cycles_per_frame", "analytic_minus_simulated"}) {
    row[k] = get(k);
  }
  if (row["mode"] == "analytic") row["bit_exact"] = nullptr;  // nothing was compared
  const bool cost = r.contains("cost") && r["cost"].contains("total");
  for (const auto& k : cost_keys()) row[k] = cost ? r["cost"]["total"].value(k, json()) : json();
  row["device"] =
      cost ? (r["cost"]["device"].is_null() ? json("none") : r["cost"]["device"]) : json();
  return row;
}

std::string to_csv(const std::vector<std::string>& columns, const std::vector<json>& rows) {
  std::ostringstream os;
  for (std::size_t i = 0; i < columns.size(); ++i) os << (i ? "," : "") << csv_field(columns[i]);
  os << "\n";
  for (const json& row : rows) {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      os << (i ? "," : "") << cell(row.contains(columns[i]) ? row[columns[i]] : json());
    }
    os << "\n";
  }
  return os.str();
}

std::string to_jsonl(const std::vector<std::string>& columns, const std::vector<json>& rows) {
  std::string out;
  for (const json& row : rows) {
    // nlohmann's ordered_json keeps the column order
    nlohmann::ordered_json o;
    for (const auto& c : columns) o[c] = row.contains(c) ? row[c] : json();
    out += o.dump() + "\n";
  }
  return out;
}

}  // namespace sm::sweep
