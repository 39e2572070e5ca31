// SPDX-License-Identifier: MIT
// Geometry compensation, compact-table address path (sm_gc with Compact = 1; docs/lut.md
// "Compact form", docs/rtl.md "sm_gc compact mode"): one sm_gc_compact per camera (node memory +
// 6-stage coordinate generator) replaces the table memories of sm_gc_addr_full. Its S0 holds, per
// issue slot (absolute pixel x, y of the frame's region, absolute plane d = first + g P of lane 0),
// the node index (s Gh + j) Gw + i of the cell (i, j) = (x >> g, y >> g) in segment s = d >> t
// (kept as running sums j Gw and s Gw Gh, started at the frame's first slot from
// (y0 >> g) Gw and (first >> t) Gw Gh: two multipliers whose products are used once per frame),
// u = x & (2^g - 1), v = y & (2^g - 1) and jk = d & (2^t - 1); every generator delivers the
// entries of all its lanes (planes jk + l of segment s). Node memories: camera 0
// MaxGw MaxGh nodes of 2 words (x, y), camera c >= 1 MaxSegs MaxGw MaxGh nodes of 4 words
// (x, y, sx, sy), MaxGw = ((MaxWidth - 1) >> MinGridShift) + 2 and MaxGh likewise; word address
// ((s Gh + j) Gw + i) words_per_node + word (the layout of sm::lut_io::compact_hex), loaded by
// $readmemh from +gc_compact_cam<c>=<file> or through the tbl_wr_* port (tbl_wr_cam_i = camera,
// tbl_wr_addr_i = word address, only while idle). Per cycle: 4 node reads per camera.
// Segment rule: every group of P lanes lies in one segment, i.e. 2^t >= D or P divides 2^t (P a
// power of two <= 2^t); exactly the condition under which no group straddles a segment boundary,
// asserted on the configuration. With a frame's plane range, groups start at first + g P: sm_gc
// asserts at the take that no group straddles (first a multiple of P, or the range in one segment).
//
// Same ports as sm_gc_addr_full. Latency: the slot presented with issue_i in cycle n gives ent_o
// in cycle n + 2 + Extra, Extra = 5 (the generator's K1..K5 beyond the one table read of the full
// path); sm_gc delays its slot control by the same Extra stages. Throughput 1 slot per cycle.
`include "sm_assert.svh"

module sm_gc_addr_compact #(
  /// sm_gc's parameters of the same names (sm_gc documents and checks them).
  parameter int unsigned NumCams = 6, Lanes = 4, MaxWidth = 256, MaxHeight = 256, MaxDisp = 32,
  parameter int unsigned MinGridShift = 2, MaxSegs = MaxDisp,
  /// Width of the table loader's word address, >= the node memories' (sm_gc passes its own).
  parameter int unsigned LdAddrBits = $clog2(4 * MaxSegs * (((MaxWidth - 1) >> MinGridShift) + 2) *
                                             (((MaxHeight - 1) >> MinGridShift) + 2)),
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
  input  logic [2:0]                  cfg_grid_shift_i,  ///< g, MinGridShift..6
  input  logic [3:0]                  cfg_seg_shift_i,   ///< t, 0..8
  input  logic                        idle_i,            ///< sm_gc idle: cfg_* may change
  // issue slot, cycle n
  input  logic                        issue_i,
  input  logic                        take_i,            ///< the frame's first slot (issue_i too)
  input  logic                        eop_i,             ///< last group of the pixel
  input  logic                        eol_i,             ///< ... of the last pixel of a row
  input  logic                        last_i,            ///< ... of the last pixel of the frame
  input  logic [XBits-1:0]            x_i,               ///< x0 + ix
  input  logic [YBits-1:0]            y_i,               ///< y0 + iy
  input  logic [DBits-1:0]            d_i,               ///< first + g P, plane of lane 0
  input  logic [Lanes-1:0]            lane_on_i,         ///< unused (lanes d >= D are zeroed later)
  // table loader
  input  logic                        tbl_wr_en_i,
  input  logic [CamBits-1:0]          tbl_wr_cam_i,
  input  logic [LdAddrBits-1:0]       tbl_wr_addr_i,
  input  logic [WordBits-1:0]         tbl_wr_data_i,
  // entries {y16, x16} of every sample, cycle n + 2 + Extra
  output logic [NumSamp*WordBits-1:0] ent_o
);
  localparam int unsigned MaxGw = ((MaxWidth - 1) >> MinGridShift) + 2;
  localparam int unsigned MaxGh = ((MaxHeight - 1) >> MinGridShift) + 2;
  localparam int unsigned BaseNodes = MaxGw * MaxGh;
  localparam int unsigned CamNodes = MaxSegs * BaseNodes;
  localparam int unsigned GwBits = $clog2(MaxGw + 1);
  localparam int unsigned GhBits = $clog2(MaxGh + 1);
  localparam int unsigned NodeBits = $clog2(CamNodes);
  localparam int unsigned CiBits = $clog2(MaxGw);  // i <= MaxGw - 2
  localparam int unsigned GsBits = 6;  // u, v and the grid mask: 2^g - 1 <= 63
  localparam int unsigned JkBits = 8;  // jk and the segment mask: 2^t - 1 <= 255

  `SM_ASSERT_INIT(ld_addr_bits, LdAddrBits >= $clog2(4 * CamNodes),
                  "LdAddrBits must cover the node memories")

  logic [GwBits-1:0] gw_q;
  logic [GhBits-1:0] gh_q;
  logic [NodeBits-1:0] gwgh_q;
  logic [CoordBits-1:0] xhi_q, yhi_q;      // min(32767, 16 (size - 1) + 4096)
  logic [16:0] xlim, ylim;
  logic [GsBits-1:0] gmask;
  logic [JkBits-1:0] tmask;
  logic [NodeBits-1:0] rb_d, rb_q, rb_cur;  // j Gw, the row of cells of pixel row y_i
  logic [NodeBits-1:0] sb_d, sb_q, sb_cur;  // s Gw Gh, the segment of plane d_i
  logic [NodeBits-1:0] sf_q, sf_cur;        // the segment of the frame's first plane
  logic [CiBits-1:0] ci;                   // i = x >> g
  logic [NodeBits-1:0] node0_q;            // S0: (s Gh + j) Gw + i
  logic [NodeBits-1:0] bnode0_q;           // S0: j Gw + i (camera 0)
  logic [GsBits-1:0] u0_q, v0c_q;          // S0: x & (2^g - 1), y & (2^g - 1)
  logic [JkBits-1:0] jk0_q;                // S0: g P & (2^t - 1)
  logic unused_slot;

  // Lanes k >= planes are zeroed downstream; the sums restart at every take.
  assign unused_slot = ^{lane_on_i, last_i, rst_ni};
  assign gmask = GsBits'((7'd1 << cfg_grid_shift_i) - 7'd1);
  assign tmask = JkBits'((9'd1 << cfg_seg_shift_i) - 9'd1);
  assign xlim = 17'({cfg_width_i - 1'b1, 4'b0}) + 17'd4096;
  assign ylim = 17'({cfg_height_i - 1'b1, 4'b0}) + 17'd4096;

  always_ff @(posedge clk_i) begin
    gw_q <= GwBits'(((cfg_width_i - 1'b1) >> cfg_grid_shift_i) + WBits'(2));
    gh_q <= GhBits'(((cfg_height_i - 1'b1) >> cfg_grid_shift_i) + HBits'(2));
    gwgh_q <= NodeBits'(gw_q) * NodeBits'(gh_q);
    xhi_q <= xlim > 17'd32767 ? CoordBits'(32767) : CoordBits'(xlim);
    yhi_q <= ylim > 17'd32767 ? CoordBits'(32767) : CoordBits'(ylim);
  end

  // Running sums instead of j Gw and s Gw Gh products: j grows by 1 when the next row starts a
  // row of cells, s by 1 when the next group starts a segment (the segment rule makes a group
  // start a segment exactly when its first plane is a multiple of 2^t); the frame's first slot
  // starts them from its origin.
  assign rb_cur = take_i ? (NodeBits'(y_i) >> cfg_grid_shift_i) * NodeBits'(gw_q) : rb_q;
  assign sf_cur = take_i ? (NodeBits'(d_i) >> cfg_seg_shift_i) * gwgh_q : sf_q;
  assign sb_cur = take_i ? sf_cur : sb_q;

  always_comb begin
    rb_d = rb_q;
    sb_d = sb_q;
    if (issue_i) begin
      rb_d = rb_cur;
      sb_d = sb_cur;
      if (eop_i) begin
        sb_d = sf_cur;
        if (eol_i && ((GsBits'(y_i) + GsBits'(1)) & gmask) == '0) rb_d = rb_cur + NodeBits'(gw_q);
      end else if (((JkBits'(d_i) + JkBits'(Lanes)) & tmask) == '0) begin
        sb_d = sb_cur + gwgh_q;
      end
    end
  end

  // Loaded at the take before they are used: no reset needed.
  always_ff @(posedge clk_i) begin
    rb_q <= rb_d;
    sb_q <= sb_d;
    sf_q <= sf_cur;
  end

  // S0: cell addresses, one for all cameras c >= 1 and one for camera 0 (segment 0).
  assign ci = CiBits'(x_i >> cfg_grid_shift_i);

  always_ff @(posedge clk_i) begin
    node0_q <= sb_cur + rb_cur + NodeBits'(ci);
    bnode0_q <= rb_cur + NodeBits'(ci);
    u0_q <= GsBits'(x_i) & gmask;
    v0c_q <= GsBits'(y_i) & gmask;
    jk0_q <= JkBits'(d_i) & tmask;
  end

  // K1..K5, S1: one coordinate generator per camera.
  for (genvar c = 0; c < NumCams; c = c + 1) begin : gen_cam
    localparam int unsigned Nodes = c == 0 ? BaseNodes : CamNodes;
    localparam int unsigned Num = c == 0 ? 1 : Lanes;
    localparam int unsigned First = c == 0 ? 0 : 1 + (c - 1) * Lanes;
    localparam int unsigned NBits = $clog2(Nodes);
    localparam int unsigned WABits = $clog2(Nodes * (c == 0 ? 2 : 4));

    sm_gc_compact #(
      .Cam(c),
      .Lanes(Num),
      .Nodes(Nodes)
    ) u_gen (
      .clk_i,
      .cfg_grid_shift_i,
      .gw_i(NBits'(gw_q)),
      .xhi_i(xhi_q),
      .yhi_i(yhi_q),
      .wr_en_i(tbl_wr_en_i && (tbl_wr_cam_i == CamBits'(c))),
      .wr_addr_i(tbl_wr_addr_i[WABits-1:0]),
      .wr_data_i(tbl_wr_data_i),
      .node_i(NBits'(c == 0 ? bnode0_q : node0_q)),
      .u_i(u0_q),
      .v_i(v0c_q),
      .jk_i(jk0_q),
      .ent_o(ent_o[First*WordBits +: Num*WordBits])
    );
  end

  // Configuration checks of the compact mode.
  localparam int unsigned SegBits = DBits + 1;
  logic [DBits-1:0] segs;
  logic [SegBits-1:0] seg_len;
  logic seg_rule;
  assign segs = ((cfg_disp_i - 1'b1) >> cfg_seg_shift_i) + 1'b1;
  assign seg_len = SegBits'(1) << cfg_seg_shift_i;
  assign seg_rule = seg_len >= SegBits'(cfg_disp_i) ||
                    ((Lanes & (Lanes - 1)) == 0 && seg_len >= SegBits'(Lanes));
  `SM_ASSERT(cfg_compact_range, !idle_i |-> cfg_grid_shift_i >= 3'(MinGridShift) &&
             cfg_grid_shift_i <= 3'd6 && cfg_seg_shift_i <= 4'd8 && segs <= DBits'(MaxSegs),
             "cfg_grid_shift (MinGridShift..6) / cfg_seg_shift (0..8, MaxSegs) out of range")
  `SM_ASSERT(cfg_segment_rule, !idle_i |-> seg_rule,
             "compact segment rule: 2^t >= D, or Lanes a power of two <= 2^t")
  `SM_ASSERT(cfg_compact_static, !idle_i |-> $stable({cfg_grid_shift_i, cfg_seg_shift_i}),
             "cfg_grid_shift / cfg_seg_shift may change only while the unit is idle")
endmodule
