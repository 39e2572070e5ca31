// SPDX-License-Identifier: MIT
// Internal to the golden model: the front-end stages over a range of rows (what the public unit
// functions compute, split so that threads can share a camera) and the band runner of the threads.
#pragma once

#include <cstdint>
#include <exception>
#include <thread>
#include <vector>

#include "sm/golden/pipeline.hpp"

namespace sm::detail {

/// The camera count (2..6) and sizes (each the base camera's, 1..max) of a run's inputs.
void check_cameras(const std::vector<RgbImage>& cameras);
void check_cameras(const std::vector<GreyImage>& cameras);

/// Rows [y0, y1) of digitize(): out (the input's size) gets the grey of those rows.
void digitize_rows(const RgbImage& in, GreyImage& out, int y0, int y1);
/// Rows [y0, y1) of log_convolve(in, kernel) into out (the input's size).
void log_convolve_rows(const GreyImage& in, const LogKernel& kernel, int y0, int y1,
                       Image<std::int32_t>& out);
/// Rows [y0, y1) of compress(response, table) into out (the response's size).
void compress_rows(const Image<std::int32_t>& response, const CompressTable& table, int y0, int y1,
                   GreyImage& out);

/// First row of band i of n over h rows (bands of nearly equal height; band n starts at h).
inline int band_start(int h, int i, int n) { return static_cast<int>(std::int64_t{h} * i / n); }

/// Runs fn(i) for i = 0..n-1, i = 0 on this thread and each other i on a thread of its own;
/// rethrows the first exception once every call has returned.
template <typename Fn>
void parallel_bands(int n, const Fn& fn) {
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
  auto guarded = [&](int i) {
    try {
      fn(i);
    } catch (...) {
      errors[static_cast<std::size_t>(i)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < n; ++i) pool.emplace_back(guarded, i);
  guarded(0);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace sm::detail
