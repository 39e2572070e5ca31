// SPDX-License-Identifier: MIT
// Geometry compensation (docs/pipeline.md "Geometry compensation", docs/rtl.md): stores the 4-bit
// code frames of all NumCams cameras, then re-projects every camera through the full
// (x, y, disparity) -> (X, Y) table with exact 4-neighbour bilinear interpolation, bit for bit as
// golden sm::gc_remap / sm::gc_sample, and emits the matching stream: for each base pixel in raster
// order, G = ceil(D / P) beats (P = Lanes), lane l of group g carrying disparity d = g P + l, with
// the base sample (camera 0 through its single table plane) and one sample per camera c >= 1.
// Lanes with d >= D carry zeros.
//
// In:  codes beat  {sof, eol, codes[NumCams-1:0][3:0]}, all cameras in lock step, raster order.
// Out: GC beat     {sof, eol, eop, base[7:0], samp[P-1:0][NumCams-2:0][7:0]}, samp[l][c-1] at bits
//      8 (l (NumCams - 1) + c - 1) +: 8; eop on the last group of a pixel.
//
// Structure: input register slice -> frame writer -> double-buffered frame store (two frames per
// camera, so frame n + 1 is written while frame n is matched) -> matcher: a 4-stage free-running
// pipeline S0 (table addresses) -> S1 (table read) -> S2 (clamp and split the coordinates) -> S3
// (read the 4 neighbours of every sample) -> bilinear interpolation -> 6-beat output FIFO. The
// matcher issues a beat only when the FIFO has room for every beat in flight (credit counter), so
// the pipeline never stalls and back-pressure only pauses the issue.
//
// Table memories (sm_gc_table_mem): one per camera, word {y16, x16}; camera 0 at y W + x, camera
// c >= 1 at (d H + y) W + x with the configured W, H, D (docs/rtl.md). Loaded by $readmemh from
// +gc_table_cam<c>=<file> in simulation, or through the tbl_wr_* port (a host loader; write only
// while the unit is idle). Frame store (sm_gc_frame_mem): per camera 2 x 2^YBits x 2^XBits codes
// addressed {buffer, y, x} (no multiplier; MaxWidth / MaxHeight that are powers of two waste
// nothing). Both are modelled as multi-ported arrays so that every lane reads 4 neighbours per
// camera per cycle; their headers say how a real implementation banks / replicates them. Per
// cycle: 1 + P (NumCams - 1) table reads and 4 (1 + P (NumCams - 1)) code reads.
//
// Latency (no stalls, measured by tests/rtl/test_gc.cpp): the first output beat of a frame is
// transferred 7 cycles after its last input beat (input slice 1, writer 1, S0..S3 4, FIFO 1).
// Throughput: 1 input beat per cycle while a frame buffer is free; 1 output beat per cycle while a
// stored frame is matched (the matching of one frame takes exactly W H G cycles).
// Cycles per frame, counted from the transfer of the first input beat (cycle 0) to the transfer
// of the last output beat, both included, input always offered and output always ready:
//   one frame into an idle unit:                W H + W H G + 6
//   F back-to-back frames, W H (G - 1) >= 3:    W H + F W H G + 6   (the output never pauses)
//   in general (e.g. G = 1, where the input waits for a free buffer), with w_k the cycle the
//   writer stores the last pixel of frame k and l_k the cycle the last beat of frame k is issued
//   (w_-1 = 0, l_-1 = l_-2 = -infinity):
//     w_k = max(w_k-1 + 1, l_k-2 + 4) + W H - 1      (a buffer is free 3 cycles after its last issue)
//     l_k = max(w_k + 1, l_k-1 + 1) + W H G - 1
//   the last output beat of frame k is transferred at cycle l_k + 5; so for G = 1 two frames take
//   2 W H + 3 cycles in the steady state.
// Paths cut: codes_ready_o comes from the input slice's registers, gc_valid_o / gc_data_o from the
// output FIFO's registers, and gc_ready_i only feeds the FIFO and the credit counter registers:
// there is no combinational path from any input to any output. idle_o is decoded from registers.
// Limits: NumCams 2..6, Lanes 1..16, MaxWidth / MaxHeight 1..2048, MaxDisp 1..256 (Verilator
// 5.006 rejects arrays above about 2^28 elements: MaxDisp MaxWidth MaxHeight <= 2^28, e.g. 64
// disparities at 2048 x 2048; a real machine keeps tables that large in external DRAM);
// cfg_width_i 1..MaxWidth, cfg_height_i 1..MaxHeight, cfg_disp_i 1..MaxDisp, quasi-static
// (they may change only while idle_o is high; asserted). Table entries may hold any value (the
// clamp handles points outside the image; the 256 px margin is the table builder's rule).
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
  localparam int unsigned InBits = 2 + CodeBits * NumCams,
  localparam int unsigned OutBits = 3 + SampleBits + SampleBits * Lanes * (NumCams - 1)
) (
  input  logic                   clk_i,
  input  logic                   rst_ni,
  input  logic [WBits-1:0]       cfg_width_i,    ///< W, 1..MaxWidth
  input  logic [HBits-1:0]       cfg_height_i,   ///< H, 1..MaxHeight
  input  logic [DBits-1:0]       cfg_disp_i,     ///< D, 1..MaxDisp
  // codes beat {sof, eol, codes[NumCams-1:0][3:0]}
  input  logic                   codes_valid_i,
  output logic                   codes_ready_o,
  input  logic [InBits-1:0]      codes_data_i,
  // GC beat {sof, eol, eop, base[7:0], samp[Lanes-1:0][NumCams-2:0][7:0]}
  output logic                   gc_valid_o,
  input  logic                   gc_ready_i,
  output logic [OutBits-1:0]     gc_data_o,
  // table loader: word tbl_wr_data_i of camera tbl_wr_cam_i at tbl_wr_addr_i (docs/rtl.md layout)
  input  logic                   tbl_wr_en_i,
  input  logic [CamBits-1:0]     tbl_wr_cam_i,
  input  logic [TblAddrBits-1:0] tbl_wr_addr_i,
  input  logic [WordBits-1:0]    tbl_wr_data_i,
  output logic                   idle_o          ///< no frame stored, in flight or being written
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

  localparam int unsigned XBits = MaxWidth > 1 ? $clog2(MaxWidth) : 1;
  localparam int unsigned YBits = MaxHeight > 1 ? $clog2(MaxHeight) : 1;
  localparam int unsigned FsAddrBits = 1 + YBits + XBits;          // {buffer, y, x}
  localparam int unsigned PixDepth = MaxWidth * MaxHeight;
  localparam int unsigned PixBits = PixDepth > 1 ? $clog2(PixDepth) : 1;
  localparam int unsigned NumSamp = 1 + Lanes * (NumCams - 1);     // sample 0 = base
  localparam int unsigned NumOther = Lanes * (NumCams - 1);
  localparam int unsigned FifoDepth = 6;                           // 4 stages + FIFO + 1 pop
  localparam int unsigned CntBits = $clog2(FifoDepth + 1);
  localparam int unsigned SumBits = DBits + 1;                     // d + Lanes without overflow

  typedef enum logic [1:0] {
    BufFree,    // may be written
    BufStored,  // holds a complete frame, not yet matched
    BufBusy     // being matched; freed when its last beat has read the frame store
  } buf_state_e;

  // ------------------------------------------------------------ configuration (quasi-static)
  logic [XBits-1:0] wm1;
  logic [YBits-1:0] hm1;
  logic [CoordBits-1:0] xmax_q, ymax_q;
  logic [TblAddrBits-1:0] hw_q, phw_q;
  logic [Lanes*TblAddrBits-1:0] lane_hw_q, lane_hw_d;

  assign wm1 = XBits'(cfg_width_i - 1'b1);
  assign hm1 = YBits'(cfg_height_i - 1'b1);

  always_comb begin
    lane_hw_d = '0;
    for (int l = 0; l < Lanes; l++) begin
      lane_hw_d[l*TblAddrBits +: TblAddrBits] = TblAddrBits'(l) * hw_q;
    end
  end

  // Products modulo 2^TblAddrBits: every address they form is < D H W <= TblDepth, so the
  // modular sums below are exact.
  always_ff @(posedge clk_i) begin
    xmax_q <= (CoordBits'(cfg_width_i) - CoordBits'(1)) << SubpixBits;
    ymax_q <= (CoordBits'(cfg_height_i) - CoordBits'(1)) << SubpixBits;
    hw_q <= TblAddrBits'(cfg_width_i) * TblAddrBits'(cfg_height_i);
    phw_q <= TblAddrBits'(Lanes) * hw_q;
    lane_hw_q <= lane_hw_d;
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
  logic [XBits-1:0] ix_d, ix_q;
  logic [YBits-1:0] iy_d, iy_q;
  logic [PixBits-1:0] p_d, p_q;      // y W + x of the pixel being issued
  logic [DBits-1:0] dg_d, dg_q;      // g P, the first disparity of the group
  logic [TblAddrBits-1:0] dghw_d, dghw_q;  // g P H W
  logic [CntBits-1:0] cnt_d, cnt_q;  // beats issued and not yet taken from the FIFO
  logic go, issue, is_sof, is_eop, is_eol, is_last, out_pop;
  logic [Lanes-1:0] lane_on;

  // Pipeline control.
  logic v0_q, v1_q, v2_q, v3_q;
  logic [2:0] hdr0_q, hdr1_q, hdr2_q, hdr3_q;   // {sof, eol, eop}
  logic last0_q, last1_q, last2_q;
  logic buf0_q, buf1_q, buf2_q;
  logic [Lanes-1:0] lv0_q, lv1_q, lv2_q, lv3_q;  // lane carries a disparity < D

  assign in_pop = in_valid && (st_q[wsel_q] == BufFree);
  assign wr_x_last = wx_q == wm1;
  assign wr_done = in_pop && wr_x_last && (wy_q == hm1);

  assign go = active_q || (st_q[rsel_q] == BufStored);
  assign issue = go && (cnt_q != CntBits'(FifoDepth));
  assign is_sof = (ix_q == '0) && (iy_q == '0) && (dg_q == '0);
  assign is_eop = (SumBits'(dg_q) + SumBits'(Lanes)) >= SumBits'(cfg_disp_i);
  assign is_eol = is_eop && (ix_q == wm1);
  assign is_last = is_eol && (iy_q == hm1);

  always_comb begin
    for (int l = 0; l < Lanes; l++) begin
      lane_on[l] = (SumBits'(dg_q) + SumBits'(l)) < SumBits'(cfg_disp_i);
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
    p_d = p_q;
    dg_d = dg_q;
    dghw_d = dghw_q;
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
      if (is_eop) begin
        dg_d = '0;
        dghw_d = '0;
        p_d = is_last ? '0 : p_q + 1'b1;
        ix_d = (ix_q == wm1) ? '0 : ix_q + 1'b1;
        if (ix_q == wm1) iy_d = is_last ? '0 : iy_q + 1'b1;
      end else begin
        dg_d = dg_q + DBits'(Lanes);
        dghw_d = dghw_q + phw_q;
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
      p_q <= '0;
      dg_q <= '0;
      dghw_q <= '0;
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
      p_q <= p_d;
      dg_q <= dg_d;
      dghw_q <= dghw_d;
      cnt_q <= cnt_d;
      v0_q <= issue;
      v1_q <= v0_q;
      v2_q <= v1_q;
      v3_q <= v2_q;
    end
  end

  // ------------------------------------------------------------ S0: table addresses
  logic [Lanes*TblAddrBits-1:0] taddr0_d, taddr0_q;   // lane l: (d H + y) W + x, 0 when d >= D
  logic [PixBits-1:0] paddr0_q;                       // camera 0: y W + x

  always_comb begin
    for (int l = 0; l < Lanes; l++) begin
      taddr0_d[l*TblAddrBits +: TblAddrBits] =
          lane_on[l] ? dghw_q + lane_hw_q[l*TblAddrBits +: TblAddrBits] + TblAddrBits'(p_q) : '0;
    end
  end

  // Datapath registers: no reset, they load every cycle; v*_q qualify them.
  always_ff @(posedge clk_i) begin
    hdr0_q <= {is_sof, is_eol, is_eop};
    last0_q <= is_last;
    buf0_q <= rsel_q;
    lv0_q <= lane_on;
    taddr0_q <= taddr0_d;
    paddr0_q <= p_q;
    hdr1_q <= hdr0_q;
    last1_q <= last0_q;
    buf1_q <= buf0_q;
    lv1_q <= lv0_q;
    hdr2_q <= hdr1_q;
    last2_q <= last1_q;
    buf2_q <= buf1_q;
    lv2_q <= lv1_q;
    hdr3_q <= hdr2_q;
    lv3_q <= lv2_q;
  end

  // ------------------------------------------------------------ memories and per-sample datapath
  // Sample s: 0 = base (camera 0); 1 + (c - 1) Lanes + l = camera c >= 1, lane l.
  logic [NumSamp*WordBits-1:0] ent1;                  // S1: table words
  logic [NumSamp*XBits-1:0] x0_d, x1_d, x0_q, x1_q;   // S2: coordinates
  logic [NumSamp*YBits-1:0] y0_d, y1_d, y0_q, y1_q;
  logic [NumSamp*SubpixBits-1:0] fx_d, fy_d, fx2_q, fy2_q, fx3_q, fy3_q;
  logic [4*NumSamp*FsAddrBits-1:0] fs_raddr;          // neighbour k of sample s at 4 s + k
  logic [4*NumSamp*CodeBits-1:0] fs_rdata;            // S3: codes
  logic [NumSamp*SampleBits-1:0] samp;

  for (genvar c = 0; c < NumCams; c++) begin : gen_cam
    localparam int unsigned First = c == 0 ? 0 : 1 + (c - 1) * Lanes;
    localparam int unsigned Num = c == 0 ? 1 : Lanes;

    if (c == 0) begin : gen_base
      sm_gc_table_mem #(
        .Cam(c),
        .Depth(PixDepth),
        .NumRd(1)
      ) u_tbl (
        .clk_i,
        .wr_en_i(tbl_wr_en_i && (tbl_wr_cam_i == CamBits'(c))),
        .wr_addr_i(tbl_wr_addr_i[PixBits-1:0]),
        .wr_data_i(tbl_wr_data_i),
        .rd_addr_i(paddr0_q),
        .rd_data_o(ent1[0 +: WordBits])
      );
    end else begin : gen_other
      sm_gc_table_mem #(
        .Cam(c),
        .Depth(TblDepth),
        .NumRd(Lanes)
      ) u_tbl (
        .clk_i,
        .wr_en_i(tbl_wr_en_i && (tbl_wr_cam_i == CamBits'(c))),
        .wr_addr_i(tbl_wr_addr_i),
        .wr_data_i(tbl_wr_data_i),
        .rd_addr_i(taddr0_q),
        .rd_data_o(ent1[First*WordBits +: Lanes*WordBits])
      );
    end

    sm_gc_frame_mem #(
      .AddrBits(FsAddrBits),
      .NumRd(4 * Num)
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
    sm_gc_coord #(
      .XBits(XBits),
      .YBits(YBits)
    ) u_coord (
      .entry_i(ent1[s*WordBits +: WordBits]),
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
    beat[OutBits-1 -: 3] = hdr3_q;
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
  `SM_ASSERT(cfg_static, !idle_o |-> $stable({cfg_width_i, cfg_height_i, cfg_disp_i}),
             "cfg_* may change only while the unit is idle")
  logic free_is_busy;  // (an array select directly inside an assertion crashes Verilator 5.006)
  assign free_is_busy = st_q[buf2_q] == BufBusy;
  `SM_ASSERT(free_only_busy, v2_q && last2_q |-> free_is_busy,
             "freeing a frame buffer that is not being matched")
endmodule
