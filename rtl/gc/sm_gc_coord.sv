// SPDX-License-Identifier: MIT
// Geometry compensation, coordinate step: one point {y, x} (signed, InBits each, 1/16 px: a table
// entry, or an entry moved by the row offset's shift) to the four neighbour coordinates and the
// fractions, with the out-of-image rule of golden sm::gc_sample:
//   Xc = clamp(X, 0, 16 (W - 1)),  x0 = Xc >> 4,  fx = Xc & 15,  x1 = min(x0 + 1, W - 1)
// and likewise for Y. Purely combinational (latency 0): two comparators and a mux per axis, one
// incrementer and one comparator for x1 / y1. Limits: W, H <= 2048 (16 (W - 1) fits 15 bits).
`include "sm_assert.svh"

module sm_gc_coord #(
  /// Column index width, bits, 1..11 (clog2 of the maximum width).
  parameter int unsigned XBits = 5,
  /// Row index width, bits, 1..11 (clog2 of the maximum height).
  parameter int unsigned YBits = 5,
  /// Bits of each input coordinate, 16..32 (16: a table entry; sm_gc passes 20 for moved points).
  parameter int unsigned InBits = sm_limits_pkg::GcCoordBits,
  localparam int unsigned CoordBits = sm_limits_pkg::GcCoordBits,
  localparam int unsigned SubpixBits = sm_limits_pkg::SubpixBits
) (
  input  logic [2*InBits-1:0]    entry_i,  ///< {y, x}, x in the low half, both signed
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
  `SM_ASSERT_INIT(in_bits_range, InBits >= CoordBits && InBits <= 32, "InBits must be 16..32")

  // One bit wider than the input, so that 0 and the (positive) maxima compare as signed values.
  localparam int unsigned SBits = InBits + 1;

  logic signed [SBits-1:0] x, y, xmax, ymax, xs, ys;
  logic unused_hi;

  always_comb begin
    x = $signed({entry_i[InBits-1], entry_i[InBits-1:0]});
    y = $signed({entry_i[2*InBits-1], entry_i[2*InBits-1:InBits]});
    xmax = $signed(SBits'(xmax_i));
    ymax = $signed(SBits'(ymax_i));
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
