// SPDX-License-Identifier: MIT
// SSAD unit: the window sum of every SAD plane over cfg_window_i x cfg_window_i pixels, the window
// clipped to the image (SAD counts 0 outside it), exactly golden sm::ssad (docs/pipeline.md
// "SSAD"). SAD beat in, SSAD beat out, both in the matching-stream order of docs/rtl.md:
//   SAD beat  (MSB..LSB): sof, eol, eop, sad[Lanes-1:0][10:0]
//   SSAD beat (MSB..LSB): sof, eol, eop, ssad[Lanes-1:0][17:0]
// Every lane is summed alike, the lanes with d >= D of a last group included (deterministic).
//
// Algorithm (running column and row sums over a virtual grid with flush slots), latency 2 cycles,
// throughput one slot per cycle and S = (W H + r (W + H)) G slots per frame, derived in
// docs/rtl.md "sm_ssad: algorithm and cycles per frame".
// Paths: valid, ready and data are cut: ssad_* come from an sm_stream_reg; sad_ready_o is a
// function of registers only (sequencer state, pipeline valid, output FIFO level).
// Configuration: cfg_* are sampled with the first beat (sof) of every frame and held for the frame
// (its flush included), so they may change as soon as a frame's last input beat has been taken.
// Limits: cfg_width_i 1..MaxWidth, cfg_height_i 1..MaxHeight, cfg_disp_i 1..MaxDisp,
// cfg_window_i odd 1..13, SAD 0..1200 (asserted: the 14-bit colsums and 18-bit SSAD are exact in
// that range); Lanes 1..16. Memories: colsum MaxWidth G' words of 14 Lanes bits, SAD history
// 13 MaxWidth G' words of 11 Lanes bits, delay line 13 G' words of 14 Lanes bits, row sums G'
// words of 18 Lanes bits, G' = ceil(MaxDisp / Lanes); each has one synchronous read port and one
// write port (82.4 Mbit at the default 2048 px, 256 disparities, 90 % of it the SAD history).
// The memories are not reset (the sums restart from zero at every frame). A read-modify-write to
// the address written at the same edge (consecutive slots, e.g. W G = 1 or G = 1) is forwarded.
`include "sm_assert.svh"

module sm_ssad #(
  /// Disparities per beat (P), 1..16.
  parameter int unsigned Lanes = 1,
  /// Largest frame width the memories hold, px, 1..2048.
  parameter int unsigned MaxWidth = 2048,
  /// Largest frame height, px, 1..2048.
  parameter int unsigned MaxHeight = 2048,
  /// Largest disparity count, 1..256.
  parameter int unsigned MaxDisp = 256,
  localparam int unsigned SadW = sm_limits_pkg::SadBits,
  localparam int unsigned SsadW = sm_limits_pkg::SsadBits,
  /// SAD beat width: 3 markers, sad per lane.
  localparam int unsigned InW = sm_pkg::MatchHdrBits + SadW * Lanes,
  /// SSAD beat width: 3 markers, ssad per lane.
  localparam int unsigned OutW = sm_pkg::MatchHdrBits + SsadW * Lanes,
  localparam int unsigned WBits = $clog2(MaxWidth + 1),
  localparam int unsigned HBits = $clog2(MaxHeight + 1),
  localparam int unsigned DBits = $clog2(MaxDisp + 1)
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  input  logic [WBits-1:0] cfg_width_i,   ///< W, px, 1..MaxWidth
  input  logic [HBits-1:0] cfg_height_i,  ///< H, px, 1..MaxHeight
  input  logic [DBits-1:0] cfg_disp_i,    ///< D, disparities, 1..MaxDisp
  input  logic [3:0]       cfg_window_i,  ///< w, odd 1..13
  input  logic             sad_valid_i,
  output logic             sad_ready_o,
  input  logic [InW-1:0]   sad_data_i,
  output logic             ssad_valid_o,
  input  logic             ssad_ready_i,
  output logic [OutW-1:0]  ssad_data_o
);
  localparam int unsigned MaxWin = sm_limits_pkg::MaxWindow;
  localparam int unsigned MaxR = MaxWin / 2;
  /// Largest SAD: 5 cameras x 240.
  localparam int unsigned SadMax = (sm_limits_pkg::MaxCameras - 1) *
                                   (((1 << sm_limits_pkg::CodeBits) - 1) <<
                                    sm_limits_pkg::SubpixBits);
  /// Column sum of up to 13 SADs.
  localparam int unsigned CsW = $clog2(MaxWin * SadMax + 1);
  localparam int unsigned GMax = (MaxDisp + Lanes - 1) / Lanes;
  localparam int unsigned XBits = $clog2(MaxWidth + MaxR + 1);
  localparam int unsigned YBits = $clog2(MaxHeight + MaxR + 1);
  localparam int unsigned D0Bits = $clog2(MaxDisp + Lanes + 1);
  localparam int unsigned GBits = GMax > 1 ? $clog2(GMax) : 1;
  localparam int unsigned CsDepth = MaxWidth * GMax;
  localparam int unsigned HiDepth = MaxWin * CsDepth;
  localparam int unsigned DlDepth = MaxWin * GMax;
  localparam int unsigned CsABits = CsDepth > 1 ? $clog2(CsDepth) : 1;
  localparam int unsigned HiABits = $clog2(HiDepth);
  localparam int unsigned DlABits = $clog2(DlDepth);
  /// The address counters hold one past the last address at the end of a row.
  localparam int unsigned CiBits = $clog2(CsDepth + 1);
  localparam int unsigned HcBits = $clog2(HiDepth + 1);

  `SM_ASSERT_INIT(lanes_range, Lanes >= 1 && Lanes <= 16, "Lanes must be 1..16")
  `SM_ASSERT_INIT(width_range, MaxWidth >= 1 && MaxWidth <= sm_limits_pkg::MaxWidth,
                  "MaxWidth must be 1..2048")
  `SM_ASSERT_INIT(height_range, MaxHeight >= 1 && MaxHeight <= sm_limits_pkg::MaxHeight,
                  "MaxHeight must be 1..2048")
  `SM_ASSERT_INIT(disp_range, MaxDisp >= 1 && MaxDisp <= sm_limits_pkg::MaxDisparities,
                  "MaxDisp must be 1..256")

  // ---------------------------------------------------------------- sequencer
  logic in_rst_q;
  logic start_d, start_q;  // at slot (0, 0, 0) of a frame, waiting for its first beat
  logic [YBits-1:0] y_d, y_q;
  logic [XBits-1:0] x_d, x_q;
  logic [GBits-1:0] g_d, g_q;
  logic [D0Bits-1:0] d0_d, d0_q;  // g Lanes
  logic [3:0] ring_d, ring_q;     // yc mod w
  logic [3:0] dcol_d, dcol_q;     // xc mod w
  logic [CiBits-1:0] ci_d, ci_q;  // colsum address x G + g
  logic [HcBits-1:0] hc_d, hc_q;  // history address (yc mod w) W G + x G + g
  logic [DlABits-1:0] dl_d, dl_q; // delay-line address (xc mod w) G + g
  logic [WBits-1:0] cfgw_d, cfgw_q;
  logic [HBits-1:0] cfgh_d, cfgh_q;
  logic [DBits-1:0] cfgd_d, cfgd_q;
  logic [2:0] cfgr_d, cfgr_q;      // r = w / 2

  logic [WBits-1:0] w_eff;
  logic [HBits-1:0] h_eff;
  logic [DBits-1:0] d_eff;
  logic [2:0] r;
  logic [3:0] wl;  // w - 1 = 2 r
  logic real_col, first_row, hist_zero, dl_zero, hs_zero, last_grp, last_col, last_row;
  logic out_slot, needs_input, en, go, fire, out_sof, out_eol;
  logic [XBits-1:0] row_end;

  // ---------------------------------------------------------------- stage 1 (read-modify-write)
  logic v1_d, v1_q;
  logic [SadW*Lanes-1:0] sad1_d, sad1_q;
  logic realcol1_d, realcol1_q, first1_d, first1_q, hzero1_d, hzero1_q;
  logic dlzero1_d, dlzero1_q, hszero1_d, hszero1_q, out1_d, out1_q;
  logic [sm_pkg::MatchHdrBits-1:0] hdr1_d, hdr1_q;
  logic [CsABits-1:0] csa1_d, csa1_q;
  logic [HiABits-1:0] hia1_d, hia1_q;
  logic [DlABits-1:0] dla1_d, dla1_q;
  logic [GBits-1:0] hsa1_d, hsa1_q;
  logic [CsABits-1:0] cs_addr;
  logic [HiABits-1:0] hi_addr;

  // Memories, their read registers and the bypass of a write at the edge of the read.
  logic [CsW*Lanes-1:0] cs_mem_q [0:CsDepth-1];
  logic [SadW*Lanes-1:0] hi_mem_q [0:HiDepth-1];
  logic [CsW*Lanes-1:0] dl_mem_q [0:DlDepth-1];
  logic [SsadW*Lanes-1:0] hs_mem_q [0:GMax-1];
  logic [CsW*Lanes-1:0] cs_rd_q, dl_rd_q;
  logic [SadW*Lanes-1:0] hi_rd_q;
  logic [SsadW*Lanes-1:0] hs_rd_q;
  logic byp_cs_d, byp_cs_q, byp_hi_d, byp_hi_q, byp_dl_d, byp_dl_q, byp_hs_d, byp_hs_q;
  logic [CsW*Lanes-1:0] csb_q;
  logic [SadW*Lanes-1:0] hib_q;
  logic [SsadW*Lanes-1:0] hsb_q;
  logic [CsW*Lanes-1:0] cs_new;
  logic [SsadW*Lanes-1:0] hs_new;
  logic wr1, ff_ready;

  // ---------------------------------------------------------------- slot decode
  always_comb begin
    w_eff = start_q ? cfg_width_i : cfgw_q;
    h_eff = start_q ? cfg_height_i : cfgh_q;
    d_eff = start_q ? cfg_disp_i : cfgd_q;
    r = start_q ? cfg_window_i[3:1] : cfgr_q;
    wl = {r, 1'b0};
    real_col = x_q < XBits'(w_eff);
    first_row = y_q == '0;
    hist_zero = y_q <= YBits'(wl);
    dl_zero = x_q <= XBits'(wl);
    hs_zero = x_q == '0;
    last_grp = d0_q + D0Bits'(Lanes) >= D0Bits'(d_eff);
    row_end = (y_q < YBits'(r)) ? XBits'(w_eff) - 1'b1 : XBits'(w_eff) + XBits'(r) - 1'b1;
    last_col = x_q == row_end;
    last_row = y_q == YBits'(h_eff) + YBits'(r) - 1'b1;
    out_slot = y_q >= YBits'(r) && x_q >= XBits'(r);
    out_sof = y_q == YBits'(r) && x_q == XBits'(r) && g_q == '0;
    out_eol = last_grp && last_col;
    // From registers only (at slot 0 the answer is 1 whatever the configuration).
    needs_input = start_q || (y_q < YBits'(cfgh_q) && x_q < XBits'(cfgw_q));
    cs_addr = ci_q[CsABits-1:0];
    hi_addr = hc_q[HiABits-1:0];
  end

  // The pipeline moves unless stage 1 holds a beat the output register cannot take.
  assign en = !(v1_q && out1_q) || ff_ready;
  assign go = en && !in_rst_q;
  assign sad_ready_o = go && needs_input;
  assign fire = go && (!needs_input || sad_valid_i);

  // ---------------------------------------------------------------- sequencer next state
  always_comb begin
    start_d = start_q;
    y_d = y_q;
    x_d = x_q;
    g_d = g_q;
    d0_d = d0_q;
    ring_d = ring_q;
    dcol_d = dcol_q;
    ci_d = ci_q;
    hc_d = hc_q;
    dl_d = dl_q;
    cfgw_d = cfgw_q;
    cfgh_d = cfgh_q;
    cfgd_d = cfgd_q;
    cfgr_d = cfgr_q;
    if (fire) begin
      start_d = 1'b0;
      if (start_q) begin
        cfgw_d = cfg_width_i;
        cfgh_d = cfg_height_i;
        cfgd_d = cfg_disp_i;
        cfgr_d = cfg_window_i[3:1];
      end
      if (real_col) begin
        ci_d = ci_q + 1'b1;
        hc_d = hc_q + 1'b1;
      end
      if (!last_grp) begin
        g_d = g_q + 1'b1;
        d0_d = d0_q + D0Bits'(Lanes);
        dl_d = dl_q + 1'b1;
      end else begin
        g_d = '0;
        d0_d = '0;
        if (!last_col) begin
          x_d = x_q + 1'b1;
          if (dcol_q == wl) begin
            dcol_d = '0;
            dl_d = '0;
          end else begin
            dcol_d = dcol_q + 1'b1;
            dl_d = dl_q + 1'b1;
          end
        end else begin
          // End of a row: the next row of the history ring starts where this one ended.
          x_d = '0;
          ci_d = '0;
          dcol_d = '0;
          dl_d = '0;
          if (ring_q == wl) begin
            ring_d = '0;
            hc_d = '0;
          end else begin
            ring_d = ring_q + 1'b1;
          end
          if (!last_row) begin
            y_d = y_q + 1'b1;
          end else begin
            y_d = '0;
            ring_d = '0;
            hc_d = '0;
            start_d = 1'b1;
          end
        end
      end
    end
  end

  // ---------------------------------------------------------------- stage 1 load
  always_comb begin
    v1_d = v1_q;
    sad1_d = sad1_q;
    realcol1_d = realcol1_q;
    first1_d = first1_q;
    hzero1_d = hzero1_q;
    dlzero1_d = dlzero1_q;
    hszero1_d = hszero1_q;
    out1_d = out1_q;
    hdr1_d = hdr1_q;
    csa1_d = csa1_q;
    hia1_d = hia1_q;
    dla1_d = dla1_q;
    hsa1_d = hsa1_q;
    byp_cs_d = byp_cs_q;
    byp_hi_d = byp_hi_q;
    byp_dl_d = byp_dl_q;
    byp_hs_d = byp_hs_q;
    if (en) v1_d = fire;
    if (fire) begin
      sad1_d = needs_input ? sad_data_i[SadW*Lanes-1:0] : '0;
      realcol1_d = real_col;
      first1_d = first_row;
      hzero1_d = hist_zero;
      dlzero1_d = dl_zero;
      hszero1_d = hs_zero;
      out1_d = out_slot;
      hdr1_d = {out_sof, out_eol, last_grp};
      csa1_d = cs_addr;
      hia1_d = hi_addr;
      dla1_d = dl_q;
      hsa1_d = g_q;
      // Stage 1 writes its beat at this same edge (fire implies en): forward it.
      byp_cs_d = v1_q && realcol1_q && real_col && csa1_q == cs_addr;
      byp_hi_d = v1_q && realcol1_q && real_col && hia1_q == hi_addr;
      byp_dl_d = v1_q && dla1_q == dl_q;
      byp_hs_d = v1_q && hsa1_q == g_q;
    end
  end

  // ---------------------------------------------------------------- stage 1 arithmetic
  logic [CsW*Lanes-1:0] cs_old, dl_old;
  logic [SadW*Lanes-1:0] hi_old;
  logic [SsadW*Lanes-1:0] hs_old;
  always_comb begin
    for (int unsigned l = 0; l < Lanes; l++) begin
      cs_old[l * CsW +: CsW] = byp_cs_q ? csb_q[l * CsW +: CsW] : cs_rd_q[l * CsW +: CsW];
      hi_old[l * SadW +: SadW] = byp_hi_q ? hib_q[l * SadW +: SadW] : hi_rd_q[l * SadW +: SadW];
      dl_old[l * CsW +: CsW] = byp_dl_q ? csb_q[l * CsW +: CsW] : dl_rd_q[l * CsW +: CsW];
      hs_old[l * SsadW +: SsadW] =
          byp_hs_q ? hsb_q[l * SsadW +: SsadW] : hs_rd_q[l * SsadW +: SsadW];
    end
    // First uses in a frame start from zero sums; the memories are never cleared.
    if (first1_q) cs_old = '0;
    if (hzero1_q) hi_old = '0;
    if (dlzero1_q) dl_old = '0;
    if (hszero1_q) hs_old = '0;
    for (int unsigned l = 0; l < Lanes; l++) begin
      cs_new[l * CsW +: CsW] = realcol1_q ? cs_old[l * CsW +: CsW]
                                            + CsW'(sad1_q[l * SadW +: SadW])
                                            - CsW'(hi_old[l * SadW +: SadW])
                                          : CsW'(0);
      hs_new[l * SsadW +: SsadW] = hs_old[l * SsadW +: SsadW]
                                   + SsadW'(cs_new[l * CsW +: CsW])
                                   - SsadW'(dl_old[l * CsW +: CsW]);
    end
  end
  assign wr1 = en && v1_q;

  // ---------------------------------------------------------------- registers
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      in_rst_q <= 1'b1;
      start_q <= 1'b1;
      y_q <= '0;
      x_q <= '0;
      g_q <= '0;
      d0_q <= '0;
      ring_q <= '0;
      dcol_q <= '0;
      ci_q <= '0;
      hc_q <= '0;
      dl_q <= '0;
      cfgw_q <= '0;
      cfgh_q <= '0;
      cfgd_q <= '0;
      cfgr_q <= '0;
      v1_q <= 1'b0;
    end else begin
      in_rst_q <= 1'b0;
      start_q <= start_d;
      y_q <= y_d;
      x_q <= x_d;
      g_q <= g_d;
      d0_q <= d0_d;
      ring_q <= ring_d;
      dcol_q <= dcol_d;
      ci_q <= ci_d;
      hc_q <= hc_d;
      dl_q <= dl_d;
      cfgw_q <= cfgw_d;
      cfgh_q <= cfgh_d;
      cfgd_q <= cfgd_d;
      cfgr_q <= cfgr_d;
      v1_q <= v1_d;
    end
  end

  // Data registers of stage 1 need no reset (qualified by v1_q).
  always_ff @(posedge clk_i) begin
    sad1_q <= sad1_d;
    realcol1_q <= realcol1_d;
    first1_q <= first1_d;
    hzero1_q <= hzero1_d;
    dlzero1_q <= dlzero1_d;
    hszero1_q <= hszero1_d;
    out1_q <= out1_d;
    hdr1_q <= hdr1_d;
    csa1_q <= csa1_d;
    hia1_q <= hia1_d;
    dla1_q <= dla1_d;
    hsa1_q <= hsa1_d;
    byp_cs_q <= byp_cs_d;
    byp_hi_q <= byp_hi_d;
    byp_dl_q <= byp_dl_d;
    byp_hs_q <= byp_hs_d;
  end

  always_ff @(posedge clk_i) begin
    if (fire) begin
      csb_q <= cs_new;
      hib_q <= sad1_q;
      hsb_q <= hs_new;
    end
  end

  always_ff @(posedge clk_i) begin
    if (fire && real_col) cs_rd_q <= cs_mem_q[cs_addr];
  end
  always_ff @(posedge clk_i) begin
    if (wr1 && realcol1_q) cs_mem_q[csa1_q] <= cs_new;
  end
  always_ff @(posedge clk_i) begin
    if (fire && real_col) hi_rd_q <= hi_mem_q[hi_addr];
  end
  always_ff @(posedge clk_i) begin
    if (wr1 && realcol1_q) hi_mem_q[hia1_q] <= sad1_q;
  end
  always_ff @(posedge clk_i) begin
    if (fire) dl_rd_q <= dl_mem_q[dl_q];
  end
  always_ff @(posedge clk_i) begin
    if (wr1) dl_mem_q[dla1_q] <= cs_new;
  end
  always_ff @(posedge clk_i) begin
    if (fire) hs_rd_q <= hs_mem_q[g_q];
  end
  always_ff @(posedge clk_i) begin
    if (wr1) hs_mem_q[hsa1_q] <= hs_new;
  end

  // ---------------------------------------------------------------- output register
  sm_stream_reg #(
    .Width(OutW)
  ) u_out (
    .clk_i,
    .rst_ni,
    .valid_i(v1_q && out1_q),
    .ready_o(ff_ready),
    .data_i({hdr1_q, hs_new}),
    .valid_o(ssad_valid_o),
    .ready_i(ssad_ready_i),
    .data_o(ssad_data_o)
  );

  // ---------------------------------------------------------------- checks
  logic in_fire, sad_in_range;
  assign in_fire = sad_valid_i && sad_ready_o;
  always_comb begin
    sad_in_range = 1'b1;
    for (int unsigned l = 0; l < Lanes; l++) begin
      if (sad_data_i[l * SadW +: SadW] > SadW'(SadMax)) sad_in_range = 1'b0;
    end
  end
  `SM_ASSERT_STABLE(sad_stable, sad_valid_i, sad_ready_o, sad_data_i)
  `SM_ASSERT(sad_range, in_fire |-> sad_in_range, "SAD above 1200")
  `SM_ASSERT(sof_marker, in_fire |-> sad_data_i[InW-1] == start_q,
             "sof must mark exactly the first beat of a frame")
  `SM_ASSERT(eol_marker, in_fire |-> sad_data_i[InW-2] == (last_grp && x_q == XBits'(w_eff) - 1'b1),
             "eol must mark exactly the last beat of each line (cfg_width_i, cfg_disp_i)")
  `SM_ASSERT(eop_marker, in_fire |-> sad_data_i[InW-3] == last_grp,
             "eop must mark exactly the last group of each pixel (cfg_disp_i)")
  `SM_ASSERT(cfg_range, in_fire && start_q |->
             cfg_width_i >= 1 && 32'(cfg_width_i) <= MaxWidth &&
             cfg_height_i >= 1 && 32'(cfg_height_i) <= MaxHeight &&
             cfg_disp_i >= 1 && 32'(cfg_disp_i) <= MaxDisp &&
             cfg_window_i[0] && cfg_window_i <= 4'(MaxWin),
             "cfg out of range (width, height, disp 1..Max*; window odd 1..13)")
endmodule
