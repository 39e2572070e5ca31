// SPDX-License-Identifier: MIT
// Per-frame configuration of the gc: region, plane range and row offsets (docs/pipeline.md
// "Per-frame configuration").
#include "sm/golden/frame_config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "check.hpp"

namespace sm {

std::int16_t epi_step_of(double b, const char* field) {
  if (!std::isfinite(b) || !(std::abs(b) < 8.0)) {
    std::ostringstream os;
    os << field << " = " << b << " must be finite and within (-8, 8) for a Q4.12 epipolar step";
    throw std::invalid_argument(os.str());
  }
  const long q = std::lround(b * (1 << kEpiStepFracBits));
  return static_cast<std::int16_t>(std::clamp<long>(q, -32768, 32767));
}

FrameConfig FrameConfig::whole(int width, int height, int disparities) {
  FrameConfig fc;
  fc.width = width;
  fc.height = height;
  fc.planes = disparities;
  return fc;
}

void FrameConfig::validate(int image_width, int image_height, int disparities, int cameras) const {
  detail::check_range("frame x0", x0, 0, image_width - 1);
  detail::check_range("frame y0", y0, 0, image_height - 1);
  detail::check_range("frame width", width, 1, image_width - x0, " (x0 + width <= image width)");
  detail::check_range("frame height", height, 1, image_height - y0,
                      " (y0 + height <= image height)");
  detail::check_range("frame first plane", first, 0, disparities - 1);
  detail::check_range("frame planes", planes, 1, disparities - first,
                      " (first + planes <= table disparities)");
  if (!row_offset16.empty()) {
    detail::check_range("frame row offsets", row_offset16.size(),
                        static_cast<std::size_t>(image_height),
                        static_cast<std::size_t>(image_height), " (one per image row)");
    for (std::size_t y = 0; y < row_offset16.size(); ++y) {
      if (row_offset16[y] < 0 || row_offset16[y] > kMaxRowOffset16) {
        throw std::invalid_argument("frame row offset of row " + std::to_string(y) + " = " +
                                    std::to_string(row_offset16[y]) +
                                    " (1/16 px) is out of range [0, " +
                                    std::to_string(kMaxRowOffset16) + "]");
      }
    }
  }
  if (!steps.empty()) {
    detail::check_range("frame epipolar steps", steps.size(), static_cast<std::size_t>(cameras - 1),
                        static_cast<std::size_t>(cameras - 1), " (one per camera after the base)");
  }
}

bool FrameConfig::is_whole(int image_width, int image_height, int disparities) const {
  const bool no_offset =
      std::all_of(row_offset16.begin(), row_offset16.end(), [](std::int32_t v) { return v == 0; });
  return whole_region(image_width, image_height) && first == 0 && planes == disparities &&
         no_offset;
}

std::string FrameConfig::key() const {
  std::ostringstream os;
  os << "region " << x0 << "," << y0 << "," << width << "x" << height << " planes " << first << "+"
     << planes << " offsets";
  for (std::int32_t v : row_offset16) os << " " << v;
  os << " steps";
  for (const EpiStep& s : steps) os << " " << s.ex << "," << s.ey;
  return os.str();
}

// ---------------------------------------------------------------- the region's view
FrameSource::FrameSource(const GcSource& source, const FrameConfig& fc) : src_(source), fc_(fc) {
  fc.validate(source.width(), source.height(), source.disparities(), source.num_cameras());
}

GcRow FrameSource::row(int camera, int d, int y, GcScratch& scratch) const {
  const int yi = fc_.y0 + y;
  GcRow r = src_.row(camera, camera == 0 ? 0 : fc_.first + d, yi, scratch);
  const std::int32_t off = camera == 0 ? 0 : fc_.offset16(yi);
  const EpiStep st = camera == 0 ? EpiStep{} : fc_.step(camera);
  const std::int32_t sx = epi_shift(off, st.ex), sy = epi_shift(off, st.ey);
  if (r.shift) {  // entry of region column i: x16 + 16 (x0 + i) - sx
    r.x16 += limits::kSubpix * fc_.x0 - sx;
    r.y16 -= sy;
    return r;
  }
  if (fc_.x0 == 0 && sx == 0 && sy == 0) return r;  // the source's own entries
  // Explicit entries moved and clamped into the image (the sampler clamps again: idempotent).
  const std::int32_t xmax = (src_.width() - 1) * limits::kSubpix;
  const std::int32_t ymax = (src_.height() - 1) * limits::kSubpix;
  const GcEntry* e = r.entries + fc_.x0;
  std::vector<GcEntry>& out = scratch.moved;
  out.resize(static_cast<std::size_t>(fc_.width));
  for (int i = 0; i < fc_.width; ++i) {
    out[static_cast<std::size_t>(i)] =
        GcEntry{static_cast<std::int16_t>(std::clamp(std::int32_t{e[i].x16} - sx, 0, xmax)),
                static_cast<std::int16_t>(std::clamp(std::int32_t{e[i].y16} - sy, 0, ymax))};
  }
  GcRow m;
  m.entries = out.data();
  return m;
}

namespace {

PipelineParams region_params(const PipelineParams& full, const FrameConfig& fc) {
  PipelineParams p = full;
  p.width = fc.width;
  p.height = fc.height;
  p.disparities = fc.planes;
  return p;
}

void check_frame_inputs(const PipelineParams& full, const GcSource& source,
                        const std::vector<GreyImage>& codes, const FrameConfig& fc) {
  full.validate();
  if (source.width() != full.width || source.height() != full.height ||
      source.disparities() != full.disparities || source.num_cameras() != full.num_cameras) {
    throw std::invalid_argument(
        "table " + std::to_string(source.width()) + "x" + std::to_string(source.height()) + ", " +
        std::to_string(source.disparities()) + " disparities does not match the pipeline's " +
        std::to_string(full.width) + "x" + std::to_string(full.height) + ", " +
        std::to_string(full.disparities));
  }
  detail::check_range("code images", codes.size(), static_cast<std::size_t>(full.num_cameras),
                      static_cast<std::size_t>(full.num_cameras));
  for (std::size_t c = 0; c < codes.size(); ++c) {
    if (codes[c].width() != full.width || codes[c].height() != full.height) {
      throw std::invalid_argument("code image of camera " + std::to_string(c) +
                                  " does not match the configured size");
    }
  }
  fc.validate(full.width, full.height, full.disparities, full.num_cameras);
}

}  // namespace

Image<MinFindOut> match_frame(const PipelineParams& full, const GcSource& source,
                              const std::vector<GreyImage>& codes, const FrameConfig& fc,
                              int threads) {
  check_threads(threads);
  check_frame_inputs(full, source, codes, fc);
  const FrameSource view(source, fc);
  const std::vector<RowSampler> samplers(codes.begin(), codes.end());
  return match_sampled(region_params(full, fc), view, samplers, threads);
}

std::vector<std::vector<GreyImage>> frame_samples(const GcSource& source,
                                                  const std::vector<GreyImage>& codes,
                                                  const FrameConfig& fc) {
  fc.validate(source.width(), source.height(), source.disparities(), source.num_cameras());
  std::vector<std::vector<GreyImage>> out(static_cast<std::size_t>(source.num_cameras()));
  for (int c = 0; c < source.num_cameras(); ++c) {
    GcScratch scratch;  // one per camera: a source may cache by (segment, row) only
    const GreyImage& q = codes[static_cast<std::size_t>(c)];
    const int planes = c == 0 ? 1 : fc.planes;
    for (int k = 0; k < planes; ++k) {
      GreyImage img(fc.width, fc.height);
      for (int j = 0; j < fc.height; ++j) {
        const int y = fc.y0 + j;
        const GcRow r = source.row(c, c == 0 ? 0 : fc.first + k, y, scratch);
        const std::int32_t off = c == 0 ? 0 : fc.offset16(y);
        const EpiStep st = c == 0 ? EpiStep{} : fc.step(c);
        const std::int32_t sx = epi_shift(off, st.ex), sy = epi_shift(off, st.ey);
        for (int i = 0; i < fc.width; ++i) {
          const int x = fc.x0 + i;
          const std::int32_t ex = r.shift ? r.x16 + limits::kSubpix * x : r.entries[x].x16;
          const std::int32_t ey = r.shift ? r.y16 : r.entries[x].y16;
          // gc_sample clamps into the image; pre-clamp the moved coordinate into int16 first.
          const std::int32_t lim = 32767;
          img.at(i, j) =
              gc_sample(q, GcEntry{static_cast<std::int16_t>(std::clamp(ex - sx, -lim, lim)),
                                   static_cast<std::int16_t>(std::clamp(ey - sy, -lim, lim))});
        }
      }
      out[static_cast<std::size_t>(c)].push_back(std::move(img));
    }
  }
  return out;
}

Image<MinFindOut> match_frame_reference(const PipelineParams& full, const GcSource& source,
                                        const std::vector<GreyImage>& codes,
                                        const FrameConfig& fc) {
  check_frame_inputs(full, source, codes, fc);
  const auto s = frame_samples(source, codes, fc);
  std::vector<std::vector<GreyImage>> others(static_cast<std::size_t>(fc.planes));
  for (int k = 0; k < fc.planes; ++k) {
    for (int c = 1; c < full.num_cameras; ++c) {
      others[static_cast<std::size_t>(k)].push_back(s[static_cast<std::size_t>(c)][k]);
    }
  }
  return compose_match(s[0][0], others, full.window);
}

}  // namespace sm
