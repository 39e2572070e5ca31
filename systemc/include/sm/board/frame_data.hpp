// SPDX-License-Identifier: MIT
// The data side of the board model: the golden intermediate results of one input frame that the
// cycle models replay (their timing is their own; docs/board.md "Cycle models"), and the beat
// payload that travels through the channels.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "sm/golden/pipeline.hpp"

namespace sm::board {

/// \brief What a sub-range min-finder sends so that the merge is exact (docs/board.md "Merge"):
/// the min-finder output over its sub-range [d0, d1) with disp local to the sub-range, plus the
/// SSAD of its first and last disparity and the minima without the first / without the last.
struct MfExt {
  MinFindOut mf;                                 ///< disp is local: 0 .. d1 - d0 - 1
  std::uint32_t first = limits::kSsadNone;       ///< SSAD(d0)
  std::uint32_t last = limits::kSsadNone;        ///< SSAD(d1 - 1)
  std::uint32_t excl_first = limits::kSsadNone;  ///< min SSAD(d0 + 1 .. d1 - 1)
  std::uint32_t excl_last = limits::kSsadNone;   ///< min SSAD(d0 .. d1 - 2)
  friend bool operator==(const MfExt& a, const MfExt& b) {
    return a.mf == b.mf && a.first == b.first && a.last == b.last && a.excl_first == b.excl_first &&
           a.excl_last == b.excl_last;
  }
};

/// Combines the sub-range results of one pixel (ascending, contiguous sub-ranges of sizes n[k])
/// into the full-range result, bit-exactly the golden min_find over the whole range.
MinFindOut merge_subranges(const std::vector<const MfExt*>& parts, const std::vector<int>& n);

/// \brief One beat on any board stream. Matching-stream beats carry their position (x, y, group)
/// and markers; the models look their data up in FrameData. Pixel and code beats carry the values
/// of every camera; min-finder beats carry MfExt.
struct Beat {
  std::uint32_t frame = 0;
  std::uint16_t x = 0, y = 0, g = 0;
  std::uint8_t sof = 0, eol = 0, eop = 0;
  std::array<std::uint8_t, 6> v{};
  MfExt mf;
};

/// \brief Golden data of the input frame (every simulated frame uses the same input).
class FrameData {
 public:
  FrameData(const PipelineConfig& config, const std::vector<GreyImage>& grey);

  const PipelineConfig& config() const { return config_; }
  int width() const { return config_.params.width; }
  int height() const { return config_.params.height; }
  int cameras() const { return config_.params.num_cameras; }
  int disparities() const { return config_.params.disparities; }
  const std::vector<GreyImage>& grey() const { return grey_; }
  const std::vector<GreyImage>& codes() const { return codes_; }
  /// The full-range golden result (run_pipeline on the same input).
  const Image<MinFindOut>& golden() const { return golden_; }

  /// Registers a sub-range; prepare() then computes the results of all registered sub-ranges.
  void want_subrange(int d0, int d1);
  void prepare();
  /// Sub-range result at pixel (x, y) (full-image SSAD, valid for every row of a stripe's core).
  const MfExt& sub(int d0, int d1, int x, int y) const;

  // ---- values for the Verilated wrappers (small frames only: keep_volume)
  std::uint8_t base_sample(int x, int y) const;
  std::uint8_t sample(int camera, int d, int x, int y) const;
  std::uint16_t sad(int d, int x, int y) const;
  /// Golden SSAD of the full image.
  std::uint32_t ssad(int d, int x, int y) const;
  bool has_volume() const { return !ssad_.empty(); }

 private:
  PipelineConfig config_;
  std::vector<GreyImage> grey_;
  std::vector<GreyImage> codes_;
  Image<MinFindOut> golden_;
  GreyImage base_;
  std::vector<std::pair<int, int>> wanted_;
  std::map<std::pair<int, int>, Image<MfExt>> sub_;
  std::vector<Image<std::uint16_t>> sad_;   // per d, when small
  std::vector<Image<std::uint32_t>> ssad_;  // per d, when small
};

}  // namespace sm::board
