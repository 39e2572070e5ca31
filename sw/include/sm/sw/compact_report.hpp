// SPDX-License-Identifier: MIT
// The compact form from a mapping (fit of the grid nodes), its error against the exact mapping,
// the choice of grid spacing and segment length for a tolerance, and the pictures of
// `stereomachine lut --report`: where the error is largest, and Williamson's Figure 4 (position of
// the matching pixel along one base column for every disparity level).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "sm/golden/compact.hpp"
#include "sm/golden/image.hpp"
#include "sm/sw/lut.hpp"

namespace sm::compact_report {

/// Nodes from the exact mapping: each node holds the mapping at its base position; per segment
/// the step is the chord from the segment's first to last disparity and the position is shifted
/// by half the chord's largest and smallest deviation (the minimax line for a convex curve);
/// rounded half away from zero to 1/2^16 px and saturated into the node ranges. Non-finite node
/// positions (behind a camera) are stored as 0 and counted in *non_finite.
compact::CompactTable fit(const lut::Mapping& m, int grid_shift, int segment_shift,
                          std::uint64_t* non_finite = nullptr);

/// \brief Error of the compact form against the exact mapping for one camera, in 1/16 px.
/// Both positions are clamped into the image first (what the sample sees), then
/// err = 16 |compact - exact| with the compact position at its full 1/2^16 px precision.
struct CameraError {
  double max16 = 0.0;
  double mean16 = 0.0;
  int worst_x = 0, worst_y = 0, worst_plane = 0;
  int max_entry_diff16 = 0;  ///< max |expanded entry - full-table entry|, 1/16 px units
  std::uint64_t entries_differing = 0;
  std::uint64_t entries = 0;
  std::uint64_t non_finite = 0;     ///< exact positions behind the camera (not measured)
  std::uint64_t beyond_margin = 0;  ///< exact positions beyond the table margin (not measured)
  /// Entries no table can represent (behind the camera or beyond the margin): not measured.
  std::uint64_t not_representable() const { return non_finite + beyond_margin; }
  /// Entries whose error max16 and mean16 describe; 0: there is no error figure at all.
  std::uint64_t measured() const { return entries - not_representable(); }
};

struct Evaluation {
  std::vector<CameraError> cameras;
  Image<float> worst16;  ///< per base pixel, max error over cameras and planes, 1/16 px
  double max16() const;
};

/// Errors of several compact tables of one mapping in one pass over the exact mapping, over the
/// base rows y = row_offset, row_offset + row_step, ... (all rows by default; a subset gives a
/// lower bound of the worst error, used to screen candidates).
std::vector<Evaluation> evaluate(const lut::Mapping& m,
                                 const std::vector<compact::CompactTable>& tables, int row_step = 1,
                                 int row_offset = 0);

/// \brief The compact form chosen for a tolerance, and every candidate tried.
struct Candidate {
  int grid_shift = 0;
  int segment_shift = 0;
  std::uint64_t bytes = 0;
  double max16 = 0.0;     ///< on the screening rows, or on all rows when measured
  bool measured = false;  ///< max16 is over all rows
};
struct Choice {
  compact::CompactTable table;
  Evaluation evaluation;
  std::vector<Candidate> candidates;
  bool tolerance_met = false;
};

/// Tries grid shifts 3..6 and segment shifts 2..ceil(log2 D) (or only the given ones)
/// and keeps the smallest table whose worst error is <= tolerance16 (1/16 px), else the most
/// accurate one. Candidates are screened on every 8th row, then measured on every row in order of
/// size until one meets the tolerance; the chosen one is always measured on every row.
Choice choose(const lut::Mapping& m, double tolerance16, std::optional<int> grid_shift = {},
              std::optional<int> segment_shift = {});

/// Heat map of worst16 (TURBO, 0..max), with a scale bar and the maximum written on it.
cv::Mat error_picture(const Image<float>& worst16);

/// Williamson's Figure 4: for base column `column`, the matching position in `camera` along the
/// axis that moves most with disparity, one line per disparity plane, against the base row.
cv::Mat column_plot(const GcTable& t, int camera, int column);

}  // namespace sm::compact_report
