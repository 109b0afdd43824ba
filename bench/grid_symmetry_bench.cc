// The cost of grid twins (localization/grid_symmetry.h): finding a map's right-angle
// self-similarities once per map (DFT cross-correlation, then refinement), and the per-update
// check the twin guard makes at the estimate (one lidar view, TwinAt for every candidate).
// Maps: the exact grids of generated hotels of 20 and 100 rooms.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "bench/hotel_fixtures.h"
#include "localization/amcl_map.h"
#include "localization/grid_symmetry.h"
#include "worlds/rasterize.h"

namespace semloc {
namespace {

std::shared_ptr<const AmclMap> HotelMap(int rooms) {
  static std::map<int, std::shared_ptr<const AmclMap>> cache;
  auto it = cache.find(rooms);
  if (it == cache.end()) {
    it = cache.emplace(rooms, MakeAmclMap(RasterizeWorld(BenchHotel(rooms, 0)), 2.0)).first;
  }
  return it->second;
}

// A point 2 m into the first corridor (the twin guard's estimate walking a corridor).
Vec2 CorridorPoint(const World& w) {
  for (const Room& room : w.rooms) {
    if (room.type != "corridor") continue;
    const Aabb b = PolygonBounds(room.polygon);
    return b.max.x - b.min.x > b.max.y - b.min.y ? Vec2{b.min.x + 2.0, 0.5 * (b.min.y + b.max.y)}
                                                 : Vec2{0.5 * (b.min.x + b.max.x), b.min.y + 2.0};
  }
  return {0.0, 0.0};
}

void BM_GridSymmetriesFind(benchmark::State& state) {
  const auto map = HotelMap(static_cast<int>(state.range(0)));
  size_t found = 0;
  for (auto _ : state) {
    const GridSymmetries s(map);
    found = s.transforms().size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["candidates"] = static_cast<double>(found);
  state.counters["cells"] = static_cast<double>(map->grid.width) * map->grid.height;
}
BENCHMARK(BM_GridSymmetriesFind)->Arg(20)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_GridTwinsAtEstimate(benchmark::State& state) {
  const int rooms = static_cast<int>(state.range(0));
  const auto map = HotelMap(rooms);
  const GridSymmetries s(map);
  const Vec2 p = CorridorPoint(BenchHotel(rooms, 0));
  int twins = 0;
  for (auto _ : state) {
    const GridSymmetries::WallView view = s.See(p);
    twins = 0;
    for (const Pose2& t : s.transforms()) twins += s.TwinAt(t, view);
    benchmark::DoNotOptimize(twins);
  }
  state.counters["twins"] = twins;
}
BENCHMARK(BM_GridTwinsAtEstimate)->Arg(20)->Arg(100)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace semloc
