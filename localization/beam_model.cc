#include "localization/beam_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace semloc {

float CastRay(const OccupancyGrid& grid, float x, float y, float dx, float dy, float max_range_m) {
  const float inv_res = static_cast<float>(1.0 / grid.resolution_m);
  const float gx = (x - static_cast<float>(grid.origin.x)) * inv_res;
  const float gy = (y - static_cast<float>(grid.origin.y)) * inv_res;
  int ix = static_cast<int>(std::floor(gx));
  int iy = static_cast<int>(std::floor(gy));
  const auto blocked = [&](int cx, int cy) {
    return !grid.Inside(cx, cy) || !CellFree(grid.At(cx, cy));
  };
  if (blocked(ix, iy)) return 0.0f;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const int step_x = dx > 0.0f ? 1 : -1;
  const int step_y = dy > 0.0f ? 1 : -1;
  // Ray parameter t (in cells) at which the next vertical / horizontal cell edge is crossed,
  // and the increments between successive edges.
  const float delta_x = dx != 0.0f ? std::abs(1.0f / dx) : kInf;
  const float delta_y = dy != 0.0f ? std::abs(1.0f / dy) : kInf;
  float next_x = dx != 0.0f ? (dx > 0.0f ? (ix + 1 - gx) : (gx - ix)) * delta_x : kInf;
  float next_y = dy != 0.0f ? (dy > 0.0f ? (iy + 1 - gy) : (gy - iy)) * delta_y : kInf;
  const float max_t = max_range_m * inv_res;
  for (;;) {
    float t;
    if (next_x < next_y) {
      t = next_x;
      next_x += delta_x;
      ix += step_x;
    } else {
      t = next_y;
      next_y += delta_y;
      iy += step_y;
    }
    if (t >= max_t) return max_range_m;
    if (blocked(ix, iy)) return t * static_cast<float>(grid.resolution_m);
  }
}

BeamModel::BeamModel(std::shared_ptr<const AmclMap> map, const BeamModelParams& params)
    : map_(std::move(map)), params_(params) {}

double BeamModel::BeamProbability(double z_m, double expected_m, double range_max_m) const {
  const double dz = z_m - expected_m;
  double pz =
      params_.z_hit * std::exp(-(dz * dz) / (2.0 * params_.sigma_hit_m * params_.sigma_hit_m));
  if (dz < 0.0)
    pz += params_.z_short * params_.lambda_short * std::exp(-params_.lambda_short * z_m);
  pz += params_.z_rand / range_max_m;
  return pz;
}

double BeamModel::PerfectFitLogLikelihood(const ScanBeams& beams) const {
  double sum = 0.0;
  for (size_t k = 0; k < beams.size(); ++k) {
    const double pz = BeamProbability(beams.range_m[k], beams.range_m[k], beams.range_max_m);
    sum += pz * pz * pz;
  }
  return std::log1p(sum);
}

void BeamModel::LogLikelihoods(const ScanBeams& beams, const ParticleSet& particles,
                               std::span<float> out, AmclWorkers* workers) const {
  assert(out.size() == particles.size());
  const size_t n = particles.size();
  const size_t nb = beams.size();
  const OccupancyGrid& grid = map_->grid;
  const float range_max = static_cast<float>(beams.range_max_m);
  const float mx = static_cast<float>(beams.sensor_pose.x);
  const float my = static_cast<float>(beams.sensor_pose.y);
  const auto chunk = [&](int c) {
    const size_t begin = static_cast<size_t>(c) * kParticleChunk;
    const size_t end = std::min(n, begin + kParticleChunk);
    for (size_t i = begin; i < end; ++i) {
      const float cs = std::cos(particles.yaw_rad[i]);
      const float sn = std::sin(particles.yaw_rad[i]);
      const float sx = particles.x_m[i] + cs * mx - sn * my;  // sensor position in the map
      const float sy = particles.y_m[i] + sn * mx + cs * my;
      double p = 1.0;
      for (size_t k = 0; k < nb; ++k) {
        const float dx = cs * beams.dir_cos[k] - sn * beams.dir_sin[k];
        const float dy = sn * beams.dir_cos[k] + cs * beams.dir_sin[k];
        const float expected = CastRay(grid, sx, sy, dx, dy, range_max);
        const double pz = BeamProbability(beams.range_m[k], expected, range_max);
        p += pz * pz * pz;
      }
      out[i] = static_cast<float>(std::log(p));
    }
  };
  const int chunks = ParticleChunkCount(n);
  if (workers) {
    workers->Run(chunks, chunk);
  } else {
    for (int c = 0; c < chunks; ++c) chunk(c);
  }
}

}  // namespace semloc
