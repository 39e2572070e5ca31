// SPDX-License-Identifier: MIT
// Compressor: LoG response (signed 20 bit) to a 4-bit code through 15 programmable thresholds,
// code = #{ k : resp >= thr[k] } (golden sm::compress_one, docs/pipeline.md "Compressor"). The
// count does not need an ascending table; the unit asserts the documented strictly ascending rule.
// The markers sof/eol pass through unchanged; the unit keeps no frame state.
// Latency: 1 cycle (a beat taken at edge n is offered at the output after edge n).
// Throughput: 1 beat/cycle; cycles per frame W H (+ 1 cycle latency for a single frame).
// Paths: the output is an sm_stream_reg, so valid_o, data_o and ready_o come from registers only
// (valid, ready and data paths are cut); the 15 comparators and their count sit before it.
// In reset ready_o is low.
// Limits: cfg_thr_i is quasi-static (change it only while no beat is in the unit).
`include "sm_assert.svh"

module sm_compress #(
  localparam int unsigned NumThr = sm_limits_pkg::NumThresholds,
  localparam int unsigned RespBits = sm_limits_pkg::LogRespBits,
  localparam int unsigned CodeBits = sm_limits_pkg::CodeBits
) (
  input  logic                       clk_i,
  input  logic                       rst_ni,
  /// Thresholds, signed RespBits each, strictly ascending; thr[k] at bits [RespBits k +: RespBits].
  input  logic [NumThr*RespBits-1:0] cfg_thr_i,
  /// LoG responses in raster order with in-band sof/eol.
  input  logic                       valid_i,
  output logic                       ready_o,
  input  sm_pkg::resp_beat_t         data_i,
  /// Codes 0..15, same order and markers.
  output logic                       valid_o,
  input  logic                       ready_i,
  output sm_pkg::code_beat_t         data_o
);
  logic signed [RespBits-1:0] thr [NumThr];
  logic [NumThr-1:0] reached;
  logic [NumThr-1:0] ascending;
  logic [CodeBits-1:0] count;
  logic [RespBits-1:0] thr_fold;  // XOR of the thresholds, each rotated by its index
  sm_pkg::code_beat_t code_d;

  always_comb begin
    count = '0;
    ascending = '1;
    for (int k = 0; k < NumThr; k++) begin
      thr[k] = cfg_thr_i[RespBits*k +: RespBits];
      reached[k] = data_i.resp >= thr[k];
      count = count + CodeBits'(reached[k]);
      if (k > 0) ascending[k] = thr[k] > thr[k-1];
    end
    code_d.m = data_i.m;
    code_d.code = count;
    thr_fold = '0;
    for (int k = 0; k < NumThr; k++) begin
      thr_fold = thr_fold ^ ((cfg_thr_i[RespBits*k +: RespBits] << k) |
                             (cfg_thr_i[RespBits*k +: RespBits] >> (RespBits - k)));
    end
  end

  sm_stream_reg #(
    .Width($bits(code_d))
  ) u_out_reg (
    .clk_i,
    .rst_ni,
    .valid_i,
    .ready_o,
    .data_i(code_d),
    .valid_o,
    .ready_i,
    .data_o
  );

  `SM_ASSERT_STABLE(in_stable, valid_i, ready_o, data_i)
  `SM_ASSERT(thr_ascending, valid_i |-> &ascending, "cfg_thr_i must be strictly ascending")
  // (Verilator 5.006 miscompiles $stable of a signal wider than 64 bits: the fold stands in.)
  `SM_ASSERT(thr_static, valid_o |-> $stable(thr_fold),
             "cfg_thr_i changed while a beat is in flight")
endmodule
