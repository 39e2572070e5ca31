// SPDX-License-Identifier: MIT
// SAD unit: for every beat of the matching stream (one pixel, one group of Lanes disparities) the
// sum over the non-base cameras c = 1..NumCams-1 of |samp[l][c-1] - base| per lane l
// (docs/pipeline.md "SAD", golden sm::sad). GC beat in, SAD beat out (docs/rtl.md):
//   GC beat  (MSB..LSB): sof, eol, eop, base[7:0], samp[Lanes-1:0][NumCams-2:0][7:0]
//   SAD beat (MSB..LSB): sof, eol, eop, sad[Lanes-1:0][10:0]
// Every lane is computed the same way, including the lanes with d >= D of a last group (the GC
// sends zeros there), so they pass through deterministically; the markers pass unchanged.
//
// Latency: 1 cycle (a beat taken at edge n is offered at the output after edge n).
// Throughput: 1 beat/cycle in and out when not stalled; no state, so no frame overhead: a frame
// of B = W H G beats (G = ceil(D / Lanes)) leaves its last beat B cycles after its first beat
// entered (edge of the last output transfer minus edge of the first input transfer, no stalls).
// Paths: the SAD is computed combinationally in front of an sm_stream_reg, which cuts valid, ready
// and data: no combinational path from any input to any output.
// Limits: NumCams 2..6, Lanes 1..16; samples 0..240 give SAD 0..1200 (any 8-bit samples up to
// NumCams 6 still fit the 11-bit SAD: 5 x 255 = 1275 < 2048).
`include "sm_assert.svh"

module sm_sad #(
  /// Cameras including the base camera, 2..6.
  parameter int unsigned NumCams = 2,
  /// Disparities per beat (P), 1..16.
  parameter int unsigned Lanes = 1,
  localparam int unsigned SampW = sm_limits_pkg::SampleBits,
  localparam int unsigned SadW = sm_limits_pkg::SadBits,
  localparam int unsigned SampAllW = SampW * Lanes * (NumCams - 1),
  /// GC beat width: 3 markers, base, samples.
  localparam int unsigned InW = sm_pkg::MatchHdrBits + SampW + SampAllW,
  /// SAD beat width: 3 markers, sad per lane.
  localparam int unsigned OutW = sm_pkg::MatchHdrBits + SadW * Lanes
) (
  input  logic            clk_i,
  input  logic            rst_ni,
  input  logic            gc_valid_i,
  output logic            gc_ready_o,
  input  logic [InW-1:0]  gc_data_i,
  output logic            sad_valid_o,
  input  logic            sad_ready_i,
  output logic [OutW-1:0] sad_data_o
);
  `SM_ASSERT_INIT(num_cams_range, NumCams >= 2 && NumCams <= 6, "NumCams must be 2..6")
  `SM_ASSERT_INIT(lanes_range, Lanes >= 1 && Lanes <= 16, "Lanes must be 1..16")

  logic [SampW-1:0] base;
  logic [sm_pkg::MatchHdrBits-1:0] hdr;
  logic [SadW*Lanes-1:0] sad;

  assign hdr = gc_data_i[InW-1 -: sm_pkg::MatchHdrBits];
  assign base = gc_data_i[SampAllW +: SampW];

  function automatic logic [SampW-1:0] abs_diff(logic [SampW-1:0] a, logic [SampW-1:0] b);
    abs_diff = a >= b ? a - b : b - a;
  endfunction

  // One adder chain of NumCams-1 absolute differences per lane.
  always_comb begin
    sad = '0;
    for (int unsigned l = 0; l < Lanes; l++) begin
      for (int unsigned c = 0; c < NumCams - 1; c++) begin
        sad[l * SadW +: SadW] = sad[l * SadW +: SadW]
            + SadW'(abs_diff(gc_data_i[(l * (NumCams - 1) + c) * SampW +: SampW], base));
      end
    end
  end

  sm_stream_reg #(
    .Width(OutW)
  ) u_out (
    .clk_i,
    .rst_ni,
    .valid_i(gc_valid_i),
    .ready_o(gc_ready_o),
    .data_i({hdr, sad}),
    .valid_o(sad_valid_o),
    .ready_i(sad_ready_i),
    .data_o(sad_data_o)
  );

  `SM_ASSERT_STABLE(gc_stable, gc_valid_i, gc_ready_o, gc_data_i)
endmodule
