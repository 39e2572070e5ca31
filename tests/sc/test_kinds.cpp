// SPDX-License-Identifier: MIT
// The table of module kinds: the built-in rows, and a kind added through the table (a
// pass-through register slot) that the checks, the board and the report all know.
#include <memory>
#include <string>

#include <catch2/catch.hpp>

#include "board_text.hpp"
#include "sim_helpers.hpp"
#include "sm/board/kinds.hpp"

using namespace sm::board;
using sm::board::test::make_sim;
using sm::board::test::small_board;

namespace {

/// The kind "reg", a pass-through register slot on the min_find stream, for the life of the
/// object.
struct RegKind {
  Kind kind;
  RegKind() {
    KindInfo k;
    k.name = "reg";
    k.inputs = {{"in", Stream::MinFind}};
    k.outputs = {{"out", Stream::MinFind}};
    k.build = [](const BuildContext& c) -> std::unique_ptr<Unit> {
      // the model class: a register stage (models.hpp), as the SAD's output register
      return std::make_unique<RegStage>(c.slot.name, find_kind("reg")->kind);
    };
    k.explain = [](const Board&, const Slot&, const Unit&) {
      return std::string("; a register passes one beat per cycle");
    };
    kind = add_kind(k);
  }
  ~RegKind() { remove_kind(kind); }
  RegKind(const RegKind&) = delete;
  RegKind& operator=(const RegKind&) = delete;
};

/// small_board() with a register slot reg0 between the min-finder and the link.
std::string reg_board(const std::string& reg_fields = "") {
  std::string t = small_board();
  const std::string route = "{from: mf0.out, to: link.in}";
  t.replace(t.find(route), route.size(),
            "{from: mf0.out, to: reg0.in}\n    - {from: reg0.out, to: link.in}");
  return t + "  - {name: reg0, module: reg" + reg_fields + "}\n";
}

std::string error_of(const std::string& text) {
  try {
    parse_board(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("kinds table: one row per built-in kind, in Kind order", "[sc][kinds]") {
  const Kind all[] = {Kind::Digitizer, Kind::Front,   Kind::Gc,    Kind::Sad,
                      Kind::Ssad,      Kind::MinFind, Kind::Merge, Kind::DspLink};
  REQUIRE(kinds().size() == 8);
  for (Kind k : all) {
    CHECK(kind_info(k).kind == k);
    CHECK(find_kind(kind_name(k)) == &kind_info(k));
    CHECK(kind_info(k).build);
    CHECK(kind_info(k).explain);
  }
  CHECK(find_kind("reg") == nullptr);
  CHECK(kind_names([](const KindInfo& k) { return k.rtl; }, " and ") ==
        "front, sad, ssad and min_find");
  CHECK(kind_names([](const KindInfo& k) { return k.chain != Chain::None; }) ==
        "gc, sad, ssad, min_find");
}

TEST_CASE("a kind added through the table: checked, built, run and reported", "[sc][kinds]") {
  const RegKind reg;
  CHECK(kind_name(reg.kind) == std::string("reg"));
  // the checks read the table: the kind is known, its ports and streams are checked
  CHECK_THAT(error_of(small_board() + "  - {name: x, module: regs}\n"),
             Catch::Contains("(digitizer, front, gc, sad, ssad, min_find, merge, dsp_link, reg)"));
  CHECK(error_of(reg_board(", impl: rtl")) ==
        "slots.reg0.impl = 'rtl': only front, sad, ssad and min_find have an RTL wrapper");
  CHECK(error_of(reg_board(", lanes: 4")) ==
        "slots.reg0: lanes / disparities / stripe apply only to gc, sad, ssad, min_find");
  std::string wrong = reg_board();
  wrong.replace(wrong.find("to: mf0.in"), 10, "to: reg0.in");
  CHECK(error_of(wrong) ==
        "crossbar.routes[4]: 'ssad0.out' carries ssad beats but 'reg0.in' takes min_find beats");

  // a board with it runs bit-exact at the same frame rate, the register adding latency
  auto plain = make_sim(small_board());
  const Report p = plain.sim->run_direct();
  auto s = make_sim(reg_board());
  const Report r = s.sim->run_direct();
  INFO(r.to_table());
  CHECK(r.bit_exact);
  CHECK(r.frames == 2);
  CHECK(r.cycles_per_frame == p.cycles_per_frame);
  CHECK(r.latency_cycles > p.latency_cycles);
  bool listed = false;
  for (const ModuleReport& m : r.modules) {
    if (m.name == "reg0") {
      listed = true;
      CHECK(m.kind == "reg");
      CHECK(m.act.busy == 2 * 40 * 24);  // one beat per pixel and frame
    }
  }
  CHECK(listed);
  CHECK(r.fifos.size() == p.fifos.size() + 1);
}
