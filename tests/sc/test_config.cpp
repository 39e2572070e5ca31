// SPDX-License-Identifier: MIT
// Board configuration: the shipped boards parse, and every kind of bad board file is rejected
// with an error naming the field and value.
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "board_text.hpp"
#include "sm/board/config.hpp"

using sm::board::parse_board;
using sm::board::test::small_board;

namespace {

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

void require_error(const std::string& text, const std::string& needle) {
  try {
    parse_board(text);
  } catch (const std::invalid_argument& e) {
    INFO("error: " << e.what());
    CHECK(std::string(e.what()).find(needle) != std::string::npos);
    return;
  }
  FAIL("accepted a bad board; expected an error containing '" << needle << "'");
}

/// The error of parsing `text` must begin with "<field> = <value> " (it names both).
void require_refused(const std::string& text, const std::string& field, const std::string& value) {
  const std::string head = field + " = " + value + " ";
  try {
    parse_board(text);
  } catch (const std::invalid_argument& e) {
    INFO("error: " << e.what());
    CHECK(std::string(e.what()).rfind(head, 0) == 0);
    return;
  }
  FAIL_CHECK("accepted a bad board; expected an error beginning '" << head << "'");
}

/// One refusal: the override key=value on a board, and the value the error must show.
struct Refusal {
  const char* key;
  const char* value;
  const char* shown;  ///< how the error shows the value (nullptr: as given)
};

void require_refusals(const std::string& board, const std::vector<Refusal>& cases) {
  for (const Refusal& c : cases) {
    INFO("--set " << c.key << "=" << c.value);
    std::string text;
    try {
      text = sm::board::apply_overrides(board, {{c.key, c.value}});
    } catch (const std::invalid_argument& e) {  // refused by the override itself
      INFO("error: " << e.what());
      CHECK(std::string(e.what()).rfind(std::string(c.key) + " = '" + c.value + "'", 0) == 0);
      continue;
    }
    require_refused(text, c.key, c.shown != nullptr ? c.shown : c.value);
  }
}

}  // namespace

TEST_CASE("shipped boards parse and validate", "[sc][config]") {
  for (const char* f : {"default", "cmu1996", "scaled", "scaled_stripes"}) {
    INFO(f);
    const auto b = sm::board::load_board(std::string(SM_CONFIGS) + "/" + f + ".yaml");
    CHECK(b.name == f);
  }
  const auto s = sm::board::load_board(std::string(SM_CONFIGS) + "/scaled.yaml");
  CHECK(s.split());
  CHECK(s.slot("gc3").d0 == 48);
  CHECK(s.slot("mf3").d1 == 64);
}

TEST_CASE("the small board parses, matching parameters flow down the chain", "[sc][config]") {
  const auto b = parse_board(small_board());
  CHECK(b.slot("mf0").lanes == 4);
  CHECK(b.slot("ssad0").d1 == 16);
  CHECK(b.slot("sad0").y1 == 24);
  CHECK_FALSE(b.split());
}

TEST_CASE("bad board files give clear errors", "[sc][config]") {
  const std::string ok = small_board();
  SECTION("unknown module") {
    require_error(replace(ok, "module: sad}", "module: sadd}"), "'sadd' is not a known module");
  }
  SECTION("unknown field") {
    require_error(replace(ok, "fifo_depth: 4", "fifo_dept: 4"), "fifo_dept is not a known field");
  }
  SECTION("route to a missing port") {
    require_error(replace(ok, "to: sad0.in}", "to: sad0.inp}"), "no input port 'inp'");
  }
  SECTION("route to a missing slot") {
    require_error(replace(ok, "to: sad0.in}", "to: sad9.in}"), "no slot 'sad9'");
  }
  SECTION("route from a missing port") {
    require_error(replace(ok, "from: gc0.out", "from: gc0.output"), "no output port 'output'");
  }
  SECTION("two drivers on one input") {
    require_error(replace(ok, "{from: sad0.out, to: ssad0.in}",
                          "{from: sad0.out, to: ssad0.in}\n    - {from: dig.out, to: ssad0.in}"),
                  "routed twice");
    std::string t =
        replace(ok, "{from: gc0.out, to: sad0.in}", "{from: gc0.out, to: [sad0.in, sadb.in]}");
    t = replace(t, "    - {from: mf0.out, to: link.in}",
                "    - {from: mf0.out, to: link.in}\n    - {from: sadb.out, to: ssad0.in}");
    t = replace(t, "  - {name: link, module: dsp_link}",
                "  - {name: link, module: dsp_link}\n  - {name: sadb, module: sad}");
    require_error(t, "'ssad0.in' has two drivers: 'sad0.out' and 'sadb.out'");
  }
  SECTION("an input without driver") {
    require_error(replace(ok, "    - {from: sad0.out, to: ssad0.in}\n", ""),
                  "'sad0.out' is not routed");
  }
  SECTION("wrong stream kind") {
    require_error(replace(ok, "{from: gc0.out, to: sad0.in}", "{from: gc0.out, to: ssad0.in}"),
                  "carries gc beats but 'ssad0.in' takes sad beats");
  }
  SECTION("a route to a slot that does not exist, further down a chain") {
    std::string t =
        replace(ok, "  - {name: link, module: dsp_link}",
                "  - {name: link, module: dsp_link}\n  - {name: sa, module: sad, lanes: 4, "
                "disparities: [0, 16], stripe: [0, 24]}\n  - {name: sb, module: ssad}");
    t = replace(t, "    - {from: mf0.out, to: link.in}",
                "    - {from: mf0.out, to: link.in}\n    - {from: sa.out, to: sb.in}\n    - {from: "
                "sb.out, to: mfx.in}");
    require_error(t, "no slot 'mfx'");
  }
  SECTION("a link too narrow for its stream") {
    require_error(
        replace(ok, "link_width: 512", "link_width: 40"),
        "crossbar.link_width = 40 bits is too narrow for the gc stream of 'gc0.out' (75 bits");
  }
  SECTION("disparity range not covered exactly once") {
    require_error(replace(ok, "lanes: 4}", "lanes: 4, disparities: [0, 12]}"),
                  "disparity 12 of row 0 is covered by 0 min_find modules");
  }
  SECTION("inconsistent chain") {
    require_error(
        replace(ok, "{name: ssad0, module: ssad}", "{name: ssad0, module: ssad, lanes: 2}"),
        "slots.ssad0.lanes = 2 differs from its input 'sad0' (4)");
  }
  SECTION("pixel clock above the board clock") {
    require_error(replace(ok, "pixel_clock_mhz: 100", "pixel_clock_mhz: 150"),
                  "cameras.pixel_clock_mhz = 150 is above board.clock_mhz = 100");
  }
  SECTION("out-of-range values") {
    require_error(replace(ok, "count: 3", "count: 7"), "cameras.count = 7 is out of range [2, 6]");
    require_error(replace(ok, "window: 5", "window: 4"), "pipeline.window = 4 is not odd");
    require_error(replace(ok, "lanes: 4}", "lanes: 17}"), "slots.gc0.lanes = 17 is out of range");
    require_error(replace(ok, "fifo_depth: 4", "fifo_depth: 0"), "fifo_depth = 0 is out of range");
  }
  SECTION("missing pieces") {
    require_error(replace(ok, "  - {name: link, module: dsp_link}\n", ""), "exactly one dsp_link");
    require_error(replace(ok, "board: {clock_mhz: 100, frames: 2}\n", ""), "board is required");
    require_error("a: [", "not valid YAML");
  }
  SECTION("the shorthand checks its chain count") {
    std::string t = sm::board::test::chains_board(17, "disparity");
    require_error(t, "matching.chains = 17 is out of range");
  }
  SECTION("the shorthand's table form goes to every gc, and only full or compact") {
    const std::string t = sm::board::test::chains_board(2, "disparity");
    const std::string compact = replace(t, "lanes: 4}", "lanes: 4, table: compact}");
    const sm::board::Board b = sm::board::parse_board(compact);
    int gcs = 0;
    for (const sm::board::Slot& s : b.slots) {
      CHECK(s.compact == (s.kind == sm::board::Kind::Gc));
      gcs += s.kind == sm::board::Kind::Gc;
    }
    CHECK(gcs == 2);
    require_error(replace(t, "lanes: 4}", "lanes: 4, table: small}"),
                  "matching.table = 'small' is not 'full' or 'compact'");
  }
}

TEST_CASE("a real loop is found", "[sc][config]") {
  // a merge that feeds one of its own chains: slots/routes written out
  const std::string t =
      "board: {clock_mhz: 100}\n"
      "cameras: {count: 2, width: 16, height: 8, pixel_clock_mhz: 10}\n"
      "pipeline: {disparities: 4, window: 3}\n"
      "crossbar:\n"
      "  routes:\n"
      "    - {from: dig.out, to: front.in}\n"
      "    - {from: front.out, to: gc0.in}\n"
      "    - {from: gc0.out, to: sad0.in}\n"
      "    - {from: sad0.out, to: ssad0.in}\n"
      "    - {from: ssad0.out, to: mf0.in}\n"
      "    - {from: mf0.out, to: [m.in0, link.in]}\n"
      "    - {from: m.out, to: m.in1}\n"
      "slots:\n"
      "  - {name: dig, module: digitizer}\n"
      "  - {name: front, module: front}\n"
      "  - {name: gc0, module: gc, lanes: 2}\n"
      "  - {name: sad0, module: sad}\n"
      "  - {name: ssad0, module: ssad}\n"
      "  - {name: mf0, module: min_find}\n"
      "  - {name: m, module: merge}\n"
      "  - {name: link, module: dsp_link}\n";
  require_error(t, "the routes form a loop: m -> m");
}

TEST_CASE("overrides edit a board before it is parsed", "[sc][config]") {
  const std::string t = sm::board::apply_overrides(
      small_board(), {{"cameras.width", "32"}, {"slots.gc0.lanes", "2"}});
  const auto b = parse_board(t);
  CHECK(b.width == 32);
  CHECK(b.slot("sad0").lanes == 2);
  const auto c = parse_board(sm::board::apply_overrides(sm::board::test::chains_board(2, "stripe"),
                                                        {{"matching.chains", "3"}}));
  CHECK(c.slot("mf2").y0 == 16);
}

TEST_CASE("every field refuses null, empty, NaN, inf, a wrong type and values out of range",
          "[sc][config]") {
  // the message begins "<field> = <value> ", ranges are printed as integers
  require_refusals(
      small_board(),
      {
          {"board.clock_mhz", "0", nullptr},
          {"board.clock_mhz", ".nan", nullptr},
          {"board.clock_mhz", ".inf", nullptr},
          {"board.clock_mhz", "-.inf", nullptr},
          {"board.clock_mhz", "~", "null"},
          {"board.clock_mhz", "fast", nullptr},
          {"board.frames", "0", nullptr},
          {"board.frames", "1001", nullptr},
          {"board.frames", "-1", nullptr},
          {"board.frames", "1.5", nullptr},
          {"board.frames", "~", "null"},
          {"board.frames", "''", "''"},
          {"board.frames", "[3]", nullptr},
          {"board.frames", "{a: 3}", nullptr},
          {"board.frames", ".nan", nullptr},
          {"board.frames", "99999999999999999999", nullptr},
          {"board.watchdog_cycles", "0", nullptr},
          {"board.watchdog_cycles", "-5", nullptr},
          {"board.watchdog_cycles", "null", "null"},
          {"cameras.count", "1", nullptr},
          {"cameras.count", "7", nullptr},
          {"cameras.width", "0", nullptr},
          {"cameras.width", "2049", nullptr},
          {"cameras.width", "010", nullptr},
          {"cameras.width", "0x10", nullptr},
          {"cameras.height", "~", "null"},
          {"cameras.pixel_clock_mhz", ".nan", nullptr},
          {"cameras.pixel_clock_mhz", "101", nullptr},
          {"cameras.h_blank", "-1", nullptr},
          {"cameras.v_blank", "100001", nullptr},
          {"cameras.mode", "''", "''"},
          {"cameras.mode", "~", "null"},
          {"pipeline.disparities", "0", nullptr},
          {"pipeline.disparities", "257", nullptr},
          {"pipeline.window", "4", nullptr},
          {"pipeline.window", "15", nullptr},
          {"pipeline.window", "~", "null"},
          {"pipeline.window", "''", "''"},
          {"pipeline.log_size", "2", nullptr},
          {"pipeline.log_size", "17", nullptr},
          {"pipeline.log_sigma", ".nan", nullptr},
          {"pipeline.log_sigma", "0.4", nullptr},
          {"pipeline.log_sigma", ".inf", nullptr},
          {"pipeline.compress_scale", "0", nullptr},
          {"pipeline.compress_scale", "32768", nullptr},
          {"pipeline.min_disparity", "1001", nullptr},
          {"fifo_depth", "0", nullptr},
          {"fifo_depth", "1048577", nullptr},
          {"fifo_depth", "~", "null"},
          {"crossbar.link_width", "0", nullptr},
          {"crossbar.link_width", "65537", nullptr},
          {"crossbar.latency", "-1", nullptr},
          {"crossbar.latency", "1001", nullptr},
          {"name", "''", "''"},
          {"name", "~", "null"},
          {"slots.gc0.lanes", "0", nullptr},
          {"slots.gc0.lanes", "17", nullptr},
          {"slots.gc0.lanes", "~", "null"},
          {"slots.gc0.fifo_depth", "0", nullptr},
          {"slots.gc0.fifo_depth", "1048577", nullptr},
          {"slots.gc0.disparities", "[-1, -1]", nullptr},
          {"slots.gc0.stripe", "[-1, -1]", nullptr},
          {"slots.gc0.disparities", "[0]", nullptr},
          {"slots.gc0.disparities", "[0, x]", "x"},
          {"slots.gc0.stripe", "[0, .nan]", ".nan"},
          {"slots.gc0.disparities", "~", "null"},
          {"slots.gc0.table_ports", "0", nullptr},
          {"slots.gc0.table_ports", "82", nullptr},
          {"slots.gc0.impl", "''", "''"},
          {"slots.gc0.impl", "fpga", "'fpga'"},
          {"slots.link.stall_after", "-5", nullptr},
          {"slots.link.stall_after", "~", "null"},
          {"slots.link.link_mbytes_s", "0", nullptr},
          {"slots.link.link_mbytes_s", ".nan", nullptr},
          {"slots.link.link_mbytes_s", ".inf", nullptr},
          {"pipeline.window", "", nullptr},  // --set pipeline.window='' (the shell's empty value)
          {"pipeline", "~", "null"},
          {"cameras", "[1]", nullptr},
          {"crossbar", "5", nullptr},
          {"crossbar.routes", "~", "null"},
      });
  const std::string no_slots = small_board().substr(0, small_board().find("slots:\n"));
  require_refused(no_slots + "slots: ~\n", "slots", "null");
  require_refused(no_slots + "slots: {a: 1}\n", "slots", "{a: 1}");
  require_refused(no_slots + "slots:\n  - {name: dig, module: ''}\n", "slots.dig.module", "''");
  // the shorthand
  require_refusals(sm::board::test::chains_board(2, "disparity"),
                   {
                       {"matching.lanes", "0", nullptr},
                       {"matching.lanes", "~", "null"},
                       {"matching.chains", "0", nullptr},
                       {"matching.fifo_depth", "0", nullptr},
                       {"matching.table_ports", "0", nullptr},
                       {"matching.split", "''", "''"},
                   });
}

TEST_CASE("ranges are printed as integers", "[sc][config]") {
  require_error(sm::board::apply_overrides(small_board(), {{"fifo_depth", "1048577"}}),
                "fifo_depth = 1048577 is out of range [1, 1048576]");
  require_error(sm::board::apply_overrides(small_board(), {{"board.watchdog_cycles", "0"}}),
                "board.watchdog_cycles = 0 is out of range [1, 1000000000000]");
}

TEST_CASE("a key given twice is refused at every level, naming its path", "[sc][config]") {
  const std::string ok = small_board();
  require_refused(replace(ok, "fifo_depth: 4\n", "fifo_depth: 4\nfifo_depth: 8\n"), "fifo_depth",
                  "8");
  require_refused(replace(ok, "width: 40,", "width: 40, width: 64,"), "cameras.width", "64");
  require_refused(replace(ok, "lanes: 4}", "lanes: 4, lanes: 2}"), "slots.gc0.lanes", "2");
  require_refused(replace(ok, "to: sad0.in}", "to: sad0.in, to: x.in}"), "crossbar.routes[2].to",
                  "x.in");
  require_refused(replace(ok, "board: {clock_mhz: 100, frames: 2}\n",
                          "board: {clock_mhz: 100, frames: 2}\nboard: {clock_mhz: 50}\n"),
                  "board", "{clock_mhz: 50}");
  // a duplicate that an override does not touch is still found, with the file's lines
  CHECK_THROWS_WITH(sm::board::apply_overrides(replace(ok, "width: 40,", "width: 40, width: 64,"),
                                               {{"cameras.height", "16"}}),
                    Catch::StartsWith("cameras.width = 64 is given twice (line 3)"));
}

TEST_CASE("not given is not a value: defaults are resolved after parsing", "[sc][config]") {
  const auto b = parse_board(small_board());
  CHECK(b.slot("gc0").lanes == 4);
  CHECK(b.slot("sad0").fifo_depth == 4);     // the board's
  CHECK(b.slot("gc0").table_ports == 0);     // as many as a beat needs
  CHECK_FALSE(b.slot("link").stall_after);   // never
  CHECK(b.slot("link").link_mbytes_s == 0);  // unlimited
  CHECK(b.watchdog_cycles == 0);             // automatic
  // the ends of every documented range are accepted
  const auto e =
      parse_board(sm::board::apply_overrides(small_board(), {{"board.frames", "1000"},
                                                             {"board.watchdog_cycles", "1"},
                                                             {"fifo_depth", "1048576"},
                                                             {"slots.sad0.fifo_depth", "1"},
                                                             {"slots.link.stall_after", "0"},
                                                             {"slots.link.link_mbytes_s", "0.001"},
                                                             {"slots.gc0.table_ports", "1"},
                                                             {"crossbar.latency", "0"}}));
  CHECK(e.frames == 1000);
  CHECK(e.slot("sad0").fifo_depth == 1);
  CHECK(e.slot("ssad0").fifo_depth == 1048576);
  CHECK(*e.slot("link").stall_after == 0);
  CHECK(e.slot("gc0").table_ports == 1);
  CHECK(e.slot("link").link_mbytes_s == 0.001);
  // the shorthand's table_ports applies to its gcs only
  const auto c = parse_board(sm::board::apply_overrides(
      sm::board::test::chains_board(2, "disparity"), {{"matching.table_ports", "3"}}));
  CHECK(c.slot("gc1").table_ports == 3);
  CHECK(c.slot("sad1").table_ports == 0);
}
