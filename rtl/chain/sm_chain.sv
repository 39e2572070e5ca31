// SPDX-License-Identifier: MIT
// The whole pipeline of docs/pipeline.md in RTL, as one module for the full-chain regression and
// the plain-Verilator speed baseline: per camera digitizer, then sm_front (per camera LoG convolver
// -> compressor, the join of the NumCams code streams into the codes beat), then geometry
// compensation -> SAD -> SSAD -> min-finder. No crossbar: the units are wired directly.
//
// In:  NumCams camera streams of rgb_beat_t (each its own valid/ready; the join waits for all).
// Out: mf_beat_t, one beat per pixel, bit-exact with golden sm::run_pipeline.
// Latency / throughput: those of the units in series (their headers); the matching stages run at
// Lanes disparities per cycle, so a frame takes about W H ceil(D / Lanes) cycles once the GC has
// stored it (the GC double-buffers, so frame n + 1 streams in while frame n is matched).
// Paths cut: every unit registers its boundary; sm_front's join registers its output.
`include "sm_assert.svh"

module sm_chain #(
  /// Cameras, 2..6; camera 0 is the base.
  parameter int unsigned NumCams = 2,
  /// Disparity lanes per beat, 1..16.
  parameter int unsigned Lanes = 4,
  /// Largest frame the memories are built for, px.
  parameter int unsigned MaxWidth = 64,
  parameter int unsigned MaxHeight = 64,
  /// Largest disparity count, 1..256.
  parameter int unsigned MaxDisp = 16,
  /// LoG kernel side, odd 3..15.
  parameter int unsigned LogSize = 11,
  localparam int unsigned CfgXBits = $clog2(sm_limits_pkg::MaxWidth + 1),
  localparam int unsigned CfgYBits = $clog2(sm_limits_pkg::MaxHeight + 1),
  localparam int unsigned CfgDBits = $clog2(sm_limits_pkg::MaxDisparities + 1),
  localparam int unsigned NumCoef = LogSize * LogSize,
  localparam int unsigned CoefBits = sm_limits_pkg::LogCoefBits,
  localparam int unsigned RespBits = sm_limits_pkg::LogRespBits,
  localparam int unsigned NumThr = sm_limits_pkg::NumThresholds,
  localparam int unsigned RgbBits = $bits(sm_pkg::rgb_beat_t),
  localparam int unsigned MfBits = $bits(sm_pkg::mf_beat_t)
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,
  input  logic [CfgXBits-1:0]           cfg_width_i,    ///< W
  input  logic [CfgYBits-1:0]           cfg_height_i,   ///< H
  input  logic [CfgDBits-1:0]           cfg_disp_i,     ///< D
  input  logic [3:0]                    cfg_window_i,   ///< odd SSAD window side
  input  logic [NumCoef*CoefBits-1:0]   cfg_coef_i,     ///< LoG kernel, row-major
  input  logic [NumThr*RespBits-1:0]    cfg_thr_i,      ///< compressor thresholds
  input  logic [NumCams-1:0]            cam_valid_i,
  output logic [NumCams-1:0]            cam_ready_o,
  input  logic [NumCams*RgbBits-1:0]    cam_data_i,     ///< camera c at bits c RgbBits +: RgbBits
  output logic                          mf_valid_o,
  input  logic                          mf_ready_i,
  output logic [MfBits-1:0]             mf_data_o
);
  `SM_ASSERT_INIT(num_cams_range, NumCams >= 2 && NumCams <= 6, "NumCams must be 2..6")

  localparam int unsigned CodeBits = sm_limits_pkg::CodeBits;
  localparam int unsigned CodesBits = sm_pkg::MarkBits + CodeBits * NumCams;
  localparam int unsigned GreyBeatBits = $bits(sm_pkg::grey_beat_t);
  localparam int unsigned GcBits =
      sm_pkg::MatchHdrBits + sm_limits_pkg::SampleBits * (1 + Lanes * (NumCams - 1));
  localparam int unsigned SadBits = sm_pkg::MatchHdrBits + sm_limits_pkg::SadBits * Lanes;
  localparam int unsigned SsadBits = sm_pkg::MatchHdrBits + sm_limits_pkg::SsadBits * Lanes;
  localparam int unsigned LogXBits = $clog2(MaxWidth + 1);
  localparam int unsigned LogYBits = $clog2(MaxHeight + 1);
  localparam int unsigned MatchXBits = $clog2(MaxWidth + 1);
  localparam int unsigned MatchYBits = $clog2(MaxHeight + 1);
  localparam int unsigned MatchDBits = $clog2(MaxDisp + 1);

  // ---------------------------------------------------------------- per camera digitizer
  logic [NumCams-1:0] grey_valid, grey_ready;
  logic [NumCams*GreyBeatBits-1:0] grey_data;

  for (genvar c = 0; c < NumCams; c++) begin : gen_cam
    sm_digitizer u_digitizer (
      .clk_i,
      .rst_ni,
      .valid_i(cam_valid_i[c]),
      .ready_o(cam_ready_o[c]),
      .data_i (sm_pkg::rgb_beat_t'(cam_data_i[c*RgbBits +: RgbBits])),
      .valid_o(grey_valid[c]),
      .ready_i(grey_ready[c]),
      .data_o (grey_data[c*GreyBeatBits +: GreyBeatBits])
    );
  end

  // ---------------------------------------------------------------- LoG, compressor, join
  logic codes_valid, codes_ready;
  logic [CodesBits-1:0] codes_data;

  sm_front #(
    .NumCams  (NumCams),
    .LogSize  (LogSize),
    .MaxWidth (MaxWidth),
    .MaxHeight(MaxHeight)
  ) u_front (
    .clk_i,
    .rst_ni,
    .cfg_width_i  (cfg_width_i[LogXBits-1:0]),
    .cfg_height_i (cfg_height_i[LogYBits-1:0]),
    .cfg_coef_i,
    .cfg_thr_i,
    .grey_valid_i (grey_valid),
    .grey_ready_o (grey_ready),
    .grey_data_i  (grey_data),
    .codes_valid_o(codes_valid),
    .codes_ready_i(codes_ready),
    .codes_data_o (codes_data)
  );

  // ---------------------------------------------------------------- matching
  logic gc_valid, gc_ready, sad_valid, sad_ready, ssad_valid, ssad_ready;
  logic [GcBits-1:0] gc_data;
  logic [SadBits-1:0] sad_data;
  logic [SsadBits-1:0] ssad_data;
  logic unused_gc_idle, unused_gc_take;

  sm_gc #(
    .NumCams  (NumCams),
    .Lanes    (Lanes),
    .MaxWidth (MaxWidth),
    .MaxHeight(MaxHeight),
    .MaxDisp  (MaxDisp)
  ) u_gc (
    .clk_i,
    .rst_ni,
    .cfg_width_i,
    .cfg_height_i,
    .cfg_disp_i,
    .cfg_grid_shift_i(3'd0),  // compact-table configuration: unused with the full table
    .cfg_seg_shift_i (4'd0),
    .cfg_step_i   ('0),  // per-frame configuration: the whole frame, every plane, no offset
    .frm_x0_i     ('0),
    .frm_y0_i     ('0),
    .frm_width_i  (cfg_width_i),
    .frm_height_i (cfg_height_i),
    .frm_first_i  ('0),
    .frm_planes_i (cfg_disp_i),
    .frm_take_o   (unused_gc_take),
    .roff_wr_en_i (1'b0),
    .roff_wr_row_i('0),
    .roff_wr_data_i('0),
    .codes_valid_i(codes_valid),
    .codes_ready_o(codes_ready),
    .codes_data_i (codes_data),
    .gc_valid_o   (gc_valid),
    .gc_ready_i   (gc_ready),
    .gc_data_o    (gc_data),
    .tbl_wr_en_i  (1'b0),
    .tbl_wr_cam_i ('0),
    .tbl_wr_addr_i('0),
    .tbl_wr_data_i('0),
    .idle_o       (unused_gc_idle)
  );

  sm_sad #(
    .NumCams(NumCams),
    .Lanes  (Lanes)
  ) u_sad (
    .clk_i,
    .rst_ni,
    .gc_valid_i (gc_valid),
    .gc_ready_o (gc_ready),
    .gc_data_i  (gc_data),
    .sad_valid_o(sad_valid),
    .sad_ready_i(sad_ready),
    .sad_data_o (sad_data)
  );

  sm_ssad #(
    .Lanes    (Lanes),
    .MaxWidth (MaxWidth),
    .MaxHeight(MaxHeight),
    .MaxDisp  (MaxDisp)
  ) u_ssad (
    .clk_i,
    .rst_ni,
    .cfg_width_i (cfg_width_i[MatchXBits-1:0]),
    .cfg_height_i(cfg_height_i[MatchYBits-1:0]),
    .cfg_disp_i  (cfg_disp_i[MatchDBits-1:0]),
    .cfg_window_i,
    .sad_valid_i (sad_valid),
    .sad_ready_o (sad_ready),
    .sad_data_i  (sad_data),
    .ssad_valid_o(ssad_valid),
    .ssad_ready_i(ssad_ready),
    .ssad_data_o (ssad_data)
  );

  sm_min_find #(
    .Lanes  (Lanes),
    .MaxDisp(MaxDisp)
  ) u_min_find (
    .clk_i,
    .rst_ni,
    .cfg_disp_i  (cfg_disp_i[MatchDBits-1:0]),
    .ssad_valid_i(ssad_valid),
    .ssad_ready_o(ssad_ready),
    .ssad_data_i (ssad_data),
    .mf_valid_o,
    .mf_ready_i,
    .mf_data_o
  );
endmodule
