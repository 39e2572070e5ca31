// SPDX-License-Identifier: MIT
// Min-finder: per pixel, over the SSAD of d = 0..D-1, the best disparity (ties pick the smallest
// d), C1 = SSAD(disp), its neighbours left = SSAD(disp - 1) and right = SSAD(disp + 1) (SsadNone
// at the ends) and C2 = min SSAD(d) over |d - disp| >= 2 (SsadNone if there is none): exactly
// golden sm::min_find (docs/pipeline.md "Min-finder"). SSAD beat in (docs/rtl.md), one mf_beat_t
// out per pixel:
//   SSAD beat (MSB..LSB): sof, eol, eop, ssad[Lanes-1:0][17:0]   (lane l is d = g Lanes + l)
//   mf_beat_t (MSB..LSB): sof, eol, disp[7:0], best, left, right, second [17:0] each (82 bits,
//                         the layout of sm_pkg::mf_beat_t; a flat vector so that yosys 0.23,
//                         which cannot read sm_pkg, synthesizes the unit)
// Lanes with d >= cfg_disp_i (in the last group of a pixel) are ignored.
//
// It implements the streaming form MinFindStream with the Lanes values of a beat folded at once:
// the beat's own earliest minimum k (a tree of compare-selects, ties to the lower lane) is a new
// best iff it is the first group or strictly below the running C1, which is exactly where the
// one-value-at-a-time recursion would last take its "new best" branch. The quantities the
// recursion would hold after lane k (left = value at k - 1, before = min of 0 .. d-2, right = value
// at k + 1, after = min of k + 2 .. end of beat) are prefix/suffix minima of the beat and the
// running prev / pre2 of the previous beats; without a new best the beat only extends right
// (its lane 0 when the best was the previous beat's last lane) and after.
// Stage 0 (input side, data-only state prev / pre2 / group base) computes the beat summary into a
// register; stage 1 merges it with the running state (one 18-bit compare in the loop) and, on the
// last group (eop), pushes the pixel's result into the output register. The longest path is in
// stage 0 (argmin tree of depth log2 Lanes, prefix/suffix minima as Lanes-deep chains); it feeds
// no loop, so more register stages could be inserted there without changing the result.
//
// Latency: 2 cycles (the eop beat of a pixel taken at edge n: its result leaves at edge n + 2 at
// the earliest). Throughput: 1 input beat/cycle when not stalled, one output beat per G input
// beats (G = ceil(D / Lanes)). Cycles per frame: B = W H G input beats; without stalls the last
// output beat of a frame leaves B + 1 cycles after its first input beat was taken, and frames
// follow back to back (one every B cycles).
// Paths: valid, ready and data are cut: mf_* come from an sm_stream_reg; ssad_ready_o is a
// function of registers only.
// Configuration: cfg_disp_i is sampled with the first beat (sof) of every frame and held.
// Limits: cfg_disp_i 1..MaxDisp, MaxDisp 1..256, Lanes 1..16; SSAD values are any 18-bit numbers
// (SsadNone in the input behaves as the largest value, as in the golden model).
`include "sm_assert.svh"

module sm_min_find #(
  /// Disparities per beat (P), 1..16.
  parameter int unsigned Lanes = 1,
  /// Largest disparity count, 1..256.
  parameter int unsigned MaxDisp = 256,
  localparam int unsigned SsadW = sm_limits_pkg::SsadBits,
  localparam int unsigned DispW = sm_limits_pkg::DispBits,
  /// SSAD beat width: 3 markers, ssad per lane.
  localparam int unsigned InW = sm_pkg::MatchHdrBits + SsadW * Lanes,
  /// mf_beat_t width: 2 markers, disp, 4 SSAD values.
  localparam int unsigned OutW = $bits(sm_pkg::mf_beat_t),
  localparam int unsigned DBits = $clog2(MaxDisp + 1)
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  input  logic [DBits-1:0] cfg_disp_i,  ///< D, disparities, 1..MaxDisp
  input  logic             ssad_valid_i,
  output logic             ssad_ready_o,
  input  logic [InW-1:0]   ssad_data_i,
  output logic             mf_valid_o,
  input  logic             mf_ready_i,
  output logic [OutW-1:0]  mf_data_o
);
  localparam logic [SsadW-1:0] None = sm_limits_pkg::SsadNone;
  localparam int unsigned D0Bits = $clog2(MaxDisp + Lanes + 1);
  /// Lane index width (>= 1), key = {lane ignored, value}.
  localparam int unsigned LBits = Lanes > 1 ? $clog2(Lanes) : 1;
  localparam int unsigned KeyW = SsadW + 1;
  /// Leaves of the argmin tree: Lanes rounded up to a power of two.
  localparam int unsigned Leaves = 1 << $clog2(Lanes);
  localparam int unsigned Nodes = 2 * Leaves - 1;

  `SM_ASSERT_INIT(lanes_range, Lanes >= 1 && Lanes <= 16, "Lanes must be 1..16")
  `SM_ASSERT_INIT(disp_range, MaxDisp >= 1 && MaxDisp <= sm_limits_pkg::MaxDisparities,
                  "MaxDisp must be 1..256")

  function automatic logic [SsadW-1:0] min2(logic [SsadW-1:0] a, logic [SsadW-1:0] b);
    min2 = b < a ? b : a;
  endfunction

  // ---------------------------------------------------------------- stage 0: beat summary
  logic in_rst_q;
  logic in_fire, s1_take, ff_ready;
  logic [D0Bits-1:0] d0_d, d0_q;        // d of lane 0 of the expected beat
  logic [SsadW-1:0] prev_d, prev_q;     // SSAD(d0 - 1), None at d0 = 0
  logic [SsadW-1:0] pre2_d, pre2_q;     // min SSAD(0 .. d0 - 2), None if empty
  logic [DBits-1:0] cfgd_d, cfgd_q;
  logic [DBits-1:0] d_eff;
  logic [sm_pkg::MatchHdrBits-1:0] hdr;
  logic [Lanes-1:0] lane_ok;
  logic [SsadW*(Lanes+1)-1:0] vm;       // lane values, None where ignored and at [Lanes]
  logic [SsadW*(Lanes+1)-1:0] pre;      // pre[k] = min SSAD(0 .. d0 + k - 2)
  logic [SsadW*(Lanes+2)-1:0] suf;      // suf[k] = min vm[k .. Lanes-1], None for k >= Lanes
  logic [KeyW*Nodes-1:0] tk;            // argmin tree, heap order, leaves in lane order
  logic [LBits*Nodes-1:0] ti;
  logic [LBits-1:0] k;
  logic last_grp;

  // Summary register (stage 1 input).
  logic v1_d, v1_q;
  logic first1_d, first1_q, sof1_d, sof1_q, eol1_d, eol1_q, eop1_d, eop1_q;
  logic [D0Bits-1:0] d01_d, d01_q;
  logic [DispW-1:0] kd1_d, kd1_q;                       // d0 + k
  logic [SsadW-1:0] m1_d, m1_q, left1_d, left1_q, before1_d, before1_q;
  logic [SsadW-1:0] right1_d, right1_q, after1_d, after1_q, v01_d, v01_q, rest1_d, rest1_q;

  always_comb begin
    hdr = ssad_data_i[InW-1 -: sm_pkg::MatchHdrBits];
    d_eff = hdr[2] ? cfg_disp_i : cfgd_q;
    last_grp = d0_q + D0Bits'(Lanes) >= D0Bits'(d_eff);
    for (int unsigned l = 0; l < Lanes; l++) begin
      lane_ok[l] = d0_q + D0Bits'(l) < D0Bits'(d_eff);
      vm[l * SsadW +: SsadW] = lane_ok[l] ? ssad_data_i[l * SsadW +: SsadW] : None;
    end
    vm[Lanes * SsadW +: SsadW] = None;
    // Prefix minima: before lane k the recursion has seen d0 + k - 1 values; pre2 covers all but
    // the last of them.
    pre = '1;
    suf = '1;
    pre[0 +: SsadW] = pre2_q;
    pre[SsadW +: SsadW] = min2(pre2_q, prev_q);
    for (int unsigned l = 2; l <= Lanes; l++) begin
      pre[l * SsadW +: SsadW] = min2(pre[(l - 1) * SsadW +: SsadW],
                                     vm[(l - 2) * SsadW +: SsadW]);
    end
    suf[Lanes * SsadW +: SsadW] = None;
    suf[(Lanes + 1) * SsadW +: SsadW] = None;
    for (int unsigned i = 0; i < Lanes; i++) begin
      suf[(Lanes - 1 - i) * SsadW +: SsadW] = min2(suf[(Lanes - i) * SsadW +: SsadW],
                                                   vm[(Lanes - 1 - i) * SsadW +: SsadW]);
    end
    // Earliest minimum over the lanes not ignored (lane 0 never is: D >= 1).
    tk = '1;
    ti = '0;
    for (int unsigned l = 0; l < Lanes; l++) begin
      tk[(Leaves - 1 + l) * KeyW +: KeyW] = {!lane_ok[l], ssad_data_i[l * SsadW +: SsadW]};
      ti[(Leaves - 1 + l) * LBits +: LBits] = LBits'(l);
    end
    for (int unsigned i = 0; i + 1 < Leaves; i++) begin
      // node n = Leaves - 2 - i, children 2 n + 1 (lower lanes, wins ties) and 2 n + 2
      if (tk[(2 * (Leaves - 2 - i) + 2) * KeyW +: KeyW] <
          tk[(2 * (Leaves - 2 - i) + 1) * KeyW +: KeyW]) begin
        tk[(Leaves - 2 - i) * KeyW +: KeyW] = tk[(2 * (Leaves - 2 - i) + 2) * KeyW +: KeyW];
        ti[(Leaves - 2 - i) * LBits +: LBits] = ti[(2 * (Leaves - 2 - i) + 2) * LBits +: LBits];
      end else begin
        tk[(Leaves - 2 - i) * KeyW +: KeyW] = tk[(2 * (Leaves - 2 - i) + 1) * KeyW +: KeyW];
        ti[(Leaves - 2 - i) * LBits +: LBits] = ti[(2 * (Leaves - 2 - i) + 1) * LBits +: LBits];
      end
    end
    k = ti[0 +: LBits];
  end

  // Stage 0 registers advance on every input beat; the summary selects lane k.
  always_comb begin
    d0_d = d0_q;
    prev_d = prev_q;
    pre2_d = pre2_q;
    cfgd_d = cfgd_q;
    v1_d = v1_q;
    first1_d = first1_q;
    sof1_d = sof1_q;
    eol1_d = eol1_q;
    eop1_d = eop1_q;
    d01_d = d01_q;
    kd1_d = kd1_q;
    m1_d = m1_q;
    left1_d = left1_q;
    before1_d = before1_q;
    right1_d = right1_q;
    after1_d = after1_q;
    v01_d = v01_q;
    rest1_d = rest1_q;
    if (s1_take) v1_d = 1'b0;
    if (in_fire) begin
      v1_d = 1'b1;
      first1_d = d0_q == '0;
      {sof1_d, eol1_d, eop1_d} = hdr;
      d01_d = d0_q;
      kd1_d = DispW'(32'(d0_q) + 32'(k));
      m1_d = ssad_data_i[32'(k) * SsadW +: SsadW];
      left1_d = k == '0 ? prev_q : ssad_data_i[(32'(k) - 1) * SsadW +: SsadW];
      before1_d = pre[32'(k) * SsadW +: SsadW];
      right1_d = vm[(32'(k) + 1) * SsadW +: SsadW];
      after1_d = suf[(32'(k) + 2) * SsadW +: SsadW];
      v01_d = ssad_data_i[0 +: SsadW];
      rest1_d = suf[SsadW +: SsadW];
      if (hdr[2]) cfgd_d = cfg_disp_i;
      if (hdr[0]) begin
        d0_d = '0;
        prev_d = None;
        pre2_d = None;
      end else begin
        d0_d = d0_q + D0Bits'(Lanes);
        prev_d = ssad_data_i[(Lanes - 1) * SsadW +: SsadW];
        pre2_d = pre[Lanes * SsadW +: SsadW];
      end
    end
  end

  // ---------------------------------------------------------------- stage 1: merge
  logic [DispW-1:0] disp_d, disp_q;
  logic [SsadW-1:0] best_d, best_q, left_d, left_q, right_d, right_q;
  logic [SsadW-1:0] before_d, before_q, after_d, after_q;
  logic psof_d, psof_q;
  logic new_best, adjacent;

  assign s1_take = v1_q && (!eop1_q || ff_ready);
  assign ssad_ready_o = !in_rst_q && (!v1_q || s1_take);
  assign in_fire = ssad_valid_i && ssad_ready_o;

  always_comb begin
    new_best = first1_q || m1_q < best_q;
    // The best is the previous beat's last lane: this beat's lane 0 is its right neighbour.
    adjacent = D0Bits'(disp_q) + 1'b1 == d01_q;
    disp_d = disp_q;
    best_d = best_q;
    left_d = left_q;
    right_d = right_q;
    before_d = before_q;
    after_d = after_q;
    psof_d = first1_q ? sof1_q : psof_q;
    if (new_best) begin
      disp_d = kd1_q;
      best_d = m1_q;
      left_d = left1_q;
      right_d = right1_q;
      before_d = before1_q;
      after_d = after1_q;
    end else if (adjacent) begin
      right_d = v01_q;
      after_d = min2(after_q, rest1_q);
    end else begin
      after_d = min2(after_q, m1_q);
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      in_rst_q <= 1'b1;
      v1_q <= 1'b0;
      d0_q <= '0;
      prev_q <= None;
      pre2_q <= None;
      cfgd_q <= '0;
    end else begin
      in_rst_q <= 1'b0;
      v1_q <= v1_d;
      d0_q <= d0_d;
      prev_q <= prev_d;
      pre2_q <= pre2_d;
      cfgd_q <= cfgd_d;
    end
  end

  // Data registers: qualified by v1_q / the first group of a pixel, no reset needed.
  always_ff @(posedge clk_i) begin
    first1_q <= first1_d;
    sof1_q <= sof1_d;
    eol1_q <= eol1_d;
    eop1_q <= eop1_d;
    d01_q <= d01_d;
    kd1_q <= kd1_d;
    m1_q <= m1_d;
    left1_q <= left1_d;
    before1_q <= before1_d;
    right1_q <= right1_d;
    after1_q <= after1_d;
    v01_q <= v01_d;
    rest1_q <= rest1_d;
  end

  always_ff @(posedge clk_i) begin
    if (s1_take) begin
      disp_q <= disp_d;
      best_q <= best_d;
      left_q <= left_d;
      right_q <= right_d;
      before_q <= before_d;
      after_q <= after_d;
      psof_q <= psof_d;
    end
  end

  // ---------------------------------------------------------------- output register
  sm_stream_reg #(
    .Width(OutW)
  ) u_out (
    .clk_i,
    .rst_ni,
    .valid_i(v1_q && eop1_q),
    .ready_o(ff_ready),
    .data_i({psof_d, eol1_q, disp_d, best_d, left_d, right_d, min2(before_d, after_d)}),
    .valid_o(mf_valid_o),
    .ready_i(mf_ready_i),
    .data_o(mf_data_o)
  );

  // ---------------------------------------------------------------- checks
  `SM_ASSERT_STABLE(ssad_stable, ssad_valid_i, ssad_ready_o, ssad_data_i)
  `SM_ASSERT(eop_marker, in_fire |-> hdr[0] == last_grp,
             "eop must mark exactly the last group of each pixel (cfg_disp_i)")
  `SM_ASSERT(sof_marker, in_fire && hdr[2] |-> d0_q == '0, "sof inside a pixel")
  `SM_ASSERT(cfg_range, in_fire && hdr[2] |-> cfg_disp_i >= 1 && 32'(cfg_disp_i) <= MaxDisp,
             "cfg_disp_i must be 1..MaxDisp")
endmodule
