// SPDX-License-Identifier: MIT
// Geometry compensation, coordinate step: one table entry {y16, x16} (signed, 1/16 px) to the four
// neighbour coordinates and the fractions, with the out-of-image rule of golden sm::gc_sample:
//   Xc = clamp(X, 0, 16 (W - 1)),  x0 = Xc >> 4,  fx = Xc & 15,  x1 = min(x0 + 1, W - 1)
// and likewise for Y. Purely combinational (latency 0): two comparators and a mux per axis, one
// incrementer and one comparator for x1 / y1. Limits: W, H <= 2048 (16 (W - 1) fits 15 bits).
`include "sm_assert.svh"

module sm_gc_coord #(
  /// Column index width, bits, 1..11 (clog2 of the maximum width).
  parameter int unsigned XBits = 5,
  /// Row index width, bits, 1..11 (clog2 of the maximum height).
  parameter int unsigned YBits = 5,
  localparam int unsigned CoordBits = sm_limits_pkg::GcCoordBits,
  localparam int unsigned SubpixBits = sm_limits_pkg::SubpixBits
) (
  input  logic [2*CoordBits-1:0] entry_i,  ///< table word {y16, x16}, x16 in the low half
  input  logic [CoordBits-1:0]   xmax_i,   ///< 16 (W - 1)
  input  logic [CoordBits-1:0]   ymax_i,   ///< 16 (H - 1)
  input  logic [XBits-1:0]       wm1_i,    ///< W - 1
  input  logic [YBits-1:0]       hm1_i,    ///< H - 1
  output logic [XBits-1:0]       x0_o,
  output logic [XBits-1:0]       x1_o,
  output logic [YBits-1:0]       y0_o,
  output logic [YBits-1:0]       y1_o,
  output logic [SubpixBits-1:0]  fx_o,
  output logic [SubpixBits-1:0]  fy_o
);
  `SM_ASSERT_INIT(xbits_range, XBits >= 1 && XBits + SubpixBits < CoordBits,
                  "XBits must be 1..11")
  `SM_ASSERT_INIT(ybits_range, YBits >= 1 && YBits + SubpixBits < CoordBits,
                  "YBits must be 1..11")

  // One bit wider than the entry, so that 0 and the (positive) maxima compare as signed values.
  localparam int unsigned SBits = CoordBits + 1;

  logic signed [SBits-1:0] x, y, xmax, ymax, xs, ys;
  logic unused_hi;

  always_comb begin
    x = $signed({entry_i[CoordBits-1], entry_i[CoordBits-1:0]});
    y = $signed({entry_i[2*CoordBits-1], entry_i[2*CoordBits-1:CoordBits]});
    xmax = $signed({1'b0, xmax_i});
    ymax = $signed({1'b0, ymax_i});
    xs = x;
    if (x < 0) xs = '0;
    else if (x > xmax) xs = xmax;
    ys = y;
    if (y < 0) ys = '0;
    else if (y > ymax) ys = ymax;
  end

  assign x0_o = xs[SubpixBits +: XBits];
  assign y0_o = ys[SubpixBits +: YBits];
  assign fx_o = xs[SubpixBits-1:0];
  assign fy_o = ys[SubpixBits-1:0];
  assign x1_o = (x0_o == wm1_i) ? x0_o : x0_o + 1'b1;
  assign y1_o = (y0_o == hm1_i) ? y0_o : y0_o + 1'b1;
  // 0 <= xs <= 16 (W - 1) < 2^(XBits + 4): the top bits of the clamped values are always 0.
  assign unused_hi = ^{xs[SBits-1:SubpixBits+XBits], ys[SBits-1:SubpixBits+YBits]};
endmodule
