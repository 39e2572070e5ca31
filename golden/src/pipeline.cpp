// SPDX-License-Identifier: MIT
// The whole pipeline: digitizer -> LoG -> compressor per camera, then the match stage.
#include <algorithm>
#include <chrono>
#include <string>

#include "check.hpp"
#include "rows.hpp"
#include "sm/golden/pipeline.hpp"
#include "sm/golden/frame_config.hpp"
#include "sm/golden/table_source.hpp"

namespace sm {

namespace {

/// \brief How the front end shares its work: every camera in `bands` row bands, thread t takes
/// band t of every camera.
struct FrontWork {
  int cameras = 0, bands = 1, height = 0;
  /// Calls fn(camera, y0, y1) for band t of every camera.
  template <typename Fn>
  void share(int t, const Fn& fn) const {
    for (int c = 0; c < cameras; ++c) {
      fn(c, detail::band_start(height, t, bands), detail::band_start(height, t + 1, bands));
    }
  }
};

/// The grey images of the run: the input itself when it is grey, else digitised (rows split
/// between the threads).
const std::vector<GreyImage>& grey_of(const std::vector<GreyImage>& cams, const FrontWork& /*w*/,
                                      std::vector<GreyImage>& /*store*/) {
  return cams;
}
const std::vector<GreyImage>& grey_of(const std::vector<RgbImage>& cams, const FrontWork& work,
                                      std::vector<GreyImage>& store) {
  store.assign(cams.size(), GreyImage(cams[0].width(), cams[0].height()));
  detail::parallel_bands(work.bands, [&](int t) {
    work.share(t, [&](int c, int y0, int y1) {
      detail::digitize_rows(cams[static_cast<std::size_t>(c)], store[static_cast<std::size_t>(c)],
                            y0, y1);
    });
  });
  return store;
}

/// Digitizer, LoG and compressor of every camera, each camera in one row band per thread (all
/// digitizer bands first, then LoG and compressor: a LoG band reads rows around its own).
template <typename Px>
std::vector<GreyImage> front(const PipelineConfig& config, const std::vector<Image<Px>>& cams,
                             int threads, PipelineTrace* trace) {
  const int n = static_cast<int>(cams.size());
  const int w = cams[0].width();
  const int h = cams[0].height();
  FrontWork work;
  work.cameras = n;
  work.height = h;
  work.bands = std::max(1, std::min(threads, h));
  std::vector<GreyImage> store;
  const std::vector<GreyImage>& grey = grey_of(cams, work, store);
  std::vector<Image<std::int32_t>> responses(static_cast<std::size_t>(n),
                                             Image<std::int32_t>(w, h));
  std::vector<GreyImage> codes(static_cast<std::size_t>(n), GreyImage(w, h));
  detail::parallel_bands(work.bands, [&](int t) {
    work.share(t, [&](int c, int y0, int y1) {
      const auto i = static_cast<std::size_t>(c);
      detail::log_convolve_rows(grey[i], config.kernel, y0, y1, responses[i]);
      detail::compress_rows(responses[i], config.compress, y0, y1, codes[i]);
    });
  });
  if (trace != nullptr) {
    trace->response = std::move(responses);
    if (store.empty()) {
      trace->grey = grey;
    } else {
      trace->grey = std::move(store);
    }
  }
  return codes;
}

/// The camera count and size must be the configuration's.
template <typename Px>
void check_inputs(const PipelineParams& p, const std::vector<Image<Px>>& cams) {
  detail::check_cameras(cams);
  detail::check_range("cameras", static_cast<int>(cams.size()), p.num_cameras, p.num_cameras);
  if (!cams[0].same_size(p.width, p.height)) {
    throw std::invalid_argument("camera images are " + std::to_string(cams[0].width()) + "x" +
                                std::to_string(cams[0].height()) + " but the configuration is " +
                                std::to_string(p.width) + "x" + std::to_string(p.height));
  }
}

template <typename Px>
Image<MinFindOut> run_front_match(const PipelineConfig& config, const GcSource& source,
                                  const std::vector<Image<Px>>& cams, int threads,
                                  PipelineTrace* trace, const FrameConfig* fc = nullptr) {
  check_threads(threads);
  check_inputs(config.params, cams);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::vector<GreyImage> codes = front(config, cams, threads, trace);
  const auto t1 = Clock::now();
  Image<MinFindOut> out = fc != nullptr ? match_frame(config.params, source, codes, *fc, threads)
                                        : match(config.params, source, codes, threads);
  const auto t2 = Clock::now();
  if (trace != nullptr) {
    trace->front_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    trace->match_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
    trace->codes = std::move(codes);
  }
  return out;
}

}  // namespace

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const std::vector<RgbImage>& cameras,
                               PipelineTrace* trace) {
  return run_pipeline(config, FullTableSource(&config.table), cameras, 1, trace);
}

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const std::vector<GreyImage>& cameras,
                               PipelineTrace* trace) {
  return run_pipeline(config, FullTableSource(&config.table), cameras, 1, trace);
}

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const GcSource& source,
                               const std::vector<RgbImage>& cameras, int threads,
                               PipelineTrace* trace) {
  return run_front_match(config, source, cameras, threads, trace);
}

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const GcSource& source,
                               const std::vector<GreyImage>& cameras, int threads,
                               PipelineTrace* trace) {
  return run_front_match(config, source, cameras, threads, trace);
}

Image<MinFindOut> run_pipeline(const PipelineConfig& config, const GcSource& source,
                               const std::vector<RgbImage>& cameras, const FrameConfig& fc,
                               int threads, PipelineTrace* trace) {
  return run_front_match(config, source, cameras, threads, trace, &fc);
}

}  // namespace sm
