#include "worlds/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace semloc {

double SignedArea(std::span<const Vec2> poly) {
  double a = 0.0;
  for (size_t i = 0, n = poly.size(); i < n; ++i) a += poly[i].Cross(poly[(i + 1) % n]);
  return 0.5 * a;
}

Vec2 PolygonCentroid(std::span<const Vec2> poly) {
  double a = 0.0, cx = 0.0, cy = 0.0;
  for (size_t i = 0, n = poly.size(); i < n; ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % n];
    const double cross = p.Cross(q);
    a += cross;
    cx += (p.x + q.x) * cross;
    cy += (p.y + q.y) * cross;
  }
  if (std::abs(a) < 1e-12) {
    Vec2 m;
    for (const Vec2& p : poly) m = m + p;
    return poly.empty() ? m : m * (1.0 / static_cast<double>(poly.size()));
  }
  return {cx / (3.0 * a), cy / (3.0 * a)};
}

bool PolygonContains(const Polygon& poly, const Vec2& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
  }
  return inside;
}

Aabb PolygonBounds(const Polygon& poly) {
  Aabb box;
  for (const Vec2& p : poly) box.Extend(p);
  return box;
}

double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.Dot(ab);
  double t = len2 > 0.0 ? (p - a).Dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (a + ab * t)).Norm();
}

namespace {
// Projects poly onto axis and returns [min, max].
std::pair<double, double> Project(const Polygon& poly, const Vec2& axis) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Vec2& p : poly) {
    const double d = p.Dot(axis);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return {lo, hi};
}

bool SeparatedByEdgeOf(const Polygon& a, const Polygon& b) {
  for (size_t i = 0, n = a.size(); i < n; ++i) {
    const Vec2 e = a[(i + 1) % n] - a[i];
    const Vec2 axis{-e.y, e.x};
    const auto [a_lo, a_hi] = Project(a, axis);
    const auto [b_lo, b_hi] = Project(b, axis);
    // Touching (within 1e-9 of the axis length) counts as separated: no positive-area overlap.
    const double tol = 1e-9 * axis.Norm();
    if (a_hi <= b_lo + tol || b_hi <= a_lo + tol) return true;
  }
  return false;
}
}  // namespace

bool ConvexPolygonsOverlap(const Polygon& a, const Polygon& b) {
  return !SeparatedByEdgeOf(a, b) && !SeparatedByEdgeOf(b, a);
}

Polygon OrientedBox(const Pose2& pose, double size_x, double size_y) {
  const double hx = 0.5 * size_x, hy = 0.5 * size_y;
  return {pose.Transform({-hx, -hy}), pose.Transform({hx, -hy}), pose.Transform({hx, hy}),
          pose.Transform({-hx, hy})};
}

}  // namespace semloc
