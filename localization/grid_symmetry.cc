#include "localization/grid_symmetry.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "localization/beam_model.h"

namespace semloc {

namespace {

// Coarse cells a peak must be from a kept one (0.5 m at 0.1 m), and from the identity.
constexpr int kPeakSeparationCells = 5;
// Every stride-th occupied cell scores a candidate's translation refinement: every third,
// and no more than kRefineCells in all, so that a large map costs no more than a small one:
// the standard error of a mean of 8,000 distances capped at 0.2 m is under 2 mm, against the
// centimetres by which a one-cell shift of a candidate changes it.
constexpr size_t kRefineStride = 3;
constexpr size_t kRefineCells = 8000;

// The coarse cell index p turned by k right angles inside a width x height grid (math
// orientation, counter-clockwise), shifted back to non-negative indices.
cv::Point Rotate(int k, const cv::Point& p, int width, int height) {
  switch (k) {
    case 1:
      return {height - 1 - p.y, p.x};
    case 2:
      return {width - 1 - p.x, height - 1 - p.y};
    case 3:
      return {p.y, width - 1 - p.x};
    default:
      return p;
  }
}

Vec2 RotateVec(int k, const Vec2& v) {
  const double c = std::cos(k * M_PI / 2.0), s = std::sin(k * M_PI / 2.0);
  return {std::round(c) * v.x - std::round(s) * v.y, std::round(s) * v.x + std::round(c) * v.y};
}

}  // namespace

GridSymmetries::GridSymmetries(std::shared_ptr<const AmclMap> map, const GridSymmetryParams& params)
    : map_(std::move(map)), params_(params) {
  const OccupancyGrid& g = map_->grid;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (CellOccupied(g.At(x, y))) occupied_.push_back(g.CellCentre(x, y));
    }
  }
  if (!occupied_.empty()) FindCandidates();
}

void GridSymmetries::FindCandidates() {
  const OccupancyGrid& g = map_->grid;
  const double c = std::max(params_.coarse_resolution_m, g.resolution_m);
  const int w = std::max(1, static_cast<int>(std::ceil(g.width * g.resolution_m / c)));
  const int h = std::max(1, static_cast<int>(std::ceil(g.height * g.resolution_m / c)));
  cv::Mat1f a(h, w, 0.0f);  // row = y index, column = x index
  for (const Vec2& p : occupied_) {
    const int x = std::clamp(static_cast<int>((p.x - g.origin.x) / c), 0, w - 1);
    const int y = std::clamp(static_cast<int>((p.y - g.origin.y) / c), 0, h - 1);
    a(y, x) = 1.0f;
  }
  const double count = cv::sum(a)[0];
  cv::Mat1f a_wide;  // a wall one coarse cell off still meets
  cv::dilate(a, a_wide, cv::Mat::ones(3, 3, CV_8U));

  struct Peak {
    float overlap;
    Pose2 transform;
  };
  std::vector<Peak> kept;
  for (int k = 0; k < 4; ++k) {
    const int bw = k % 2 ? h : w, bh = k % 2 ? w : h;
    cv::Mat1f b(bh, bw, 0.0f);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (a(y, x) > 0.0f) {
          const cv::Point q = Rotate(k, {x, y}, w, h);
          b(q.y, q.x) = 1.0f;
        }
      }
    }
    // C(d) = sum_q a_wide(q + d) b(q): how many turned walls land on walls when moved by d.
    const int cols = cv::getOptimalDFTSize(w + bw - 1), rows = cv::getOptimalDFTSize(h + bh - 1);
    cv::Mat1f pa(rows, cols, 0.0f), pb(rows, cols, 0.0f);
    a_wide.copyTo(pa(cv::Rect(0, 0, w, h)));
    b.copyTo(pb(cv::Rect(0, 0, bw, bh)));
    cv::Mat fa, fb, product;
    cv::Mat1f corr;
    cv::dft(pa, fa);
    cv::dft(pb, fb);
    cv::mulSpectrums(fa, fb, product, 0, /*conjB=*/true);
    cv::idft(product, corr, cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);

    std::vector<std::pair<float, cv::Point>> above;
    const float threshold = static_cast<float>(params_.min_overlap_fraction * count);
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        if (corr(y, x) < threshold) continue;
        // Unwrap the circular shift to the signed range.
        const cv::Point d{x > cols - bw ? x - cols : x, y > rows - bh ? y - rows : y};
        if (k == 0 && std::abs(d.x) <= kPeakSeparationCells &&
            std::abs(d.y) <= kPeakSeparationCells) {
          continue;
        }
        above.push_back({corr(y, x), d});
      }
    }
    std::sort(above.begin(), above.end(),
              [](const auto& l, const auto& r) { return l.first > r.first; });
    std::vector<cv::Point> peaks;
    for (const auto& [v, d] : above) {
      if (static_cast<int>(peaks.size()) >= params_.max_candidates_per_rotation) break;
      bool near = false;
      for (const cv::Point& q : peaks) {
        near |= std::abs(q.x - d.x) <= kPeakSeparationCells &&
                std::abs(q.y - d.y) <= kPeakSeparationCells;
      }
      if (near) continue;
      peaks.push_back(d);
      // T(P) = R_k P + tau for the cell map p -> Rotate(k, p) + d (cell centres at
      // origin + c (p + 1/2)).
      const Vec2 s = k == 1   ? Vec2{h - 1.0, 0.0}
                     : k == 2 ? Vec2{w - 1.0, h - 1.0}
                     : k == 3 ? Vec2{0.0, w - 1.0}
                              : Vec2{0.0, 0.0};
      const Vec2 o = g.origin.Position();
      const Vec2 ro = RotateVec(k, o), rh = RotateVec(k, {0.5, 0.5});
      const Vec2 tau{o.x - ro.x + c * (s.x + d.x + 0.5 - rh.x),
                     o.y - ro.y + c * (s.y + d.y + 0.5 - rh.y)};
      kept.push_back({v, Pose2{tau.x, tau.y, NormalizeAngle(k * M_PI / 2.0)}});
    }
  }
  std::sort(kept.begin(), kept.end(),
            [](const Peak& l, const Peak& r) { return l.overlap > r.overlap; });
  for (const Peak& p : kept) {
    if (static_cast<int>(transforms_.size()) >= params_.max_candidates) break;
    const Pose2 t = RefineTranslation(p.transform);
    bool duplicate = false;
    for (const Pose2& q : transforms_) {
      duplicate |= std::abs(NormalizeAngle(q.yaw_rad - t.yaw_rad)) < 0.1 &&
                   std::hypot(q.x - t.x, q.y - t.y) < 2.0 * c;
    }
    if (!duplicate) transforms_.push_back(t);
  }
}

double GridSymmetries::MisfitM(const Pose2& t) const {
  // Mean distance from the images of the occupied cells to the nearest wall, each capped at
  // twice the tolerance so that walls without a copy weigh alike: no plateau, unlike a count.
  const OccupancyGrid& g = map_->grid;
  const double cap = 2.0 * params_.match_tolerance_m;
  double sum = 0.0;
  size_t n = 0;
  const size_t stride = std::max(kRefineStride, occupied_.size() / kRefineCells);
  for (size_t i = 0; i < occupied_.size(); i += stride) {
    ++n;
    const CellIndex cell = g.WorldToCell(t.Transform(occupied_[i]));
    sum += g.Inside(cell.x, cell.y)
               ? std::min(cap, static_cast<double>(map_->distance_m[g.Index(cell.x, cell.y)]))
               : cap;
  }
  return n ? sum / static_cast<double>(n) : cap;
}

Pose2 GridSymmetries::RefineTranslation(const Pose2& t) const {
  const double step = map_->grid.resolution_m;
  const int reach = static_cast<int>(std::lround(2.0 * params_.coarse_resolution_m / step));
  Pose2 best = t;
  double best_misfit = INFINITY;
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      const Pose2 c{t.x + i * step, t.y + j * step, t.yaw_rad};
      const double misfit = MisfitM(c);
      if (misfit < best_misfit) {
        best_misfit = misfit;
        best = c;
      }
    }
  }
  return best;
}

GridSymmetries::WallView GridSymmetries::See(const Vec2& p) const {
  // Rays every degree (6 cm apart at 3.5 m, about a cell), cast as the beam model casts them
  // (CastRay: to the first cell that is not free); a ray's wall is that cell when it is
  // occupied, none when it is unknown (the map has not seen past it) or out of range.
  const OccupancyGrid& g = map_->grid;
  constexpr int kRays = 360;
  const float range = static_cast<float>(params_.verify_radius_m);
  const double into_cell = 0.01 * g.resolution_m;  // past the edge CastRay stops at
  WallView view{p, {}};
  std::vector<CellIndex>& walls = view.walls;
  for (int k = 0; k < kRays; ++k) {
    const double a = 2.0 * M_PI * k / kRays, dx = std::cos(a), dy = std::sin(a);
    const float r = CastRay(g, static_cast<float>(p.x), static_cast<float>(p.y),
                            static_cast<float>(dx), static_cast<float>(dy), range);
    if (r >= range) continue;
    const CellIndex c = g.WorldToCell({p.x + (r + into_cell) * dx, p.y + (r + into_cell) * dy});
    if (g.Inside(c.x, c.y) && CellOccupied(g.At(c.x, c.y))) walls.push_back(c);
  }
  const auto before = [](const CellIndex& l, const CellIndex& r) {
    return l.y != r.y ? l.y < r.y : l.x < r.x;
  };
  const auto same = [](const CellIndex& l, const CellIndex& r) { return l.x == r.x && l.y == r.y; };
  std::sort(walls.begin(), walls.end(), before);
  walls.erase(std::unique(walls.begin(), walls.end(), same), walls.end());
  return view;
}

double GridSymmetries::MatchedFraction(const Pose2& t, const WallView& view) const {
  const int n = static_cast<int>(view.walls.size());
  if (n < params_.min_cells) return 0.0;
  const OccupancyGrid& g = map_->grid;
  int hit = 0;
  for (const CellIndex& c : view.walls) {
    const CellIndex image = g.WorldToCell(t.Transform(g.CellCentre(c.x, c.y)));
    if (g.Inside(image.x, image.y) &&
        map_->distance_m[g.Index(image.x, image.y)] <= params_.match_tolerance_m) {
      ++hit;
    }
  }
  return static_cast<double>(hit) / n;
}

bool GridSymmetries::HoldsAt(const Pose2& t, const WallView& view) const {
  if (MatchedFraction(t, view) < params_.min_match_fraction) return false;
  return MatchedFraction(InversePose(t), See(t.Transform(view.at))) >= params_.min_match_fraction;
}

bool GridSymmetries::TwinAt(const Pose2& t, const WallView& view) const {
  const WallView twin = See(t.Transform(view.at));
  const Pose2 back = InversePose(t);
  if (MatchedFraction(back, twin) < params_.min_match_fraction) return false;
  const double d = params_.continuum_shift_m;
  for (const Vec2& shift : {Vec2{d, 0.0}, Vec2{-d, 0.0}, Vec2{0.0, d}, Vec2{0.0, -d}}) {
    const Pose2 moved{back.x + shift.x, back.y + shift.y, back.yaw_rad};
    if (MatchedFraction(moved, twin) >= params_.min_match_fraction) return false;
  }
  return true;
}

}  // namespace semloc
