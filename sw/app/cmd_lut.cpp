// SPDX-License-Identifier: MIT
// stereomachine lut: geometry-compensation tables from a calibrated rig file, from plane
// homographies (parallel planes or the ground-plane scheme) or from an existing table file; writes
// the full table (binary, $readmemh hex per camera and memory), the compact form (binary, hex) and
// a JSON report; --report prints sizes and compact-form errors and draws the error map and the
// Williamson's Figure 4. docs/lut.md describes every file.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "command.hpp"
#include "sm/golden/compact.hpp"
#include "sm/golden/limits.hpp"
#include "sm/sw/compact_report.hpp"
#include "sm/sw/homography.hpp"
#include "sm/sw/lut.hpp"
#include "sm/sw/lut_io.hpp"
#include "sm/sw/output.hpp"
#include "sm/sw/rig.hpp"
#include "sm/sw/text.hpp"
#include "sm/sw/yaml_keys.hpp"

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;
using sm::cli::InputError;

struct LutOptions {
  std::string rig;
  std::string homographies;
  std::string table;
  std::vector<std::string> cameras;
  int disparities = 64;
  int min_disparity = 0;
  double tolerance = 0.5;
  std::optional<int> grid_shift;     ///< not given: search 3..6
  std::optional<int> segment_shift;  ///< not given: search
  bool allow_outside = false;
  std::vector<std::string> write{"table", "compact"};
  bool report = false;
  std::optional<int> plot_column;  ///< not given: W / 2
  int plot_camera = 1;
  std::string out_dir = "out/lut";
  std::string prefix = "lut";
};

Eigen::Matrix3d yaml_matrix(const YAML::Node& n, const std::string& where) {
  if (!n || n.IsNull()) throw InputError(where + " is missing");
  std::vector<double> v;
  try {
    for (const auto& row : n) {
      if (row.IsSequence()) {
        for (const auto& x : row) v.push_back(x.as<double>());
      } else {
        v.push_back(row.as<double>());
      }
    }
  } catch (const YAML::Exception&) {
    throw InputError(where + " is not a 3x3 matrix of numbers");
  }
  for (double x : v) {
    if (!std::isfinite(x)) throw InputError(where + " has " + sm::text::num(x) + ": not finite");
  }
  if (v.size() != 9) {
    throw InputError(where + " has " + std::to_string(v.size()) + " numbers, expected 9 (3x3)");
  }
  Eigen::Matrix3d m;
  m << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
  return m;
}

double yaml_distance(const YAML::Node& n, const std::string& where) {
  if (!n || n.IsNull()) throw InputError(where + " is missing");
  const std::string s = n.Scalar();
  if (s == "inf" || s == ".inf" || s == "infinity") return std::numeric_limits<double>::infinity();
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(where + " = '" + s + "' is not a number or inf");
  }
  if (!(v > 0)) {
    throw InputError(where + " = '" + s + "' is not a distance > 0 (or inf)");
  }
  return v;
}

int yaml_int(const YAML::Node& n, const std::string& where) {
  if (!n || n.IsNull()) throw InputError(where + " is missing");
  try {
    return n.as<int>();
  } catch (const YAML::Exception&) {
    throw InputError(where + " = '" + n.Scalar() + "' is not an integer");
  }
}

/// A homography scheme file (docs/lut.md): planes (H1, H2, z1, z2) or ground (H_ground,
/// H_infinity).
std::unique_ptr<sm::lut::Mapping> load_homographies(const std::string& path, const LutOptions& o,
                                                    std::string& scheme, json& info) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError("homography file '" + path + "' cannot be read");
  } catch (const YAML::Exception& e) {
    throw InputError("homography file '" + path + "' is not valid YAML: " + e.what());
  }
  if (!root.IsMap() || !root["scheme"])
    throw InputError(path + ": scheme is missing (planes or ground)");
  sm::yaml::check_keys(root, {"scheme", "width", "height", "z1", "z2", "cameras"}, path + ": ");
  scheme = root["scheme"].Scalar();
  const int w = yaml_int(root["width"], path + ": width");
  const int h = yaml_int(root["height"], path + ": height");
  const YAML::Node cams = root["cameras"];
  if (!cams || !cams.IsSequence() || cams.size() == 0) {
    throw InputError(path + ": cameras is missing (one entry per non-base camera)");
  }
  std::vector<Eigen::Matrix3d> a, b;
  int i = 0;
  for (const auto& c : cams) {
    ++i;
    const std::string where = path + ": camera #" + std::to_string(i) + " ";
    if (!c || !c.IsMap()) throw InputError(where + "is missing (empty list item)");
    if (scheme == "planes") {
      sm::yaml::check_keys(c, {"H1", "H2"}, where);
      a.push_back(yaml_matrix(c["H1"], where + "H1"));
      b.push_back(yaml_matrix(c["H2"], where + "H2"));
    } else if (scheme == "ground") {
      sm::yaml::check_keys(c, {"H_ground", "H_infinity"}, where);
      a.push_back(yaml_matrix(c["H_ground"], where + "H_ground"));
      b.push_back(yaml_matrix(c["H_infinity"], where + "H_infinity"));
    } else {
      throw InputError(path + ": scheme = '" + scheme + "' is not planes or ground");
    }
  }
  if (scheme == "planes") {
    sm::homography::PlanesScheme s;
    s.width = w;
    s.height = h;
    s.z1 = yaml_distance(root["z1"], path + ": z1");
    s.z2 = yaml_distance(root["z2"], path + ": z2");
    s.h1 = a;
    s.h2 = b;
    s.disparities = o.disparities;
    s.min_disparity = o.min_disparity;
    auto m = std::make_unique<sm::homography::PlanesMapping>(s);
    json depths = json::array();
    for (int k = 0; k < o.disparities; ++k) {
      const double z = m->depth_of(k);
      depths.push_back(std::isinf(z) ? json("inf") : json(z));
    }
    info["plane_depths"] = depths;
    info["centre_displacement_px"] = m->centre_displacement();
    return m;
  }
  sm::homography::GroundScheme s;
  s.width = w;
  s.height = h;
  s.ground = a;
  s.infinity = b;
  s.disparities = o.disparities;
  s.min_disparity = o.min_disparity;
  auto m = std::make_unique<sm::homography::GroundMapping>(s);
  const Eigen::Vector3d hz = m->horizon();
  info["horizon_line"] = {hz.x(), hz.y(), hz.z()};
  return m;
}

std::string where(const sm::lut::TableStats::At& a, const std::vector<std::string>& names) {
  return "camera " + std::to_string(a.camera) + " '" + names[static_cast<std::size_t>(a.camera)] +
         "' plane " + std::to_string(a.plane) + " base pixel (" + std::to_string(a.x) + ", " +
         std::to_string(a.y) + ")";
}

/// Refuses tables with points behind a camera, and with entries beyond the kGcMargin band (which
/// would be clamped into it) unless allow_outside. A table read from a file has no stats.
void check_entries(const sm::lut::TableStats& st, const std::vector<std::string>& names,
                   bool allow_outside) {
  const auto of = [&](std::uint64_t n) {
    return std::to_string(n) + " of " + std::to_string(st.entries);
  };
  if (st.non_finite > 0) {
    throw InputError("table entries behind a camera = " + of(st.non_finite) +
                     " (first: " + where(st.first_non_finite, names) +
                     "): those disparities put the point behind that camera (check its R and t, "
                     "the homographies, --min-disparity and --disparities)");
  }
  if (st.saturated > 0 && !allow_outside) {
    throw InputError("table entries beyond the " + std::to_string(sm::limits::kGcMargin) +
                     " px margin = " + of(st.saturated) +
                     " (first: " + where(st.first_saturated, names) +
                     "): they would be clamped into the margin; give --allow-outside to write "
                     "such tables anyway");
  }
}

std::string png_bytes(const cv::Mat& img) {
  std::vector<unsigned char> buf;
  if (!cv::imencode(".png", img, buf)) throw std::runtime_error("cannot encode PNG");
  return std::string(buf.begin(), buf.end());
}

/// \brief Where the tables come from: the mapping, its JSON description, camera names, a title.
struct Source {
  std::unique_ptr<sm::lut::Mapping> mapping;
  json source;
  std::vector<std::string> names;  ///< one per camera
  std::string title;
};

/// The mapping of --rig, --homographies or --table (exactly one is given).
Source load_source(const LutOptions& o) {
  Source src;
  if (!o.rig.empty()) {
    const sm::rig::Rig rig = sm::rig::load(o.rig).select(o.cameras);
    auto m = std::make_unique<sm::rig::RigMapping>(rig, o.disparities, o.min_disparity);
    const auto& r = m->rectification();
    if (r.ambiguous_x)
      std::fprintf(stderr, "warning: %s\n", sm::rig::x_axis_warning(rig, r).c_str());
    json base = json::array();
    for (const auto& b : r.baseline) base.push_back({b.x(), b.y(), b.z()});
    src.source = {{"rig", o.rig},
                  {"name", rig.name},
                  {"rectified_focal_px", r.K(0, 0)},
                  {"rectified_principal_point", {r.K(0, 2), r.K(1, 2)}},
                  {"unit_baseline", r.unit_baseline},
                  {"baselines", base}};
    for (const auto& c : rig.cameras) src.names.push_back(c.name);
    src.title = "rig '" + rig.name + "'";
    src.mapping = std::move(m);
  } else if (!o.homographies.empty()) {
    std::string scheme;
    json info;
    src.mapping = load_homographies(o.homographies, o, scheme, info);
    src.source = {{"homographies", o.homographies}, {"scheme", scheme}};
    src.source.update(info);
    src.title = scheme + " scheme '" + o.homographies + "'";
  } else {
    sm::GcTable t = sm::lut_io::read_table(o.table);
    src.source = {{"table", o.table}};
    src.title = "table '" + o.table + "'";
    src.mapping = std::make_unique<sm::lut::TableMapping>(std::move(t));
  }
  for (int c = static_cast<int>(src.names.size()); c < src.mapping->num_cameras(); ++c) {
    src.names.push_back("camera" + std::to_string(c));
  }
  return src;
}

/// Per camera: the compact form's error against the exact mapping and what it cannot represent.
json cameras_json(const sm::compact_report::Choice& choice, const std::vector<std::string>& names) {
  json cams = json::array();
  for (std::size_t c = 0; c < choice.evaluation.cameras.size(); ++c) {
    const auto& e = choice.evaluation.cameras[c];
    cams.push_back({{"camera", c},
                    {"name", names[c]},
                    {"max_error16", e.measured() > 0 ? json(e.max16) : json(nullptr)},
                    {"mean_error16", e.measured() > 0 ? json(e.mean16) : json(nullptr)},
                    {"worst", {{"x", e.worst_x}, {"y", e.worst_y}, {"plane", e.worst_plane}}},
                    {"entries", e.entries},
                    {"entries_differing_from_full", e.entries_differing},
                    {"max_entry_difference16", e.max_entry_diff16},
                    {"not_representable",
                     {{"behind_camera", e.non_finite}, {"beyond_margin", e.beyond_margin}}}});
  }
  return cams;
}

/// Every compact form tried.
json candidates_json(const sm::compact_report::Choice& choice) {
  json cand = json::array();
  for (const auto& c : choice.candidates) {
    cand.push_back({{"grid_px", 1 << c.grid_shift},
                    {"segment_disparities", 1 << c.segment_shift},
                    {"bytes", c.bytes},
                    {"max_error16", c.max16},
                    {"measured_on", c.measured ? "all rows" : "every 8th row"}});
  }
  return cand;
}

/// One camera's row of the compact-error table; entries no table can represent are counted, never
/// shown as an error of 0.
void print_camera_error(int c, const std::vector<std::string>& names,
                        const sm::compact_report::Evaluation& ev) {
  const auto& e = ev.cameras[static_cast<std::size_t>(c)];
  const char* name = names[static_cast<std::size_t>(c)].c_str();
  if (e.measured() == 0) {
    std::printf("    %d %-12s      n/a      n/a   no entry representable\n", c, name);
  } else {
    std::printf("    %d %-12s %8.4f %8.4f   (%d, %d, %d)   %llu of %llu (max %d/16 px)\n", c, name,
                e.max16, e.mean16, e.worst_x, e.worst_y, e.worst_plane,
                static_cast<unsigned long long>(e.entries_differing),
                static_cast<unsigned long long>(e.entries), e.max_entry_diff16);
  }
  if (e.not_representable() > 0) {
    std::printf(
        "      not representable (not measured): %llu of %llu entries (behind the camera "
        "%llu, beyond the %d px margin %llu)\n",
        static_cast<unsigned long long>(e.not_representable()),
        static_cast<unsigned long long>(e.entries), static_cast<unsigned long long>(e.non_finite),
        sm::limits::kGcMargin, static_cast<unsigned long long>(e.beyond_margin));
  }
}

/// Which files --write asks for.
struct Writes {
  bool table = false, hex = false, compact = false;
};

Writes parse_writes(const std::vector<std::string>& write) {
  Writes want;
  for (const auto& w : write) {
    if (w == "table") want.table = true;
    else if (w == "hex") want.hex = true;
    else if (w == "compact") want.compact = true;
    else if (w != "none")
      throw InputError("--write = '" + w + "' is not table, hex, compact or none");
  }
  return want;
}

/// The column of the Figure-4 plot, with --plot-camera and --plot-column checked (with --report).
int plot_column(const LutOptions& o, const sm::lut::Mapping& mapping) {
  if (o.report && (o.plot_camera < 1 || o.plot_camera >= mapping.num_cameras())) {
    throw InputError("--plot-camera = " + std::to_string(o.plot_camera) + " is out of range [1, " +
                     std::to_string(mapping.num_cameras() - 1) + "]");
  }
  const int column = o.plot_column.value_or(mapping.width() / 2);
  if (o.report && column >= mapping.width()) {
    throw InputError("--plot-column = " + std::to_string(column) + " is out of range [0, " +
                     std::to_string(mapping.width() - 1) + "]");
  }
  return column;
}

/// Bytes of the full table: 4 per entry, every plane of every camera.
std::uint64_t full_table_bytes(const sm::GcTable& table) {
  std::uint64_t full_bytes = 0;
  const int w = table.width(), h = table.height();
  for (int c = 0; c < table.num_cameras(); ++c) {
    full_bytes += std::uint64_t{4} * static_cast<std::uint64_t>(table.planes_of(c)) *
                  static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h);
  }
  return full_bytes;
}

/// Every file to a temporary name (the report with the list of them), renamed only when all are
/// written.
void write_files(const LutOptions& o, const Writes& want, const sm::GcTable& table,
                 const sm::compact_report::Choice& choice, int column, json& report,
                 sm::io::OutputTransaction& out) {
  const fs::path dir(o.out_dir);
  const std::string base = (dir / o.prefix).string();
  if (want.table) out.add(base + ".smgc", sm::lut_io::table_bytes(table));
  if (want.hex) {
    for (int c = 0; c < table.num_cameras(); ++c) {
      out.add(sm::lut_io::table_hex_name(base, c), sm::lut_io::table_hex(table, c));
    }
  }
  if (want.compact) {
    out.add(base + ".smcpt", sm::lut_io::compact_bytes(choice.table));
    for (int c = 0; c < table.num_cameras(); ++c) {
      out.add(sm::lut_io::compact_hex_name(base, c), sm::lut_io::compact_hex(choice.table, c));
    }
  }
  if (o.report) {
    out.add(base + "_error.png",
            png_bytes(sm::compact_report::error_picture(choice.evaluation.worst16)));
    out.add(base + "_fig4.png",
            png_bytes(sm::compact_report::column_plot(table, o.plot_camera, column)));
  }
  json files = json::array();
  for (const auto& p : out.paths()) files.push_back(p);
  files.push_back(base + "_report.json");
  report["outputs"] = files;
  out.add(base + "_report.json", report.dump(2) + "\n");
  out.commit();
}

/// The summary on stdout: sizes, compact-form errors (with --report), entries outside the image.
void print_summary(const LutOptions& o, const Source& src, const sm::GcTable& table,
                   const sm::compact_report::Choice& choice, const sm::lut::TableStats& stats) {
  const int w = table.width(), h = table.height();
  const std::uint64_t full_bytes = full_table_bytes(table);
  const std::uint64_t compact_bytes = choice.table.bytes();
  const double ratio = static_cast<double>(full_bytes) / static_cast<double>(compact_bytes);
  std::printf("stereomachine lut: %s, %d cameras, %dx%d, %d disparities from %d\n",
              src.title.c_str(), table.num_cameras(), w, h, table.disparities(), o.min_disparity);
  if (o.report) {
    std::printf("  full table    %12llu bytes  (1 + %d x %d planes of %dx%d, 4 bytes per entry)\n",
                static_cast<unsigned long long>(full_bytes), table.num_cameras() - 1,
                table.disparities(), w, h);
    std::printf(
        "  compact form  %12llu bytes  (grid %d px, segments of %d disparities)  ratio %.1fx\n",
        static_cast<unsigned long long>(compact_bytes), 1 << choice.table.grid_shift(),
        1 << choice.table.segment_shift(), ratio);
    std::printf("  compact error against the exact mapping, 1/16 px (tolerance %.3f: %s):\n",
                o.tolerance, choice.tolerance_met ? "met" : "NOT met");
    std::printf("    camera            worst    mean   at (x, y, plane)   entries != full table\n");
    for (int c = 0; c < table.num_cameras(); ++c)
      print_camera_error(c, src.names, choice.evaluation);
  }
  if (stats.entries > 0) {
    std::printf(
        "  table entries outside the image %llu of %llu (the sample clamps them), beyond "
        "the %d px margin %llu%s, behind a camera %llu\n",
        static_cast<unsigned long long>(stats.outside),
        static_cast<unsigned long long>(stats.entries), sm::limits::kGcMargin,
        static_cast<unsigned long long>(stats.saturated),
        stats.saturated > 0 ? " (clamped into it: --allow-outside)" : "",
        static_cast<unsigned long long>(stats.non_finite));
  }
}

int cmd_lut(const LutOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const int sources = !o.rig.empty() + !o.homographies.empty() + !o.table.empty();
  if (sources != 1) {
    throw InputError("give exactly one of --rig, --homographies, --table (got " +
                     std::to_string(sources) + ")");
  }
  const Writes want = parse_writes(o.write);

  // ---- the mapping and the full table; everything is checked before anything is written
  Source src = load_source(o);
  const std::unique_ptr<sm::lut::Mapping>& mapping = src.mapping;
  const std::vector<std::string>& names = src.names;
  const json& source = src.source;
  const int column = plot_column(o, *mapping);
  sm::lut::TableStats stats;
  const auto* as_table = dynamic_cast<const sm::lut::TableMapping*>(mapping.get());
  const sm::GcTable table =
      as_table ? as_table->table() : sm::lut::table_from_mapping(*mapping, &stats);
  table.validate();
  check_entries(stats, names, o.allow_outside);
  const auto t1 = Clock::now();
  const sm::compact_report::Choice choice =
      sm::compact_report::choose(*mapping, o.tolerance, o.grid_shift, o.segment_shift);
  const auto t2 = Clock::now();

  // ---- report
  const int w = table.width(), h = table.height();
  const std::uint64_t full_bytes = full_table_bytes(table);
  const std::uint64_t compact_bytes = choice.table.bytes();
  const double ratio = static_cast<double>(full_bytes) / static_cast<double>(compact_bytes);
  const json cams = cameras_json(choice, names);
  const json cand = candidates_json(choice);
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  json report{{"tool", "stereomachine lut"},
              {"source", source},
              {"width", w},
              {"height", h},
              {"cameras", table.num_cameras()},
              {"disparities", table.disparities()},
              {"min_disparity", o.min_disparity},
              {"full_bytes", full_bytes},
              {"compact",
               {{"bytes", compact_bytes},
                {"ratio", ratio},
                {"grid_shift", choice.table.grid_shift()},
                {"segment_shift", choice.table.segment_shift()},
                {"tolerance16", o.tolerance},
                {"tolerance_met", choice.tolerance_met},
                {"cameras", cams},
                {"candidates", cand}}},
              {"table_entries",
               {{"entries", stats.entries},
                {"saturated", stats.saturated},
                {"behind_camera", stats.non_finite},
                {"outside_image", stats.outside},
                {"allow_outside", o.allow_outside}}},
              {"timings_ms", {{"table", ms(t0, t1)}, {"compact", ms(t1, t2)}}}};

  // ---- write: every file to a temporary name, renamed only when all are written
  sm::io::OutputTransaction out;
  write_files(o, want, table, choice, column, report, out);

  print_summary(o, src, table, choice, stats);
  for (const auto& p : out.paths()) std::printf("  wrote %s\n", p.c_str());
  return 0;
}

std::vector<std::string> split_commas(const std::vector<std::string>& in) {
  std::vector<std::string> out;
  for (const auto& s : in) {
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');) {
      if (!item.empty()) out.push_back(item);
    }
  }
  return out;
}

const sm::cli::Registrar kLut(
    "lut",
    "Geometry-compensation tables from a rig file, plane homographies or a table file: the full "
    "table (PREFIX.smgc, --write hex: $readmemh files), the compact form (PREFIX.smcpt, hex) and "
    "PREFIX_report.json; --report prints sizes and compact-form errors (docs/lut.md)",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<LutOptions>();
      using sm::cli::in_range;
      using sm::cli::non_empty;
      sub.add_option("--rig", o->rig, "rig YAML file (cameras: K, distortion, R, t)")
          ->check(non_empty());
      sub.add_option("--cameras", o->cameras,
                     "with --rig: the cameras to use by name, base first (comma separated)")
          ->delimiter(',')
          ->check(non_empty());
      sub.add_option("--homographies", o->homographies,
                     "homography scheme YAML file (scheme: planes or ground)")
          ->check(non_empty());
      sub.add_option("--table", o->table, "an existing binary table (.smgc) to convert and measure")
          ->check(non_empty());
      sub.add_option("-d,--disparities", o->disparities, "disparity planes, 1..256")
          ->check(in_range(sm::limits::kMinDisparities, sm::limits::kMaxDisparities))
          ->capture_default_str();
      sub.add_option("--min-disparity", o->min_disparity,
                     "disparity of plane 0, px, 0..1024 (ground scheme: -1024..1024)")
          ->check(in_range(-1024, 1024))
          ->capture_default_str();
      sub.add_option("--tolerance", o->tolerance,
                     "worst compact-form error allowed, 1/16 px, 0.001..256 (0.5 = 1/32 px)")
          ->check(in_range(0.001, 256))
          ->capture_default_str();
      auto raw = std::make_shared<std::array<int, 3>>();  // grid, segment, column as given
      CLI::Option* grid =
          sub.add_option("--grid-shift", (*raw)[0],
                         "compact grid spacing 2^G px, G in 2..6 "
                         "(not given: search 3..6)")
              ->check(in_range(sm::compact::kMinGridShift, sm::compact::kMaxGridShift));
      CLI::Option* seg = sub.add_option("--segment-shift", (*raw)[1],
                                        "compact segments of 2^T disparities, T "
                                        "in 0..8 (not given: search)")
                             ->check(in_range(0, sm::compact::kMaxSegmentShift));
      sub.add_option("--write", o->write, "files: table, hex, compact, none (comma separated)")
          ->delimiter(',')
          ->check(non_empty())
          ->capture_default_str();
      sub.add_flag("--report", o->report,
                   "print sizes and errors; write PREFIX_error.png and PREFIX_fig4.png");
      sub.add_flag("--allow-outside", o->allow_outside,
                   "write tables with entries beyond the 256 px margin (clamped into it)");
      CLI::Option* column = sub.add_option("--plot-column", (*raw)[2],
                                           "base column of the Figure-4 plot, "
                                           "0..W-1 (not given: W/2)")
                                ->check(in_range(0, sm::limits::kMaxWidth - 1));
      sub.add_option("--plot-camera", o->plot_camera, "camera of the Figure-4 plot, 1..N-1")
          ->check(in_range(1, sm::limits::kMaxCameras - 1))
          ->capture_default_str();
      sub.add_option("-o,--out", o->out_dir, "output directory")
          ->check(non_empty())
          ->capture_default_str();
      sub.add_option("--prefix", o->prefix, "output file prefix")
          ->check(non_empty())
          ->capture_default_str();
      return [o, raw, grid, seg, column] {
        o->grid_shift = sm::cli::given((*raw)[0], grid);
        o->segment_shift = sm::cli::given((*raw)[1], seg);
        o->plot_column = sm::cli::given((*raw)[2], column);
        o->cameras = split_commas(o->cameras);
        return cmd_lut(*o);
      };
    });

}  // namespace
