// SPDX-License-Identifier: MIT
// Compact geometry compensation, exact bilinear interpolation of one node word (docs/lut.md
// "Compact form", golden sm::compact::interpolate), G = 2^g:
//   top = a (G - u) + b u,  bot = c (G - u) + d u,  val = top (G - v) + bot v,
//   res = (val + 2^(2g-1)) >>> 2g                     (round half up)
// with a, b, c, d the word of the nodes (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1).
// Three registered stages (a free-running pipeline, no valid, no reset): top / bot (one product by
// a 7-bit factor and an add each), val (the same), res (an add and a shift by 2g). u_i comes with
// the nodes, v_i one cycle later (when top / bot are registered); res_o follows 3 cycles after the
// nodes. Exact for any Bits-bit signed node values: |top| <= 2^(Bits+5) fits Bits + 6 bits, |val|
// plus the half unit fits Bits + 12 bits, and res lies between the smallest and largest node.
`include "sm_assert.svh"

module sm_gc_bilerp #(
  /// Node word width, signed bits, 2..32 (29 for positions, 25 for steps).
  parameter int unsigned Bits = 29,
  localparam int unsigned TopBits = Bits + 6,
  localparam int unsigned ValBits = Bits + 12
) (
  input  logic                   clk_i,
  input  logic [2:0]             grid_shift_i,  ///< g, 2..6 (quasi-static)
  input  logic signed [Bits-1:0] a_i,           ///< node (i, j)
  input  logic signed [Bits-1:0] b_i,           ///< node (i + 1, j)
  input  logic signed [Bits-1:0] c_i,           ///< node (i, j + 1)
  input  logic signed [Bits-1:0] d_i,           ///< node (i + 1, j + 1)
  input  logic [5:0]             u_i,           ///< x & (G - 1), with the nodes
  input  logic [5:0]             v_i,           ///< y & (G - 1), one cycle after the nodes
  output logic signed [Bits-1:0] res_o          ///< 3 cycles after the nodes
);
  `SM_ASSERT_INIT(bits_range, Bits >= 2 && Bits <= 32, "Bits must be 2..32")

  logic [6:0] gsz, gu, gv;
  logic [3:0] shift;
  logic signed [TopBits-1:0] top_d, bot_d, top_q, bot_q;
  logic signed [ValBits-1:0] val_d, val_q, half;
  logic signed [Bits-1:0] res_d, res_q;

  always_comb begin
    gsz = 7'd1 << grid_shift_i;
    gu = gsz - {1'b0, u_i};
    gv = gsz - {1'b0, v_i};
    shift = {grid_shift_i, 1'b0};
    half = $signed(ValBits'(1) << (shift - 4'd1));
    top_d = TopBits'(a_i) * $signed(TopBits'(gu)) + TopBits'(b_i) * $signed(TopBits'(u_i));
    bot_d = TopBits'(c_i) * $signed(TopBits'(gu)) + TopBits'(d_i) * $signed(TopBits'(u_i));
    val_d = ValBits'(top_q) * $signed(ValBits'(gv)) + ValBits'(bot_q) * $signed(ValBits'(v_i));
    res_d = Bits'((val_q + half) >>> shift);
  end

  always_ff @(posedge clk_i) begin
    top_q <= top_d;
    bot_q <= bot_d;
    val_q <= val_d;
    res_q <= res_d;
  end

  assign res_o = res_q;
endmodule
