// SPDX-License-Identifier: MIT
// Registered stream slice (skid buffer): a 2-beat sm_stream_fifo.
// Latency 1 cycle, throughput 1 beat/cycle, cuts valid, ready and data paths. Put one at every
// module boundary that must not pass a combinational path.
module sm_stream_reg #(
  /// Payload width, bits, >= 1.
  parameter int unsigned Width = 8
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  input  logic             valid_i,
  output logic             ready_o,
  input  logic [Width-1:0] data_i,
  output logic             valid_o,
  input  logic             ready_i,
  output logic [Width-1:0] data_o
);
  logic [1:0] unused_level;

  sm_stream_fifo #(
    .Width(Width),
    .Depth(2)
  ) u_fifo (
    .clk_i,
    .rst_ni,
    .clr_i(1'b0),
    .valid_i,
    .ready_o,
    .data_i,
    .valid_o,
    .ready_i,
    .data_o,
    .level_o(unused_level)
  );
endmodule
