// SPDX-License-Identifier: MIT
// Front of the chain for NumCams cameras in lock step: per camera LoG convolver (sm_log_conv) ->
// compressor (sm_compress), then a join of the NumCams code streams into one codes beat
// {sof, eol, code[NumCams-1] .. code[0]} (docs/rtl.md), the input of sm_gc. sm_chain uses it after
// its digitizers; the board model's `front` slot runs it as its RTL.
//
// Join: the codes beat is valid when every camera offers a code; all cameras are popped in the
// same cycle, and the markers of camera 0 go out (the cameras must be in lock step: asserted).
// Latency (no stalls): codes (x, y) leave 9 cycles after grey input (min(x + R, W-1),
// min(y + R, H-1)) arrived (sm_log_conv 7, sm_compress 1, join register 1), R = LogSize / 2;
// the first codes beat of a frame 9 + min(R, W-1) + W min(R, H-1) cycles after its first input.
// Throughput: 1 beat/cycle in (on every camera) and out, also across back-to-back frames; N
// back-to-back W x H frames take N W H + W min(R, H-1) + min(R, W-1) + 9 cycles, first input
// transfer to last output transfer. Given the same input timing on every camera, every camera's
// grey_ready_o is the same in every cycle.
// Paths: grey_ready_o, codes_valid_o and codes_data_o come from registers only (the input
// register of sm_log_conv, the join register): valid, ready and data paths are cut. In reset
// grey_ready_o is low.
// Limits: those of sm_log_conv (cfg_width_i 1..MaxWidth, cfg_height_i 1..MaxHeight, cfg_* stable
// while busy) and sm_compress (thresholds strictly ascending).
`include "sm_assert.svh"

module sm_front #(
  /// Cameras, 2..6; camera 0 is the base.
  parameter int unsigned NumCams = 2,
  /// LoG kernel side, px, odd 3..15.
  parameter int unsigned LogSize = 11,
  /// Longest line the LoG row memories hold, px, 2..2048.
  parameter int unsigned MaxWidth = 64,
  /// Largest frame height, lines, 1..2048.
  parameter int unsigned MaxHeight = 64,
  localparam int unsigned XBits = $clog2(MaxWidth + 1),
  localparam int unsigned YBits = $clog2(MaxHeight + 1),
  localparam int unsigned NumCoef = LogSize * LogSize,
  localparam int unsigned CoefBits = sm_limits_pkg::LogCoefBits,
  localparam int unsigned RespBits = sm_limits_pkg::LogRespBits,
  localparam int unsigned NumThr = sm_limits_pkg::NumThresholds,
  localparam int unsigned CodeBits = sm_limits_pkg::CodeBits,
  localparam int unsigned GreyBeatBits = $bits(sm_pkg::grey_beat_t),
  localparam int unsigned RespBeatBits = $bits(sm_pkg::resp_beat_t),
  localparam int unsigned CodeBeatBits = $bits(sm_pkg::code_beat_t),
  localparam int unsigned CodesBits = sm_pkg::MarkBits + CodeBits * NumCams
) (
  input  logic                            clk_i,
  input  logic                            rst_ni,
  /// Frame width, px, 1..MaxWidth; change only while the unit is idle.
  input  logic [XBits-1:0]                cfg_width_i,
  /// Frame height, lines, 1..MaxHeight; change only while the unit is idle.
  input  logic [YBits-1:0]                cfg_height_i,
  /// LoG kernel, coefficient k (row-major) at bits [12 k +: 12], signed.
  input  logic [NumCoef*CoefBits-1:0]     cfg_coef_i,
  /// Compressor thresholds, threshold k at bits [20 k +: 20], signed, strictly ascending.
  input  logic [NumThr*RespBits-1:0]      cfg_thr_i,
  /// Grey pixels of camera c (grey_beat_t at bits [c GreyBeatBits +: GreyBeatBits]) in raster
  /// order with in-band sof/eol, each camera its own valid/ready.
  input  logic [NumCams-1:0]              grey_valid_i,
  output logic [NumCams-1:0]              grey_ready_o,
  input  logic [NumCams*GreyBeatBits-1:0] grey_data_i,
  /// Codes beat: sof [CodesBits-1], eol [CodesBits-2], code of camera c at [4 c +: 4].
  output logic                            codes_valid_o,
  input  logic                            codes_ready_i,
  output logic [CodesBits-1:0]            codes_data_o
);
  `SM_ASSERT_INIT(num_cams_range, NumCams >= 2 && NumCams <= 6, "NumCams must be 2..6")

  // ---------------------------------------------------------------- per camera LoG, compressor
  // Flat vectors, not arrays of structs: yosys 0.23 reads no member of an array element.
  logic [NumCams-1:0] resp_valid, resp_ready, code_valid, code_ready;
  logic [NumCams*RespBeatBits-1:0] resp_data;
  logic [NumCams*CodeBeatBits-1:0] code_data;

  for (genvar c = 0; c < NumCams; c++) begin : gen_cam
    sm_log_conv #(
      .Size     (LogSize),
      .MaxWidth (MaxWidth),
      .MaxHeight(MaxHeight)
    ) u_log_conv (
      .clk_i,
      .rst_ni,
      .cfg_width_i,
      .cfg_height_i,
      .cfg_coef_i,
      .valid_i(grey_valid_i[c]),
      .ready_o(grey_ready_o[c]),
      .data_i (grey_data_i[c*GreyBeatBits +: GreyBeatBits]),
      .valid_o(resp_valid[c]),
      .ready_i(resp_ready[c]),
      .data_o (resp_data[c*RespBeatBits +: RespBeatBits])
    );
    sm_compress u_compress (
      .clk_i,
      .rst_ni,
      .cfg_thr_i,
      .valid_i(resp_valid[c]),
      .ready_o(resp_ready[c]),
      .data_i (resp_data[c*RespBeatBits +: RespBeatBits]),
      .valid_o(code_valid[c]),
      .ready_i(code_ready[c]),
      .data_o (code_data[c*CodeBeatBits +: CodeBeatBits])
    );
  end

  // ---------------------------------------------------------------- join: all cameras, one beat
  logic join_valid, join_ready;
  logic [CodesBits-1:0] join_data;
  assign join_valid = &code_valid;
  // code_beat_t c at [c CodeBeatBits +: CodeBeatBits]: sof, eol, then the code in the low bits.
  always_comb begin
    join_data = '0;
    join_data[CodesBits-1 -: 2] = code_data[CodeBits +: 2];
    for (int c = 0; c < NumCams; c++) begin
      join_data[c*CodeBits +: CodeBits] = code_data[c*CodeBeatBits +: CodeBits];
    end
  end
  // An array index inside an assertion crashes Verilator 5.006 (V3Unknown): compare outside it.
  logic [NumCams-1:0] in_step;
  for (genvar c = 0; c < NumCams; c++) begin : gen_join_ready
    assign code_ready[c] = join_ready && join_valid;
    assign in_step[c] = code_data[c*CodeBeatBits + CodeBits +: 2] == code_data[CodeBits +: 2];
  end
  `SM_ASSERT(markers_in_step, !join_valid || &in_step, "camera streams are not in lock step")

  sm_stream_reg #(.Width(CodesBits)) u_join_reg (
    .clk_i,
    .rst_ni,
    .valid_i(join_valid),
    .ready_o(join_ready),
    .data_i (join_data),
    .valid_o(codes_valid_o),
    .ready_i(codes_ready_i),
    .data_o (codes_data_o)
  );
endmodule
