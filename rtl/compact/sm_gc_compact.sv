// SPDX-License-Identifier: MIT
// Compact geometry compensation, coordinate generator of one camera (docs/lut.md "Compact form",
// golden sm::compact::entry / expand): the node memory of the camera and a free-running pipeline
// that turns one cell address per cycle into the full-table entries {y16, x16} of Lanes
// consecutive planes jk_i .. jk_i + Lanes - 1 of one segment, bit for bit as the golden model.
// sm_gc instantiates one per camera in its compact mode (Compact = 1); its issue stage computes
// the cell inputs (docs/rtl.md "sm_gc compact mode").
//
// Stages (no valid, no reset; the owner qualifies the slots), inputs presented in cycle n:
//   K1 (edge n + 1)  node memory read: the 4 nodes A = node_i, B = A + 1, C = A + Gw, D = C + 1
//   K2..K4           sm_gc_bilerp per node word: position P (x, y) and step S (sx, sy) of the
//                    pixel, round half up at 2^-2g
//   K5               per lane l: p = P + (jk_i + l) S  (exact, 34 bits; p = P for the base)
//   K6 (edge n + 6)  E = (p + 2^11) >>> 12, clamped into [-4096, hi] per axis (hi = xhi_i / yhi_i)
// Latency 6 cycles, throughput 1 cell per cycle. ent_o comes from registers.
// Camera 0 (base) has 2-word nodes (x, y) and one lane; cameras >= 1 have 4-word nodes
// (x, y, sx, sy). Only the low 29 bits of a position word and the low 25 bits of a step word are
// used (the documented node ranges |x|, |y| <= 2^28 - 1, |sx|, |sy| <= 2^24 - 1; other values
// give other results than the golden model, which rejects them). jk_i + l must stay <= 255 for
// the lanes whose entries are used (true for every plane of a segment).
// Node memory: sm_gc_table_mem with Compact = 1 (+gc_compact_cam<Cam> or the write port, word
// address n WordsPerNode + word), 4 read ports of one node each; its header says how a real
// implementation banks it.
`include "sm_assert.svh"

module sm_gc_compact #(
  /// Camera 0..5; 0 is the base camera (2-word nodes, Lanes must be 1).
  parameter int unsigned Cam = 1,
  /// Planes per cell, 1..16 (the GC's lanes); 1 for camera 0.
  parameter int unsigned Lanes = 4,
  /// Node capacity of the memory, >= 4 (segments x Gw x Gh of the largest configuration).
  parameter int unsigned Nodes = 1024,
  localparam int unsigned WordsPerNode = Cam == 0 ? 2 : 4,
  localparam int unsigned NodeBits = $clog2(Nodes),
  localparam int unsigned WordAddrBits = $clog2(Nodes * WordsPerNode),
  localparam int unsigned CoordBits = sm_limits_pkg::GcCoordBits,
  localparam int unsigned WordBits = 2 * CoordBits
) (
  input  logic                      clk_i,
  input  logic [2:0]                cfg_grid_shift_i,  ///< g, 2..6 (quasi-static)
  input  logic [NodeBits-1:0]       gw_i,              ///< Gw = ((W - 1) >> g) + 2
  input  logic [CoordBits-1:0]      xhi_i,             ///< min(32767, 16 (W - 1) + 4096)
  input  logic [CoordBits-1:0]      yhi_i,             ///< min(32767, 16 (H - 1) + 4096)
  // node memory write port: word wr_data_i at word address wr_addr_i
  input  logic                      wr_en_i,
  input  logic [WordAddrBits-1:0]   wr_addr_i,
  input  logic [WordBits-1:0]       wr_data_i,
  // cell, cycle n
  input  logic [NodeBits-1:0]       node_i,  ///< (s Gh + j) Gw + i: node (i, j) of segment s
  input  logic [5:0]                u_i,     ///< x & (G - 1)
  input  logic [5:0]                v_i,     ///< y & (G - 1)
  input  logic [7:0]                jk_i,    ///< plane of lane 0 within the segment
  // entries, cycle n + 6: lane l {y16, x16} at [l 32 +: 32]
  output logic [Lanes*WordBits-1:0] ent_o
);
  `SM_ASSERT_INIT(cam_range, Cam < sm_limits_pkg::MaxCameras, "Cam must be 0..5")
  `SM_ASSERT_INIT(lanes_range, Lanes >= 1 && Lanes <= 16 && (Cam != 0 || Lanes == 1),
                  "Lanes must be 1..16, and 1 for camera 0")
  `SM_ASSERT_INIT(nodes_range, Nodes >= 4, "Nodes must be >= 4")

  localparam int unsigned PosBits = 29;   // |x|, |y| <= 2^28 - 1
  localparam int unsigned StepBits = 25;  // |sx|, |sy| <= 2^24 - 1
  localparam int unsigned JkBits = 8;
  localparam int unsigned PBits = 34;     // |P + jk S| < 2^28 + 255 2^24
  localparam int unsigned FracShift = 12; // 1/2^16 px -> 1/16 px
  localparam int unsigned EBits = PBits - FracShift;
  localparam int unsigned Margin16 = sm_limits_pkg::GcMargin << sm_limits_pkg::SubpixBits;
  localparam logic signed [EBits-1:0] ELo = -EBits'(Margin16);
  localparam logic signed [PBits-1:0] PHalf = PBits'(1) << (FracShift - 1);

  // ------------------------------------------------------------ K1: node memory
  logic [4*NodeBits-1:0] rd_addr;
  logic [4*WordsPerNode*WordBits-1:0] nodes1;  // node q word w at (q WordsPerNode + w) 32

  assign rd_addr = {node_i + gw_i + NodeBits'(1), node_i + gw_i, node_i + NodeBits'(1), node_i};

  sm_gc_table_mem #(
    .Cam(Cam),
    .Compact(1),
    .Depth(Nodes * WordsPerNode),
    .NumRd(4),
    .ReadWords(WordsPerNode)
  ) u_mem (
    .clk_i,
    .wr_en_i,
    .wr_addr_i,
    .wr_data_i,
    .rd_addr_i(rd_addr),
    .rd_data_o(nodes1)
  );

  logic [5:0] u1_q, v1_q, v2_q;
  logic [JkBits-1:0] jk1_q, jk2_q, jk3_q, jk4_q;

  always_ff @(posedge clk_i) begin
    u1_q <= u_i;
    v1_q <= v_i;
    v2_q <= v1_q;
    jk1_q <= jk_i;
    jk2_q <= jk1_q;
    jk3_q <= jk2_q;
    jk4_q <= jk3_q;
  end

  // ------------------------------------------------------------ K2..K4: bilinear per word
  logic signed [PosBits-1:0] pos4 [2];    // P of x, y
  logic signed [StepBits-1:0] step4 [2];  // S of x, y (cameras >= 1)

  for (genvar w = 0; w < WordsPerNode; w = w + 1) begin : gen_word
    localparam int unsigned Bits = w < 2 ? PosBits : StepBits;
    logic signed [Bits-1:0] res;
    logic [4*(WordBits-Bits)-1:0] unused_hi;

    assign unused_hi = {nodes1[(3*WordsPerNode + w)*WordBits + Bits +: WordBits - Bits],
                        nodes1[(2*WordsPerNode + w)*WordBits + Bits +: WordBits - Bits],
                        nodes1[(1*WordsPerNode + w)*WordBits + Bits +: WordBits - Bits],
                        nodes1[(0*WordsPerNode + w)*WordBits + Bits +: WordBits - Bits]};

    sm_gc_bilerp #(
      .Bits(Bits)
    ) u_bilerp (
      .clk_i,
      .grid_shift_i(cfg_grid_shift_i),
      .a_i($signed(nodes1[(0*WordsPerNode + w)*WordBits +: Bits])),
      .b_i($signed(nodes1[(1*WordsPerNode + w)*WordBits +: Bits])),
      .c_i($signed(nodes1[(2*WordsPerNode + w)*WordBits +: Bits])),
      .d_i($signed(nodes1[(3*WordsPerNode + w)*WordBits +: Bits])),
      .u_i(u1_q),
      .v_i(v2_q),
      .res_o(res)
    );

    if (w < 2) begin : gen_pos
      assign pos4[w] = res;
    end else begin : gen_step
      assign step4[w-2] = res;
    end
  end

  // ------------------------------------------------------------ K5: p = P + jk S per lane
  logic [Lanes*2*PBits-1:0] p5_d, p5_q;  // lane l axis a at (2 l + a) PBits

  if (Cam == 0) begin : gen_base
    logic unused_steps;
    assign step4[0] = '0;
    assign step4[1] = '0;
    assign unused_steps = ^{jk4_q, step4[0], step4[1]};
    always_comb begin
      p5_d = '0;
      for (int a = 0; a < 2; a++) p5_d[a*PBits +: PBits] = PBits'(pos4[a]);
    end
  end else begin : gen_steps
    always_comb begin
      p5_d = '0;
      for (int l = 0; l < Lanes; l++) begin
        for (int a = 0; a < 2; a++) begin
          p5_d[(2*l + a)*PBits +: PBits] =
              PBits'(pos4[a]) + $signed(PBits'(JkBits'(jk4_q + JkBits'(l)))) * PBits'(step4[a]);
        end
      end
    end
  end

  // ------------------------------------------------------------ K6: round to 1/16 px and clamp
  logic [Lanes*WordBits-1:0] ent_d, ent_q;  // lane l axis a at (2 l + a) 16

  for (genvar l = 0; l < Lanes; l = l + 1) begin : gen_lane
    for (genvar a = 0; a < 2; a = a + 1) begin : gen_axis
      logic signed [PBits-1:0] p;
      logic signed [EBits-1:0] e, hi;
      assign p = $signed(p5_q[(2*l + a)*PBits +: PBits]);
      assign e = EBits'((p + PHalf) >>> FracShift);
      assign hi = $signed(a == 0 ? EBits'(xhi_i) : EBits'(yhi_i));
      assign ent_d[(2*l + a)*CoordBits +: CoordBits] =
          e < ELo ? CoordBits'(ELo) : e > hi ? CoordBits'(hi) : CoordBits'(e);
    end
  end

  always_ff @(posedge clk_i) begin
    p5_q <= p5_d;
    ent_q <= ent_d;
  end

  assign ent_o = ent_q;
endmodule
