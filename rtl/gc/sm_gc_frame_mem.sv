// SPDX-License-Identifier: MIT
// Geometry compensation, code frame store of one camera: 2^AddrBits 4-bit codes, one write port
// and NumRd read ports with registered read data (latency 1: the address presented before edge n
// gives the data after edge n; a read and a write of one address at one edge read the old code).
// The owner addresses it as {buffer, y, x}, so it holds both halves of the double buffer.
//
// A simulation model of a multi-ported RAM: NumRd = 4 per sample. A real implementation builds it
// from single-read-port RAMs, e.g. 2x2 row/column-parity banking (the four neighbours (x0, y0),
// (x0 + 1, y0), (x0, y0 + 1), (x0 + 1, y0 + 1) always fall into four different banks {x, y} mod 2;
// x1 = x0 where the weight is 0 may instead address x0 + 1) and NumRd / 4 replicated copies of the
// four banks, each copy written by the same write port.
module sm_gc_frame_mem #(
  /// Address width, bits, >= 1 (depth 2^AddrBits codes).
  parameter int unsigned AddrBits = 11,
  /// Read ports, >= 1.
  parameter int unsigned NumRd = 4,
  localparam int unsigned CodeBits = sm_limits_pkg::CodeBits
) (
  input  logic                         clk_i,
  input  logic                         wr_en_i,
  input  logic [AddrBits-1:0]          wr_addr_i,
  input  logic [CodeBits-1:0]          wr_data_i,
  input  logic [NumRd*AddrBits-1:0]    rd_addr_i,   ///< port i at [i AddrBits +: AddrBits]
  output logic [NumRd*CodeBits-1:0]    rd_data_o    ///< port i at [i CodeBits +: CodeBits]
);
  localparam int unsigned Depth = 1 << AddrBits;

  logic [CodeBits-1:0] mem_q [Depth];
  logic [NumRd*CodeBits-1:0] rd_d, rd_q;

  always_comb begin
    rd_d = '0;
    for (int i = 0; i < NumRd; i++) begin
      rd_d[i*CodeBits +: CodeBits] = mem_q[rd_addr_i[i*AddrBits +: AddrBits]];
    end
  end

  always_ff @(posedge clk_i) begin
    if (wr_en_i) mem_q[wr_addr_i] <= wr_data_i;
  end

  always_ff @(posedge clk_i) begin
    rd_q <= rd_d;
  end

  assign rd_data_o = rd_q;
endmodule
