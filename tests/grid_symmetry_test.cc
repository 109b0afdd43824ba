// GridSymmetries (localization/grid_symmetry.h) on grids drawn by hand: the transforms it
// finds are the ones the drawing has, and they hold where the walls are copies.
#include "localization/grid_symmetry.h"

#include <gtest/gtest.h>

#include <cmath>

#include "localization/amcl_map.h"

namespace semloc {
namespace {

constexpr double kRes = 0.05;

// A free grid of w x h metres with walls drawn as axis-aligned boxes (metres).
struct Drawing {
  OccupancyGrid grid;
  Drawing(double w, double h)
      : grid(static_cast<int>(w / kRes), static_cast<int>(h / kRes), kRes, Pose2{-1.0, -2.0, 0.0},
             kCellFree) {}
  void Box(double x0, double y0, double x1, double y1) {
    const Vec2 o = grid.origin.Position();
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        const Vec2 c = grid.CellCentre(x, y);
        if (c.x - o.x >= x0 && c.x - o.x <= x1 && c.y - o.y >= y0 && c.y - o.y <= y1) {
          grid.At(x, y) = kCellOccupied;
        }
      }
    }
  }
  // A 4 x 4 m room with its lower-left corner at (x, y), 0.1 m walls, a 1 m door in the
  // bottom wall starting door_x from the left.
  void Room(double x, double y, double door_x) {
    Box(x, y + 3.9, x + 4.0, y + 4.0);
    Box(x, y, x + 0.1, y + 4.0);
    Box(x + 3.9, y, x + 4.0, y + 4.0);
    Box(x, y, x + door_x, y + 0.1);
    Box(x + door_x + 1.0, y, x + 4.0, y + 0.1);
  }
  std::shared_ptr<const AmclMap> Map() const { return MakeAmclMap(grid, 2.0); }
};

Vec2 Origin(const Drawing& d) { return d.grid.origin.Position(); }

bool HasTransform(const GridSymmetries& s, double yaw, const Vec2& moves_from, const Vec2& to,
                  double tolerance_m) {
  for (const Pose2& t : s.transforms()) {
    if (std::abs(NormalizeAngle(t.yaw_rad - yaw)) > 0.01) continue;
    const Vec2 q = t.Transform(moves_from);
    if (std::hypot(q.x - to.x, q.y - to.y) < tolerance_m) return true;
  }
  return false;
}

TEST(GridSymmetries, TwoIdenticalRoomsInARowAreAShiftApart) {
  Drawing d(14.0, 6.0);
  d.Room(1.0, 1.0, 1.5);
  d.Room(8.0, 1.0, 1.5);  // the same room 7 m to the right
  const GridSymmetries s(d.Map());
  const Vec2 o = Origin(d);
  const Vec2 in_first{o.x + 2.0, o.y + 3.0}, in_second{o.x + 9.0, o.y + 3.0};
  EXPECT_TRUE(HasTransform(s, 0.0, in_first, in_second, 0.06));
  // The shift holds in the rooms, both ways.
  for (const Pose2& t : s.transforms()) {
    if (std::abs(t.yaw_rad) < 0.01 && std::hypot(t.x - 7.0, t.y) < 0.1) {
      const GridSymmetries::WallView view = s.See(in_first);
      EXPECT_TRUE(s.HoldsAt(t, view));
      EXPECT_TRUE(s.TwinAt(t, view));
      EXPECT_GT(s.MatchedFraction(t, view), 0.95);
      // The room's inner faces, 15 m less the door in 0.05 m cells, less what a 1-degree fan
      // misses.
      EXPECT_GT(view.walls.size(), 200u);
    }
  }
}

TEST(GridSymmetries, APlaceWhoseWallsArePartOfTheEstimatesIsItsTwinOneWayOnly) {
  // Two rooms 7 m apart, the second with a 1.5 m partition standing out of its right wall. A
  // robot in the first room makes scans whose beams all end on walls the second room has too,
  // so the likelihood field explains them in the second room as well: believing the second,
  // the first is a twin. Believing the first, the second is none: a robot there would see the
  // partition, which the first room lacks. Both ways (HoldsAt) the rooms are no copies.
  Drawing d(14.0, 6.0);
  d.Room(1.0, 1.0, 1.5);
  d.Room(8.0, 1.0, 1.5);
  d.Box(10.4, 2.5, 11.9, 2.6);  // the partition, from the second room's right wall
  const GridSymmetries s(d.Map());
  const Vec2 o = Origin(d);
  const Vec2 in_first{o.x + 2.0, o.y + 3.0}, in_second{o.x + 9.0, o.y + 3.0};
  int found = 0;
  for (const Pose2& t : s.transforms()) {
    if (std::abs(t.yaw_rad) > 0.01 || std::abs(std::abs(t.x) - 7.0) > 0.1 || std::abs(t.y) > 0.1) {
      continue;
    }
    ++found;
    if (t.x < 0.0) {  // from the second room to the first
      EXPECT_TRUE(s.TwinAt(t, s.See(in_second)));
      EXPECT_FALSE(s.HoldsAt(t, in_second));
    } else {
      EXPECT_FALSE(s.TwinAt(t, s.See(in_first)));
      EXPECT_FALSE(s.HoldsAt(t, in_first));
    }
  }
  EXPECT_EQ(found, 2);
}

TEST(GridSymmetries, ARoomWithADifferentDoorIsNoCopy) {
  Drawing d(14.0, 6.0);
  d.Room(1.0, 1.0, 0.5);
  d.Room(8.0, 1.0, 2.5);  // door 2 m further right: the rooms differ
  const GridSymmetries s(d.Map());
  const Vec2 o = Origin(d);
  const Vec2 in_first{o.x + 2.0, o.y + 3.0};
  for (const Pose2& t : s.transforms()) EXPECT_FALSE(s.HoldsAt(t, in_first)) << t.x << " " << t.y;
}

TEST(GridSymmetries, AHalfTurnedBuildingHasTheHalfTurn) {
  // Two rooms facing each other across a corridor, the far one the near one turned by pi (as
  // the generators build the far side), the corridor walls between them.
  Drawing d(10.0, 12.0);
  d.Room(1.0, 1.0, 1.0);
  // Near room turned by pi about the building centre (5, 6): its door is in its top wall.
  const double cx = 5.0, cy = 6.0;
  auto turned_box = [&](double x0, double y0, double x1, double y1) {
    d.Box(2 * cx - x1, 2 * cy - y1, 2 * cx - x0, 2 * cy - y0);
  };
  turned_box(1.0, 4.9, 5.0, 5.0);
  turned_box(1.0, 1.0, 1.1, 5.0);
  turned_box(4.9, 1.0, 5.0, 5.0);
  turned_box(1.0, 1.0, 2.0, 1.1);
  turned_box(3.0, 1.0, 5.0, 1.1);
  const Vec2 o = Origin(d);
  const Vec2 near_room{o.x + 2.0, o.y + 2.0};
  const Vec2 far_room{o.x + 2 * cx - 2.0, o.y + 2 * cy - 2.0};
  const GridSymmetries s(d.Map());
  EXPECT_TRUE(HasTransform(s, M_PI, near_room, far_room, 0.06));
  bool held = false;
  for (const Pose2& t : s.transforms()) held |= s.HoldsAt(t, near_room);
  EXPECT_TRUE(held);
  // No quarter turn: the building is 10 x 12 m with rooms of one orientation per side.
  for (const Pose2& t : s.transforms()) {
    if (std::abs(std::abs(NormalizeAngle(t.yaw_rad)) - M_PI / 2.0) < 0.01) {
      EXPECT_FALSE(s.HoldsAt(t, near_room));
    }
  }
}

TEST(GridSymmetries, AFeaturelessCorridorIsACopyOfItselfButNoTwin) {
  // A closed 20 x 2 m corridor: from its middle the lidar sees two straight walls and no end,
  // so a shift along it carries the view onto itself, and so does the same shift moved by
  // 0.3 m: a stretch of featureless wall, the filter's spread along it, no second place.
  Drawing d(22.0, 6.0);
  d.Box(1.0, 2.0, 21.0, 2.1);
  d.Box(1.0, 3.9, 21.0, 4.0);
  d.Box(1.0, 2.0, 1.1, 4.0);
  d.Box(20.9, 2.0, 21.0, 4.0);
  const GridSymmetries s(d.Map());
  const Vec2 o = Origin(d);
  const GridSymmetries::WallView middle = s.See({o.x + 11.0, o.y + 3.0});
  int held = 0;
  for (const Pose2& t : s.transforms()) {
    if (!s.HoldsAt(t, middle)) continue;
    ++held;
    EXPECT_FALSE(s.TwinAt(t, middle)) << t.x << " " << t.y << " " << t.yaw_rad;
  }
  EXPECT_GT(held, 0);
  // Near an end the end wall is in view: the corridor's half turn about its centre carries
  // that end onto the other and is a twin there.
  const Vec2 near_end{o.x + 2.5, o.y + 3.0};
  EXPECT_TRUE(HasTransform(s, M_PI, near_end, {o.x + 19.5, o.y + 3.0}, 0.06));
  bool twin = false;
  for (const Pose2& t : s.transforms()) twin |= s.TwinAt(t, s.See(near_end));
  EXPECT_TRUE(twin);
}

TEST(GridSymmetries, AnEmptyOrOpenMapHasNone) {
  Drawing d(6.0, 6.0);
  const GridSymmetries empty(d.Map());
  EXPECT_TRUE(empty.transforms().empty());
  d.Box(0.0, 0.0, 0.1, 0.1);  // one post: too few cells to make a neighbourhood
  const GridSymmetries post(d.Map());
  const Vec2 o = Origin(d);
  for (const Pose2& t : post.transforms())
    EXPECT_FALSE(post.HoldsAt(t, Vec2{o.x + 1.0, o.y + 1.0}));
}

}  // namespace
}  // namespace semloc
