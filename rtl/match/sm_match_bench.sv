// SPDX-License-Identifier: MIT
// Verilation wrapper of the testbenches (not part of the machine): the three matching units side
// by side, unconnected, each with its own ports (prefix sad_, ssad_, mf_; in_/out_ streams). One
// Verilated model per parameter set thus covers SAD, SSAD and min-finder, which keeps the RTL
// build of tests/rtl/test_{sad,ssad,min_find,match_chain}.cpp inside the CI budget; a testbench
// drives one unit and leaves the others idle, or wires them into the chain in C++ (their
// boundaries are registered, so a C++ copy per cycle is a wire).
// Latency, throughput and limits are those of sm_sad, sm_ssad and sm_min_find.
module sm_match_bench #(
  /// Cameras of the SAD unit, 2..6.
  parameter int unsigned NumCams = 2,
  /// Disparities per beat of all three units, 1..16.
  parameter int unsigned Lanes = 1,
  /// SSAD memory sizes, px.
  parameter int unsigned MaxWidth = 40,
  parameter int unsigned MaxHeight = 24,
  /// Largest disparity count, 1..256.
  parameter int unsigned MaxDisp = 16,
  localparam int unsigned GcW =
      sm_pkg::MatchHdrBits + sm_limits_pkg::SampleBits * (1 + Lanes * (NumCams - 1)),
  localparam int unsigned SadW = sm_pkg::MatchHdrBits + sm_limits_pkg::SadBits * Lanes,
  localparam int unsigned SsadW = sm_pkg::MatchHdrBits + sm_limits_pkg::SsadBits * Lanes,
  localparam int unsigned MfW = $bits(sm_pkg::mf_beat_t),
  localparam int unsigned WBits = $clog2(MaxWidth + 1),
  localparam int unsigned HBits = $clog2(MaxHeight + 1),
  localparam int unsigned DBits = $clog2(MaxDisp + 1)
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  // SAD
  input  logic             sad_in_valid_i,
  output logic             sad_in_ready_o,
  input  logic [GcW-1:0]   sad_in_data_i,
  output logic             sad_out_valid_o,
  input  logic             sad_out_ready_i,
  output logic [SadW-1:0]  sad_out_data_o,
  // SSAD
  input  logic [WBits-1:0] ssad_cfg_width_i,
  input  logic [HBits-1:0] ssad_cfg_height_i,
  input  logic [DBits-1:0] ssad_cfg_disp_i,
  input  logic [3:0]       ssad_cfg_window_i,
  input  logic             ssad_in_valid_i,
  output logic             ssad_in_ready_o,
  input  logic [SadW-1:0]  ssad_in_data_i,
  output logic             ssad_out_valid_o,
  input  logic             ssad_out_ready_i,
  output logic [SsadW-1:0] ssad_out_data_o,
  // min-finder
  input  logic [DBits-1:0] mf_cfg_disp_i,
  input  logic             mf_in_valid_i,
  output logic             mf_in_ready_o,
  input  logic [SsadW-1:0] mf_in_data_i,
  output logic             mf_out_valid_o,
  input  logic             mf_out_ready_i,
  output logic [MfW-1:0]   mf_out_data_o
);
  sm_sad #(
    .NumCams(NumCams),
    .Lanes(Lanes)
  ) u_sad (
    .clk_i,
    .rst_ni,
    .gc_valid_i(sad_in_valid_i),
    .gc_ready_o(sad_in_ready_o),
    .gc_data_i(sad_in_data_i),
    .sad_valid_o(sad_out_valid_o),
    .sad_ready_i(sad_out_ready_i),
    .sad_data_o(sad_out_data_o)
  );

  sm_ssad #(
    .Lanes(Lanes),
    .MaxWidth(MaxWidth),
    .MaxHeight(MaxHeight),
    .MaxDisp(MaxDisp)
  ) u_ssad (
    .clk_i,
    .rst_ni,
    .cfg_width_i(ssad_cfg_width_i),
    .cfg_height_i(ssad_cfg_height_i),
    .cfg_disp_i(ssad_cfg_disp_i),
    .cfg_window_i(ssad_cfg_window_i),
    .sad_valid_i(ssad_in_valid_i),
    .sad_ready_o(ssad_in_ready_o),
    .sad_data_i(ssad_in_data_i),
    .ssad_valid_o(ssad_out_valid_o),
    .ssad_ready_i(ssad_out_ready_i),
    .ssad_data_o(ssad_out_data_o)
  );

  sm_min_find #(
    .Lanes(Lanes),
    .MaxDisp(MaxDisp)
  ) u_min_find (
    .clk_i,
    .rst_ni,
    .cfg_disp_i(mf_cfg_disp_i),
    .ssad_valid_i(mf_in_valid_i),
    .ssad_ready_o(mf_in_ready_o),
    .ssad_data_i(mf_in_data_i),
    .mf_valid_o(mf_out_valid_o),
    .mf_ready_i(mf_out_ready_i),
    .mf_data_o(mf_out_data_o)
  );
endmodule
