// SPDX-License-Identifier: MIT
// The cost model (docs/cost.md): the resource library belongs to the RTL sources it was made
// from, its models evaluate as scripts/synth-fit fitted them, the block-RAM geometry, device
// names, and the energy per frame of the matching slots linear in pixels x disparities.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <catch2/catch.hpp>

#include "board_text.hpp"
#include "sim_helpers.hpp"
#include "sm/board/cost.hpp"
#include "sm/sw/compact_report.hpp"

namespace fs = std::filesystem;
using namespace sm::board;

namespace {

const std::string kRoot = fs::path(SM_CONFIGS).parent_path().string();

std::map<std::string, double> params_of(const nlohmann::json& p) {
  std::map<std::string, double> m;
  for (const auto& [k, v] : p.items()) m[k] = v.get<double>();
  return m;
}

}  // namespace

TEST_CASE("the resource library was made from the RTL sources as they are", "[cost]") {
  const nlohmann::json& lib = ResourceLibrary::builtin().json();
  int files = 0;
  const std::string now = rtl_hash(kRoot, &files);
  INFO(
      "an RTL source changed since configs/cost/resources.json was made: re-run "
      "scripts/synth --grid --raw RAW.tsv and scripts/synth-fit RAW.tsv (docs/cost.md)");
  CHECK(lib.at("rtl_files").get<int>() == files);
  CHECK(lib.at("rtl_hash").get<std::string>() == now);
}

TEST_CASE("the RTL hash changes when one byte of one source changes", "[cost]") {
  const fs::path tmp = fs::temp_directory_path() / ("sm_cost_hash_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp / "rtl");
  fs::copy(fs::path(kRoot) / "rtl", tmp / "rtl", fs::copy_options::recursive);
  const std::string before = rtl_hash(tmp.string());
  CHECK(before == rtl_hash(kRoot));
  { std::ofstream(tmp / "rtl" / "prim" / "sm_stream_reg.sv", std::ios::app) << " "; }
  CHECK(rtl_hash(tmp.string()) != before);
  fs::remove_all(tmp);
}

TEST_CASE("the models evaluate within the fit error the library records", "[cost]") {
  const ResourceLibrary& lib = ResourceLibrary::builtin();
  for (const auto& [model, u] : lib.json().at("units").items()) {
    for (const nlohmann::json& pt : u.at("points")) {
      if (!pt.at("held_out").get<bool>()) continue;
      const Resources r = lib.logic(model, params_of(pt.at("params")));
      const std::pair<const char*, double> got[] = {{"lut", r.lut}, {"ff", r.ff}, {"dsp", r.dsp}};
      for (const auto& [name, v] : got) {
        const double meas = pt.at(name).get<double>();
        const double err = std::abs(v - meas) / std::max(meas, 1.0);
        INFO(model << " " << pt.at("params").dump() << " " << name << ": model " << v << ", yosys "
                   << meas);
        CHECK(err <= u.at("fit_error").at(name).get<double>() + 0.5 / std::max(meas, 1.0));
      }
    }
  }
}

TEST_CASE("block RAMs follow the 36 Kbit block geometry", "[cost]") {
  CHECK(bram36_blocks(1024, 36) == 1);
  CHECK(bram36_blocks(512, 36) == 0.5);  // one 18 Kbit half
  CHECK(bram36_blocks(1025, 36) == 2);   // 2 x (1K x 36), or 2 x (2K x 18) side by side
  CHECK(bram36_blocks(32768, 1) == 1);
  CHECK(bram36_blocks(4096, 4) == 0.5);
  CHECK(bram36_blocks(65536, 32) == 64);
  CHECK(bram36_blocks(0, 8) == 0);
}

TEST_CASE("a device not in the devices file is refused naming the field", "[cost]") {
  std::string t = test::small_board();
  t.replace(t.find("frames: 2}"), 10, "frames: 2, device: xc7z999}");
  try {
    parse_board(t);
    FAIL("accepted an unknown device");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).rfind("board.device = 'xc7z999' ", 0) == 0);
  }
  t = test::small_board();
  t.replace(t.find("frames: 2}"), 10, "frames: 2, device: xc7a100t}");
  CHECK(parse_board(t).device == std::optional<std::string>("xc7a100t"));
}

TEST_CASE("matching energy per frame is linear in pixels x disparities", "[cost]") {
  const auto matching_mj = [](int w, int d) {
    test::Sim s = test::make_sim(test::small_board(w, 24, d, 4));
    const Report r = s.sim->run_direct();
    double mj = 0;
    for (const SlotCost& c : r.cost.slots) {
      if (c.kind == "gc" || c.kind == "sad" || c.kind == "ssad" || c.kind == "min_find") {
        mj += c.energy_mj;
      }
    }
    return mj;
  };
  const double e = matching_mj(40, 16);
  REQUIRE(e > 0);
  CHECK(matching_mj(80, 16) / e == Approx(2.0).epsilon(0.03));
  CHECK(matching_mj(40, 32) / e == Approx(2.0).epsilon(0.03));
}

TEST_CASE("the compact table of a board's gc expands to its full table", "[cost]") {
  // the geometry the cost report sizes (grid shift 6, one segment) on the built-in rig: the
  // compact mode reads the same entries, so the board stays bit-exact with table: compact
  for (const char* name : {"default", "cmu1996"}) {  // one gc over all disparities
    const Board b = load_board(std::string(SM_CONFIGS) + "/" + name + ".yaml");
    const BoardInput in = builtin_input(b);
    const Slot& gc = *std::find_if(b.slots.begin(), b.slots.end(),
                                   [](const Slot& s) { return s.kind == Kind::Gc; });
    const sm::compact::CompactTable geo = compact_geometry(b, gc);
    const sm::compact::CompactTable ct =
        sm::compact_report::fit(sm::lut::RectifiedMapping(b.width, b.height, in.baselines,
                                                          b.params.disparities, b.min_disparity),
                                geo.grid_shift(), geo.segment_shift());
    INFO(name);
    CHECK(ct.bytes() == geo.bytes());
    CHECK(sm::compact::expand(ct) == make_table_source(b, in)->materialise());
  }
}

namespace {

/// small_board() with gc0's table in a memory of `mbytes_s` (and `size_mbytes`).
std::string memory_board(const std::string& mbytes_s, const std::string& size = "2",
                         const std::string& gc = "gc0") {
  return test::small_board(128, 64) + "memory:\n  - {gc: " + gc +
         ", kind: external, size_mbytes: " + size + ", mbytes_s: " + mbytes_s +
         ", nj_per_access: 1.3}\n";
}

}  // namespace

TEST_CASE("a table memory of limited bandwidth slows the gc by the factor it predicts", "[cost]") {
  // 3 cameras x 4 lanes: 9 entries of 4 bytes per beat; at 100 MHz one beat per cycle needs
  // 3600 MB/s, 1200 MB/s gives one beat every 3 cycles
  test::Sim s = test::make_sim(memory_board("1200"));
  const Report r = s.sim->run_direct();
  REQUIRE(r.fps);
  const double want = 1200e6 / 36 / (128.0 * 64 * 4);  // beats/s over the gc's beats per frame
  CHECK(r.limit == "memory");
  CHECK(r.bound_fps == Approx(want));
  CHECK(*r.fps / want == Approx(1.0).epsilon(0.02));
  CHECK(r.bottleneck == "gc0");
  CHECK(r.explanation.find("external table memory is the bottleneck") != std::string::npos);
  CHECK(r.bit_exact);
  CHECK(r.cost.slots[2].bandwidth_bytes_s == Approx(36.0 * 128 * 64 * 4 * *r.fps));
}

TEST_CASE("a bad table memory is refused naming the field", "[cost]") {
  const std::pair<std::string, std::string> bad[] = {
      {memory_board("-5"), "memory[0].mbytes_s = -5 "},
      {memory_board("100", "0.01"), "memory[0].size_mbytes = 0.01: the full table of slot gc0"},
      {memory_board("100", "2", "sad0"), "memory[0].gc = 'sad0' is not a gc slot"},
      {memory_board("100", "2", "gc9"), "memory[0].gc = 'gc9' is not a gc slot"}};
  for (const auto& [text, head] : bad) {
    try {
      parse_board(text);
      FAIL("accepted: " << head);
    } catch (const std::invalid_argument& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).rfind(head, 0) == 0);
    }
  }
}
