// SPDX-License-Identifier: MIT
// Stream payloads of the stereo pipeline (docs/rtl.md gives each bit layout; packed structs put the
// first member in the most significant bits). Widths come from sm_limits_pkg (generated).
package sm_pkg;
  import sm_limits_pkg::*;

  /// In-band frame markers of every stream: sof on the first beat of a frame, eol on the last beat
  /// of each line (for the matching streams: the last beat of the last pixel of a line).
  typedef struct packed {
    logic sof;
    logic eol;
  } mark_t;

  /// Camera pixel: R [23:16], G [15:8], B [7:0].
  typedef struct packed {
    mark_t m;
    logic [23:0] rgb;
  } rgb_beat_t;

  typedef struct packed {
    mark_t m;
    logic [GreyBits-1:0] grey;
  } grey_beat_t;

  typedef struct packed {
    mark_t m;
    logic signed [LogRespBits-1:0] resp;
  } resp_beat_t;

  typedef struct packed {
    mark_t m;
    logic [CodeBits-1:0] code;
  } code_beat_t;

  /// Header of the matching streams (GC -> SAD -> SSAD -> min-finder): one beat per pixel and group
  /// of P disparities; eop on the last group of a pixel.
  typedef struct packed {
    logic sof;
    logic eol;
    logic eop;
  } mhdr_t;

  /// Min-finder output, one beat per pixel (docs/pipeline.md "Min-finder").
  typedef struct packed {
    mark_t m;
    logic [DispBits-1:0] disp;
    logic [SsadBits-1:0] best;
    logic [SsadBits-1:0] left;
    logic [SsadBits-1:0] right;
    logic [SsadBits-1:0] second;
  } mf_beat_t;
endpackage
