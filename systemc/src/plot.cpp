// SPDX-License-Identifier: MIT
// Sweep plot: see plot.hpp.
#include "sm/board/plot.hpp"

#include <algorithm>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "sm/sw/io.hpp"

namespace sm::board {

void write_sweep_plot(const std::string& path, const std::string& title, const std::string& xlabel,
                      const std::vector<SweepPoint>& pts) {
  const int Wd = 900, Ht = 560, L = 90, R = 90, T = 60, B = 80;
  cv::Mat img(Ht, Wd, CV_8UC3, cv::Scalar(255, 255, 255));
  const int pw = Wd - L - R, ph = Ht - T - B;
  double fmax = 1, mmax = 1;
  for (const auto& p : pts) {
    fmax = std::max({fmax, p.fps, p.ideal_fps});
    mmax = std::max(mmax, p.mpds);
  }
  fmax *= 1.1;
  mmax *= 1.1;
  const int n = static_cast<int>(pts.size());
  auto X = [&](int i) { return L + (n <= 1 ? pw / 2 : pw * i / (n - 1)); };
  auto Yf = [&](double v) { return T + ph - static_cast<int>(ph * v / fmax); };
  auto Ym = [&](double v) { return T + ph - static_cast<int>(ph * v / mmax); };
  const cv::Scalar black(0, 0, 0), blue(200, 80, 0), red(0, 0, 200), grey(150, 150, 150);
  cv::rectangle(img, {L, T}, {L + pw, T + ph}, black, 1);
  char buf[64];
  for (int k = 0; k <= 5; ++k) {
    const double vf = fmax * k / 5, vm = mmax * k / 5;
    const int y = T + ph - ph * k / 5;
    cv::line(img, {L, y}, {L + pw, y}, cv::Scalar(230, 230, 230), 1);
    std::snprintf(buf, sizeof buf, "%.0f", vf);
    cv::putText(img, buf, {8, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, blue, 1, cv::LINE_AA);
    std::snprintf(buf, sizeof buf, "%.0f", vm);
    cv::putText(img, buf, {L + pw + 8, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, red, 1, cv::LINE_AA);
  }
  for (int i = 0; i < n; ++i) {
    cv::putText(img, pts[static_cast<std::size_t>(i)].label, {X(i) - 20, T + ph + 22},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    if (i > 0) {
      const auto& a = pts[static_cast<std::size_t>(i - 1)];
      const auto& b = pts[static_cast<std::size_t>(i)];
      cv::line(img, {X(i - 1), Ym(a.mpds)}, {X(i), Ym(b.mpds)}, red, 1, cv::LINE_AA);
      cv::line(img, {X(i - 1), Yf(a.fps)}, {X(i), Yf(b.fps)}, blue, 3, cv::LINE_AA);
      // the ideal bound, dashed
      for (int s = 0; s < 10; s += 2) {
        const double t0 = s / 10.0, t1 = (s + 1) / 10.0;
        auto lerp = [&](double t, int x0, int x1) { return static_cast<int>(x0 + t * (x1 - x0)); };
        cv::line(img, {lerp(t0, X(i - 1), X(i)), lerp(t0, Yf(a.ideal_fps), Yf(b.ideal_fps))},
                 {lerp(t1, X(i - 1), X(i)), lerp(t1, Yf(a.ideal_fps), Yf(b.ideal_fps))}, grey, 1,
                 cv::LINE_AA);
      }
    }
    const int ym = Ym(pts[static_cast<std::size_t>(i)].mpds);
    cv::rectangle(img, {X(i) - 7, ym - 7}, {X(i) + 7, ym + 7}, red, 1, cv::LINE_AA);
    cv::circle(img, {X(i), Yf(pts[static_cast<std::size_t>(i)].fps)}, 5, blue, -1, cv::LINE_AA);
  }
  cv::putText(img, title, {L, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, xlabel, {L + pw / 2 - 60, Ht - 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(img, "frames/s (blue; ideal dashed)", {L, T - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, blue,
              1, cv::LINE_AA);
  cv::putText(img, "Mpds/s (red squares)", {L + pw - 100, T - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, red, 1,
              cv::LINE_AA);
  io::write_png(path, img);
}

}  // namespace sm::board
