// SPDX-License-Identifier: MIT
// Geometry compensation (docs/pipeline.md "Geometry compensation", docs/rtl.md): stores the 4-bit
// code frames of all NumCams cameras, then re-projects every camera through the full
// (x, y, disparity) -> (X, Y) table with exact 4-neighbour bilinear interpolation, bit for bit as
// golden sm::frame_samples / sm::gc_sample, and emits the matching stream of every frame under its
// frame configuration (docs/pipeline.md "Per-frame configuration", docs/rtl.md "sm_gc: per-frame
// configuration"): for each pixel (x0 + ix, y0 + iy), ix < width, iy < height, in raster order,
// G' = ceil(planes / P) beats (P = Lanes), lane l of group g carrying k = g P + l (table plane
// first + k), with the base sample (camera 0 through its single table plane) and one sample per
// camera c >= 1, whose table entry (X, Y) is first moved to (X - sx, Y - sy) by the row offset of
// its row y: sx = (off16(y) ex_c + 2^11) >>> 12, sy likewise (20 signed bits, then the clamp).
// Lanes with k >= planes carry zeros. The whole frame (x0 = y0 = 0, width = W, height = H,
// first = 0, planes = D, offsets 0) is the unit without per-frame configuration. The table is
// either stored whole (Compact = 0) or expanded on the fly from its compact form (Compact = 1,
// golden sm::compact::expand), bit for bit.
//
// Frame configuration: frm_* are sampled in the cycle the first beat of a frame is issued
// (frm_take_o high; a function of registers only) and held for the frame; a host presents frame
// n's configuration until it sees frm_take_o, then frame n + 1's. Row-offset memory: two banks of
// MaxHeight 15-bit offsets (1/16 px), written through roff_wr_* into the bank not in use (in the
// take cycle: not in use after its swap); at frm_take_o the banks swap if the idle bank was written
// since the last swap (dirty bit), so a frame with no writes keeps the previous offsets. A valid bit
// per word (reset) makes both banks read 0 after reset. cfg_step_i is quasi-static like cfg_*.
//
// In:  codes beat  {sof, eol, codes[NumCams-1:0][3:0]}, all cameras in lock step, raster order.
// Out: GC beat     {sof, eol, eop, base[7:0], samp[P-1:0][NumCams-2:0][7:0]}, samp[l][c-1] at bits
//      8 (l (NumCams - 1) + c - 1) +: 8; eop on the last group of a pixel.
//
// Structure: input register slice -> frame writer -> double-buffered frame store (two frames per
// camera, so frame n + 1 is written while frame n is matched) -> matcher: a free-running pipeline
// S0 (table addresses, the row's offset read) -> S1 (table entries, the row's shifts: 2 (NumCams
// - 1) products of the offset by a step) -> S2 (move, clamp and split the coordinates) -> S3 (read
// the 4 neighbours of every sample) -> bilinear interpolation -> output FIFO of FifoDepth beats.
// The matcher issues a beat only when the FIFO has room for every beat in flight (credit
// counter), so the pipeline never stalls and back-pressure only pauses the issue.
//
// Address paths, chosen by Compact and with the same ports: sm_gc_addr_full (S0 -> S1 is one read
// of the full (x, y, d) table memories) and sm_gc_addr_compact (node memories and one coordinate
// generator per camera, Extra = 5 more stages K1 .. K5 at the same throughput; the row offset is
// delayed by the same stages). Both take the absolute x, y and the table plane of lane 0. Their
// headers give the table layouts, loaders and read ports.
//
// Frame store (sm_gc_table_mem, Init = 0): per camera 2 x 2^YBits x 2^XBits codes addressed
// {buffer, y, x} (no multiplier; MaxWidth / MaxHeight that are powers of two waste nothing);
// 4 (1 + P (NumCams - 1)) code reads per cycle. All memories are modelled as multi-ported arrays; their
// headers say how a real implementation banks / replicates them.
//
// Latency (no stalls, measured by tests/rtl/test_gc.cpp and tests/rtl/test_gc_compact.cpp): the
// first output beat of a frame is transferred 7 + Extra cycles after its last input beat (input
// slice 1, writer 1, S0..S3 4, compact stages Extra, FIFO 1); Extra = 0 (full) or 5 (compact).
// Throughput: 1 input beat per cycle while a frame buffer is free; 1 output beat per cycle while a
// stored frame is matched (the matching of one frame takes exactly width height G' cycles, in both
// modes; the writer always stores the whole W x H frame). The per-frame configuration changes
// neither the latency nor the throughput. Cycles per frame: one whole frame W H + W H G + 6 +
// Extra; the general recurrence (back-to-back frames, buffer reuse, any region) and its closed
// forms: docs/rtl.md "sm_gc: cycles per frame".
// The output FIFO holds FifoDepth = sm_pkg::GcFifoDepth (6) + Extra beats: the credits of every
// beat in flight.
// Paths cut: codes_ready_o comes from the input slice's registers, gc_valid_o / gc_data_o from the
// output FIFO's registers, and gc_ready_i only feeds the FIFO and the credit counter registers:
// there is no combinational path from any input to any output. idle_o is decoded from registers.
// Limits: NumCams 2..6, Lanes 1..16, MaxWidth / MaxHeight 1..2048, MaxDisp 1..256 (Verilator
// 5.006 rejects arrays above about 2^28 elements: MaxDisp MaxWidth MaxHeight <= 2^28, e.g. 64
// disparities at 2048 x 2048; a real machine keeps tables that large in external DRAM);
// cfg_width_i 1..MaxWidth, cfg_height_i 1..MaxHeight, cfg_disp_i 1..MaxDisp and, in compact mode,
// cfg_grid_shift_i MinGridShift..6 and cfg_seg_shift_i 0..8 with ((D - 1) >> t) + 1 <= MaxSegs
// and the segment rule; all quasi-static (they may change only while idle_o is high; asserted).
// At every take (asserted, as sm::FrameConfig::validate): 1 <= frm_width, frm_x0 + frm_width <=
// W, likewise y; 1 <= frm_planes, frm_first + frm_planes <= D; in compact mode no lane group may
// straddle a segment (frm_first a multiple of P, or planes first .. first + planes - 1 in one
// segment). roff_wr_row_i < MaxHeight.
// Full-table entries may hold any value (the clamp handles points outside the image; the 256 px
// margin is the table builder's rule); compact nodes must lie in the documented node ranges.
`include "sm_assert.svh"

module sm_gc #(
  /// Cameras, 2..6; camera 0 is the base.
  parameter int unsigned NumCams = 6,
  /// Disparity lanes P per output beat, 1..16.
  parameter int unsigned Lanes = 4,
  /// Largest frame width the memories are built for, px, 1..2048.
  parameter int unsigned MaxWidth = 256,
  /// Largest frame height, px, 1..2048.
  parameter int unsigned MaxHeight = 256,
  /// Largest disparity count, 1..256.
  parameter int unsigned MaxDisp = 32,
  /// Table form: 0 full (x, y, d) table memories, 1 compact node memories (docs/lut.md).
  parameter int unsigned Compact = 0,
  /// Compact mode: smallest grid shift g the node memories are built for, 2..6.
  parameter int unsigned MinGridShift = 2,
  /// Compact mode: segments per camera c >= 1 the node memories are built for, 1..MaxDisp.
  parameter int unsigned MaxSegs = MaxDisp,
  localparam int unsigned CodeBits = sm_limits_pkg::CodeBits,
  localparam int unsigned SampleBits = sm_limits_pkg::SampleBits,
  localparam int unsigned SubpixBits = sm_limits_pkg::SubpixBits,
  localparam int unsigned CoordBits = sm_limits_pkg::GcCoordBits,
  localparam int unsigned WordBits = 2 * CoordBits,
  localparam int unsigned WBits = $clog2(sm_limits_pkg::MaxWidth + 1),
  localparam int unsigned HBits = $clog2(sm_limits_pkg::MaxHeight + 1),
  localparam int unsigned DBits = $clog2(sm_limits_pkg::MaxDisparities + 1),
  localparam int unsigned CamBits = $clog2(sm_limits_pkg::MaxCameras),
  localparam int unsigned TblDepth = MaxDisp * MaxWidth * MaxHeight,
  localparam int unsigned TblAddrBits = TblDepth > 1 ? $clog2(TblDepth) : 1,
  localparam int unsigned MaxGw = ((MaxWidth - 1) >> MinGridShift) + 2,
  localparam int unsigned MaxGh = ((MaxHeight - 1) >> MinGridShift) + 2,
  localparam int unsigned BaseNodes = MaxGw * MaxGh,
  localparam int unsigned CamNodes = MaxSegs * BaseNodes,
  localparam int unsigned LdAddrBits = Compact != 0 ? $clog2(4 * CamNodes) : TblAddrBits,
  localparam int unsigned InBits = sm_pkg::MarkBits + CodeBits * NumCams,
  localparam int unsigned OutBits =
      sm_pkg::MatchHdrBits + SampleBits + SampleBits * Lanes * (NumCams - 1),
  localparam int unsigned YBits = MaxHeight > 1 ? $clog2(MaxHeight) : 1,
  localparam int unsigned RoffBits = 15
) (
  input  logic                   clk_i,
  input  logic                   rst_ni,
  input  logic [WBits-1:0]       cfg_width_i,       ///< W, 1..MaxWidth
  input  logic [HBits-1:0]       cfg_height_i,      ///< H, 1..MaxHeight
  input  logic [DBits-1:0]       cfg_disp_i,        ///< D, 1..MaxDisp
  input  logic [2:0]             cfg_grid_shift_i,  ///< compact: g, MinGridShift..6 (else unused)
  input  logic [3:0]             cfg_seg_shift_i,   ///< compact: t, 0..8 (else unused)
  /// Epipolar step of camera c >= 1 at [(c - 1) 32 +: 32] = {ey[15:0], ex[15:0]}, signed Q4.12
  input  logic [(NumCams-1)*32-1:0] cfg_step_i,
  // frame configuration: sampled in the cycle frm_take_o is high, held for the frame
  input  logic [WBits-1:0]       frm_x0_i,          ///< region origin x0
  input  logic [HBits-1:0]       frm_y0_i,          ///< region origin y0
  input  logic [WBits-1:0]       frm_width_i,       ///< region width, 1..W - x0
  input  logic [HBits-1:0]       frm_height_i,      ///< region height, 1..H - y0
  input  logic [DBits-1:0]       frm_first_i,       ///< first table plane
  input  logic [DBits-1:0]       frm_planes_i,      ///< planes, 1..D - first
  output logic                   frm_take_o,        ///< the frame's first beat is issued
  // row-offset memory write port: offset of base-image row roff_wr_row_i, 1/16 px, to the bank
  // not in use
  input  logic                   roff_wr_en_i,
  input  logic [YBits-1:0]       roff_wr_row_i,
  input  logic [RoffBits-1:0]    roff_wr_data_i,
  // codes beat {sof, eol, codes[NumCams-1:0][3:0]}
  input  logic                   codes_valid_i,
  output logic                   codes_ready_o,
  input  logic [InBits-1:0]      codes_data_i,
  // GC beat {sof, eol, eop, base[7:0], samp[Lanes-1:0][NumCams-2:0][7:0]}
  output logic                   gc_valid_o,
  input  logic                   gc_ready_i,
  output logic [OutBits-1:0]     gc_data_o,
  // table loader: word tbl_wr_data_i of camera tbl_wr_cam_i at word address tbl_wr_addr_i
  // (full table or compact node layout, docs/rtl.md)
  input  logic                   tbl_wr_en_i,
  input  logic [CamBits-1:0]     tbl_wr_cam_i,
  input  logic [LdAddrBits-1:0]  tbl_wr_addr_i,
  input  logic [WordBits-1:0]    tbl_wr_data_i,
  output logic                   idle_o             ///< no frame stored, in flight or being written
);
  `SM_ASSERT_INIT(num_cams_range, NumCams >= sm_limits_pkg::MinCameras &&
                  NumCams <= sm_limits_pkg::MaxCameras, "NumCams must be 2..6")
  `SM_ASSERT_INIT(lanes_range, Lanes >= 1 && Lanes <= 16, "Lanes must be 1..16")
  `SM_ASSERT_INIT(max_width_range, MaxWidth >= 1 && MaxWidth <= sm_limits_pkg::MaxWidth,
                  "MaxWidth must be 1..2048")
  `SM_ASSERT_INIT(max_height_range, MaxHeight >= 1 && MaxHeight <= sm_limits_pkg::MaxHeight,
                  "MaxHeight must be 1..2048")
  `SM_ASSERT_INIT(max_disp_range, MaxDisp >= 1 && MaxDisp <= sm_limits_pkg::MaxDisparities,
                  "MaxDisp must be 1..256")
  `SM_ASSERT_INIT(compact_range, Compact <= 1, "Compact must be 0 or 1")
  `SM_ASSERT_INIT(min_grid_shift_range, MinGridShift >= 2 && MinGridShift <= 6,
                  "MinGridShift must be 2..6")
  `SM_ASSERT_INIT(max_segs_range, MaxSegs >= 1 && MaxSegs <= MaxDisp, "MaxSegs must be 1..MaxDisp")

  localparam int unsigned XBits = MaxWidth > 1 ? $clog2(MaxWidth) : 1;
  localparam int unsigned FsAddrBits = 1 + YBits + XBits;          // {buffer, y, x}
  localparam int unsigned NumSamp = 1 + Lanes * (NumCams - 1);     // sample 0 = base
  localparam int unsigned NumOther = Lanes * (NumCams - 1);
  localparam int unsigned Extra = Compact != 0 ? 5 : 0;            // compact stages K1..K5
  localparam int unsigned FifoDepth = sm_pkg::GcFifoDepth + Extra;  // 4 + Extra stages, FIFO, pop
  localparam int unsigned CntBits = $clog2(FifoDepth + 1);
  localparam int unsigned SumBits = DBits + 1;                     // d + Lanes without overflow
  localparam int unsigned StepBits = 16;                           // Q4.12 epipolar step
  localparam int unsigned ShBits = 19;   // |(off e + 2^11) >>> 12| <= 262136
  localparam int unsigned PtBits = 20;   // a table coordinate minus a shift
  // {hdr, last, buf, lane on}
  localparam int unsigned CtlBits = sm_pkg::MatchHdrBits + 1 + 1 + Lanes;

  typedef enum logic [1:0] {
    BufFree,    // may be written
    BufStored,  // holds a complete frame, not yet matched
    BufBusy     // being matched; freed when its last beat has read the frame store
  } buf_state_e;

  // ------------------------------------------------------------ configuration (quasi-static)
  logic [XBits-1:0] wm1;
  logic [YBits-1:0] hm1;
  logic [CoordBits-1:0] xmax_q, ymax_q;

  assign wm1 = XBits'(cfg_width_i - 1'b1);
  assign hm1 = YBits'(cfg_height_i - 1'b1);

  always_ff @(posedge clk_i) begin
    xmax_q <= (CoordBits'(cfg_width_i) - CoordBits'(1)) << SubpixBits;
    ymax_q <= (CoordBits'(cfg_height_i) - CoordBits'(1)) << SubpixBits;
  end

  // ------------------------------------------------------------ input slice
  logic in_valid, in_pop;
  logic [InBits-1:0] in_data;
  logic [1:0] in_level;

  sm_stream_fifo #(
    .Width(InBits),
    .Depth(2)
  ) u_in (
    .clk_i,
    .rst_ni,
    .clr_i(1'b0),
    .valid_i(codes_valid_i),
    .ready_o(codes_ready_o),
    .data_i(codes_data_i),
    .valid_o(in_valid),
    .ready_i(in_pop),
    .data_o(in_data),
    .level_o(in_level)
  );

  // ------------------------------------------------------------ buffer states, writer, issue
  buf_state_e st_q [2];
  buf_state_e st_d [2];
  logic [XBits-1:0] wx_d, wx_q;
  logic [YBits-1:0] wy_d, wy_q;
  logic wsel_d, wsel_q;
  logic wr_x_last, wr_done;

  logic active_d, active_q;          // issuing the frame in buffer rsel_q
  logic rsel_d, rsel_q;
  logic [XBits-1:0] ix_d, ix_q;      // x0 + ix of the pixel being issued (after the take)
  logic [YBits-1:0] iy_d, iy_q;      // y0 + iy
  logic [DBits-1:0] dg_d, dg_q;      // g P, the first plane index k of the group
  logic [CntBits-1:0] cnt_d, cnt_q;  // beats issued and not yet taken from the FIFO
  logic go, issue, take, is_sof, is_eop, is_eol, is_last, out_pop;
  logic [Lanes-1:0] lane_on;
  // The issue slot: the frame's origin at the take, the counters after it.
  logic [XBits-1:0] sx_slot;
  logic [YBits-1:0] sy_slot;
  logic [DBits-1:0] sk_slot, sd_slot;  // k of lane 0; its table plane first + k
  // Frame configuration of the frame being issued: the inputs at the take, the latched copy after.
  logic [XBits-1:0] fx0_q, fxe_q, fx0, fxe;  // x0, x0 + width - 1
  logic [YBits-1:0] fye_q, fye;              // y0 + height - 1
  logic [DBits-1:0] ffirst_q, fplanes_q, ffirst, fplanes;

  // Pipeline control.
  logic v0_q, v1_q, v2_q, v3_q;
  logic [sm_pkg::MatchHdrBits-1:0] hdr0_q, hdr1_q, hdr2_q, hdr3_q;   // {sof, eol, eop}
  logic last0_q, last1_q, last2_q;
  logic buf0_q, buf1_q, buf2_q;
  logic [Lanes-1:0] lv0_q, lv1_q, lv2_q, lv3_q;  // lane carries a plane index k < planes
  logic v0x;                                      // v0_q, hdr0_q .. lv0_q after the Extra stages
  logic [CtlBits-1:0] ctl0x;

  assign in_pop = in_valid && (st_q[wsel_q] == BufFree);
  assign wr_x_last = wx_q == wm1;
  assign wr_done = in_pop && wr_x_last && (wy_q == hm1);

  assign go = active_q || (st_q[rsel_q] == BufStored);
  assign issue = go && (cnt_q != CntBits'(FifoDepth));
  assign take = issue && !active_q;
  assign frm_take_o = take;

  assign fx0 = active_q ? fx0_q : XBits'(frm_x0_i);
  assign fxe = active_q ? fxe_q : XBits'(frm_x0_i + frm_width_i - 1'b1);
  assign fye = active_q ? fye_q : YBits'(frm_y0_i + frm_height_i - 1'b1);
  assign ffirst = active_q ? ffirst_q : frm_first_i;
  assign fplanes = active_q ? fplanes_q : frm_planes_i;
  assign sx_slot = active_q ? ix_q : fx0;
  assign sy_slot = active_q ? iy_q : YBits'(frm_y0_i);
  assign sk_slot = active_q ? dg_q : '0;
  assign sd_slot = ffirst + sk_slot;

  assign is_sof = !active_q;
  assign is_eop = (SumBits'(sk_slot) + SumBits'(Lanes)) >= SumBits'(fplanes);
  assign is_eol = is_eop && (sx_slot == fxe);
  assign is_last = is_eol && (sy_slot == fye);

  always_comb begin
    for (int l = 0; l < Lanes; l++) begin
      lane_on[l] = (SumBits'(sk_slot) + SumBits'(l)) < SumBits'(fplanes);
    end
  end

  // Loaded at every take, read only after it: no reset.
  always_ff @(posedge clk_i) begin
    if (take) begin
      fx0_q <= fx0;
      fxe_q <= fxe;
      fye_q <= fye;
      ffirst_q <= ffirst;
      fplanes_q <= fplanes;
    end
  end

  always_comb begin
    st_d[0] = st_q[0];
    st_d[1] = st_q[1];
    wx_d = wx_q;
    wy_d = wy_q;
    wsel_d = wsel_q;
    active_d = active_q;
    rsel_d = rsel_q;
    ix_d = ix_q;
    iy_d = iy_q;
    dg_d = dg_q;
    // writer
    if (in_pop) begin
      wx_d = wr_x_last ? '0 : wx_q + 1'b1;
      if (wr_x_last) wy_d = (wy_q == hm1) ? '0 : wy_q + 1'b1;
    end
    if (wr_done) begin
      st_d[wsel_q] = BufStored;
      wsel_d = !wsel_q;
    end
    // issue
    if (issue) begin
      if (!active_q) begin
        st_d[rsel_q] = BufBusy;
        active_d = 1'b1;
      end
      ix_d = sx_slot;
      iy_d = sy_slot;
      if (is_eop) begin
        dg_d = '0;
        ix_d = is_eol ? fx0 : sx_slot + 1'b1;
        if (is_eol) iy_d = sy_slot + 1'b1;
      end else begin
        dg_d = sk_slot + DBits'(Lanes);
      end
      if (is_last) begin
        active_d = 1'b0;
        rsel_d = !rsel_q;
      end
    end
    // The frame's last beat has read the frame store at this edge: the buffer may be rewritten.
    if (v2_q && last2_q) st_d[buf2_q] = BufFree;
  end

  assign out_pop = gc_valid_o && gc_ready_i;
  assign cnt_d = cnt_q + CntBits'(issue) - CntBits'(out_pop);

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      st_q[0] <= BufFree;
      st_q[1] <= BufFree;
      wx_q <= '0;
      wy_q <= '0;
      wsel_q <= 1'b0;
      active_q <= 1'b0;
      rsel_q <= 1'b0;
      ix_q <= '0;
      iy_q <= '0;
      dg_q <= '0;
      cnt_q <= '0;
      v0_q <= 1'b0;
      v1_q <= 1'b0;
      v2_q <= 1'b0;
      v3_q <= 1'b0;
    end else begin
      st_q[0] <= st_d[0];
      st_q[1] <= st_d[1];
      wx_q <= wx_d;
      wy_q <= wy_d;
      wsel_q <= wsel_d;
      active_q <= active_d;
      rsel_q <= rsel_d;
      ix_q <= ix_d;
      iy_q <= iy_d;
      dg_q <= dg_d;
      cnt_q <= cnt_d;
      v0_q <= issue;
      v1_q <= v0x;
      v2_q <= v1_q;
      v3_q <= v2_q;
    end
  end

  // ------------------------------------------------------------ row-offset memory
  // Two banks of MaxHeight offsets (1/16 px). The bank in use is read by every issue slot (its
  // row); writes go to the other bank and mark it dirty; at a take the banks swap when the idle
  // bank is dirty. In the take cycle itself "in use" means after the swap, so a write in that
  // cycle belongs to the next frame. A valid bit per word (reset) makes both banks read 0 after
  // reset; the words themselves have no reset.
  logic bank_q, bank_cur, dirty_q, wbank;
  logic [MaxHeight-1:0] roff_vld_q [2];
  logic [RoffBits-1:0] roff_mem [2][MaxHeight];
  logic [RoffBits-1:0] off0_q;  // S0: the offset of the slot's row

  assign bank_cur = (take && dirty_q) ? !bank_q : bank_q;
  assign wbank = !bank_cur;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      bank_q <= 1'b0;
      dirty_q <= 1'b0;
      roff_vld_q[0] <= '0;
      roff_vld_q[1] <= '0;
    end else begin
      bank_q <= bank_cur;
      dirty_q <= roff_wr_en_i || (dirty_q && !take);
      if (roff_wr_en_i) roff_vld_q[wbank][roff_wr_row_i] <= 1'b1;
    end
  end

  always_ff @(posedge clk_i) begin
    if (roff_wr_en_i) roff_mem[wbank][roff_wr_row_i] <= roff_wr_data_i;
    off0_q <= roff_vld_q[bank_cur][sy_slot] ? roff_mem[bank_cur][sy_slot] : '0;
  end

  // Datapath registers: no reset, they load every cycle; v*_q qualify them.
  always_ff @(posedge clk_i) begin
    hdr0_q <= {is_sof, is_eol, is_eop};
    last0_q <= is_last;
    buf0_q <= rsel_q;
    lv0_q <= lane_on;
    {hdr1_q, last1_q, buf1_q, lv1_q} <= ctl0x;
    hdr2_q <= hdr1_q;
    last2_q <= last1_q;
    buf2_q <= buf1_q;
    lv2_q <= lv1_q;
    hdr3_q <= hdr2_q;
    lv3_q <= lv2_q;
  end

  // ------------------------------------------------------------ S0 control through K1..K5
  // The control of stage 0 and the row offset delayed by the Extra compact stages (wires in
  // full-table mode).
  logic [RoffBits-1:0] offx;  // off0_q after the Extra stages

  if (Extra == 0) begin : gen_ctl_direct
    assign v0x = v0_q;
    assign ctl0x = {hdr0_q, last0_q, buf0_q, lv0_q};
    assign offx = off0_q;
  end else begin : gen_ctl_delay
    localparam int unsigned CtlxBits = Extra * CtlBits;
    logic [Extra-1:0] vx_q;              // stage k at bit k
    logic [CtlxBits-1:0] ctlx_q;         // stage k at [k CtlBits +: CtlBits]
    logic [Extra*RoffBits-1:0] offx_q;   // stage k at [k RoffBits +: RoffBits]

    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        vx_q <= '0;
      end else begin
        vx_q <= Extra'({vx_q, v0_q});
      end
    end

    always_ff @(posedge clk_i) begin
      ctlx_q <= CtlxBits'({ctlx_q, hdr0_q, last0_q, buf0_q, lv0_q});
      offx_q <= (Extra * RoffBits)'({offx_q, off0_q});
    end

    assign v0x = vx_q[Extra-1];
    assign ctl0x = ctlx_q[(Extra-1)*CtlBits +: CtlBits];
    assign offx = offx_q[(Extra-1)*RoffBits +: RoffBits];
  end

  // ------------------------------------------------------------ S1: shifts of the slot's row
  // Camera c >= 1: sx = (off16 ex + 2^11) >>> 12, sy likewise (round half up), 2 (NumCams - 1)
  // products of the 15-bit offset by a 16-bit step per cycle; registered beside the table entries
  // they move (the base camera is never moved).
  logic [(NumCams-1)*2*ShBits-1:0] sh1;  // camera c: {sy, sx} at [(c - 1) 2 ShBits +: 2 ShBits]

  for (genvar c = 1; c < NumCams; c++) begin : gen_shift
    for (genvar a = 0; a < 2; a++) begin : gen_axis
      logic signed [StepBits-1:0] step;
      logic signed [2*StepBits-1:0] prod;
      logic [ShBits-1:0] sh_q;
      assign step = $signed(cfg_step_i[(c-1)*32 + a*StepBits +: StepBits]);
      assign prod = $signed({1'b0, offx}) * step + (2 * StepBits)'(1 << 11);
      always_ff @(posedge clk_i) begin
        sh_q <= ShBits'(prod >>> 12);
      end
      assign sh1[((c-1)*2 + a)*ShBits +: ShBits] = sh_q;
    end
  end

  // ------------------------------------------------------------ S0 -> S1: table entries
  // Sample s: 0 = base (camera 0); 1 + (c - 1) Lanes + l = camera c >= 1, lane l. The two address
  // paths have the same ports; the compact one is Extra cycles longer.
  logic [NumSamp*WordBits-1:0] ent1;                  // S1: table words {y16, x16}

  if (Compact == 0) begin : gen_full
    sm_gc_addr_full #(
      .NumCams(NumCams),
      .Lanes(Lanes),
      .MaxWidth(MaxWidth),
      .MaxHeight(MaxHeight),
      .MaxDisp(MaxDisp),
      .LdAddrBits(LdAddrBits)
    ) u_addr (
      .clk_i,
      .rst_ni,
      .cfg_width_i,
      .cfg_height_i,
      .cfg_disp_i,
      .cfg_grid_shift_i,
      .cfg_seg_shift_i,
      .idle_i(idle_o),
      .issue_i(issue),
      .take_i(take),
      .eop_i(is_eop),
      .eol_i(is_eol),
      .last_i(is_last),
      .x_i(sx_slot),
      .y_i(sy_slot),
      .d_i(sd_slot),
      .lane_on_i(lane_on),
      .tbl_wr_en_i,
      .tbl_wr_cam_i,
      .tbl_wr_addr_i,
      .tbl_wr_data_i,
      .ent_o(ent1)
    );
  end else begin : gen_compact
    sm_gc_addr_compact #(
      .NumCams(NumCams),
      .Lanes(Lanes),
      .MaxWidth(MaxWidth),
      .MaxHeight(MaxHeight),
      .MaxDisp(MaxDisp),
      .MinGridShift(MinGridShift),
      .MaxSegs(MaxSegs),
      .LdAddrBits(LdAddrBits)
    ) u_addr (
      .clk_i,
      .rst_ni,
      .cfg_width_i,
      .cfg_height_i,
      .cfg_disp_i,
      .cfg_grid_shift_i,
      .cfg_seg_shift_i,
      .idle_i(idle_o),
      .issue_i(issue),
      .take_i(take),
      .eop_i(is_eop),
      .eol_i(is_eol),
      .last_i(is_last),
      .x_i(sx_slot),
      .y_i(sy_slot),
      .d_i(sd_slot),
      .lane_on_i(lane_on),
      .tbl_wr_en_i,
      .tbl_wr_cam_i,
      .tbl_wr_addr_i,
      .tbl_wr_data_i,
      .ent_o(ent1)
    );
  end

  // ------------------------------------------------------------ per-sample datapath S2, S3
  logic [NumSamp*XBits-1:0] x0_d, x1_d, x0_q, x1_q;   // S2: coordinates
  logic [NumSamp*YBits-1:0] y0_d, y1_d, y0_q, y1_q;
  logic [NumSamp*SubpixBits-1:0] fx_d, fy_d, fx2_q, fy2_q, fx3_q, fy3_q;
  logic [4*NumSamp*FsAddrBits-1:0] fs_raddr;          // neighbour k of sample s at 4 s + k
  logic [4*NumSamp*CodeBits-1:0] fs_rdata;            // S3: codes
  logic [NumSamp*SampleBits-1:0] samp;

  for (genvar c = 0; c < NumCams; c++) begin : gen_cam
    localparam int unsigned First = c == 0 ? 0 : 1 + (c - 1) * Lanes;
    localparam int unsigned Num = c == 0 ? 1 : Lanes;

    sm_gc_table_mem #(
      .Init(0),
      .Depth(1 << FsAddrBits),
      .NumRd(4 * Num),
      .WordBits(CodeBits)
    ) u_frame (
      .clk_i,
      .wr_en_i(in_pop),
      .wr_addr_i({wsel_q, wy_q, wx_q}),
      .wr_data_i(in_data[c*CodeBits +: CodeBits]),
      .rd_addr_i(fs_raddr[4*First*FsAddrBits +: 4*Num*FsAddrBits]),
      .rd_data_o(fs_rdata[4*First*CodeBits +: 4*Num*CodeBits])
    );
  end

  for (genvar s = 0; s < NumSamp; s++) begin : gen_samp
    // S2: the entry {Y, X} moved by its camera's shift, (X - sx, Y - sy) in PtBits signed bits.
    localparam int unsigned Cam = s == 0 ? 0 : 1 + (s - 1) / Lanes;
    logic signed [PtBits-1:0] px, py;
    if (s == 0) begin : gen_base
      assign px = PtBits'($signed(ent1[s*WordBits +: CoordBits]));
      assign py = PtBits'($signed(ent1[s*WordBits + CoordBits +: CoordBits]));
    end else begin : gen_moved
      assign px = PtBits'($signed(ent1[s*WordBits +: CoordBits])) -
                  PtBits'($signed(sh1[(Cam-1)*2*ShBits +: ShBits]));
      assign py = PtBits'($signed(ent1[s*WordBits + CoordBits +: CoordBits])) -
                  PtBits'($signed(sh1[(Cam-1)*2*ShBits + ShBits +: ShBits]));
    end

    sm_gc_coord #(
      .XBits(XBits),
      .YBits(YBits),
      .InBits(PtBits)
    ) u_coord (
      .entry_i({py, px}),
      .xmax_i(xmax_q),
      .ymax_i(ymax_q),
      .wm1_i(wm1),
      .hm1_i(hm1),
      .x0_o(x0_d[s*XBits +: XBits]),
      .x1_o(x1_d[s*XBits +: XBits]),
      .y0_o(y0_d[s*YBits +: YBits]),
      .y1_o(y1_d[s*YBits +: YBits]),
      .fx_o(fx_d[s*SubpixBits +: SubpixBits]),
      .fy_o(fy_d[s*SubpixBits +: SubpixBits])
    );

    assign fs_raddr[(4*s+0)*FsAddrBits +: FsAddrBits] =
        {buf2_q, y0_q[s*YBits +: YBits], x0_q[s*XBits +: XBits]};
    assign fs_raddr[(4*s+1)*FsAddrBits +: FsAddrBits] =
        {buf2_q, y0_q[s*YBits +: YBits], x1_q[s*XBits +: XBits]};
    assign fs_raddr[(4*s+2)*FsAddrBits +: FsAddrBits] =
        {buf2_q, y1_q[s*YBits +: YBits], x0_q[s*XBits +: XBits]};
    assign fs_raddr[(4*s+3)*FsAddrBits +: FsAddrBits] =
        {buf2_q, y1_q[s*YBits +: YBits], x1_q[s*XBits +: XBits]};

    sm_gc_interp u_interp (
      .p00_i(fs_rdata[(4*s+0)*CodeBits +: CodeBits]),
      .p10_i(fs_rdata[(4*s+1)*CodeBits +: CodeBits]),
      .p01_i(fs_rdata[(4*s+2)*CodeBits +: CodeBits]),
      .p11_i(fs_rdata[(4*s+3)*CodeBits +: CodeBits]),
      .fx_i(fx3_q[s*SubpixBits +: SubpixBits]),
      .fy_i(fy3_q[s*SubpixBits +: SubpixBits]),
      .samp_o(samp[s*SampleBits +: SampleBits])
    );
  end

  always_ff @(posedge clk_i) begin
    x0_q <= x0_d;
    x1_q <= x1_d;
    y0_q <= y0_d;
    y1_q <= y1_d;
    fx2_q <= fx_d;
    fy2_q <= fy_d;
    fx3_q <= fx2_q;
    fy3_q <= fy2_q;
  end

  // ------------------------------------------------------------ output beat and FIFO
  logic [OutBits-1:0] beat;
  logic fifo_ready;
  logic [CntBits-1:0] unused_fifo_level;

  always_comb begin
    beat = '0;
    beat[OutBits-1 -: sm_pkg::MatchHdrBits] = hdr3_q;
    beat[NumOther*SampleBits +: SampleBits] = samp[0 +: SampleBits];
    for (int c = 1; c < NumCams; c++) begin
      for (int l = 0; l < Lanes; l++) begin
        beat[(l*(NumCams-1) + c - 1)*SampleBits +: SampleBits] =
            lv3_q[l] ? samp[(1 + (c-1)*Lanes + l)*SampleBits +: SampleBits] : '0;
      end
    end
  end

  sm_stream_fifo #(
    .Width(OutBits),
    .Depth(FifoDepth)
  ) u_out (
    .clk_i,
    .rst_ni,
    .clr_i(1'b0),
    .valid_i(v3_q),
    .ready_o(fifo_ready),
    .data_i(beat),
    .valid_o(gc_valid_o),
    .ready_i(gc_ready_i),
    .data_o(gc_data_o),
    .level_o(unused_fifo_level)
  );

  assign idle_o = (wx_q == '0) && (wy_q == '0) && (st_q[0] == BufFree) && (st_q[1] == BufFree) &&
                  (in_level == '0) && (cnt_q == '0);

  // ------------------------------------------------------------ checks
  `SM_ASSERT_STABLE(codes_stable, codes_valid_i, codes_ready_o, codes_data_i)
  `SM_ASSERT(in_sof, in_pop |-> in_data[InBits-1] == ((wx_q == '0) && (wy_q == '0)),
             "codes beat: sof must mark exactly the first pixel of a frame (cfg_width/height)")
  `SM_ASSERT(in_eol, in_pop |-> in_data[InBits-2] == wr_x_last,
             "codes beat: eol must mark exactly the last pixel of each line (cfg_width)")
  `SM_ASSERT(fifo_has_room, v3_q |-> fifo_ready, "GC output FIFO overflow (credit error)")
  `SM_ASSERT(cfg_range, !idle_o |-> cfg_width_i >= 1 && cfg_width_i <= WBits'(MaxWidth) &&
             cfg_height_i >= 1 && cfg_height_i <= HBits'(MaxHeight) &&
             cfg_disp_i >= 1 && cfg_disp_i <= DBits'(MaxDisp),
             "cfg_width/height/disp out of range for MaxWidth/MaxHeight/MaxDisp")
  `SM_ASSERT(cfg_static, !idle_o |-> $stable({cfg_width_i, cfg_height_i, cfg_disp_i, cfg_step_i}),
             "cfg_* may change only while the unit is idle")
  // The frame configuration at its take (the ranges of sm::FrameConfig::validate).
  logic [WBits:0] frm_xend;
  logic [HBits:0] frm_yend;
  logic [DBits:0] frm_dend;
  assign frm_xend = (WBits + 1)'(frm_x0_i) + (WBits + 1)'(frm_width_i);
  assign frm_yend = (HBits + 1)'(frm_y0_i) + (HBits + 1)'(frm_height_i);
  assign frm_dend = (DBits + 1)'(frm_first_i) + (DBits + 1)'(frm_planes_i);
  `SM_ASSERT(frm_region_range, take |-> frm_width_i >= 1 && frm_height_i >= 1 &&
             frm_xend <= (WBits + 1)'(cfg_width_i) && frm_yend <= (HBits + 1)'(cfg_height_i),
             "frame region out of range: 1 <= frm_width, frm_x0 + frm_width <= cfg_width (and y)")
  `SM_ASSERT(frm_planes_range, take |-> frm_planes_i >= 1 &&
             frm_dend <= (DBits + 1)'(cfg_disp_i),
             "frame planes out of range: 1 <= frm_planes, frm_first + frm_planes <= cfg_disp")
  `SM_ASSERT(roff_row_range, roff_wr_en_i |-> (YBits + 1)'(roff_wr_row_i) <
             (YBits + 1)'(MaxHeight), "roff_wr_row must be < MaxHeight")
  if (Compact != 0) begin : gen_frm_segments
    // Groups start at first + g P: none may straddle a segment (first a multiple of P, or the
    // whole range in one segment).
    logic [DBits-1:0] seg_first, seg_last;
    assign seg_first = frm_first_i >> cfg_seg_shift_i;
    assign seg_last = DBits'(frm_dend - 1'b1) >> cfg_seg_shift_i;
    `SM_ASSERT(frm_segment_rule, take |-> seg_first == seg_last ||
               (int'(frm_first_i) % Lanes) == 0,
               "compact mode: frm_first must be a multiple of Lanes unless the planes lie in one segment")
  end
  logic free_is_busy;  // (an array select directly inside an assertion crashes Verilator 5.006)
  assign free_is_busy = st_q[buf2_q] == BufBusy;
  `SM_ASSERT(free_only_busy, v2_q && last2_q |-> free_is_busy,
             "freeing a frame buffer that is not being matched")
endmodule
