#include "localization/likelihood_field_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <immintrin.h>

namespace semloc {

LikelihoodFieldModel::LikelihoodFieldModel(std::shared_ptr<const AmclMap> map,
                                           const LikelihoodFieldParams& params)
    : map_(std::move(map)), params_(params) {}

double LikelihoodFieldModel::BeamProbability(double d_m, double range_max_m) const {
  const double d = std::min(d_m, map_->max_distance_m);
  const double denom = 2.0 * params_.sigma_hit_m * params_.sigma_hit_m;
  return params_.z_hit * std::exp(-(d * d) / denom) + params_.z_rand / range_max_m;
}

double LikelihoodFieldModel::PerfectFitLogLikelihood(const ScanBeams& beams) const {
  const double k = static_cast<double>(beams.size());
  if (k == 0.0) return 0.0;
  const double pz = BeamProbability(0.0, beams.range_max_m);
  return params_.product ? k * std::log(pz) : std::log1p(k * pz * pz * pz);
}

void LikelihoodFieldModel::BuildTable(double range_max_m) {
  const OccupancyGrid& g = map_->grid;
  stride_ = g.width + 2;
  const auto value = [&](double d) {
    const double pz = BeamProbability(d, range_max_m);
    return static_cast<float>(params_.product ? std::log(pz) : pz * pz * pz);
  };
  table_.assign(static_cast<size_t>(stride_) * (g.height + 2), value(map_->max_distance_m));
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      table_[static_cast<size_t>(y + 1) * stride_ + x + 1] = value(map_->distance_m[g.Index(x, y)]);
    }
  }
  table_range_max_m_ = range_max_m;
}

namespace {

// Everything the inner loop reads, for one scan.
struct FieldKernel {
  const float* table;
  int stride;
  float max_gx, max_gy;  // clamp bounds (the far border cells)
  float inv_res, origin_gx, origin_gy;
  const float* beam_gx;  // end points in cells, base frame
  const float* beam_gy;
  size_t beams;
  const float* x;
  const float* y;
  const float* yaw;
  float* sum;  // per particle: sum over beams of the table value
};

// One particle; the reference the vector path reproduces bit for bit (same operations in
// the same order, no fused multiply-add).
inline void SumOne(const FieldKernel& k, size_t i) {
  const float cs = std::cos(k.yaw[i]);
  const float sn = std::sin(k.yaw[i]);
  const float gx0 = k.x[i] * k.inv_res - k.origin_gx;
  const float gy0 = k.y[i] * k.inv_res - k.origin_gy;
  float sum = 0.0f;
  for (size_t b = 0; b < k.beams; ++b) {
    float gx = gx0 + (cs * k.beam_gx[b] - sn * k.beam_gy[b]);
    float gy = gy0 + (sn * k.beam_gx[b] + cs * k.beam_gy[b]);
    gx = std::min(std::max(gx, 0.0f), k.max_gx);
    gy = std::min(std::max(gy, 0.0f), k.max_gy);
    sum += k.table[static_cast<int>(gy) * k.stride + static_cast<int>(gx)];
  }
  k.sum[i] = sum;
}

void SumGeneric(const FieldKernel& k, size_t begin, size_t end) {
  for (size_t i = begin; i < end; ++i) SumOne(k, i);
}

// Eight particles per step in AVX2 lanes, the table read by one gather per beam. Compiled
// for AVX2 whatever the build's target and chosen at run time (SumFor).
__attribute__((target("avx2"))) void SumAvx2(const FieldKernel& k, size_t begin, size_t end) {
  const __m256 zero = _mm256_setzero_ps();
  const __m256 max_gx = _mm256_set1_ps(k.max_gx);
  const __m256 max_gy = _mm256_set1_ps(k.max_gy);
  const __m256 inv_res = _mm256_set1_ps(k.inv_res);
  const __m256 origin_gx = _mm256_set1_ps(k.origin_gx);
  const __m256 origin_gy = _mm256_set1_ps(k.origin_gy);
  const __m256i stride = _mm256_set1_epi32(k.stride);
  size_t i = begin;
  for (; i + 8 <= end; i += 8) {
    alignas(32) float c[8], s[8];
    for (int l = 0; l < 8; ++l) {
      c[l] = std::cos(k.yaw[i + l]);
      s[l] = std::sin(k.yaw[i + l]);
    }
    const __m256 cs = _mm256_load_ps(c);
    const __m256 sn = _mm256_load_ps(s);
    const __m256 gx0 = _mm256_sub_ps(_mm256_mul_ps(_mm256_loadu_ps(k.x + i), inv_res), origin_gx);
    const __m256 gy0 = _mm256_sub_ps(_mm256_mul_ps(_mm256_loadu_ps(k.y + i), inv_res), origin_gy);
    __m256 sum = zero;
    for (size_t b = 0; b < k.beams; ++b) {
      const __m256 bx = _mm256_set1_ps(k.beam_gx[b]);
      const __m256 by = _mm256_set1_ps(k.beam_gy[b]);
      __m256 gx = _mm256_add_ps(gx0, _mm256_sub_ps(_mm256_mul_ps(cs, bx), _mm256_mul_ps(sn, by)));
      __m256 gy = _mm256_add_ps(gy0, _mm256_add_ps(_mm256_mul_ps(sn, bx), _mm256_mul_ps(cs, by)));
      gx = _mm256_min_ps(_mm256_max_ps(gx, zero), max_gx);
      gy = _mm256_min_ps(_mm256_max_ps(gy, zero), max_gy);
      const __m256i cell = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_cvttps_epi32(gy), stride),
                                            _mm256_cvttps_epi32(gx));
      sum = _mm256_add_ps(sum, _mm256_i32gather_ps(k.table, cell, 4));
    }
    _mm256_storeu_ps(k.sum + i, sum);
  }
  for (; i < end; ++i) SumOne(k, i);
}

using SumFn = void (*)(const FieldKernel&, size_t, size_t);
SumFn SumFor() {
  static const SumFn fn = __builtin_cpu_supports("avx2") ? SumAvx2 : SumGeneric;
  return fn;
}

}  // namespace

bool LikelihoodFieldModel::VectorLoopAvailable() { return SumFor() == SumAvx2; }

void LikelihoodFieldModel::LogLikelihoods(const ScanBeams& beams, const ParticleSet& particles,
                                          std::span<float> out, AmclWorkers* workers) {
  assert(out.size() == particles.size());
  const size_t n = particles.size();
  const size_t nb = beams.size();
  if (nb == 0) {
    std::fill(out.begin(), out.end(), 0.0f);
    return;
  }
  if (beams.range_max_m != table_range_max_m_) BuildTable(beams.range_max_m);

  const OccupancyGrid& g = map_->grid;
  const float inv_res = static_cast<float>(1.0 / g.resolution_m);
  beam_gx_.resize(nb);
  beam_gy_.resize(nb);
  for (size_t k = 0; k < nb; ++k) {
    beam_gx_[k] = beams.end_x_m[k] * inv_res;
    beam_gy_[k] = beams.end_y_m[k] * inv_res;
  }
  // Cell coordinates are shifted by the one-cell border; clamping into the padded table
  // sends every off-map end point to a border cell, which holds the capped distance's value.
  FieldKernel k;
  k.table = table_.data();
  k.stride = stride_;
  k.max_gx = static_cast<float>(g.width + 1);
  k.max_gy = static_cast<float>(g.height + 1);
  k.inv_res = inv_res;
  k.origin_gx = static_cast<float>(g.origin.x) * inv_res - 1.0f;
  k.origin_gy = static_cast<float>(g.origin.y) * inv_res - 1.0f;
  k.beam_gx = beam_gx_.data();
  k.beam_gy = beam_gy_.data();
  k.beams = nb;
  k.x = particles.x_m.data();
  k.y = particles.y_m.data();
  k.yaw = particles.yaw_rad.data();
  k.sum = out.data();
  const SumFn sum_fn = plain_loop_ ? SumGeneric : SumFor();
  const bool product = params_.product;
  const auto chunk = [&](int c) {
    const size_t begin = static_cast<size_t>(c) * kParticleChunk;
    const size_t end = std::min(n, begin + kParticleChunk);
    sum_fn(k, begin, end);
    // ROS's weight 1 + sum pz^3 as a log; the product form's sum of logs is one already.
    if (!product) {
      for (size_t i = begin; i < end; ++i) out[i] = std::log1p(out[i]);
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
