// SPDX-License-Identifier: MIT
// sm_gc_compact: streaming expansion of ONE camera's compact geometry-compensation table
// (docs/lut.md "Compact form", golden sm::compact::expand) into full-table entries {y16, x16}.
// Cameras >= 1 only (4 node words x, y, sx, sy per node). The node memory (MaxNodes nodes,
// 4 x 32-bit words each, address ((s Gh + j) Gw + i) * 4 + word) is loaded by $readmemh from the
// plusarg +gc_compact_cam=<file> (simulation only) or written through load_we_i/load_addr_i/
// load_data_i (one word per cycle; do not write while busy_o).
//
// Operation: a start_i pulse while idle (busy_o low) samples cfg_* and emits, as a valid/ready
// stream, the entry of every base pixel in raster order and, per pixel, of every plane
// k = 0..D-1 in order; sof_o marks the first entry of the frame, eof_o the last.
// Datapath per (pixel, segment): 17 cycles reading the 16 node words (one word per cycle, 1-cycle
// registered memory read), 1 cycle of bilinear interpolation (registered P and S per axis), then
// one entry per cycle for the segment's planes, p += S once per plane, E = (p + 2^11) >>> 12
// clamped into the margin band.
// Throughput (honest): NOT 1 entry/cycle. Without output back-pressure a frame takes
//   cycles = W H sum_s (18 + n_s)   (n_s = planes of segment s; sum_s n_s = D)
//          = W H (18 S + D)  cycles from the start pulse to the last entry entering the output
// register (+1 cycle output latency); e.g. D = 64, one segment: 82 cycles per 64 entries.
// Latency: valid_o of the first entry rises 19 clock edges after the edge that samples start_i
// (17 load + 1 calc + 1 output register; derived from the FSM, not measured by the test).
// Paths cut: the output is registered by sm_stream_reg (valid, ready and data cut).
// Limits: W <= MaxWidth, H <= MaxHeight, 1 <= D <= MaxDisp, g 2..6, t 0..8, node memory of
// MaxNodes nodes (>= S Gw Gh); the node values must lie within the documented ranges.
`include "sm_assert.svh"

module sm_gc_compact #(
  parameter int unsigned MaxWidth  = 64,
  parameter int unsigned MaxHeight = 64,
  parameter int unsigned MaxDisp   = 64,
  parameter int unsigned MaxNodes  = 1024
) (
  input  logic        clk_i,
  input  logic        rst_ni,
  input  logic [15:0] cfg_width_i,
  input  logic [15:0] cfg_height_i,
  input  logic [8:0]  cfg_disp_i,
  input  logic [2:0]  cfg_grid_shift_i,
  input  logic [3:0]  cfg_seg_shift_i,
  // node memory write port (host load; the simulation also loads via $readmemh)
  input  logic                         load_we_i,
  input  logic [$clog2(MaxNodes*4)-1:0] load_addr_i,
  input  logic [31:0]                  load_data_i,
  input  logic        start_i,
  output logic        busy_o,
  output logic        valid_o,
  input  logic        ready_i,
  output logic [31:0] data_o,
  output logic        sof_o,
  output logic        eof_o
);
  `SM_ASSERT_INIT(max_width_range, MaxWidth >= 1 && MaxWidth <= 2048, "MaxWidth must be 1..2048")
  `SM_ASSERT_INIT(max_height_range, MaxHeight >= 1 && MaxHeight <= 2048,
                  "MaxHeight must be 1..2048")
  `SM_ASSERT_INIT(max_disp_range, MaxDisp >= 1 && MaxDisp <= 256, "MaxDisp must be 1..256")
  `SM_ASSERT_INIT(max_nodes_range, MaxNodes >= 4, "MaxNodes must be >= 4")

  localparam int unsigned Words = MaxNodes * 4;
  localparam int unsigned AW = $clog2(Words);
  localparam int VW = 48;  // bilinear value / position width (43 + sign needed at g = 6)

  // ---------------------------------------------------------------- node memory (ROM)
  logic [31:0] mem [Words];
  logic [AW-1:0] rd_addr;
  logic [31:0] rd_q;
`ifndef SYNTHESIS
  initial begin : load
    string f;
    if ($value$plusargs("gc_compact_cam=%s", f)) $readmemh(f, mem);
  end
`endif
  always_ff @(posedge clk_i) begin
    if (load_we_i) mem[load_addr_i] <= load_data_i;
    rd_q <= mem[rd_addr];
  end

  // ---------------------------------------------------------------- configuration
  logic [15:0] w_q, h_q;
  logic [8:0]  d_q;
  logic [2:0]  g_q;
  logic [3:0]  t_q;
  logic [15:0] gw_q, gh_q;
  logic [15:0] x_q, y_q;
  logic [8:0]  k_q;   // plane
  logic [8:0]  jk_q;  // plane within segment
  logic [8:0]  s_q;   // segment
  logic [4:0]  n_q;   // load counter 0..16
  logic        first_q;

  typedef enum logic [2:0] {Idle, Load, Calc, Emit} state_e;
  state_e state_q;

  // node words: nd[q*4 + w], q = A B C D, w = x y sx sy
  logic signed [31:0] nd [16];
  logic signed [VW-1:0] pos_q [2];
  logic signed [VW-1:0] stp_q [2];

  // address of load index n_q: node q = n>>2 (di = q&1, dj = q>>1), word n&3
  logic [15:0] gi, gj;
  logic [31:0] node_idx;
  assign gi = (x_q >> g_q) + {15'd0, n_q[2]};
  assign gj = (y_q >> g_q) + {15'd0, n_q[3]};
  assign node_idx = ({23'd0, s_q} * {16'd0, gh_q} + {16'd0, gj}) * {16'd0, gw_q} + {16'd0, gi};
  assign rd_addr = AW'({node_idx[29:0], n_q[1:0]});

  // ---------------------------------------------------------------- bilinear interpolation
  logic [6:0] gsz, u, v, gu, gv;
  assign gsz = 7'd1 << g_q;
  assign u = 7'(x_q) & (gsz - 7'd1);
  assign v = 7'(y_q) & (gsz - 7'd1);
  assign gu = gsz - u;
  assign gv = gsz - v;

  logic signed [VW-1:0] res [4];
  for (genvar w = 0; w < 4; w = w + 1) begin : g_bilerp
    logic signed [VW-1:0] a, b, c, d, top, bot, val, half;
    assign a = VW'(nd[0 + w]);
    assign b = VW'(nd[4 + w]);
    assign c = VW'(nd[8 + w]);
    assign d = VW'(nd[12 + w]);
    assign top = a * $signed({41'd0, gu}) + b * $signed({41'd0, u});
    assign bot = c * $signed({41'd0, gu}) + d * $signed({41'd0, u});
    assign val = top * $signed({41'd0, gv}) + bot * $signed({41'd0, v});
    assign half = $signed(VW'(1) << ({g_q, 1'b0} - 4'd1));
    assign res[w] = (val + half) >>> {g_q, 1'b0};
  end

  // ---------------------------------------------------------------- entry rounding and clamp
  logic signed [VW-1:0] rnd [2];
  logic signed [VW-1:0] hi [2];
  logic [15:0] ent [2];
  for (genvar a = 0; a < 2; a = a + 1) begin : g_entry
    logic signed [VW-1:0] lim;
    assign lim = $signed({32'd0, (a == 0 ? w_q : h_q)}) * 16 + 48'sd4080;  // 16 (size-1) + 4096
    assign hi[a] = lim > 48'sd32767 ? 48'sd32767 : lim;
    assign rnd[a] = (pos_q[a] + 48'sd2048) >>> 12;
    assign ent[a] = rnd[a] < -48'sd4096 ? 16'hF000 :
                    rnd[a] > hi[a] ? hi[a][15:0] : rnd[a][15:0];
  end

  // ---------------------------------------------------------------- control
  logic out_ready, emit;
  logic last_plane, last_in_seg, last_x, last_y;
  logic [8:0] seg_len;
  assign seg_len = 9'd1 << t_q;
  assign last_plane = (k_q + 9'd1 == d_q);
  assign last_in_seg = last_plane || (jk_q + 9'd1 == seg_len);
  assign last_x = (x_q + 16'd1 == w_q);
  assign last_y = (y_q + 16'd1 == h_q);
  assign emit = (state_q == Emit) && out_ready;
  assign busy_o = (state_q != Idle);

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q <= Idle;
      w_q <= '0; h_q <= '0; d_q <= '0; g_q <= 3'd2; t_q <= '0; gw_q <= '0; gh_q <= '0;
      x_q <= '0; y_q <= '0; k_q <= '0; jk_q <= '0; s_q <= '0; n_q <= '0; first_q <= 1'b0;
      for (int i = 0; i < 16; i = i + 1) nd[i] <= '0;
      for (int i = 0; i < 2; i = i + 1) begin
        pos_q[i] <= '0;
        stp_q[i] <= '0;
      end
    end else begin
      case (state_q)
        Idle: if (start_i) begin
          w_q <= cfg_width_i; h_q <= cfg_height_i; d_q <= cfg_disp_i;
          g_q <= cfg_grid_shift_i; t_q <= cfg_seg_shift_i;
          gw_q <= ((cfg_width_i - 16'd1) >> cfg_grid_shift_i) + 16'd2;
          gh_q <= ((cfg_height_i - 16'd1) >> cfg_grid_shift_i) + 16'd2;
          x_q <= '0; y_q <= '0; k_q <= '0; jk_q <= '0; s_q <= '0; n_q <= '0;
          first_q <= 1'b1;
          state_q <= Load;
        end
        Load: begin
          if (n_q != 5'd0) nd[n_q[3:0] - 4'd1] <= rd_q;
          if (n_q == 5'd16) begin
            nd[15] <= rd_q;
            n_q <= '0;
            state_q <= Calc;
          end else begin
            n_q <= n_q + 5'd1;
          end
        end
        Calc: begin
          pos_q[0] <= res[0];
          pos_q[1] <= res[1];
          stp_q[0] <= res[2];
          stp_q[1] <= res[3];
          state_q <= Emit;
        end
        Emit: if (out_ready) begin
          first_q <= 1'b0;
          pos_q[0] <= pos_q[0] + stp_q[0];
          pos_q[1] <= pos_q[1] + stp_q[1];
          k_q <= k_q + 9'd1;
          jk_q <= jk_q + 9'd1;
          if (last_in_seg) begin
            jk_q <= '0;
            s_q <= s_q + 9'd1;
            state_q <= Load;
            if (last_plane) begin
              k_q <= '0;
              s_q <= '0;
              x_q <= x_q + 16'd1;
              if (last_x) begin
                x_q <= '0;
                y_q <= y_q + 16'd1;
                if (last_y) state_q <= Idle;
              end
            end
          end
        end
        default: state_q <= Idle;
      endcase
    end
  end

  // ---------------------------------------------------------------- registered output
  logic [33:0] out_d;
  assign out_d = {last_plane && last_x && last_y, first_q, ent[1], ent[0]};
  sm_stream_reg #(
    .Width(34)
  ) u_out (
    .clk_i,
    .rst_ni,
    .valid_i(state_q == Emit),
    .ready_o(out_ready),
    .data_i (out_d),
    .valid_o,
    .ready_i,
    .data_o ({eof_o, sof_o, data_o})
  );
  logic unused;
  assign unused = ^{emit, node_idx[31:30], MaxWidth, MaxHeight, MaxDisp};
endmodule
