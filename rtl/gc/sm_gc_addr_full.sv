// SPDX-License-Identifier: MIT
// Geometry compensation, full-table address path (sm_gc with Compact = 0; docs/rtl.md "sm_gc").
// Turns the issue slot of sm_gc (absolute pixel x_i, y_i of the frame's region, absolute table
// plane d_i = first + g P of lane 0, lanes lane_on_i) into the table entries of every sample, one
// table read later. Table memories (sm_gc_table_mem): one per camera, word {y16, x16}; camera 0 at
// y W + x, camera c >= 1 at (d H + y) W + x with the configured W, H (the frame-store image) and
// the table's D planes. Loaded by $readmemh from +gc_table_cam<c>=<file> in simulation, or through
// the tbl_wr_* port (a host loader; write only while the unit is idle). Per cycle:
// 1 + P (NumCams - 1) table reads.
// Sample s of ent_o: 0 = base (camera 0); 1 + (c - 1) Lanes + l = camera c >= 1, lane l.
// Addresses are running sums: p = y W + x (+1 per pixel; at the end of a region row the jump to
// the next row's first pixel, row start + W) and d H W (+P H W per group, back to first H W per
// pixel). The first slot of a frame (take_i) starts them from y0 W + x0 and first H W: two
// multipliers whose products are used once per frame.
//
// Same ports as sm_gc_addr_compact, so sm_gc chooses one by its Compact parameter.
// Latency: the slot presented with issue_i in cycle n gives ent_o in cycle n + 2 (S0 address
// register, S1 table read). Throughput 1 slot per cycle; no stall (the owner issues only when its
// output FIFO has room). Lanes with d >= first + planes read address 0 (their samples are zeroed
// downstream).
`include "sm_assert.svh"

module sm_gc_addr_full #(
  /// sm_gc's parameters of the same names (sm_gc documents and checks them).
  parameter int unsigned NumCams = 6, Lanes = 4, MaxWidth = 256, MaxHeight = 256, MaxDisp = 32,
  /// Width of the table loader's word address, >= the table's (sm_gc passes its own).
  parameter int unsigned LdAddrBits = MaxDisp * MaxWidth * MaxHeight > 1 ?
                                      $clog2(MaxDisp * MaxWidth * MaxHeight) : 1,
  localparam int unsigned CoordBits = sm_limits_pkg::GcCoordBits, WordBits = 2 * CoordBits,
  localparam int unsigned WBits = $clog2(sm_limits_pkg::MaxWidth + 1),
                          HBits = $clog2(sm_limits_pkg::MaxHeight + 1),
                          DBits = $clog2(sm_limits_pkg::MaxDisparities + 1),
                          CamBits = $clog2(sm_limits_pkg::MaxCameras),
  localparam int unsigned XBits = MaxWidth > 1 ? $clog2(MaxWidth) : 1,
                          YBits = MaxHeight > 1 ? $clog2(MaxHeight) : 1,
                          NumSamp = 1 + Lanes * (NumCams - 1)
) (
  input  logic                        clk_i,
  input  logic                        rst_ni,
  input  logic [WBits-1:0]            cfg_width_i,
  input  logic [HBits-1:0]            cfg_height_i,
  input  logic [DBits-1:0]            cfg_disp_i,
  input  logic [2:0]                  cfg_grid_shift_i,  ///< compact mode only (unused here)
  input  logic [3:0]                  cfg_seg_shift_i,   ///< compact mode only (unused here)
  input  logic                        idle_i,            ///< sm_gc idle (compact checks only)
  // issue slot, cycle n
  input  logic                        issue_i,
  input  logic                        take_i,            ///< the frame's first slot (issue_i too)
  input  logic                        eop_i,             ///< last group of the pixel
  input  logic                        eol_i,             ///< ... of the last pixel of a row
  input  logic                        last_i,            ///< ... of the last pixel of the frame
  input  logic [XBits-1:0]            x_i,               ///< x0 + ix
  input  logic [YBits-1:0]            y_i,               ///< y0 + iy
  input  logic [DBits-1:0]            d_i,               ///< first + g P, plane of lane 0
  input  logic [Lanes-1:0]            lane_on_i,         ///< lane l carries k = g P + l < planes
  // table loader
  input  logic                        tbl_wr_en_i,
  input  logic [CamBits-1:0]          tbl_wr_cam_i,
  input  logic [LdAddrBits-1:0]       tbl_wr_addr_i,
  input  logic [WordBits-1:0]         tbl_wr_data_i,
  // entries {y16, x16} of every sample, cycle n + 2
  output logic [NumSamp*WordBits-1:0] ent_o
);
  localparam int unsigned TblDepth = MaxDisp * MaxWidth * MaxHeight;
  localparam int unsigned TblAddrBits = TblDepth > 1 ? $clog2(TblDepth) : 1;
  localparam int unsigned PixDepth = MaxWidth * MaxHeight;
  localparam int unsigned PixBits = PixDepth > 1 ? $clog2(PixDepth) : 1;

  `SM_ASSERT_INIT(ld_addr_bits, LdAddrBits >= TblAddrBits, "LdAddrBits must cover the table")

  logic [TblAddrBits-1:0] hw_q, phw_q;
  logic [Lanes*TblAddrBits-1:0] lane_hw_q, lane_hw_d;
  logic [PixBits-1:0] p_d, p_q, p_cur;               // y W + x of the pixel being issued
  logic [PixBits-1:0] rs_d, rs_q, rs_cur;            // y W + x0, the first pixel of its row
  logic [TblAddrBits-1:0] dhw_d, dhw_q, dhw_cur;     // d H W of lane 0
  logic [TblAddrBits-1:0] fhw_q, fhw_cur;            // first H W
  logic [Lanes*TblAddrBits-1:0] taddr0_d, taddr0_q;  // lane l: (d H + y) W + x, 0 when off
  logic [PixBits-1:0] paddr0_q;                      // camera 0: y W + x
  logic unused_slot;

  // The running sums replace x, y, d after the take; the compact controls are not needed.
  assign unused_slot = ^{rst_ni, cfg_grid_shift_i, cfg_seg_shift_i, cfg_disp_i, idle_i, last_i};

  always_comb begin
    lane_hw_d = '0;
    for (int l = 0; l < Lanes; l++) begin
      lane_hw_d[l*TblAddrBits +: TblAddrBits] = TblAddrBits'(l) * hw_q;
    end
  end

  // Products modulo 2^TblAddrBits (pixel indices modulo 2^PixBits): every address they form is
  // < D H W <= TblDepth (pixel indices < W H <= PixDepth), so the modular sums below are exact.
  always_ff @(posedge clk_i) begin
    hw_q <= TblAddrBits'(cfg_width_i) * TblAddrBits'(cfg_height_i);
    phw_q <= TblAddrBits'(Lanes) * hw_q;
    lane_hw_q <= lane_hw_d;
  end

  // The frame's first slot starts the sums from its origin; every other slot continues them.
  assign rs_cur = take_i ? PixBits'(y_i) * PixBits'(cfg_width_i) + PixBits'(x_i) : rs_q;
  assign p_cur = take_i ? rs_cur : p_q;
  assign fhw_cur = take_i ? TblAddrBits'(d_i) * hw_q : fhw_q;
  assign dhw_cur = take_i ? fhw_cur : dhw_q;

  always_comb begin
    p_d = p_q;
    rs_d = rs_q;
    dhw_d = dhw_q;
    if (issue_i) begin
      p_d = p_cur;
      rs_d = rs_cur;
      if (eop_i) begin
        dhw_d = fhw_cur;
        p_d = p_cur + 1'b1;
        if (eol_i) begin
          rs_d = rs_cur + PixBits'(cfg_width_i);
          p_d = rs_d;
        end
      end else begin
        dhw_d = dhw_cur + phw_q;
      end
    end
  end

  // Loaded at the take before they are used: no reset needed.
  always_ff @(posedge clk_i) begin
    p_q <= p_d;
    rs_q <= rs_d;
    dhw_q <= dhw_d;
    fhw_q <= fhw_cur;
  end

  // S0: table addresses
  always_comb begin
    for (int l = 0; l < Lanes; l++) begin
      taddr0_d[l*TblAddrBits +: TblAddrBits] =
          lane_on_i[l] ? dhw_cur + lane_hw_q[l*TblAddrBits +: TblAddrBits] + TblAddrBits'(p_cur)
                       : '0;
    end
  end

  always_ff @(posedge clk_i) begin
    taddr0_q <= taddr0_d;
    paddr0_q <= p_cur;
  end

  // S1: table read
  for (genvar c = 0; c < NumCams; c = c + 1) begin : gen_cam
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
        .rd_data_o(ent_o[0 +: WordBits])
      );
    end else begin : gen_other
      sm_gc_table_mem #(
        .Cam(c),
        .Depth(TblDepth),
        .NumRd(Lanes)
      ) u_tbl (
        .clk_i,
        .wr_en_i(tbl_wr_en_i && (tbl_wr_cam_i == CamBits'(c))),
        .wr_addr_i(tbl_wr_addr_i[TblAddrBits-1:0]),
        .wr_data_i(tbl_wr_data_i),
        .rd_addr_i(taddr0_q),
        .rd_data_o(ent_o[(1 + (c-1)*Lanes)*WordBits +: Lanes*WordBits])
      );
    end
  end
endmodule
