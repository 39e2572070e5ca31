// SPDX-License-Identifier: MIT
// LoG convolver: r(x, y) = sum_{kx, ky} coef[ky Size + kx] g(clamp(x + kx - R), clamp(y + ky - R))
// with R = Size / 2 and coordinates clamped into the image (border rule REPLICATE), the exact
// integer sum of golden sm::log_convolve (docs/pipeline.md "LoG convolver"). The sum is formed
// modulo 2^20: it equals the exact sum whenever that fits signed 20 bits, which every kernel that
// passes the golden check 255 * (positive sum) < 2^19 guarantees; otherwise resp is its low 20 bits.
//
// Structure (c0 .. c5 are pipeline stages, one cycle each):
//   input sm_stream_reg -> c0 vertical control, Size-1 row memories (ring, one slot per row)
//   -> c1 column vector (Size pixels of one column, rows clamped) into a shift register of Size
//   column vectors -> c2 horizontal window (columns clamped) -> c3 Size x Size products, one sum
//   per kernel column -> c4 total -> c5 output sm_stream_fifo (OutDepth beats; credits keep it
//   from overflowing, so nothing after c0 ever stalls).
// Every pixel is read once per output row that needs it and no border costs a cycle: the last
// min(R, H) output rows of a frame, which need no input beyond row H - 1, are read from the row
// memories while the next frame's first rows are written (or, after the last frame, with no input
// at all), and the last min(R + 1, W) outputs of a line are finished while the next line's first
// columns arrive. The border rule is a clamp of the row (c0) and column (c2) indices.
//
// Latency (no stalls): output (x, y) leaves 7 cycles after input (min(x + R, W-1), min(y + R, H-1))
// arrives (input register 1, c0 .. c4 5, output FIFO 1), i.e. the first output of a frame
// 7 + min(R, W-1) + W min(R, H-1) cycles after its first input beat.
// Throughput: 1 beat/cycle in and out, for every W and H, also across back-to-back frames.
// Cycles per frame: with the input always valid and the output always ready, N back-to-back W x H
// frames take, counted from the cycle of the first input transfer to the cycle of the last
// output transfer (both inclusive),   N W H + W min(R, H-1) + min(R, W-1) + 7   cycles.
// Paths: valid_o, data_o and ready_o come from registers only (input sm_stream_reg, output
// sm_stream_fifo): the valid, ready and data paths are all cut.
// Limits: cfg_width_i 1..MaxWidth and cfg_height_i 1..MaxHeight (1-pixel lines and columns work),
// quasi-static (asserted); MaxWidth 2..2048 words per row memory, MaxHeight 1..2048; Size odd
// 3..15. Memory: Size-1 rows of MaxWidth x 8 bits. In reset ready_o is low.
`include "sm_assert.svh"

module sm_log_conv #(
  /// Kernel side, px, odd, 3..15.
  parameter int unsigned Size = 11,
  /// Longest line the row memories hold, px, 2..2048.
  parameter int unsigned MaxWidth = 2048,
  /// Largest frame height, lines, 1..2048.
  parameter int unsigned MaxHeight = 2048,
  localparam int unsigned CoefBits = sm_limits_pkg::LogCoefBits,
  localparam int unsigned NumCoef = Size * Size,
  localparam int unsigned XBits = $clog2(MaxWidth + 1),
  localparam int unsigned YBits = $clog2(MaxHeight + 1)
) (
  input  logic                        clk_i,
  input  logic                        rst_ni,
  /// Frame width, px, 1..MaxWidth; change only while the unit is idle.
  input  logic [XBits-1:0]            cfg_width_i,
  /// Frame height, lines, 1..MaxHeight; change only while the unit is idle.
  input  logic [YBits-1:0]            cfg_height_i,
  /// Kernel, NumCoef signed 12-bit coefficients, coefficient ky Size + kx at bits
  /// [12 (ky Size + kx) +: 12] (the layout of a packed [NumCoef-1:0][11:0] array).
  input  logic [NumCoef*CoefBits-1:0] cfg_coef_i,
  /// Grey pixels in raster order with in-band sof/eol.
  input  logic                        valid_i,
  output logic                        ready_o,
  input  sm_pkg::grey_beat_t          data_i,
  /// Responses, same order and markers.
  output logic                        valid_o,
  input  logic                        ready_i,
  output sm_pkg::resp_beat_t          data_o
);
  localparam int unsigned R = (Size - 1) / 2;
  localparam int unsigned NumSlots = Size - 1;           // row memories
  localparam int unsigned SlotBits = $clog2(NumSlots);
  localparam int unsigned IdxBits = $clog2(Size);          // tap / window index, 0 .. 2R
  localparam int unsigned TapBits = IdxBits + 2;           // slot sums up to 4R - 1
  localparam int unsigned AddrBits = $clog2(MaxWidth);
  localparam int unsigned GreyBits = sm_limits_pkg::GreyBits;
  localparam int unsigned RespBits = sm_limits_pkg::LogRespBits;
  localparam int unsigned PosBits = XBits + 3;             // signed window index arithmetic
  localparam int unsigned RowBits = (YBits + 1 > TapBits + 1) ? YBits + 1 : TapBits + 1;
  localparam int unsigned ColBits = Size * GreyBits;       // column vector, tap ky at 8 ky
  // Output FIFO depth. At full rate R + 5 outputs are between the c0 decision and the FIFO (the
  // horizontal stage lags R + 1 columns, c1 .. c5 hold 4) and one is in the FIFO: by this count
  // R + 7 sustains 1 beat/cycle with the registered FIFO level; R + 8 keeps one beat of margin.
  localparam int unsigned OutDepth = R + sm_pkg::LogFifoSlack;
  localparam int unsigned LvlBits = $clog2(OutDepth + 1);

  `SM_ASSERT_INIT(size_odd, Size % 2 == 1, "Size must be odd")
  `SM_ASSERT_INIT(size_range, Size >= 3 && Size <= 15, "Size must be 3..15")
  `SM_ASSERT_INIT(max_width_range, MaxWidth >= 2 && MaxWidth <= 2048, "MaxWidth must be 2..2048")
  `SM_ASSERT_INIT(max_height_range, MaxHeight >= 1 && MaxHeight <= 2048,
                  "MaxHeight must be 1..2048")

  // ---------------------------------------------------------------- input register
  logic in_valid, accept;
  sm_pkg::grey_beat_t in_beat;

  sm_stream_reg #(
    .Width($bits(in_beat))
  ) u_in_reg (
    .clk_i,
    .rst_ni,
    .valid_i,
    .ready_o,
    .data_i,
    .valid_o(in_valid),
    .ready_i(accept),
    .data_o (in_beat)
  );

  logic [XBits-1:0] w_last;
  logic [YBits-1:0] h_last;
  assign w_last = cfg_width_i - 1'b1;
  assign h_last = cfg_height_i - 1'b1;

  // ---------------------------------------------------------------- c0: vertical control
  // Input side: position (xi, ji) of the next input pixel, slot of its row, and whether the input
  // is already one frame ahead of the output side.
  logic [XBits-1:0] xi_d, xi_q;
  logic [YBits-1:0] ji_d, ji_q;
  logic [SlotBits-1:0] s_in_d, s_in_q;
  logic in_ahead_d, in_ahead_q;
  // Output side: column vector (xo, yo) to emit next, slot of row max(yo - R, 0).
  logic [XBits-1:0] xo_d, xo_q;
  logic [YBits-1:0] yo_d, yo_q;
  logic [SlotBits-1:0] slot_a_d, slot_a_q;
  // Outputs between the c0 decision and the FIFO input (credits).
  logic [LvlBits-1:0] inflight_d, inflight_q;
  logic [LvlBits-1:0] fifo_level;

  logic [YBits:0] yo_plus_r, row_a, row_b, tgt_row;
  logic [RowBits-1:0] row_span;
  logic unused_span_hi;
  logic [TapBits-1:0] t0, span;
  logic in_gt_req, in_eq_req, out_gt_tgt, out_eq_tgt;
  logic emit_free, emit_byp_ok, credit, emit, emit_byp, last_in, last_out, in_done, out_done;
  logic v5_q;  // c5 valid: an output enters the FIFO
  logic [TapBits-1:0] off [Size];
  logic [TapBits-1:0] sel_sum [Size];
  logic [SlotBits-1:0] sel_d [Size];
  logic [Size-1:0] byp_d;
  logic [TapBits-1:0] slot_next;

  always_comb begin
    // Rows a..b feed output row yo: a = max(yo - R, 0), b = min(yo + R, H - 1); tap ky reads row
    // a + clamp(ky - t0, 0, span) with t0 = max(R - yo, 0) taps clamped to row 0.
    yo_plus_r = {1'b0, yo_q} + (YBits + 1)'(R);
    row_a = (yo_q >= YBits'(R)) ? {1'b0, yo_q} - (YBits + 1)'(R) : '0;
    row_b = (yo_plus_r > {1'b0, h_last}) ? {1'b0, h_last} : yo_plus_r;
    t0 = (yo_q >= YBits'(R)) ? '0 : TapBits'(R) - TapBits'(yo_q);
    row_span = RowBits'(row_b) - RowBits'(row_a);
    span = row_span[TapBits-1:0];  // <= 2R
    unused_span_hi = ^row_span[RowBits-1:TapBits];

    // Emitting (xo, yo) needs input pixel (xo, b): already stored (input past it, or a frame
    // ahead), or arriving now (bypass).
    in_gt_req = ({1'b0, ji_q} > row_b) || ({1'b0, ji_q} == row_b && xi_q > xo_q);
    in_eq_req = ({1'b0, ji_q} == row_b) && (xi_q == xo_q);
    emit_free = in_ahead_q || in_gt_req;
    emit_byp_ok = !in_ahead_q && in_eq_req;
    credit = ({1'b0, inflight_q} + {1'b0, fifo_level}) < (LvlBits + 1)'(OutDepth);
    emit = credit && (emit_free || (emit_byp_ok && in_valid));
    emit_byp = emit && !emit_free;

    // Storing input (xi, ji) overwrites row ji - 2R of its slot, which output rows up to ji - R
    // read: the output must be past (xi, ji - R), or emitting it now (the memory reads before it
    // writes). An input one frame ahead is at row H + ji of the output's frame.
    tgt_row = {1'b0, ji_q} + (in_ahead_q ? {1'b0, cfg_height_i} : '0);
    out_gt_tgt = (yo_plus_r > tgt_row) || (yo_plus_r == tgt_row && xo_q > xi_q);
    out_eq_tgt = (yo_plus_r == tgt_row) && (xo_q == xi_q);
    last_in = (xi_q == w_last) && (ji_q == h_last);
    last_out = (xo_q == w_last) && (yo_q == h_last);
    // The input runs at most one frame ahead (only frames with H <= R can get that far).
    accept = in_valid && (out_gt_tgt || (out_eq_tgt && emit)) &&
             !(in_ahead_q && last_in && !(emit && last_out));

    xi_d = xi_q;
    ji_d = ji_q;
    s_in_d = s_in_q;
    in_done = 1'b0;
    if (accept) begin
      if (xi_q == w_last) begin
        xi_d = '0;
        s_in_d = (s_in_q == SlotBits'(NumSlots - 1)) ? '0 : s_in_q + 1'b1;
        if (ji_q == h_last) begin
          ji_d = '0;
          in_done = 1'b1;
        end else begin
          ji_d = ji_q + 1'b1;
        end
      end else begin
        xi_d = xi_q + 1'b1;
      end
    end

    xo_d = xo_q;
    yo_d = yo_q;
    slot_a_d = slot_a_q;
    out_done = 1'b0;
    // Next frame's row 0 follows row H - 1 = a + span; a row step moves a when yo >= R.
    slot_next = TapBits'(slot_a_q) + span + 1'b1;
    if (emit) begin
      if (xo_q == w_last) begin
        xo_d = '0;
        if (yo_q == h_last) begin
          yo_d = '0;
          out_done = 1'b1;
          slot_a_d = SlotBits'((slot_next >= TapBits'(NumSlots)) ?
                               slot_next - TapBits'(NumSlots) : slot_next);
        end else begin
          yo_d = yo_q + 1'b1;
          if (yo_q >= YBits'(R)) begin
            slot_a_d = (slot_a_q == SlotBits'(NumSlots - 1)) ? '0 : slot_a_q + 1'b1;
          end
        end
      end else begin
        xo_d = xo_q + 1'b1;
      end
    end
    in_ahead_d = in_ahead_q ^ in_done ^ out_done;

    for (int ky = 0; ky < Size; ky++) begin
      if (TapBits'(ky) < t0) begin
        off[ky] = '0;
      end else if (TapBits'(ky) - t0 > span) begin
        off[ky] = span;
      end else begin
        off[ky] = TapBits'(ky) - t0;
      end
      sel_sum[ky] = TapBits'(slot_a_q) + off[ky];
      sel_d[ky] = SlotBits'((sel_sum[ky] >= TapBits'(NumSlots)) ?
                            sel_sum[ky] - TapBits'(NumSlots) : sel_sum[ky]);
      byp_d[ky] = emit_byp && (off[ky] == span);
    end

    inflight_d = inflight_q + LvlBits'(emit) - LvlBits'(v5_q);
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      xi_q <= '0;
      ji_q <= '0;
      s_in_q <= '0;
      in_ahead_q <= 1'b0;
      xo_q <= '0;
      yo_q <= '0;
      slot_a_q <= '0;
    end else begin
      xi_q <= xi_d;
      ji_q <= ji_d;
      s_in_q <= s_in_d;
      in_ahead_q <= in_ahead_d;
      xo_q <= xo_d;
      yo_q <= yo_d;
      slot_a_q <= slot_a_d;
    end
  end

  // ---------------------------------------------------------------- row memories (c0 -> c1)
  // One slot per row, ring order; read before write when both hit one address in a cycle.
  logic [GreyBits-1:0] rd_q [NumSlots];
  for (genvar s = 0; s < NumSlots; s++) begin : gen_slot
    logic [GreyBits-1:0] mem_q [MaxWidth];
    logic [GreyBits-1:0] rd_slot_q;
    logic we;
    assign we = accept && (s_in_q == SlotBits'(s));
    always_ff @(posedge clk_i) begin
      if (we) mem_q[xi_q[AddrBits-1:0]] <= in_beat.grey;
    end
    always_ff @(posedge clk_i) begin
      if (emit) rd_slot_q <= mem_q[xo_q[AddrBits-1:0]];
    end
    assign rd_q[s] = rd_slot_q;
  end

  // ---------------------------------------------------------------- c1: column vector
  logic v1_q;
  logic [SlotBits-1:0] sel1_q [Size];
  logic [Size-1:0] byp1_q;
  logic [GreyBits-1:0] pix1_q;
  logic [ColBits-1:0] col;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      v1_q <= 1'b0;
    end else begin
      v1_q <= emit;
    end
  end

  always_ff @(posedge clk_i) begin
    if (emit) begin
      for (int ky = 0; ky < Size; ky++) sel1_q[ky] <= sel_d[ky];
      byp1_q <= byp_d;
      pix1_q <= in_beat.grey;
    end
  end

  always_comb begin
    for (int ky = 0; ky < Size; ky++) begin
      col[GreyBits*ky +: GreyBits] = byp1_q[ky] ? pix1_q : rd_q[sel1_q[ky]];
    end
  end

  // ---------------------------------------------------------------- c2: horizontal window
  // sh_q[i] is the column vector that arrived i arrivals ago. The output line (ho_x, ho_y) reads
  // column c of its line at index idx(c): while the line is still arriving idx(c) = na - 1 - c,
  // once it is complete (h_ahead, the next line has na columns in) idx(c) = na + W - 1 - c.
  logic [ColBits-1:0] sh_d [Size];
  logic [ColBits-1:0] sh_q [Size];
  logic [XBits-1:0] na_d, na_q, ho_x_d, ho_x_q;
  logic [YBits-1:0] ho_y_d, ho_y_q;
  logic h_ahead_d, h_ahead_q, h_emit, line_in_done, line_out_done, sof_d, eol_d;
  logic signed [PosBits-1:0] q_pos, lo_pos, hi_pos;
  logic signed [PosBits-1:0] t_pos [Size];
  logic signed [PosBits-1:0] idx_pos [Size];
  logic [IdxBits-1:0] idx [Size];
  logic [Size-1:0] idx_ok;
  logic [ColBits-1:0] win_d [Size];

  always_comb begin
    for (int i = 0; i < Size; i++) sh_d[i] = sh_q[i];
    if (v1_q) begin
      sh_d[0] = col;
      for (int i = 1; i < Size; i++) sh_d[i] = sh_q[i-1];
    end

    // Output (ho_x) is known once column min(ho_x + R, W - 1) of its line has arrived.
    h_emit = h_ahead_q || ({1'b0, na_q} > {1'b0, ho_x_q} + (XBits + 1)'(R));

    na_d = na_q;
    line_in_done = 1'b0;
    if (v1_q) begin
      if (na_q == w_last) begin
        na_d = '0;
        line_in_done = 1'b1;
      end else begin
        na_d = na_q + 1'b1;
      end
    end
    ho_x_d = ho_x_q;
    ho_y_d = ho_y_q;
    line_out_done = 1'b0;
    if (h_emit) begin
      if (ho_x_q == w_last) begin
        ho_x_d = '0;
        line_out_done = 1'b1;
        ho_y_d = (ho_y_q == h_last) ? '0 : ho_y_q + 1'b1;
      end else begin
        ho_x_d = ho_x_q + 1'b1;
      end
    end
    h_ahead_d = h_ahead_q ^ line_in_done ^ line_out_done;
    sof_d = (ho_x_q == '0) && (ho_y_q == '0);
    eol_d = ho_x_q == w_last;

    // Window column kx reads column clamp(ho_x - R + kx, 0, W - 1): index q_pos - kx clamped to
    // [lo_pos, hi_pos] = [index of column W - 1, index of column 0].
    if (h_ahead_q) begin
      hi_pos = PosBits'(na_q) + PosBits'(w_last);
      lo_pos = PosBits'(na_q);
    end else begin
      hi_pos = PosBits'(na_q) - PosBits'(1);
      lo_pos = '0;
    end
    q_pos = hi_pos - PosBits'(ho_x_q) + PosBits'(R);
    for (int kx = 0; kx < Size; kx++) begin
      t_pos[kx] = q_pos - PosBits'(kx);
      if (t_pos[kx] > hi_pos) begin
        idx_pos[kx] = hi_pos;
      end else if (t_pos[kx] < lo_pos) begin
        idx_pos[kx] = lo_pos;
      end else begin
        idx_pos[kx] = t_pos[kx];
      end
      idx_ok[kx] = !idx_pos[kx][PosBits-1] && idx_pos[kx] <= PosBits'(Size - 1);
      idx[kx] = IdxBits'(idx_pos[kx]);
      win_d[kx] = sh_q[idx[kx]];
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      na_q <= '0;
      ho_x_q <= '0;
      ho_y_q <= '0;
      h_ahead_q <= 1'b0;
    end else begin
      na_q <= na_d;
      ho_x_q <= ho_x_d;
      ho_y_q <= ho_y_d;
      h_ahead_q <= h_ahead_d;
    end
  end

  always_ff @(posedge clk_i) begin
    for (int i = 0; i < Size; i++) begin
      sh_q[i] <= sh_d[i];
    end
  end

  // ---------------------------------------------------------------- c3: products, column sums
  logic v3_q, sof3_q, eol3_q;
  logic [ColBits-1:0] win_q [Size];
  logic signed [RespBits-1:0] col_sum [Size];

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      v3_q <= 1'b0;
    end else begin
      v3_q <= h_emit;
    end
  end

  always_ff @(posedge clk_i) begin
    if (h_emit) begin
      for (int kx = 0; kx < Size; kx++) begin
        win_q[kx] <= win_d[kx];
      end
      sof3_q <= sof_d;
      eol3_q <= eol_d;
    end
  end

  // 12 x 8 bit products fit 20 bits exactly; the sums wrap modulo 2^20 (see the header).
  always_comb begin
    for (int kx = 0; kx < Size; kx++) begin
      col_sum[kx] = '0;
      for (int ky = 0; ky < Size; ky++) begin
        col_sum[kx] = col_sum[kx] +
                      RespBits'(signed'(cfg_coef_i[CoefBits*(ky*Size + kx) +: CoefBits])) *
                      RespBits'(win_q[kx][GreyBits*ky +: GreyBits]);
      end
    end
  end

  // ---------------------------------------------------------------- c4: total
  logic v4_q, sof4_q, eol4_q;
  logic signed [RespBits-1:0] col_sum_q [Size];
  logic signed [RespBits-1:0] total;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      v4_q <= 1'b0;
    end else begin
      v4_q <= v3_q;
    end
  end

  always_ff @(posedge clk_i) begin
    if (v3_q) begin
      for (int kx = 0; kx < Size; kx++) col_sum_q[kx] <= col_sum[kx];
      sof4_q <= sof3_q;
      eol4_q <= eol3_q;
    end
  end

  always_comb begin
    total = '0;
    for (int kx = 0; kx < Size; kx++) total = total + col_sum_q[kx];
  end

  // ---------------------------------------------------------------- c5: output FIFO
  sm_pkg::resp_beat_t res_q;
  logic fifo_ready;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      v5_q <= 1'b0;
      inflight_q <= '0;
    end else begin
      v5_q <= v4_q;
      inflight_q <= inflight_d;
    end
  end

  always_ff @(posedge clk_i) begin
    if (v4_q) begin
      res_q.m.sof <= sof4_q;
      res_q.m.eol <= eol4_q;
      res_q.resp <= total;
    end
  end

  sm_stream_fifo #(
    .Width($bits(res_q)),
    .Depth(OutDepth)
  ) u_out_fifo (
    .clk_i,
    .rst_ni,
    .clr_i  (1'b0),
    .valid_i(v5_q),
    .ready_o(fifo_ready),
    .data_i (res_q),
    .valid_o,
    .ready_i,
    .data_o,
    .level_o(fifo_level)
  );

  // ---------------------------------------------------------------- checks
  logic busy;
  logic [CoefBits-1:0] coef_fold;  // XOR of the coefficients, each rotated by its index
  assign busy = in_ahead_q || xi_q != '0 || ji_q != '0 || xo_q != '0 || yo_q != '0 ||
                inflight_q != '0;
  always_comb begin
    coef_fold = '0;
    for (int i = 0; i < NumCoef; i++) begin
      coef_fold = coef_fold ^ ((cfg_coef_i[CoefBits*i +: CoefBits] << (i % CoefBits)) |
                               (cfg_coef_i[CoefBits*i +: CoefBits] >> (CoefBits - i % CoefBits)));
    end
  end

  `SM_ASSERT_STABLE(in_stable, valid_i, ready_o, data_i)
  `SM_ASSERT(cfg_width_range, valid_i |-> cfg_width_i >= 1 && cfg_width_i <= XBits'(MaxWidth),
             "cfg_width_i must be 1..MaxWidth")
  `SM_ASSERT(cfg_height_range,
             valid_i |-> cfg_height_i >= 1 && cfg_height_i <= YBits'(MaxHeight),
             "cfg_height_i must be 1..MaxHeight")
  // (Verilator 5.006 miscompiles $stable of a signal wider than 64 bits: the fold stands in.)
  `SM_ASSERT(cfg_static, busy |-> $stable(cfg_width_i) && $stable(cfg_height_i) &&
             $stable(coef_fold), "cfg_* changed while a frame is in the unit")
  `SM_ASSERT(sof_marker, accept |-> in_beat.m.sof == (xi_q == '0 && ji_q == '0),
             "sof must mark exactly the first pixel of a frame")
  `SM_ASSERT(eol_marker, accept |-> in_beat.m.eol == (xi_q == w_last),
             "eol must mark exactly the last pixel of each line (cfg_width_i)")
  `SM_ASSERT(bypass_taken, emit_byp |-> accept, "a bypassed pixel must be taken")
  `SM_ASSERT(frames_ahead, !(in_done && !out_done && in_ahead_q),
             "input more than one frame ahead")
  `SM_ASSERT(frames_behind, !(out_done && !in_done && !in_ahead_q), "output ahead of input")
  `SM_ASSERT(lines_ahead, !(line_in_done && !line_out_done && h_ahead_q),
             "horizontal stage more than one line behind")
  `SM_ASSERT(window_in_range, h_emit |-> &idx_ok, "window column no longer held")
  `SM_ASSERT(no_overflow, v5_q |-> fifo_ready, "output FIFO overflow (credit error)")
endmodule
