// SPDX-License-Identifier: MIT
// The data side of the board model: the golden intermediate results of one input frame that the
// cycle models replay (their timing is their own; docs/board.md "Cycle models"), and the beat
// payload that travels through the channels.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "sm/golden/frame_config.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/golden/table_source.hpp"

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
/// of every camera; min-finder beats point to their MfExt (null on other streams), which lives
/// while the beat is in flight: in FrameData (the models' golden values) or in the producer's
/// MfRing.
struct Beat {
  std::uint32_t frame = 0;
  std::uint16_t x = 0, y = 0, g = 0;
  std::uint8_t sof = 0, eol = 0, eop = 0;
  std::array<std::uint8_t, 6> v{};
  const MfExt* mf = nullptr;
};

/// \brief Where a unit that computes its min-finder values keeps them for its beats in flight: a
/// ring as long as the beats its output can hold (the largest FIFO it feeds plus its registers),
/// so a value is overwritten only after its beat has been taken (consumers read it when they pop).
class MfRing {
 public:
  /// capacity: beats that can be in flight at once (>= 1).
  void reserve(std::size_t capacity) { ring_.assign(capacity, MfExt{}); }
  bool ready() const { return !ring_.empty(); }
  const MfExt* put(const MfExt& v) {
    ring_[next_] = v;
    const MfExt* p = &ring_[next_];
    next_ = next_ + 1 == ring_.size() ? 0 : next_ + 1;
    return p;
  }

 private:
  std::vector<MfExt> ring_;
  std::size_t next_ = 0;
};

/// \brief Golden data of the input frame (every simulated frame uses the same input). The golden
/// frame and the sub-range results come from the streaming matcher (sm::match over the table
/// source), equal to composing gc_remap, sad, ssad and min_find; the SAD and SSAD volumes of small
/// frames (for the Verilated wrappers' checks) from those unit functions themselves. Boards with
/// the same input may share one FrameData: want_subrange() and prepare() are thread-safe.
class FrameData {
 public:
  /// config: the front end's kernel and compressor and the params (config.table is not used);
  /// table: the geometry table, e.g. the rectified rig's ShiftSource (never materialised).
  FrameData(const PipelineConfig& config, std::shared_ptr<const GcSource> table,
            const std::vector<GreyImage>& grey);
  /// The reference form: config.table materialised (config().table keeps it).
  FrameData(PipelineConfig config, const std::vector<GreyImage>& grey);
  /// One frame's configuration on the same input (docs/pipeline.md "Per-frame configuration"):
  /// the region's golden data (width() x height(), disparities() = fc.planes), matched from the
  /// full-size codes of `full` through its table; codes() and grey() are full's (shared). No
  /// volumes (the Verilated wrappers do not run a schedule).
  FrameData(const FrameData& full, const FrameConfig& fc);
  FrameData(const FrameData&) = delete;
  FrameData& operator=(const FrameData&) = delete;

  const PipelineConfig& config() const { return config_; }
  const GcSource& table() const { return *table_; }
  int width() const { return config_.params.width; }
  int height() const { return config_.params.height; }
  int cameras() const { return config_.params.num_cameras; }
  int disparities() const { return config_.params.disparities; }
  const std::vector<GreyImage>& grey() const { return *grey_; }
  /// The epipolar step of every camera c >= 1 (at c - 1) a frame configuration's row offsets move
  /// along (make_frame_data: from the rig's baselines); empty: offsets move nothing.
  const std::vector<EpiStep>& epi_steps() const { return epi_steps_; }
  void set_epi_steps(std::vector<EpiStep> steps) { epi_steps_ = std::move(steps); }
  const std::vector<GreyImage>& codes() const { return *codes_; }
  /// The full-range golden result (run_pipeline on the same input).
  const Image<MinFindOut>& golden() const { return golden_; }

  /// Registers a sub-range; prepare() then computes the results of all registered sub-ranges
  /// (each once, however many boards share the FrameData).
  void want_subrange(int d0, int d1);
  void prepare();
  /// Sub-range result at pixel (x, y) (full-image SSAD, valid for every row of a stripe's core).
  const MfExt& sub(int d0, int d1, int x, int y) const { return sub_image(d0, d1).at(x, y); }
  /// The prepared sub-range's results; the reference stays valid while the FrameData lives (the
  /// models keep it: looking it up takes the lock).
  const Image<MfExt>& sub_image(int d0, int d1) const;

  // ---- values for the Verilated wrappers (small frames only: keep_volume)
  std::uint8_t base_sample(int x, int y) const;
  std::uint8_t sample(int camera, int d, int x, int y) const;
  std::uint16_t sad(int d, int x, int y) const;
  /// Golden SSAD of the full image.
  std::uint32_t ssad(int d, int x, int y) const;
  bool has_volume() const { return !ssad_.empty(); }

 private:
  /// The sub-range's result from three matcher runs: [d0, d1), d0 alone and d1 - 1 alone.
  Image<MfExt> subrange(int d0, int d1) const;
  /// The golden frame, the codes, the base samples and (small frames) the volumes.
  void init();
  /// The SAD / SSAD volumes and the sample planes by the unit functions (small frames only).
  void keep_volumes();

  /// The match stage of planes [first, first + count) of this data's range (golden, sub-ranges).
  Image<MinFindOut> run_range(int first, int count) const;

  PipelineConfig config_;
  std::shared_ptr<const GcSource> table_;
  std::optional<FrameConfig> frame_;  ///< a frame configuration's data: its configuration
  PipelineParams full_params_;        ///< the whole image's parameters (the table's shape)
  std::vector<EpiStep> epi_steps_;
  int threads_ = 1;
  mutable std::mutex mutex_;  ///< guards wanted_ and sub_
  /// The whole images and their codes, shared with the frame configurations' data made from it.
  std::shared_ptr<const std::vector<GreyImage>> grey_, codes_;
  Image<MinFindOut> golden_;
  GreyImage base_;
  std::vector<std::pair<int, int>> wanted_;
  std::map<std::pair<int, int>, std::unique_ptr<const Image<MfExt>>> sub_;
  std::vector<GreyImage> samples_;          // per d (N - 1) + camera - 1, when small
  std::vector<Image<std::uint16_t>> sad_;   // per d, when small
  std::vector<Image<std::uint32_t>> ssad_;  // per d, when small
};

}  // namespace sm::board
