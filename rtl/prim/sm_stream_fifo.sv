// SPDX-License-Identifier: MIT
// Valid/ready stream FIFO of Depth beats of Width bits.
// Latency: 1 cycle (a beat written at edge n is at the output after edge n).
// Throughput: 1 beat/cycle in and out when Depth >= 2; Depth = 1 alternates (0.5 beat/cycle).
// Cuts every path: valid_o, ready_o and data_o come from registers only (no fall-through).
// In reset ready_o is low. level_o counts the stored beats (high-water marks for the board model).
`include "sm_assert.svh"

module sm_stream_fifo #(
  /// Payload width, bits, >= 1.
  parameter int unsigned Width = 8,
  /// Capacity, beats, >= 1.
  parameter int unsigned Depth = 2,
  localparam int unsigned PtrBits = Depth > 1 ? $clog2(Depth) : 1,
  localparam int unsigned CntBits = $clog2(Depth + 1)
) (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic               clr_i,    ///< synchronous flush
  input  logic               valid_i,
  output logic               ready_o,
  input  logic [Width-1:0]   data_i,
  output logic               valid_o,
  input  logic               ready_i,
  output logic [Width-1:0]   data_o,
  output logic [CntBits-1:0] level_o
);
  `SM_ASSERT_INIT(width_ge1, Width >= 1, "Width must be >= 1")
  `SM_ASSERT_INIT(depth_ge1, Depth >= 1, "Depth must be >= 1")

  logic [Width-1:0] mem_q [Depth];
  logic [PtrBits-1:0] wptr_d, wptr_q, rptr_d, rptr_q;
  logic [CntBits-1:0] cnt_d, cnt_q;
  logic in_rst_q;
  logic push, pop;

  assign ready_o = !in_rst_q && (cnt_q != CntBits'(Depth));
  assign valid_o = cnt_q != '0;
  assign data_o  = mem_q[rptr_q];
  assign level_o = cnt_q;
  assign push = valid_i && ready_o;
  assign pop  = valid_o && ready_i;

  // Written with an assignment, not `return`: yosys 0.23 rejects return in functions.
  function automatic logic [PtrBits-1:0] next_ptr(logic [PtrBits-1:0] p);
    next_ptr = (Depth == 1 || p == PtrBits'(Depth - 1)) ? '0 : p + 1'b1;
  endfunction

  always_comb begin
    wptr_d = wptr_q;
    rptr_d = rptr_q;
    cnt_d = cnt_q;
    if (push) wptr_d = next_ptr(wptr_q);
    if (pop) rptr_d = next_ptr(rptr_q);
    if (push && !pop) cnt_d = cnt_q + 1'b1;
    if (pop && !push) cnt_d = cnt_q - 1'b1;
    if (clr_i) begin
      wptr_d = '0;
      rptr_d = '0;
      cnt_d = '0;
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      wptr_q <= '0;
      rptr_q <= '0;
      cnt_q <= '0;
      in_rst_q <= 1'b1;
    end else begin
      wptr_q <= wptr_d;
      rptr_q <= rptr_d;
      cnt_q <= cnt_d;
      in_rst_q <= 1'b0;
    end
  end

  always_ff @(posedge clk_i) begin
    if (push) mem_q[wptr_q] <= data_i;
  end

  `SM_ASSERT(no_overflow, !(cnt_q == CntBits'(Depth) && push), "push into a full FIFO")
  `SM_ASSERT(no_underflow, !(cnt_q == '0 && pop), "pop from an empty FIFO")
  `SM_ASSERT_STABLE(in_stable, valid_i, ready_o, data_i)
endmodule
