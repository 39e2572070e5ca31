// SPDX-License-Identifier: MIT
// Assertion macros of the project. They stay ON under Verilator (build with --assert); under
// synthesis (SYNTHESIS defined, as yosys does) they expand to nothing.
//   SM_ASSERT(name, prop, msg)              concurrent, clk_i / rst_ni
//   SM_ASSERT_CLK(name, prop, clk, rst, msg) concurrent, explicit clock and active-high reset
//   SM_ASSERT_INIT(name, cond, msg)         elaboration-time parameter check ($fatal)
//   SM_ASSERT_STABLE(name, valid, ready, data)  valid/ready stream rule: a stalled beat stays
`ifndef SM_ASSERT_SVH
`define SM_ASSERT_SVH

`ifndef SYNTHESIS
`define SM_ASSERT_CLK(name, prop, clk, rst, msg) \
  name: assert property (@(posedge clk) disable iff (rst) (prop)) \
    else $error("%m: %s", msg);
`define SM_ASSERT(name, prop, msg) `SM_ASSERT_CLK(name, prop, clk_i, !rst_ni, msg)
`define SM_ASSERT_INIT(name, cond, msg) \
  if (!(cond)) begin : name \
    $fatal(1, msg); \
  end
`define SM_ASSERT_STABLE(name, valid, ready, data) \
  `SM_ASSERT(name, (valid) && !(ready) |=> (valid) && $stable(data), \
             "a stalled beat must keep valid high and data stable")
`else
`define SM_ASSERT_CLK(name, prop, clk, rst, msg)
`define SM_ASSERT(name, prop, msg)
`define SM_ASSERT_INIT(name, cond, msg)
`define SM_ASSERT_STABLE(name, valid, ready, data)
`endif

`endif  // SM_ASSERT_SVH
