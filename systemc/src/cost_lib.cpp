// SPDX-License-Identifier: MIT
// The cost data built into the program (configs/cost/*.json, docs/cost.md): the resource
// library and its fitted models, the devices, the block-RAM geometry and the RTL source hash.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "sm/board/cost.hpp"

namespace sm::board {

Resources& Resources::operator+=(const Resources& o) {
  lut += o.lut;
  ff += o.ff;
  bram36 += o.bram36;
  dsp += o.dsp;
  return *this;
}

const ResourceLibrary& ResourceLibrary::builtin() {
  static const ResourceLibrary lib(nlohmann::json::parse(kCostResourcesJson));
  return lib;
}

ResourceLibrary::ResourceLibrary(const nlohmann::json& j) : j_(j) {}

std::map<std::string, double> model_variables(const std::map<std::string, double>& p) {
  std::map<std::string, double> v = p;
  const auto g = [&p](const char* k, double d) {
    const auto it = p.find(k);
    return it == p.end() ? d : it->second;
  };
  v["C1"] = g("NumCams", 2) - 1;
  v["S"] = 1 + g("Lanes", 1) * v["C1"];
  v["M1"] = g("Lanes", 1) > 1 ? 1 : 0;
  v["LogDepth"] = std::log2(g("Depth", 2));
  v["LogD"] = std::log2(g("MaxDisp", 2));
  v["LogW"] = std::log2(g("MaxWidth", 2));
  v["LogWH"] = std::log2(g("MaxWidth", 2) * g("MaxHeight", 2));
  v["LogWG"] = std::log2(g("MaxWidth", 2) * std::ceil(g("MaxDisp", 2) / g("Lanes", 1)));
  return v;
}

Resources ResourceLibrary::logic(const std::string& model,
                                 const std::map<std::string, double>& params) const {
  const nlohmann::json& u = j_.at("units").at(model);
  const std::map<std::string, double> v = model_variables(params);
  std::vector<double> f;
  for (const nlohmann::json& feature : u.at("features")) {
    double x = 1;
    for (const nlohmann::json& name : feature) x *= v.at(name.get<std::string>());
    f.push_back(x);
  }
  const auto eval = [&](const char* r) {
    double s = 0;
    const nlohmann::json& c = u.at(r);
    for (std::size_t k = 0; k < f.size(); ++k) s += c.at(k).get<double>() * f[k];
    return std::max(0.0, std::round(s));
  };
  Resources out;
  out.lut = eval("lut");
  out.ff = eval("ff");
  out.dsp = eval("dsp");
  return out;
}

std::string rtl_hash(const std::string& root, int* files) {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(root) / "rtl")) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".sv" || ext == ".svh")) {
      names.push_back(fs::relative(e.path(), root).generic_string());
    }
  }
  std::sort(names.begin(), names.end());
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const auto eat = [&h](unsigned char c) { h = (h ^ c) * 0x100000001b3ULL; };
  for (const std::string& n : names) {
    for (char c : n) eat(static_cast<unsigned char>(c));
    eat(0);
    std::ifstream is(fs::path(root) / n, std::ios::binary);
    std::ostringstream ss;
    ss << is.rdbuf();
    for (char c : ss.str()) eat(static_cast<unsigned char>(c));
    eat(0);
  }
  if (files != nullptr) *files = static_cast<int>(names.size());
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

double bram36_blocks(std::uint64_t depth, std::uint64_t width) {
  if (depth == 0 || width == 0) return 0;
  static const std::uint64_t kShape[][2] = {{1, 32768}, {2, 16384}, {4, 8192}, {9, 4096},
                                            {18, 2048}, {36, 1024}, {72, 512}};
  double best = 1e300;
  for (const auto& [w, d] : kShape) {
    const std::uint64_t n = ((width + w - 1) / w) * ((depth + d - 1) / d);
    // one 18 Kbit half: half the depth at the same width (not the 72-bit shape)
    best = std::min(best, n == 1 && w <= 36 && depth <= d / 2 ? 0.5 : double(n));
  }
  return best;
}

const std::vector<Device>& devices() {
  static const std::vector<Device> list = [] {
    std::vector<Device> out;
    const nlohmann::json file = nlohmann::json::parse(kCostDevicesJson);
    for (const nlohmann::json& d : file.at("devices")) {
      out.push_back(Device{d.at("name"), d.at("family"), d.at("lut"), d.at("ff"), d.at("bram36"),
                           d.at("dsp"), d.at("static_w")});
    }
    return out;
  }();
  return list;
}

const Device& device_named(const std::string& field, const std::string& name) {
  std::string known;
  for (const Device& d : devices()) {
    if (d.name == name) return d;
    known += (known.empty() ? "" : ", ") + d.name;
  }
  throw std::invalid_argument(field + " = '" + name +
                              "' is not a device of configs/cost/devices.json (" + known + ")");
}

std::optional<Device> smallest_device(const Resources& r) {
  for (const Device& d : devices()) {
    if (d.holds(r)) return d;
  }
  return std::nullopt;
}

}  // namespace sm::board
