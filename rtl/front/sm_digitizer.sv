// SPDX-License-Identifier: MIT
// Digitizer: one RGB camera pixel to 8-bit grey with the ITU-R BT.601 integer weights of
// docs/pipeline.md, g = (77 R + 150 G + 29 B + 128) >> 8 (exact, 0..255; grey RGB (v, v, v) gives v).
// The markers sof/eol pass through unchanged; the unit keeps no frame state.
// Latency: 1 cycle (a beat taken at edge n is offered at the output after edge n).
// Throughput: 1 beat/cycle; cycles per frame W H (+ 1 cycle latency for a single frame).
// Paths: the output is an sm_stream_reg, so valid_o, data_o and ready_o come from registers only
// (valid, ready and data paths are cut). In reset ready_o is low.
// Limits: none (any frame size; the unit does not look at the markers).
`include "sm_assert.svh"

module sm_digitizer (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  /// Camera pixels in raster order with in-band sof/eol.
  input  logic                 valid_i,
  output logic                 ready_o,
  input  sm_pkg::rgb_beat_t    data_i,
  /// Grey pixels, same order and markers.
  output logic                 valid_o,
  input  logic                 ready_i,
  output sm_pkg::grey_beat_t   data_o
);
  localparam int unsigned WeightBits = 16;  // 77 * 255 + 150 * 255 + 29 * 255 + 128 < 2^16

  logic [WeightBits-1:0] weighted;
  logic [7:0] unused_fraction;  // the bits below the >> 8
  sm_pkg::grey_beat_t grey_d;

  always_comb begin
    weighted = WeightBits'(77) * WeightBits'(data_i.rgb[23:16]) +
               WeightBits'(150) * WeightBits'(data_i.rgb[15:8]) +
               WeightBits'(29) * WeightBits'(data_i.rgb[7:0]) + WeightBits'(128);
    grey_d.m = data_i.m;
    grey_d.grey = weighted[WeightBits-1:8];
    unused_fraction = weighted[7:0];
  end

  sm_stream_reg #(
    .Width($bits(grey_d))
  ) u_out_reg (
    .clk_i,
    .rst_ni,
    .valid_i,
    .ready_o,
    .data_i(grey_d),
    .valid_o,
    .ready_i,
    .data_o
  );

  `SM_ASSERT_STABLE(in_stable, valid_i, ready_o, data_i)
endmodule
