// SPDX-License-Identifier: MIT
// Geometry compensation, bilinear step: the exact 4-neighbour interpolation of 4-bit codes and the
// round-half-up to a 4.4 fixed-point sample, as golden sm::gc_sample (docs/pipeline.md):
//   top = 16 p00 + fx (p10 - p00),  bot = 16 p01 + fx (p11 - p01)
//   v   = 16 top + fy (bot - top)   (0..3840),   s = (v + 8) >> 4   (0..240)
// Purely combinational (latency 0, the caller registers its inputs and its output); two 5 x 5 bit
// and one 5 x 10 bit signed products, five adders.
module sm_gc_interp #(
  localparam int unsigned CodeBits = sm_limits_pkg::CodeBits,
  localparam int unsigned SubpixBits = sm_limits_pkg::SubpixBits,
  localparam int unsigned SampleBits = sm_limits_pkg::SampleBits
) (
  input  logic [CodeBits-1:0]   p00_i,   ///< code at (x0, y0)
  input  logic [CodeBits-1:0]   p10_i,   ///< code at (x1, y0)
  input  logic [CodeBits-1:0]   p01_i,   ///< code at (x0, y1)
  input  logic [CodeBits-1:0]   p11_i,   ///< code at (x1, y1)
  input  logic [SubpixBits-1:0] fx_i,    ///< horizontal fraction, 1/16 px
  input  logic [SubpixBits-1:0] fy_i,    ///< vertical fraction, 1/16 px
  output logic [SampleBits-1:0] samp_o   ///< 4.4 fixed point, 0..240
);
  // Sized so that nothing overflows: |p10 - p00| <= 15 (5 bits signed), |fx (p10 - p00)| <= 225
  // and 0 <= top, bot <= 240 and |bot - top| <= 240 (10 bits), |fy (bot - top)| <= 3600 and
  // 0 <= v <= 3840, v + 8 < 4096 (14 bits). tests/rtl/test_gc.cpp checks all 2^24 inputs against
  // golden gc_sample. (609 generic yosys cells, against 673 for plain 14-bit arithmetic.)
  logic signed [4:0] fx, fy, dx0, dx1;
  logic signed [9:0] tx0, tx1, top, bot, dy;
  logic signed [13:0] ty, v, v_rnd;
  logic unused_rnd;

  always_comb begin
    fx = $signed({1'b0, fx_i});
    fy = $signed({1'b0, fy_i});
    dx0 = $signed({1'b0, p10_i}) - $signed({1'b0, p00_i});
    dx1 = $signed({1'b0, p11_i}) - $signed({1'b0, p01_i});
    tx0 = fx * dx0;
    tx1 = fx * dx1;
    top = $signed({2'b00, p00_i, {SubpixBits{1'b0}}}) + tx0;
    bot = $signed({2'b00, p01_i, {SubpixBits{1'b0}}}) + tx1;
    dy = bot - top;
    ty = fy * dy;
    v = $signed({top, {SubpixBits{1'b0}}}) + ty;
    v_rnd = v + 14'sd8;
  end

  assign samp_o = v_rnd[SubpixBits +: SampleBits];
  // v + 8 is 0..3848: its top bits are always 0, its low bits are the dropped fraction.
  assign unused_rnd = ^{v_rnd[13:SubpixBits+SampleBits], v_rnd[SubpixBits-1:0]};
endmodule
