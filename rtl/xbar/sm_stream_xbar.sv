// SPDX-License-Identifier: MIT
// Stream crossbar: NumInp valid/ready input streams to NumOut output streams, routed by a
// destination mask per input (bit i*NumOut + j of route_i set: beats of input i go to output j;
// several bits set = multicast), with round-robin arbitration per output that holds a grant for a
// whole packet.
//
// Structure: every input enters through an sm_stream_reg; the fabric between the input registers
// and the outputs is combinational; with OutReg = 1 every output leaves through an sm_stream_reg.
//
// Routing and multicast: a beat of input i is delivered once to every output whose route bit is
// set. Each output takes it when it is granted to input i and can accept (a per-input "sent" mask
// records the outputs that already have it); the beat leaves input i when every destination has
// it. With OutReg = 1 and no destination register full, all destinations take it in the same
// cycle (the first cycle it waits in the input register). A full one takes it later and the others
// do not take it twice: no duplication, no loss, and no valid that depends on a ready (also with
// OutReg = 0, where an atomic all-in-one-cycle transfer would need exactly that).
//
// Arbitration: an output that is not held by a packet grants, in the cycle a request appears, the
// first requesting input at or after its round-robin pointer, and moves the pointer past the
// winner. The grant holds until the beat with payload bit LockBit set (e.g. the eol marker) has
// passed that output, so packets of different inputs never interleave on an output. LockBit = -1:
// every beat is its own packet (arbitration per beat). A multicast input acquires its destination
// outputs in ascending index order, a lower one before a higher one, in the same cycle when they
// are free (the arbiters form a ripple chain): this ordering makes overlapping multicast packets
// deadlock-free (no two inputs each hold an output the other waits for). Two saturated inputs to
// one output alternate packets; an input waits at most one packet of each other input per output.
//
// Latency: 1 (input register) + OutReg (output register) cycles; with no stalls a beat accepted at
// the edge of cycle t is accepted by the sink at the edge of cycle t + Latency.
// Throughput: 1 beat/cycle on every output and on every input whose destinations all accept; no
// bubble when an output switches packets: the first beat of the next packet moves in the cycle
// after the last beat of the previous one (grant and transfer in the same cycle).
// Cycles: n beats on routes that share no output, no stalls, counted from the cycle of the first
// input transfer to the cycle of the last output transfer (inclusive): n + Latency. An output fed
// with B beats in total by saturated contending inputs: B + Latency.
// Paths cut: inp_valid_i and inp_data_i reach only the input registers, and inp_ready_o comes
// from them (no combinational path from any input port to any output port).
// OutReg = 1: out_valid_o, out_data_o come from registers, out_ready_i only reaches registers.
// OutReg = 0: out_valid_o and out_data_o are combinational from the input registers, the grant
// state and route_i (quasi-static); out_ready_i reaches only registers. The longest path is the
// arbiter ripple chain across the NumOut outputs (NumOut round-robin arbiters of NumInp inputs).
// Route table: route_i may change only while the fabric is idle: a new value may appear only in a
// cycle in which idle_o is high (no beat in the input registers, no output held by a packet);
// beats already in the output registers are not affected. Asserted. An input with an empty mask
// must not send (its beat would wait forever): asserted too.
// Limits: NumInp, NumOut 1..16.
`include "sm_assert.svh"

module sm_stream_xbar #(
  /// Number of input streams, 1..16.
  parameter int unsigned NumInp = 2,
  /// Number of output streams, 1..16.
  parameter int unsigned NumOut = 2,
  /// Payload width, bits, >= 1.
  parameter int unsigned Width = 8,
  /// Payload bit that ends a packet (e.g. eol), 0..Width-1; -1: no packets, arbitrate per beat.
  parameter int LockBit = -1,
  /// 1: outputs through an sm_stream_reg each (registered); 0: outputs straight from the fabric.
  parameter int unsigned OutReg = 1,
  localparam int unsigned IdxBits = NumInp > 1 ? $clog2(NumInp) : 1
) (
  input  logic                     clk_i,
  input  logic                     rst_ni,
  input  logic [NumInp-1:0]        inp_valid_i,
  output logic [NumInp-1:0]        inp_ready_o,
  /// Input i at bits [i*Width +: Width] (the layout of a packed [NumInp-1:0][Width-1:0]).
  input  logic [NumInp*Width-1:0]  inp_data_i,
  /// Destination masks: bit i*NumOut + j sends input i to output j (route_i[i] = bits
  /// [i*NumOut +: NumOut], the layout of a packed [NumInp-1:0][NumOut-1:0]).
  input  logic [NumInp*NumOut-1:0] route_i,
  output logic [NumOut-1:0]        out_valid_o,
  input  logic [NumOut-1:0]        out_ready_i,
  /// Output j at bits [j*Width +: Width].
  output logic [NumOut*Width-1:0]  out_data_o,
  /// No beat in the input registers and no output held by a packet: route_i may change.
  output logic                     idle_o
);
  `SM_ASSERT_INIT(numinp_range, NumInp >= 1 && NumInp <= 16, "NumInp must be 1..16")
  `SM_ASSERT_INIT(numout_range, NumOut >= 1 && NumOut <= 16, "NumOut must be 1..16")
  `SM_ASSERT_INIT(width_ge1, Width >= 1, "Width must be >= 1")
  `SM_ASSERT_INIT(lockbit_range, LockBit >= -1 && LockBit < int'(Width),
                  "LockBit must be -1 (no packets) or 0..Width-1")
  `SM_ASSERT_INIT(outreg_bool, OutReg <= 1, "OutReg must be 0 or 1")

  // Arrays are flat vectors (element e of an [N][M] array at bits [e*M +: M]): yosys 0.23 does
  // not parse multi-dimensional packed arrays.

  // ---- input registers
  logic [NumInp-1:0]       iv;       // a beat waits in input register i
  logic [NumInp-1:0]       ipop;     // it leaves (every destination has it)
  logic [NumInp*Width-1:0] id;
  logic [NumInp-1:0]       ilast;    // it ends a packet

  for (genvar i = 0; i < NumInp; i++) begin : gen_inp
    sm_stream_reg #(
      .Width(Width)
    ) u_inp_reg (
      .clk_i,
      .rst_ni,
      .valid_i(inp_valid_i[i]),
      .ready_o(inp_ready_o[i]),
      .data_i (inp_data_i[i*Width +: Width]),
      .valid_o(iv[i]),
      .ready_i(ipop[i]),
      .data_o (id[i*Width +: Width])
    );
    if (LockBit >= 0) begin : gen_lock
      assign ilast[i] = id[i*Width + LockBit];
    end else begin : gen_nolock
      assign ilast[i] = 1'b1;
    end
  end

  // ---- fabric state
  logic [NumInp*NumOut-1:0]  sent_d, sent_q;  // (i, j): output j already took input i's beat
  logic [NumOut-1:0]         held_d, held_q;  // output j is held by a packet of own_q[j]
  logic [NumOut*IdxBits-1:0] own_d, own_q;
  logic [NumOut*IdxBits-1:0] ptr_d, ptr_q;    // round-robin pointer: highest priority

  // ---- fabric
  logic [NumInp*NumOut-1:0]  pend;   // (i, j): input i's beat still has to go to output j
  logic [NumInp*NumOut-1:0]  has;    // (i, j): output j is granted to input i this cycle
  logic [NumInp*NumOut-1:0]  took;   // (i, j): output j takes input i's beat this cycle
  logic [NumOut-1:0]         new_gnt, fv, fire, oready;
  logic [NumOut*IdxBits-1:0] gnt;
  logic [NumOut*Width-1:0]   fd;

  always_comb begin : p_fabric
    logic [NumInp-1:0] req;
    logic [IdxBits-1:0] g;
    logic ok, found;
    req = '0;
    g = '0;
    ok = 1'b0;
    found = 1'b0;
    pend = '0;
    has = '0;
    took = '0;
    new_gnt = '0;
    gnt = '0;
    fv = '0;
    fire = '0;
    fd = '0;
    ipop = '0;
    sent_d = sent_q;
    held_d = held_q;
    own_d = own_q;
    ptr_d = ptr_q;
    for (int unsigned i = 0; i < NumInp; i++) begin
      if (iv[i]) begin
        pend[i*NumOut +: NumOut] = route_i[i*NumOut +: NumOut] & ~sent_q[i*NumOut +: NumOut];
      end
    end
    // Grants, output by output in ascending order (the ripple chain): input i requests output j
    // only when it has every lower output its beat still needs.
    for (int unsigned j = 0; j < NumOut; j++) begin
      for (int unsigned i = 0; i < NumInp; i++) begin
        ok = pend[i*NumOut + j];
        for (int unsigned k = 0; k < NumOut; k++) begin
          if (k < j && pend[i*NumOut + k] && !has[i*NumOut + k]) ok = 1'b0;
        end
        req[i] = ok;
      end
      if (held_q[j]) begin
        g = own_q[j*IdxBits +: IdxBits];
        found = 1'b1;
      end else begin
        g = '0;
        found = 1'b0;
        // Round robin: the first request at or after the pointer, else the first one.
        for (int unsigned i = 0; i < NumInp; i++) begin
          if (!found && req[i] && IdxBits'(i) >= ptr_q[j*IdxBits +: IdxBits]) begin
            found = 1'b1;
            g = IdxBits'(i);
          end
        end
        for (int unsigned i = 0; i < NumInp; i++) begin
          if (!found && req[i]) begin
            found = 1'b1;
            g = IdxBits'(i);
          end
        end
        new_gnt[j] = found;
      end
      gnt[j*IdxBits +: IdxBits] = g;
      for (int unsigned i = 0; i < NumInp; i++) begin
        has[i*NumOut + j] = found && (g == IdxBits'(i));
      end
    end
    // Transfers into the outputs (AND-OR multiplexers: has is one-hot per output).
    for (int unsigned j = 0; j < NumOut; j++) begin
      for (int unsigned i = 0; i < NumInp; i++) begin
        if (has[i*NumOut + j]) begin
          fv[j] = fv[j] | pend[i*NumOut + j];
          fd[j*Width +: Width] = fd[j*Width +: Width] | id[i*Width +: Width];
        end
      end
      fire[j] = fv[j] && oready[j];
      for (int unsigned i = 0; i < NumInp; i++) begin
        took[i*NumOut + j] = fire[j] && has[i*NumOut + j];
      end
    end
    // A beat leaves its input when every destination has it; an empty route never lets it go.
    for (int unsigned i = 0; i < NumInp; i++) begin
      ipop[i] = iv[i] && (route_i[i*NumOut +: NumOut] != '0)
                && ((pend[i*NumOut +: NumOut] & ~took[i*NumOut +: NumOut]) == '0);
      if (ipop[i]) sent_d[i*NumOut +: NumOut] = '0;
      else sent_d[i*NumOut +: NumOut] = sent_q[i*NumOut +: NumOut] | took[i*NumOut +: NumOut];
    end
    // Grant state: a new grant moves the pointer past the winner and holds the output until the
    // packet's last beat has passed it.
    for (int unsigned j = 0; j < NumOut; j++) begin
      g = gnt[j*IdxBits +: IdxBits];
      if (new_gnt[j]) begin
        ptr_d[j*IdxBits +: IdxBits] = (g == IdxBits'(NumInp - 1)) ? '0 : g + 1'b1;
        held_d[j] = 1'b1;
        own_d[j*IdxBits +: IdxBits] = g;
      end
      for (int unsigned i = 0; i < NumInp; i++) begin
        if (took[i*NumOut + j] && ilast[i]) held_d[j] = 1'b0;
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      sent_q <= '0;
      held_q <= '0;
      own_q <= '0;
      ptr_q <= '0;
    end else begin
      sent_q <= sent_d;
      held_q <= held_d;
      own_q <= own_d;
      ptr_q <= ptr_d;
    end
  end

  assign idle_o = (iv == '0) && (held_q == '0);

  // ---- outputs
  if (OutReg != 0) begin : gen_out_reg
    for (genvar j = 0; j < NumOut; j++) begin : gen_out
      sm_stream_reg #(
        .Width(Width)
      ) u_out_reg (
        .clk_i,
        .rst_ni,
        .valid_i(fv[j]),
        .ready_o(oready[j]),
        .data_i (fd[j*Width +: Width]),
        .valid_o(out_valid_o[j]),
        .ready_i(out_ready_i[j]),
        .data_o (out_data_o[j*Width +: Width])
      );
    end
  end else begin : gen_out_comb
    assign out_valid_o = fv;
    assign out_data_o = fd;
    assign oready = out_ready_i;
  end

  // ---- checks
  for (genvar i = 0; i < NumInp; i++) begin : gen_chk
    `SM_ASSERT_STABLE(inp_stable, inp_valid_i[i], inp_ready_o[i], inp_data_i[i*Width +: Width])
    `SM_ASSERT(route_nowhere, !(inp_valid_i[i] && route_i[i*NumOut +: NumOut] == '0),
               "an input with an empty route mask must not send")
  end
  `SM_ASSERT(route_static, !idle_o |-> $stable(route_i),
             "route_i may change only while the crossbar is idle")
endmodule
