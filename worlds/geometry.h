// Plain 2D geometry of the world model: points, poses, polygons and segments.
// Everything in metres and radians, world frame x right, y up, yaw counter-clockwise.
#pragma once

#include <cmath>
#include <span>
#include <vector>

namespace semloc {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  Vec2 operator+(const Vec2& o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(const Vec2& o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  bool operator==(const Vec2& o) const = default;
  double Dot(const Vec2& o) const { return x * o.x + y * o.y; }
  double Cross(const Vec2& o) const { return x * o.y - y * o.x; }
  double Norm() const { return std::hypot(x, y); }
};

// A planar pose: position and heading (yaw about +z).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw_rad = 0.0;

  bool operator==(const Pose2& o) const = default;
  Vec2 Position() const { return {x, y}; }
  // Maps a point given in this pose's frame to the parent frame.
  Vec2 Transform(const Vec2& local) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {x + c * local.x - s * local.y, y + s * local.x + c * local.y};
  }
  // Composition this * other (other expressed in this frame).
  Pose2 Compose(const Pose2& other) const {
    const Vec2 p = Transform(other.Position());
    return {p.x, p.y, NormalizeAngle(yaw_rad + other.yaw_rad)};
  }
  static double NormalizeAngle(double a) { return std::remainder(a, 2.0 * M_PI); }
};

inline double NormalizeAngle(double a) { return Pose2::NormalizeAngle(a); }

// The inverse of a rigid transform: InversePose(t).Compose(t) is the identity.
inline Pose2 InversePose(const Pose2& t) {
  const double c = std::cos(t.yaw_rad), s = std::sin(t.yaw_rad);
  return {-(c * t.x + s * t.y), -(-s * t.x + c * t.y), NormalizeAngle(-t.yaw_rad)};
}

struct Aabb {
  Vec2 min{1e300, 1e300};
  Vec2 max{-1e300, -1e300};
  void Extend(const Vec2& p) {
    min.x = std::min(min.x, p.x);
    min.y = std::min(min.y, p.y);
    max.x = std::max(max.x, p.x);
    max.y = std::max(max.y, p.y);
  }
  void Extend(const Aabb& o) {
    Extend(o.min);
    Extend(o.max);
  }
  bool Valid() const { return min.x <= max.x && min.y <= max.y; }
  bool Overlaps(const Aabb& o) const {
    return min.x < o.max.x && o.min.x < max.x && min.y < o.max.y && o.min.y < max.y;
  }
  bool Contains(const Vec2& p) const {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y;
  }
};

using Polygon = std::vector<Vec2>;

// Signed area (shoelace formula); positive for counter-clockwise vertex order.
double SignedArea(std::span<const Vec2> poly);
// Area centroid (shoelace formula) of a simple polygon; the mean of its vertices when its
// area is (numerically) zero, the origin when it has none.
Vec2 PolygonCentroid(std::span<const Vec2> poly);
// Even-odd point-in-polygon test.
bool PolygonContains(const Polygon& poly, const Vec2& p);
Aabb PolygonBounds(const Polygon& poly);
// Distance from p to the segment [a, b].
double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b);
// True when the convex polygons a and b overlap with positive area (separating axis theorem).
bool ConvexPolygonsOverlap(const Polygon& a, const Polygon& b);
// Corners of a box of size (size_x, size_y) centred at pose, counter-clockwise.
Polygon OrientedBox(const Pose2& pose, double size_x, double size_y);

}  // namespace semloc
