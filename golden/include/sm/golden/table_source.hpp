// SPDX-License-Identifier: MIT
// Bounded geometry-compensation tables: the match stage reads the table one row (camera, plane,
// base row) at a time, so it never needs the whole W x H x D x (N - 1) table in memory. Three
// sources give the same rows: the materialised full table (the reference), a rectified rig's
// per-plane shifts (entries computed from the baselines), and a compact table expanded row by row
// with the fixed point of sm::compact::expand. docs/pipeline.md ("Bounded tables") states why each
// gives exactly the samples of its full table.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "sm/golden/compact.hpp"
#include "sm/golden/pipeline.hpp"

namespace sm {

/// \brief One row of table entries of one camera and plane: either a pure shift (entry x is
/// (x16 + 16 x, y16), possibly outside the kGcMargin band: sampling clamps into the image first,
/// so the band's saturation never changes a sample) or explicit entries.
struct GcRow {
  bool shift = false;
  int x16 = 0;
  int y16 = 0;
  const GcEntry* entries = nullptr;  ///< width entries when !shift
};

/// \brief Per-worker scratch a source may fill (one per camera and thread; reused across rows).
struct GcScratch {
  std::vector<GcEntry> entries;
  std::vector<compact::Sample> samples;
  std::vector<GcEntry> moved;  ///< FrameSource: a region's entries moved by the row offset
  int segment = -1;            ///< key of the cached samples: segment and base row
  int y = -1;
};

/// \brief Where the geometry-compensation rows come from. Thread-safe: row() only reads *this.
class GcSource {
 public:
  virtual ~GcSource() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual int num_cameras() const = 0;
  virtual int disparities() const = 0;
  /// Row y of plane (camera, d) (d ignored for camera 0); may use `scratch` for its entries.
  virtual GcRow row(int camera, int d, int y, GcScratch& scratch) const = 0;
  /// Bytes the source holds (the table's share of the peak memory).
  virtual std::uint64_t bytes() const = 0;
  /// Throws std::invalid_argument naming the bad entry or node.
  virtual void validate() const = 0;
};

/// \brief The materialised full table (the reference form), owned or borrowed.
class FullTableSource : public GcSource {
 public:
  explicit FullTableSource(GcTable table)
      : owned_(std::make_shared<const GcTable>(std::move(table))), table_(owned_.get()) {}
  /// Borrows *table, which must outlive the source.
  explicit FullTableSource(const GcTable* table) : table_(table) {}
  int width() const override { return table_->width(); }
  int height() const override { return table_->height(); }
  int num_cameras() const override { return table_->num_cameras(); }
  int disparities() const override { return table_->disparities(); }
  GcRow row(int camera, int d, int y, GcScratch& scratch) const override;
  std::uint64_t bytes() const override;
  void validate() const override { table_->validate(); }
  const GcTable& table() const { return *table_; }

 private:
  std::shared_ptr<const GcTable> owned_;
  const GcTable* table_;
};

/// \brief A rectified rig: camera c at plane k is the base shifted by (-dx16, -dy16) in 1/16 px,
/// i.e. entry (16 x - dx16, 16 y - dy16), the full table's entry before its band saturation.
class ShiftSource : public GcSource {
 public:
  /// dx16[(c - 1) D + k], dy16 likewise, for c = 1..cameras-1, k = 0..D-1; |offset| <= 2^20.
  ShiftSource(int width, int height, int cameras, int disparities, std::vector<std::int32_t> dx16,
              std::vector<std::int32_t> dy16);
  int width() const override { return width_; }
  int height() const override { return height_; }
  int num_cameras() const override { return cameras_; }
  int disparities() const override { return disparities_; }
  GcRow row(int camera, int d, int y, GcScratch& scratch) const override;
  std::uint64_t bytes() const override { return 8u * dx16_.size(); }
  void validate() const override {}
  /// The full table this source stands for (entries saturated into the band as rectified_table).
  GcTable materialise() const;

 private:
  int width_, height_, cameras_, disparities_;
  std::vector<std::int32_t> dx16_, dy16_;
};

/// \brief A compact table expanded row by row, bit-exact with sm::compact::expand.
class CompactSource : public GcSource {
 public:
  /// Validates the table.
  explicit CompactSource(compact::CompactTable table);
  int width() const override { return table_.width(); }
  int height() const override { return table_.height(); }
  int num_cameras() const override { return table_.num_cameras(); }
  int disparities() const override { return table_.disparities(); }
  GcRow row(int camera, int d, int y, GcScratch& scratch) const override;
  std::uint64_t bytes() const override { return table_.bytes(); }
  void validate() const override { table_.validate(); }

 private:
  compact::CompactTable table_;
};

/// Samples of one camera's code image, one table row at a time: pure-shift rows (given as such or
/// detected among explicit entries) take a vectorised path, any other row the per-pixel path; both
/// equal gc_sample() exactly (tests compare them).
class RowSampler {
 public:
  explicit RowSampler(const GreyImage& codes);
  /// out[x] = gc_sample(codes, entry x of the row), x = 0..width-1.
  void sample(const GcRow& row, std::uint8_t* out) const;
  /// The same for n entries (a row of a region narrower than the image, FrameSource), n >= 1.
  void sample(const GcRow& row, std::uint8_t* out, int n) const;

 private:
  void sample_shift(int x16, int y16, std::uint8_t* out, int n) const;
  std::uint8_t one(int x16, int y16) const;

  int w_, h_, pw_;
  std::vector<std::uint8_t> padded_;
};

/// The match stage (as match()) reading its table from `source`, rows split into `threads` bands
/// (1..256) run in parallel; the result does not depend on the thread count.
Image<MinFindOut> match(const PipelineParams& params, const GcSource& source,
                        const std::vector<GreyImage>& codes, int threads = 1);

/// The match stage of `p` (its size and disparities those of `source`) with samplers of code images
/// at least as large (a region of them, FrameSource); the caller validates. threads 1..256.
Image<MinFindOut> match_sampled(const PipelineParams& p, const GcSource& source,
                                const std::vector<RowSampler>& samplers, int threads);

/// The whole pipeline (as run_pipeline()) with the table from `source` and `threads` threads for
/// the match stage (the front end runs its cameras in parallel too).
Image<MinFindOut> run_pipeline(const PipelineConfig& config, const GcSource& source,
                               const std::vector<RgbImage>& cameras, int threads,
                               PipelineTrace* trace = nullptr);
Image<MinFindOut> run_pipeline(const PipelineConfig& config, const GcSource& source,
                               const std::vector<GreyImage>& cameras, int threads,
                               PipelineTrace* trace = nullptr);

/// Throws std::invalid_argument "threads = N is out of range [1, 256]" unless 1 <= n <= 256.
void check_threads(int threads);
inline constexpr int kMaxThreads = 256;

}  // namespace sm
