// SPDX-License-Identifier: MIT
// Geometry compensation, table memory of one camera: Depth 32-bit words {y16, x16} (docs/rtl.md:
// camera 0 one plane at y W + x, camera c >= 1 at (d H + y) W + x), one write port for a host
// loader and NumRd read ports with registered read data (latency 1).
//
// In simulation the memory is loaded at time 0 by $readmemh from the file named by the plusarg
// +gc_table_cam<Cam>=<file> (one hex word per line, address order), when that plusarg is given;
// a Verilated testbench sets it with Verilated::commandArgs before constructing the model (every
// model reads the plusargs again when it first evaluates). Under SYNTHESIS the memory is loaded
// through the write port only.
//
// A simulation model of a multi-ported RAM (NumRd = Lanes for cameras >= 1). Lane l of the GC only
// ever reads planes d = l mod Lanes, so a real implementation banks the table by d mod Lanes into
// Lanes single-read-port RAMs of ceil(MaxDisp / Lanes) planes each (the loader routes plane d to
// bank d mod Lanes, address ((d / Lanes) H + y) W + x); no replication is needed.
`include "sm_assert.svh"

module sm_gc_table_mem #(
  /// Camera index 0..5 (selects the plusarg +gc_table_cam<Cam>).
  parameter int unsigned Cam = 0,
  /// Words, >= 1.
  parameter int unsigned Depth = 1024,
  /// Read ports, >= 1.
  parameter int unsigned NumRd = 1,
  localparam int unsigned AddrBits = Depth > 1 ? $clog2(Depth) : 1,
  localparam int unsigned WordBits = 2 * sm_limits_pkg::GcCoordBits
) (
  input  logic                      clk_i,
  input  logic                      wr_en_i,
  input  logic [AddrBits-1:0]       wr_addr_i,
  input  logic [WordBits-1:0]       wr_data_i,
  input  logic [NumRd*AddrBits-1:0] rd_addr_i,   ///< port i at [i AddrBits +: AddrBits]
  output logic [NumRd*WordBits-1:0] rd_data_o    ///< port i at [i WordBits +: WordBits]
);
  `SM_ASSERT_INIT(cam_range, Cam < sm_limits_pkg::MaxCameras, "Cam must be 0..5")
  `SM_ASSERT_INIT(depth_ge1, Depth >= 1, "Depth must be >= 1")

  logic [WordBits-1:0] mem_q [Depth];
  logic [NumRd*WordBits-1:0] rd_d, rd_q;

`ifndef SYNTHESIS
  initial begin : init_from_plusarg
    string file;
    logic found;
    case (Cam)
      0: found = 1'($value$plusargs("gc_table_cam0=%s", file));
      1: found = 1'($value$plusargs("gc_table_cam1=%s", file));
      2: found = 1'($value$plusargs("gc_table_cam2=%s", file));
      3: found = 1'($value$plusargs("gc_table_cam3=%s", file));
      4: found = 1'($value$plusargs("gc_table_cam4=%s", file));
      default: found = 1'($value$plusargs("gc_table_cam5=%s", file));
    endcase
    if (found) $readmemh(file, mem_q);
  end
`endif

  always_comb begin
    rd_d = '0;
    for (int i = 0; i < NumRd; i++) begin
      rd_d[i*WordBits +: WordBits] = mem_q[rd_addr_i[i*AddrBits +: AddrBits]];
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
