// SPDX-License-Identifier: MIT
// The road profile in v-disparity and the DSP's row-offset loop (road_profile.hpp).
#include "sm/sw/road_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sm/golden/limits.hpp"
#include "sm/sw/text.hpp"

namespace sm::road {

namespace {

using text::num;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBinPx = 0.25;    // histogram bin of a row's disparities
constexpr double kClipPx = 1.0;    // a peak this close to the lowest plane is clipped
constexpr double kInlierPx = 1.5;  // line fit: rows farther off are rejected
constexpr int kFitRounds = 3;      // refits of the line as it grows
constexpr int kBreakRows = 3;      // consecutive measured rows off the line end it
/// Going up the image the road gets farther: a row's peak more than this nearer than the road
/// below it is something standing on the road (kProfileStepPx of the profile detector: what is
/// that much nearer than the road is an obstacle there).
constexpr double kRisePx = 1.0;
constexpr double kMaxShiftRows = 200;  // largest predicted horizon move per frame (4 deg at f 3500)

void check_range(const std::string& field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    throw std::invalid_argument(field + " = " + num(v) + " is out of range [" + num(lo) + ", " +
                                num(hi) + "]");
  }
}

/// The road disparity of row y, or NaN: the peak of the histogram of the row's confident
/// disparities (with its neighbour bins) when it holds min_fraction of them.
double row_peak(const Image<float>& disp, const Image<float>& conf, int y,
                const ProfileOptions& opt, std::vector<int>& hist) {
  std::fill(hist.begin(), hist.end(), 0);
  int votes = 0;
  for (int x = 0; x < disp.width(); ++x) {
    const float d = disp.at(x, y);
    if (!(d >= 0) || !(conf.at(x, y) >= opt.min_confidence)) continue;
    const auto b = static_cast<std::size_t>(std::min<double>(d / kBinPx, hist.size() - 1.0));
    ++hist[b];
    ++votes;
  }
  if (votes < opt.min_votes) return kNaN;
  std::size_t best = 0;
  int best_count = -1;
  for (std::size_t b = 0; b < hist.size(); ++b) {
    const int c = hist[b] + (b > 0 ? hist[b - 1] : 0) + (b + 1 < hist.size() ? hist[b + 1] : 0);
    if (c > best_count) {
      best_count = c;
      best = b;
    }
  }
  if (best_count < opt.min_fraction * votes) return kNaN;
  double sum = 0.0;
  int n = 0;
  for (int x = 0; x < disp.width(); ++x) {
    const float d = disp.at(x, y);
    if (!(d >= 0) || !(conf.at(x, y) >= opt.min_confidence)) continue;
    const double b = std::min<double>(d / kBinPx, hist.size() - 1.0);
    if (std::abs(std::floor(b) - static_cast<double>(best)) <= 1) {
      sum += d;
      ++n;
    }
  }
  return sum / n;
}

/// Median over a window of `w` measured rows, narrowed near the ends so that it stays centred
/// (NaN rows skipped and kept NaN).
std::vector<double> median_rows(const std::vector<double>& v, int w) {
  std::vector<int> idx;
  for (std::size_t y = 0; y < v.size(); ++y) {
    if (!std::isnan(v[y])) idx.push_back(static_cast<int>(y));
  }
  std::vector<double> out(v.size(), kNaN), win;
  const int n = static_cast<int>(idx.size());
  for (int i = 0; i < n; ++i) {
    win.clear();
    const int r = std::min({w / 2, i, n - 1 - i});  // symmetric: a straight line stays straight
    for (int j = i - r; j <= i + r; ++j) {
      win.push_back(v[static_cast<std::size_t>(idx[static_cast<std::size_t>(j)])]);
    }
    std::nth_element(win.begin(), win.begin() + static_cast<long>(win.size() / 2), win.end());
    out[static_cast<std::size_t>(idx[static_cast<std::size_t>(i)])] = win[win.size() / 2];
  }
  return out;
}

/// Least-squares line d = s y + c over the rows whose `use` flag is set; false when degenerate.
bool fit_line(const std::vector<double>& d, const std::vector<char>& use, double& s, double& c) {
  double n = 0, sy = 0, sd = 0, syy = 0, syd = 0;
  for (std::size_t y = 0; y < d.size(); ++y) {
    if (!use[y]) continue;
    const double yy = static_cast<double>(y);
    n += 1;
    sy += yy;
    sd += d[y];
    syy += yy * yy;
    syd += yy * d[y];
  }
  const double den = n * syy - sy * sy;
  if (n < 2 || !(std::abs(den) > 0)) return false;
  s = (n * syd - sy * sd) / den;
  c = (sd - s * sy) / n;
  return true;
}

/// \brief The near-road line d = s y + c and the rows it was fitted to.
struct NearLine {
  double s = 0.0, c = 0.0;
  int rows = 0;           ///< measured rows within kInlierPx of the line
  int top = 0;            ///< the highest of them
  std::vector<char> use;  ///< per row: one of them
};

/// The near-road line grown up from the bottom: fitted to the lowest `seed` measured rows, then
/// to every measured row from the bottom up to the first kBreakRows consecutive measured rows off
/// the line by more than kInlierPx (a grade change bends the profile away), refitted until the
/// rows no longer change (at most kFitRounds + 1 fits after the seed). On a level road it takes
/// every measured row; on a vertical curve the rows where one line holds.
NearLine near_line(const std::vector<double>& d, int seed) {
  NearLine l;
  const int h = static_cast<int>(d.size());
  l.use.assign(d.size(), 0);
  int n = 0;
  for (int y = h - 1; y >= 0 && n < seed; --y) {
    if (std::isnan(d[static_cast<std::size_t>(y)])) continue;
    l.use[static_cast<std::size_t>(y)] = 1;
    ++n;
  }
  if (n < 2) return l;
  for (int round = 0; round <= kFitRounds + 1; ++round) {
    if (!fit_line(d, l.use, l.s, l.c)) return NearLine{};
    std::vector<char> use(d.size(), 0);
    int off = 0;
    for (int y = h - 1; y >= 0 && off < kBreakRows; --y) {
      const double v = d[static_cast<std::size_t>(y)];
      if (std::isnan(v)) continue;
      const bool in = std::abs(v - (l.s * y + l.c)) <= kInlierPx;
      use[static_cast<std::size_t>(y)] = in;
      off = in ? 0 : off + 1;
    }
    if (use == l.use) break;
    l.use = std::move(use);
  }
  l.rows = static_cast<int>(std::count(l.use.begin(), l.use.end(), 1));
  l.top = static_cast<int>(std::find(l.use.begin(), l.use.end(), 1) - l.use.begin());
  return l;
}

/// The road above the near line, followed up row by row: a measured row is road when it is at
/// most kRisePx nearer than the road below it (farther is a grade: a sag's far side, the road
/// beyond a crest); a nearer peak is something standing on the road and is skipped. Rows between
/// road rows are joined linearly; above the highest road row the road carries on along the near
/// line's slope. Sets p.residual (the profile minus the near line) on every row.
void follow_up(Profile& p, const NearLine& line) {
  const int h = static_cast<int>(p.disp.size());
  auto at_line = [&](int y) { return line.s * y + line.c; };
  std::vector<double> road(p.disp.size(), kNaN);
  int bottom = h - 1;  // below the near line's lowest row the line carries on
  while (bottom > 0 && !line.use[static_cast<std::size_t>(bottom)]) --bottom;
  for (int y = bottom; y >= line.top; --y) {
    const auto i = static_cast<std::size_t>(y);
    road[i] = line.use[i] ? p.disp[i] : kNaN;
  }
  for (int y = bottom + 1; y < h; ++y) road[static_cast<std::size_t>(y)] = at_line(y);
  // the road above the line's top row is no nearer than the line there (the smoothed top row may
  // hold some of a wall standing on the road just above it)
  double last = std::min(p.disp[static_cast<std::size_t>(line.top)], at_line(line.top));
  road[static_cast<std::size_t>(line.top)] = last;
  int top = line.top;
  for (int y = line.top - 1; y >= 0; --y) {
    const double v = p.disp[static_cast<std::size_t>(y)];
    if (std::isnan(v) || v > last + kRisePx) continue;
    road[static_cast<std::size_t>(y)] = last = v;
    top = y;
  }
  int below = h;  // the nearest road row below the current one
  for (int y = h - 1; y >= top; --y) {
    const auto i = static_cast<std::size_t>(y);
    if (!std::isnan(road[i])) {
      below = y;
      continue;
    }
    int above = y - 1;
    while (std::isnan(road[static_cast<std::size_t>(above)])) --above;
    const double a = road[static_cast<std::size_t>(above)],
                 b = road[static_cast<std::size_t>(below)];
    road[i] = a + (b - a) * (y - above) / double(below - above);
  }
  p.top_row = top;
  for (int y = 0; y < h; ++y) {
    const auto i = static_cast<std::size_t>(y);
    p.residual[i] =
        y >= top ? road[i] - at_line(y) : road[static_cast<std::size_t>(top)] - at_line(top);
  }
}
}  // namespace

void ProfileOptions::validate() const {
  check_range("profile min_confidence", min_confidence, 0, 1);
  if (!(min_fraction > 0 && min_fraction <= 1)) {
    throw std::invalid_argument("profile min_fraction = " + num(min_fraction) +
                                " is out of range (0, 1]");
  }
  check_range("profile min_votes", min_votes, 1, 1e9);
  check_range("profile min_rows", min_rows, 2, 1e9);
  check_range("profile smooth_rows", smooth_rows, 1, 99);
  if (smooth_rows % 2 == 0) {
    throw std::invalid_argument("profile smooth_rows = " + std::to_string(smooth_rows) +
                                " is not odd");
  }
}

Profile estimate(const Image<float>& disp, const Image<float>& conf,
                 const std::vector<std::int32_t>& row_base16, int planes,
                 const ProfileOptions& opt) {
  opt.validate();
  if (!disp.same_size(conf)) {
    throw std::invalid_argument("road profile: confidence is " + std::to_string(conf.width()) +
                                "x" + std::to_string(conf.height()) + ", disparity " +
                                std::to_string(disp.width()) + "x" + std::to_string(disp.height()));
  }
  if (row_base16.size() != static_cast<std::size_t>(disp.height())) {
    throw std::invalid_argument("road profile: " + std::to_string(row_base16.size()) +
                                " row offsets for " + std::to_string(disp.height()) + " rows");
  }
  check_range("road profile planes", planes, limits::kMinDisparities, limits::kMaxDisparities);
  const auto h = static_cast<std::size_t>(disp.height());
  Profile p;
  p.disp.assign(h, kNaN);
  p.residual.assign(h, 0.0);
  std::vector<int> hist(static_cast<std::size_t>((2048 + planes) / kBinPx) + 1);
  for (std::size_t y = 0; y < h; ++y) {
    const double d = row_peak(disp, conf, static_cast<int>(y), opt, hist);
    if (std::isnan(d)) continue;
    if (d < row_base16[y] / double{limits::kSubpix} + kClipPx) {
      ++p.rows_clipped;
      continue;
    }
    p.disp[y] = d;
  }
  p.disp = median_rows(p.disp, opt.smooth_rows);
  const NearLine line = near_line(p.disp, opt.min_rows);
  p.rows_measured = line.rows;
  if (p.rows_measured < opt.min_rows) {
    p.reason = "road profile not found: " + std::to_string(p.rows_measured) +
               " rows measured on one line (" + std::to_string(opt.min_rows) + " needed), " +
               std::to_string(p.rows_clipped) + " rows on the lowest plane";
    return p;
  }
  if (!(line.s > 0)) {
    p.reason = "road profile not found: its disparity falls toward the bottom (" + num(line.s) +
               " px per row)";
    return p;
  }
  p.found = true;
  p.slope = line.s;
  p.horizon_row = -line.c / line.s;
  follow_up(p, line);
  return p;
}

std::vector<double> Profile::road_disparity() const {
  std::vector<double> out(disp.size(), kNaN);
  if (!found) return out;
  double run = 0.0;
  for (std::size_t y = 0; y < disp.size(); ++y) {
    run = std::max(run, slope * (static_cast<double>(y) - horizon_row) + residual[y]);
    if (run > 0) out[y] = run;
  }
  return out;
}

void TrackerOptions::validate() const {
  check_range("tracker planes", planes, limits::kMinDisparities, limits::kMaxDisparities);
  check_range("tracker below_px", below_px, 0, planes - 1);
  profile.validate();
}

std::string to_string(TrackState s) {
  switch (s) {
    case TrackState::kNominal: return "nominal";
    case TrackState::kTracking: return "tracking";
    case TrackState::kLost: return "lost";
  }
  return "?";
}

RoadTracker::RoadTracker(const obstacle::Geometry& geometry, int height, const TrackerOptions& opt)
    : geo_(geometry), height_(height), opt_(opt) {
  geo_.validate();
  opt_.validate();
  check_range("tracker height", height, 1, limits::kMaxHeight);
  set_level(geo_.cy, opt_.below_px);
}

void RoadTracker::set_level(double horizon_row, int below_px) {
  horizon_ = horizon_row;
  offsets_.assign(static_cast<std::size_t>(height_), 0);
  const double slope = geo_.baseline_m / geo_.camera_height_m;
  for (int y = 0; y < height_; ++y) {
    const double base = std::clamp(slope * (y - horizon_row) - below_px, 0.0, 2048.0 - opt_.planes);
    offsets_[static_cast<std::size_t>(y)] =
        static_cast<std::int32_t>(std::lround(limits::kSubpix * base));
  }
}

obstacle::Geometry RoadTracker::geometry() const {
  obstacle::Geometry g = geo_;
  if (state_ == TrackState::kTracking) g.cy = horizon_;
  return g;
}

const Profile& RoadTracker::update(const Image<float>& disp, const Image<float>& conf) {
  if (disp.height() != height_) {
    throw std::invalid_argument("road tracker: a frame of " + std::to_string(disp.height()) +
                                " rows, the tracker has " + std::to_string(height_));
  }
  return update(estimate(disp, conf, offsets_, opt_.planes, opt_.profile));
}

const Profile& RoadTracker::update(Profile profile) {
  if (profile.disp.size() != static_cast<std::size_t>(height_)) {
    throw std::invalid_argument("road tracker: a profile of " +
                                std::to_string(profile.disp.size()) + " rows, the tracker has " +
                                std::to_string(height_));
  }
  last_ = std::move(profile);
  if (!last_.found) {
    state_ = TrackState::kLost;
    have_prev_ = false;
    set_level(geo_.cy, opt_.planes / 2);  // widest margin on both sides of the level road
    return last_;
  }
  // Constant-velocity prediction of the horizon (the pitch) one frame ahead.
  const double measured = last_.horizon_row;
  const double move =
      have_prev_ ? std::clamp(measured - prev_horizon_, -kMaxShiftRows, kMaxShiftRows) : 0.0;
  prev_horizon_ = measured;
  have_prev_ = true;
  horizon_ = measured + move;
  state_ = TrackState::kTracking;
  const auto shift = static_cast<long>(std::lround(move));
  for (int y = 0; y < height_; ++y) {
    const long src = y - shift;
    const double r =
        src >= 0 && src < height_ ? last_.residual[static_cast<std::size_t>(src)] : 0.0;
    const double d = last_.slope * (y - horizon_) + r;
    const double base = std::clamp(d - opt_.below_px, 0.0, 2048.0 - opt_.planes);
    offsets_[static_cast<std::size_t>(y)] =
        static_cast<std::int32_t>(std::lround(limits::kSubpix * base));
  }
  return last_;
}

}  // namespace sm::road
