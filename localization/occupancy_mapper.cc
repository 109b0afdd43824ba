#include "localization/occupancy_mapper.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "worlds/input_error.h"

namespace semloc {

namespace {

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

void CheckOccupancyMapperParams(const OccupancyMapperParams& p, const std::string& source) {
  auto fail = [&](const char* field, const std::string& what) {
    throw InputError(source, 0, field, what);
  };
  if (!(Finite(p.resolution_m) && p.resolution_m > 0.0)) {
    fail("resolution_m", "must be a positive number of metres");
  }
  if (!(Finite(p.lattice_origin.x) && Finite(p.lattice_origin.y))) {
    fail("lattice_origin", "must be finite");
  }
  const double probs[] = {p.p_min, p.p_miss, p.p_hit, p.p_max};
  const char* names[] = {"p_min", "p_miss", "p_hit", "p_max"};
  for (int i = 0; i < 4; ++i) {
    if (!(probs[i] > 0.0 && probs[i] < 1.0)) fail(names[i], "must lie strictly between 0 and 1");
  }
  if (!(p.p_miss < 0.5)) fail("p_miss", "must be below 0.5 (a miss lowers the occupancy)");
  if (!(p.p_hit > 0.5)) fail("p_hit", "must be above 0.5 (a hit raises the occupancy)");
  if (!(p.p_min <= p.p_miss)) fail("p_min", "must not exceed p_miss");
  if (!(p.p_max >= p.p_hit)) fail("p_max", "must not be below p_hit");
  if (!(Finite(p.no_return_clear_m) && p.no_return_clear_m >= 0.0)) {
    fail("no_return_clear_m", "must be a finite distance >= 0");
  }
  if (!(Finite(p.max_range_m) && p.max_range_m >= 0.0)) {
    fail("max_range_m", "must be a finite distance >= 0 (0: the scan's range_max_m)");
  }
  if (p.beam_stride < 1) fail("beam_stride", "must be at least 1");
  if (!(Finite(p.growth_margin_m) && p.growth_margin_m >= 0.0)) {
    fail("growth_margin_m", "must be a finite distance >= 0");
  }
}

OccupancyMapper::OccupancyMapper(const OccupancyMapperParams& params)
    : params_(params),
      l_hit_(static_cast<float>(LogOdds(params.p_hit))),
      l_miss_(static_cast<float>(LogOdds(params.p_miss))),
      l_min_(static_cast<float>(LogOdds(params.p_min))),
      l_max_(static_cast<float>(LogOdds(params.p_max))) {}

CellIndex OccupancyMapper::LatticeCell(const Vec2& p) const {
  return {static_cast<int>(std::floor((p.x - params_.lattice_origin.x) / params_.resolution_m)),
          static_cast<int>(std::floor((p.y - params_.lattice_origin.y) / params_.resolution_m))};
}

float OccupancyMapper::CellLogOdds(const CellIndex& c) const {
  return Stored(c.x, c.y) ? log_odds_[Offset(c.x, c.y)] : 0.0f;
}

bool OccupancyMapper::CellObserved(const CellIndex& c) const {
  return Stored(c.x, c.y) && last_scan_[Offset(c.x, c.y)] != 0;
}

void OccupancyMapper::ExtractWindow(const Aabb& bounds, double occupied_thresh,
                                    MapWindow* window) const {
  window->obstacles.clear();
  window->resolution_m = params_.resolution_m;
  if (!bounds.Valid()) {
    window->width = window->height = 0;
    window->observed.clear();
    return;
  }
  const CellIndex lo = LatticeCell(bounds.min), hi = LatticeCell(bounds.max);
  window->origin = CellCorner(lo);
  window->width = hi.x - lo.x + 1;
  window->height = hi.y - lo.y + 1;
  window->observed.assign(static_cast<size_t>(window->width) * static_cast<size_t>(window->height),
                          0);
  const float l_occupied = static_cast<float>(LogOdds(occupied_thresh));
  for (int gy = std::max(lo.y, y0_); gy <= std::min(hi.y, y0_ + height_ - 1); ++gy) {
    for (int gx = std::max(lo.x, x0_); gx <= std::min(hi.x, x0_ + width_ - 1); ++gx) {
      const size_t o = Offset(gx, gy);
      if (last_scan_[o] == 0) continue;
      window->observed[static_cast<size_t>(gy - lo.y) * static_cast<size_t>(window->width) +
                       static_cast<size_t>(gx - lo.x)] = 1;
      if (!(log_odds_[o] > l_occupied)) continue;
      // The mean of the cell's hits: where in the cell the surface lies (the centre for a
      // cell with none, which a scan only marks occupied through a hit anyway).
      const float count = hit_count_[o];
      window->obstacles.push_back(
          CellCorner({gx, gy}) +
          (count > 0.0f ? Vec2{hit_sum_x_[o] / count, hit_sum_y_[o] / count}
                        : Vec2{0.5 * params_.resolution_m, 0.5 * params_.resolution_m}));
    }
  }
}

void OccupancyMapper::Reserve(const Aabb& bounds) {
  if (!bounds.Valid()) return;
  EnsureCovers(LatticeCell(bounds.min), LatticeCell(bounds.max));
}

void OccupancyMapper::EnsureCovers(CellIndex lo, CellIndex hi) {
  if (width_ > 0 && Stored(lo.x, lo.y) && Stored(hi.x, hi.y)) return;
  const int margin = static_cast<int>(std::ceil(params_.growth_margin_m / params_.resolution_m));
  int nx0, ny0, nx1, ny1;  // new block, inclusive
  if (width_ == 0) {
    nx0 = lo.x - margin;
    ny0 = lo.y - margin;
    nx1 = hi.x + margin;
    ny1 = hi.y + margin;
  } else {
    // Grow only the sides that need it, by the margin beyond what is needed.
    nx0 = lo.x < x0_ ? lo.x - margin : x0_;
    ny0 = lo.y < y0_ ? lo.y - margin : y0_;
    nx1 = hi.x >= x0_ + width_ ? hi.x + margin : x0_ + width_ - 1;
    ny1 = hi.y >= y0_ + height_ ? hi.y + margin : y0_ + height_ - 1;
  }
  const int nw = nx1 - nx0 + 1, nh = ny1 - ny0 + 1;
  std::vector<float> log_odds(static_cast<size_t>(nw) * static_cast<size_t>(nh), 0.0f);
  std::vector<uint32_t> last_scan(log_odds.size(), 0);
  std::vector<float> sx(log_odds.size(), 0.0f), sy(log_odds.size(), 0.0f),
      sn(log_odds.size(), 0.0f);
  for (int y = 0; y < height_; ++y) {
    const ptrdiff_t from = static_cast<ptrdiff_t>(y) * width_;
    const ptrdiff_t to = static_cast<ptrdiff_t>(y0_ + y - ny0) * nw + (x0_ - nx0);
    std::copy_n(log_odds_.begin() + from, width_, log_odds.begin() + to);
    std::copy_n(last_scan_.begin() + from, width_, last_scan.begin() + to);
    std::copy_n(hit_sum_x_.begin() + from, width_, sx.begin() + to);
    std::copy_n(hit_sum_y_.begin() + from, width_, sy.begin() + to);
    std::copy_n(hit_count_.begin() + from, width_, sn.begin() + to);
  }
  log_odds_ = std::move(log_odds);
  last_scan_ = std::move(last_scan);
  hit_sum_x_ = std::move(sx);
  hit_sum_y_ = std::move(sy);
  hit_count_ = std::move(sn);
  x0_ = nx0;
  y0_ = ny0;
  width_ = nw;
  height_ = nh;
}

void OccupancyMapper::UpdateMiss(size_t offset) {
  if (last_scan_[offset] == scan_number_) return;  // hit or already missed in this scan
  last_scan_[offset] = scan_number_;
  log_odds_[offset] = std::max(l_min_, log_odds_[offset] + l_miss_);
}

// Bresenham's line algorithm (all octants) from (x0, y0) to (x1, y1), the end cell excluded.
void OccupancyMapper::TraceFree(int x0, int y0, int x1, int y1) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  const ptrdiff_t step_x = sx, step_y = sy * static_cast<ptrdiff_t>(width_);
  ptrdiff_t offset = static_cast<ptrdiff_t>(Offset(x0, y0));
  int err = dx + dy;
  int x = x0, y = y0;
  while (x != x1 || y != y1) {
    UpdateMiss(static_cast<size_t>(offset));
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
      offset += step_x;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
      offset += step_y;
    }
  }
}

void OccupancyMapper::Integrate(const LaserScan& scan, const Pose2& base_pose) {
  ++scans_;
  const Pose2 laser = base_pose.Compose(scan.sensor_pose);
  const CellIndex start = LatticeCell(laser.Position());
  const double cut_m = params_.max_range_m > 0.0 ? std::min(params_.max_range_m, scan.range_max_m)
                                                 : scan.range_max_m;
  const double clear_m = std::min(params_.no_return_clear_m, scan.range_max_m);

  rays_.clear();
  CellIndex lo = start, hi = start;
  const size_t stride = static_cast<size_t>(params_.beam_stride);
  for (size_t i = 0; i < scan.ranges_m.size(); i += stride) {
    const float r = scan.ranges_m[i];
    double length_m;
    bool hit;
    if (std::isnan(r) || r < scan.range_min_m) {
      continue;  // dropout, or too close to tell (-inf)
    } else if (r >= scan.range_max_m) {
      if (clear_m <= 0.0) continue;  // no return: free space only
      length_m = clear_m;
      hit = false;
    } else if (r > cut_m) {
      length_m = cut_m;
      hit = false;
    } else {
      length_m = r;
      hit = true;
    }
    const double a = laser.yaw_rad + scan.BeamAngle(i);
    const Vec2 e{laser.x + length_m * std::cos(a), laser.y + length_m * std::sin(a)};
    const CellIndex end = LatticeCell(e);
    const Vec2 corner = CellCorner(end);
    rays_.push_back({end.x, end.y, hit, static_cast<float>(e.x - corner.x),
                     static_cast<float>(e.y - corner.y)});
    lo = {std::min(lo.x, end.x), std::min(lo.y, end.y)};
    hi = {std::max(hi.x, end.x), std::max(hi.y, end.y)};
  }
  if (rays_.empty()) return;

  EnsureCovers(lo, hi);
  if (!observed_any_) {
    observed_lo_ = lo;
    observed_hi_ = hi;
    observed_any_ = true;
  } else {
    observed_lo_ = {std::min(observed_lo_.x, lo.x), std::min(observed_lo_.y, lo.y)};
    observed_hi_ = {std::max(observed_hi_.x, hi.x), std::max(observed_hi_.y, hi.y)};
  }

  ++scan_number_;
  assert(scan_number_ != 0);
  // Table 9.1 line 4 with the inverse sensor model's hit value: end cells first, so that a
  // hit wins over a miss of another beam of this scan.
  for (const Ray& ray : rays_) {
    if (!ray.hit) continue;
    const size_t o = Offset(ray.x1, ray.y1);
    hit_sum_x_[o] += ray.ex;
    hit_sum_y_[o] += ray.ey;
    hit_count_[o] += 1.0f;
    if (last_scan_[o] == scan_number_) continue;
    last_scan_[o] = scan_number_;
    log_odds_[o] = std::min(l_max_, log_odds_[o] + l_hit_);
  }
  // The miss value for the cells in the perceptual field before each end point.
  for (const Ray& ray : rays_) {
    TraceFree(start.x, start.y, ray.x1, ray.y1);
    if (!ray.hit) UpdateMiss(Offset(ray.x1, ray.y1));  // a cut or no-return ray ends free
  }
}

int8_t OccupancyMapper::CellPercent(int gx, int gy) const {
  if (!Stored(gx, gy)) return kCellUnknown;
  const size_t o = Offset(gx, gy);
  if (last_scan_[o] == 0) return kCellUnknown;
  return static_cast<int8_t>(std::lround(100.0 * ProbabilityFromLogOdds(log_odds_[o])));
}

OccupancyGrid OccupancyMapper::ToOccupancyGrid(int padding_cells) const {
  if (!observed_any_) return OccupancyGrid(0, 0, params_.resolution_m, {}, kCellUnknown);
  const CellIndex lo{observed_lo_.x - padding_cells, observed_lo_.y - padding_cells};
  const CellIndex hi{observed_hi_.x + padding_cells, observed_hi_.y + padding_cells};
  const double res = params_.resolution_m;
  OccupancyGrid grid(
      hi.x - lo.x + 1, hi.y - lo.y + 1, res,
      {params_.lattice_origin.x + lo.x * res, params_.lattice_origin.y + lo.y * res, 0.0});
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) grid.At(x, y) = CellPercent(lo.x + x, lo.y + y);
  }
  return grid;
}

OccupancyGrid OccupancyMapper::ToOccupancyGrid(const Aabb& bounds) const {
  const double res = params_.resolution_m;
  if (!bounds.Valid()) return OccupancyGrid(0, 0, res, {}, kCellUnknown);
  const CellIndex lo = LatticeCell(bounds.min), hi = LatticeCell(bounds.max);
  OccupancyGrid grid(
      hi.x - lo.x + 1, hi.y - lo.y + 1, res,
      {params_.lattice_origin.x + lo.x * res, params_.lattice_origin.y + lo.y * res, 0.0});
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) grid.At(x, y) = CellPercent(lo.x + x, lo.y + y);
  }
  return grid;
}

OccupancyGrid OccupancyMapper::ToOccupancyGridLike(const OccupancyGrid& frame) const {
  OccupancyGrid grid(frame.width, frame.height, frame.resolution_m, frame.origin);
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      const CellIndex c = LatticeCell(frame.CellCentre(x, y));
      grid.At(x, y) = CellPercent(c.x, c.y);
    }
  }
  return grid;
}

}  // namespace semloc
