// SPDX-License-Identifier: MIT
// Geometry compensation, memory of one camera: Depth words of WordBits, one word-wide write port
// and NumRd read ports of ReadWords consecutive words each, with registered read data (latency 1:
// the address presented before edge n gives the data after edge n; a read and a write of one
// address at one edge read the old word). Three uses in sm_gc (docs/rtl.md "Geometry-compensation
// table memories"):
//   full table (Init = 1, Compact = 0, ReadWords = 1, WordBits 32): words {y16, x16}, camera 0
//     one plane at y W + x, camera c >= 1 at (d H + y) W + x;
//   compact node memory (Init = 1, Compact = 1, ReadWords = words per node: 2 for camera 0, 4 for
//     c >= 1): node n = (s Gh + j) Gw + i at words n ReadWords + 0 .. ReadWords - 1 (x, y[, sx,
//     sy]), the layout of sm::lut_io::compact_hex; read port q returns node rd_addr_i[q] whole
//     (word w at bits WordBits w of the port);
//   code frame store (Init = 0, WordBits = 4, ReadWords = 1): 4-bit codes addressed by the owner
//     as {buffer, y, x}, so it holds both halves of the double buffer.
//
// With Init = 1, in simulation the memory is loaded at time 0 by $readmemh from the file named by
// the plusarg +gc_table_cam<Cam>=<file> (Compact = 0) or +gc_compact_cam<Cam>=<file> (Compact = 1),
// one hex word per line in address order, when that plusarg is given; a Verilated testbench sets
// it with Verilated::commandArgs before constructing the model (every model reads the plusargs
// again when it first evaluates). Under SYNTHESIS it is loaded through the write port only.
//
// A simulation model of a multi-ported RAM. Full table: NumRd = Lanes for cameras >= 1; lane l of
// the GC only ever reads planes d = l mod Lanes, so a real implementation banks the table by
// d mod Lanes into Lanes single-read-port RAMs of ceil(MaxDisp / Lanes) planes each (the loader
// routes plane d to bank d mod Lanes, address ((d / Lanes) H + y) W + x); no replication is needed.
// Compact: NumRd = 4, the nodes (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1) of one cell, which
// always have four different parities (i mod 2, j mod 2); a real implementation banks the nodes by
// that parity into 4 single-read-port RAMs of ReadWords-wide words (bank (i & 1) + 2 (j & 1),
// address (s ceil(Gh / 2) + (j >> 1)) ceil(Gw / 2) + (i >> 1); the loader routes each node there),
// so that every bank serves one node per cycle; no replication is needed.
// Frame store: NumRd = 4 per sample, the four neighbours (x0, y0), (x0 + 1, y0), (x0, y0 + 1),
// (x0 + 1, y0 + 1), which always fall into four different banks {x, y} mod 2 (x1 = x0 where the
// weight is 0 may instead address x0 + 1): a real implementation builds it from 2x2 row/column-
// parity banks of single-read-port RAMs and NumRd / 4 replicated copies of the four banks, each
// copy written by the same write port.
`include "sm_assert.svh"

module sm_gc_table_mem #(
  /// 1: load from the plusarg below in simulation; 0: no initial load (the frame store).
  parameter int unsigned Init = 1,
  /// Camera index 0..5 (selects the plusarg).
  parameter int unsigned Cam = 0,
  /// 0: full-table memory (+gc_table_cam<Cam>); 1: compact node memory (+gc_compact_cam<Cam>).
  parameter int unsigned Compact = 0,
  /// Words, >= 1, a multiple of ReadWords.
  parameter int unsigned Depth = 1024,
  /// Read ports, >= 1.
  parameter int unsigned NumRd = 1,
  /// Words per read port (consecutive, the first at rd_addr ReadWords), 1, 2 or 4.
  parameter int unsigned ReadWords = 1,
  localparam int unsigned AddrBits = Depth > 1 ? $clog2(Depth) : 1,
  localparam int unsigned RdDepth = Depth / ReadWords,
  localparam int unsigned RdAddrBits = RdDepth > 1 ? $clog2(RdDepth) : 1,
  /// Bits per word: 2 GcCoordBits for tables and nodes, CodeBits for the frame store.
  parameter int unsigned WordBits = 2 * sm_limits_pkg::GcCoordBits,
  localparam int unsigned WordSel = $clog2(ReadWords)
) (
  input  logic                                clk_i,
  input  logic                                wr_en_i,
  input  logic [AddrBits-1:0]                 wr_addr_i,
  input  logic [WordBits-1:0]                 wr_data_i,
  input  logic [NumRd*RdAddrBits-1:0]         rd_addr_i,  ///< port i at i RdAddrBits
  output logic [NumRd*ReadWords*WordBits-1:0] rd_data_o   ///< port i word w at (i ReadWords + w) WordBits
);
  `SM_ASSERT_INIT(cam_range, Cam < sm_limits_pkg::MaxCameras, "Cam must be 0..5")
  `SM_ASSERT_INIT(depth_ge1, Depth >= 1, "Depth must be >= 1")
  `SM_ASSERT_INIT(read_words, (ReadWords == 1 || ReadWords == 2 || ReadWords == 4) &&
                  Depth % ReadWords == 0, "ReadWords must be 1, 2 or 4 and divide Depth")

  logic [WordBits-1:0] mem_q [Depth];
  logic [NumRd*ReadWords*WordBits-1:0] rd_d, rd_q;

`ifndef SYNTHESIS
  initial begin : init_from_plusarg
    string file;
    logic found;
    found = 1'b0;
    if (Init != 0 && Compact != 0) begin
      case (Cam)
        0: found = 1'($value$plusargs("gc_compact_cam0=%s", file));
        1: found = 1'($value$plusargs("gc_compact_cam1=%s", file));
        2: found = 1'($value$plusargs("gc_compact_cam2=%s", file));
        3: found = 1'($value$plusargs("gc_compact_cam3=%s", file));
        4: found = 1'($value$plusargs("gc_compact_cam4=%s", file));
        default: found = 1'($value$plusargs("gc_compact_cam5=%s", file));
      endcase
    end else if (Init != 0) begin
      case (Cam)
        0: found = 1'($value$plusargs("gc_table_cam0=%s", file));
        1: found = 1'($value$plusargs("gc_table_cam1=%s", file));
        2: found = 1'($value$plusargs("gc_table_cam2=%s", file));
        3: found = 1'($value$plusargs("gc_table_cam3=%s", file));
        4: found = 1'($value$plusargs("gc_table_cam4=%s", file));
        default: found = 1'($value$plusargs("gc_table_cam5=%s", file));
      endcase
    end
    if (found) $readmemh(file, mem_q);
  end
`endif

  always_comb begin
    rd_d = '0;
    for (int i = 0; i < NumRd; i++) begin
      for (int w = 0; w < ReadWords; w++) begin
        rd_d[(i*ReadWords + w)*WordBits +: WordBits] =
            mem_q[(AddrBits'(rd_addr_i[i*RdAddrBits +: RdAddrBits]) << WordSel) | AddrBits'(w)];
      end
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
