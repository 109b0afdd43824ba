#include "worlds/room_layout.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "worlds/atomic_file.h"
#include "worlds/input_error.h"

#include "worlds/furniture.h"
#include "worlds/validate.h"

namespace semloc {

namespace {

enum class Anchor {
  kWall,      // back against the back, left or right wall, facing into the room
  kBackWall,  // against the back wall (opposite the door)
  kFree,      // anywhere, axis-aligned
  kFacing,    // a chair facing item `target` (a desk or a table)
  kBeside,    // against the same wall as item `target` (a bed), at its head: a bedside cabinet
};

struct RecipeItem {
  ObjectClass cls;
  Anchor anchor = Anchor::kWall;
  int target = -1;
};

using Recipe = std::vector<RecipeItem>;

constexpr double kClearance = 0.05;  // between items
constexpr double kDoorZone = 1.2;    // kept clear in front of the door (square side)

struct Interior {
  double ax, ay;  // half extents of the usable floor
};

Interior InteriorOf(const RoomGeometry& g) {
  return {0.5 * g.width_m - 0.5 * g.wall_thickness_m - 0.02,
          0.5 * g.depth_m - 0.5 * g.wall_thickness_m - 0.02};
}

Polygon FootprintAt(ObjectClass cls, const Pose2& pose) {
  return ObjectFootprint(MakeFurniture(cls, pose));
}

bool Fits(const RoomGeometry& g, const RoomLayout& placed, ObjectClass cls, const Pose2& pose,
          int ignore_target) {
  const Interior in = InteriorOf(g);
  const Polygon fp = FootprintAt(cls, pose);
  for (const Vec2& p : fp) {
    if (std::abs(p.x) > in.ax + 1e-9 || std::abs(p.y) > in.ay + 1e-9) return false;
  }
  const Polygon door = OrientedBox({g.door_x_m, in.ay - 0.5 * kDoorZone, 0}, kDoorZone, kDoorZone);
  if (ConvexPolygonsOverlap(fp, door)) return false;
  // Inflate this footprint by the clearance for the overlap test (except against the item a
  // chair is drawn up to).
  const Polygon grown =
      OrientedBox({0.5 * (fp[0].x + fp[2].x), 0.5 * (fp[0].y + fp[2].y), pose.yaw_rad},
                  (fp[1] - fp[0]).Norm() + 2 * kClearance, (fp[3] - fp[0]).Norm() + 2 * kClearance);
  for (size_t i = 0; i < placed.size(); ++i) {
    const Polygon other = FootprintAt(placed[i].cls, placed[i].local);
    if (ConvexPolygonsOverlap(static_cast<int>(i) == ignore_target ? fp : grown, other)) {
      return false;
    }
  }
  return true;
}

double QuarterTurn(Rng& rng) { return (static_cast<int>(rng.UniformInt(4)) - 1) * 0.5 * M_PI; }

// One sampled pose for the item, or nothing when this try does not fit.
bool TryPlace(const RoomGeometry& g, const RecipeItem& item, RoomLayout& placed, Rng& rng) {
  const Interior in = InteriorOf(g);
  const Vec2 size = FurnitureSize(item.cls);
  Pose2 pose;
  int ignore = -1;
  switch (item.anchor) {
    case Anchor::kWall:
    case Anchor::kBackWall: {
      // Wall 0: back (y = -ay), 1: left (x = -ax), 2: right (x = +ax).
      const int wall = item.anchor == Anchor::kBackWall ? 0 : static_cast<int>(rng.UniformInt(3));
      const double half_len = 0.5 * size.y, depth = size.x;
      if (wall == 0) {
        if (in.ax < half_len) return false;
        pose = {rng.Uniform(-in.ax + half_len, in.ax - half_len), -in.ay + 0.5 * depth, M_PI / 2};
      } else {
        if (in.ay < half_len) return false;
        const double x = wall == 1 ? -in.ax + 0.5 * depth : in.ax - 0.5 * depth;
        pose = {x, rng.Uniform(-in.ay + half_len, in.ay - half_len), wall == 1 ? 0.0 : M_PI};
      }
      break;
    }
    case Anchor::kFree: {
      const double r = 0.5 * std::hypot(size.x, size.y);
      if (in.ax < r || in.ay < r) return false;
      pose = {rng.Uniform(-in.ax + r, in.ax - r), rng.Uniform(-in.ay + r, in.ay - r),
              QuarterTurn(rng)};
      break;
    }
    case Anchor::kBeside: {
      const Placement& t = placed[item.target];
      const Vec2 ts = FurnitureSize(t.cls);
      const double side = rng.Bernoulli(0.5) ? 1.0 : -1.0;
      // In the target's frame: back flush with the target's back (-x), beside its long side.
      const Vec2 local{-0.5 * ts.x + 0.5 * size.x, side * (0.5 * ts.y + 0.5 * size.y + 0.05)};
      const Vec2 p = t.local.Transform(local);
      pose = {p.x, p.y, t.local.yaw_rad};
      break;
    }
    case Anchor::kFacing: {
      const Placement& t = placed[item.target];
      const Vec2 ts = FurnitureSize(t.cls);
      const Vec2 cs = FurnitureSize(item.cls);
      double side_yaw;  // direction from the target's centre to the chair, in its frame
      double reach;
      if (t.cls == ObjectClass::kDesk) {
        side_yaw = 0.0;  // a desk stands against a wall: the chair goes in front (+x)
        reach = 0.5 * ts.x + 0.5 * cs.x + 0.03;
      } else {
        const int side = static_cast<int>(rng.UniformInt(4));
        side_yaw = side * 0.5 * M_PI;
        reach = (side % 2 == 0 ? 0.5 * ts.x : 0.5 * ts.y) + 0.5 * cs.x + 0.03;
      }
      const double a = t.local.yaw_rad + side_yaw;
      // Along a long side, chairs may sit off centre.
      const double along = t.cls == ObjectClass::kTable && std::fmod(side_yaw, M_PI) != 0.0
                               ? rng.Uniform(-0.3, 0.3)
                               : 0.0;
      pose = {t.local.x + reach * std::cos(a) - along * std::sin(a),
              t.local.y + reach * std::sin(a) + along * std::cos(a), NormalizeAngle(a + M_PI)};
      ignore = item.target;
      break;
    }
  }
  if (!Fits(g, placed, item.cls, pose, ignore)) return false;
  placed.push_back({item.cls, pose});
  return true;
}

std::optional<RoomLayout> TryPlaceRecipe(const Recipe& recipe, const RoomGeometry& g, Rng& rng,
                                         int attempts) {
  for (int attempt = 0; attempt < attempts; ++attempt) {
    RoomLayout placed;
    std::vector<int> index_of(recipe.size(), -1);
    bool ok = true;
    for (size_t i = 0; i < recipe.size() && ok; ++i) {
      RecipeItem item = recipe[i];
      if (item.anchor == Anchor::kFacing || item.anchor == Anchor::kBeside) {
        if (item.target < 0 || index_of[item.target] < 0) continue;  // its target was dropped
        item.target = index_of[item.target];
      }
      bool placed_it = false;
      for (int t = 0; t < 60 && !placed_it; ++t) placed_it = TryPlace(g, item, placed, rng);
      ok = placed_it;
      index_of[i] = static_cast<int>(placed.size()) - 1;
    }
    if (ok && LayoutFits(placed, g)) return placed;
  }
  return std::nullopt;
}

RoomLayout PlaceRecipe(const Recipe& recipe, const RoomGeometry& g, Rng& rng) {
  if (auto l = TryPlaceRecipe(recipe, g, rng, 200)) return *l;
  throw InputError("generator parameters", 0, "--room-width/--room-depth",
                   "a room of " + FormatNumber(g.width_m) + " m x " + FormatNumber(g.depth_m) +
                       " m is too small for the template's furniture");
}

Recipe BaseRecipe(const std::string& t, const RoomGeometry& g) {
  using C = ObjectClass;
  if (t == "hotel") {
    return {{C::kBed, Anchor::kWall},
            {C::kWardrobe, Anchor::kWall},
            {C::kDesk, Anchor::kWall},
            {C::kChair, Anchor::kFacing, 2},
            {C::kTv, Anchor::kWall}};
  }
  if (t == "ward") {
    Recipe r;
    const int beds = std::max(1, std::min(3, static_cast<int>((g.width_m - 0.6) / 1.9)));
    for (int i = 0; i < beds; ++i) {
      r.push_back({C::kBed, Anchor::kBackWall});
      r.push_back({C::kCabinet, Anchor::kBeside, static_cast<int>(r.size()) - 1});
    }
    r.push_back({C::kChair, Anchor::kFree});
    r.push_back({C::kWardrobe, Anchor::kWall});
    return r;
  }
  if (t == "office") {
    return {{C::kDesk, Anchor::kWall},    {C::kChair, Anchor::kFacing, 0},
            {C::kDesk, Anchor::kWall},    {C::kChair, Anchor::kFacing, 2},
            {C::kCabinet, Anchor::kWall}, {C::kPlant, Anchor::kFree}};
  }
  if (t == "paper") {
    return {{C::kSofa, Anchor::kBackWall},
            {C::kTable, Anchor::kFree},
            {C::kChair, Anchor::kFacing, 1},
            {C::kChair, Anchor::kFacing, 1}};
  }
  return {};  // classroom: see ClassroomLayout
}

std::vector<ObjectClass> DefaultPalette(const std::string& t) {
  using C = ObjectClass;
  if (t == "hotel") return {C::kSofa, C::kPlant, C::kCabinet, C::kTable};
  if (t == "ward") return {C::kTv, C::kPlant, C::kChair, C::kTable};
  if (t == "office") return {C::kTable, C::kSofa, C::kPlant, C::kCabinet};
  if (t == "classroom") return {C::kPlant, C::kCabinet, C::kTv};
  return {C::kChair, C::kTable, C::kPlant, C::kCabinet};
}

Anchor AnchorFor(ObjectClass c) {
  switch (c) {
    case ObjectClass::kTable:
    case ObjectClass::kChair:
    case ObjectClass::kPlant:
      return Anchor::kFree;
    default:
      return Anchor::kWall;
  }
}

// Rows of student desks facing the back wall, a teacher's desk there, storage on the walls.
RoomLayout ClassroomLayout(const RoomGeometry& g, int drop_cols, int drop_rows,
                           const std::vector<ObjectClass>& extras, double drop_desk_p, Rng& rng) {
  const Interior in = InteriorOf(g);
  const double pitch_x = 1.7, pitch_y = 1.5;
  const int cols = std::max(1, static_cast<int>((2 * in.ax - 0.8) / pitch_x) - drop_cols);
  const double front = -in.ay + 2.0;            // teacher zone
  const double back = in.ay - kDoorZone - 0.2;  // keep the door zone free
  const int rows = std::max(1, static_cast<int>((back - front) / pitch_y) - drop_rows);
  for (int attempt = 0; attempt < 200; ++attempt) {
    RoomLayout placed;
    const Vec2 ds = FurnitureSize(ObjectClass::kDesk);
    // Teacher's desk against the back wall, facing the class.
    const double tx = rng.Uniform(-in.ax + 0.5 * ds.y + 0.8, in.ax - 0.5 * ds.y - 0.8);
    placed.push_back({ObjectClass::kDesk, {tx, -in.ay + 0.5 * ds.x, M_PI / 2}});
    placed.push_back({ObjectClass::kChair, {tx, -in.ay + ds.x + 0.26, -M_PI / 2}});
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        if (rng.Bernoulli(drop_desk_p)) continue;
        const double x = (c - 0.5 * (cols - 1)) * pitch_x;
        const double y = front + 0.3 + r * pitch_y;
        placed.push_back({ObjectClass::kDesk, {x, y, M_PI / 2}});
        placed.push_back({ObjectClass::kChair, {x, y + 0.56, -M_PI / 2}});
      }
    }
    bool ok = true;
    for (ObjectClass e : extras) {
      bool done = false;
      for (int t = 0; t < 60 && !done; ++t) done = TryPlace(g, {e, AnchorFor(e)}, placed, rng);
      ok = ok && done;
    }
    if (ok && LayoutFits(placed, g)) return placed;
  }
  throw InputError("generator parameters", 0, "--room-width/--room-depth",
                   "a classroom of " + FormatNumber(g.width_m) + " m x " + FormatNumber(g.depth_m) +
                       " m is too small for its desks");
}

}  // namespace

RoomLayout CanonicalLayout(const std::string& t, const RoomGeometry& g, Rng& rng) {
  if (t == "paper") return PaperRoomLayout(0, g);
  if (t == "classroom") {
    return ClassroomLayout(g, 0, 0, {ObjectClass::kCabinet, ObjectClass::kPlant}, 0.0, rng);
  }
  return PlaceRecipe(BaseRecipe(t, g), g, rng);
}

RoomLayout VariedLayout(const std::string& t, const RoomGeometry& g,
                        const std::vector<ObjectClass>& palette_in, Rng& rng) {
  const std::vector<ObjectClass> palette = palette_in.empty() ? DefaultPalette(t) : palette_in;
  std::vector<ObjectClass> extras;
  const int n_extra = static_cast<int>(rng.UniformInt(3));
  for (int i = 0; i < n_extra; ++i) extras.push_back(palette[rng.UniformInt(palette.size())]);
  if (t == "classroom") {
    return ClassroomLayout(g, static_cast<int>(rng.UniformInt(2)),
                           static_cast<int>(rng.UniformInt(2)), extras, 0.15, rng);
  }
  Recipe base = BaseRecipe(t, g);
  Recipe r;
  std::vector<int> new_index(base.size(), -1);
  for (size_t i = 0; i < base.size(); ++i) {
    // Keep the first item (the room's anchor); drop others with probability 1/4.
    if (i > 0 && rng.Bernoulli(0.25)) continue;
    RecipeItem item = base[i];
    if (item.anchor == Anchor::kFacing || item.anchor == Anchor::kBeside) {
      if (new_index[item.target] < 0) continue;
      item.target = new_index[item.target];
    }
    new_index[i] = static_cast<int>(r.size());
    r.push_back(item);
  }
  for (ObjectClass e : extras) r.push_back({e, AnchorFor(e)});
  // When the variation does not fit, drop items from the end until it does (the first item
  // always stays, and the canonical recipe is known to fit).
  while (r.size() > 1) {
    if (auto l = TryPlaceRecipe(r, g, rng, 20)) return *l;
    r.pop_back();
  }
  return PlaceRecipe(r, g, rng);
}

RoomLayout PaperRoomLayout(int index, const RoomGeometry& g) {
  using C = ObjectClass;
  const Interior in = InteriorOf(g);
  const Vec2 sofa = FurnitureSize(C::kSofa);
  // Every room has the same shell and a sofa against its back wall, so a 2D lidar sees
  // nearly the same room four times over; tables and chairs show it only legs. What tells
  // the rooms apart is where the sofa stands along that wall and one solid piece (cabinet,
  // wardrobe, TV stand, plant pot) on a different wall of each room. The paper's AMCL with
  // 20,000 particles does find the true room (its figure 11), so its rooms differ to the
  // lidar; with identical sofas and nothing but legs to differ, even a filter started with
  // equal mass at the truth and at its three twins picked the truth only by chance (9 of
  // 30 trials; notes/amcl_results.md).
  const double sofa_x[4] = {0.8, -1.5, 1.8, -0.5};
  RoomLayout l{{C::kSofa, {sofa_x[index % 4], -in.ay + 0.5 * sofa.x, M_PI / 2}}};
  switch (index % 4) {
    case 0:  // table in the middle, two chairs at its long sides
      l.push_back({C::kTable, {-0.6, 0.0, 0.0}});
      l.push_back({C::kChair, {-0.6, -0.65, M_PI / 2}});
      l.push_back({C::kChair, {-0.6, 0.65, -M_PI / 2}});
      l.push_back({C::kCabinet, {in.ax - 0.2, 1.0, M_PI}});
      break;
    case 1:  // three chairs along the left wall
      for (double y : {-1.2, -0.4, 0.4}) l.push_back({C::kChair, {-in.ax + 0.3, y, 0.0}});
      l.push_back({C::kWardrobe, {in.ax - 0.3, -0.5, M_PI}});
      break;
    case 2:  // table by the right wall, one chair at its end
      l.push_back({C::kTable, {in.ax - 0.6, 0.9, M_PI / 2}});
      l.push_back({C::kChair, {in.ax - 0.6, 0.05, M_PI / 2}});
      l.push_back({C::kTv, {-in.ax + 0.2, -0.5, 0.0}});
      break;
    default:  // two chairs facing the sofa
      l.push_back({C::kChair, {0.3, 0.2, -M_PI / 2}});
      l.push_back({C::kChair, {1.3, 0.2, -M_PI / 2}});
      l.push_back({C::kPlant, {-in.ax + 0.35, -in.ay + 0.35, 0.0}});
      break;
  }
  return l;
}

RoomLayout Jitter(const RoomLayout& layout, double jitter_m, double jitter_rad, Rng& rng) {
  RoomLayout out = layout;
  for (Placement& p : out) {
    p.local.x += rng.Normal(0.0, jitter_m);
    p.local.y += rng.Normal(0.0, jitter_m);
    p.local.yaw_rad = NormalizeAngle(p.local.yaw_rad + rng.Normal(0.0, jitter_rad));
  }
  return out;
}

std::string LayoutSignature(const RoomLayout& layout) {
  std::vector<std::string> items;
  for (const Placement& p : layout) {
    const long yaw = std::lround(NormalizeAngle(p.local.yaw_rad) / (5.0 * M_PI / 180.0));
    items.push_back(std::string(ObjectClassName(p.cls)) + "@" +
                    std::to_string(std::lround(p.local.x / 0.05)) + "," +
                    std::to_string(std::lround(p.local.y / 0.05)) + "," + std::to_string(yaw));
  }
  std::sort(items.begin(), items.end());
  std::string s;
  for (const auto& i : items) s += i + ";";
  return s;
}

bool LayoutFits(const RoomLayout& layout, const RoomGeometry& g) {
  // A one-room world: the shell, its door and a corridor landing in front of the door.
  World w;
  const double hx = 0.5 * g.width_m, hy = 0.5 * g.depth_m, landing = 1.6;
  auto wall = [&](Vec2 a, Vec2 b) {
    w.walls.push_back({static_cast<int>(w.walls.size()), a, b, g.wall_thickness_m, 2.5});
  };
  wall({-hx, -hy}, {hx, -hy});
  wall({-hx, -hy}, {-hx, hy + landing});
  wall({hx, -hy}, {hx, hy + landing});
  wall({-hx, hy}, {hx, hy});
  wall({-hx, hy + landing}, {hx, hy + landing});
  w.doors.push_back({0, 3, g.door_x_m + hx, g.door_width_m});
  w.rooms.push_back(
      {0, "corridor", {{-hx, hy}, {hx, hy}, {hx, hy + landing}, {-hx, hy + landing}}});
  w.rooms.push_back({1, "room", {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}});
  int id = 0;
  for (const Placement& p : layout) {
    WorldObject o = MakeFurniture(p.cls, p.local);
    o.id = id++;
    o.room_id = 1;
    w.objects.push_back(std::move(o));
  }
  return ValidateWorld(w).empty();
}

}  // namespace semloc
