#include "localization/particle_clusters.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

namespace semloc {

double PositionSpread(const ParticleCluster& cluster) {
  const Eigen::Matrix3d& c = cluster.covariance;
  const double mean = 0.5 * (c(0, 0) + c(1, 1));
  const double half_diff = 0.5 * (c(0, 0) - c(1, 1));
  const double largest = mean + std::sqrt(half_diff * half_diff + c(0, 1) * c(1, 0));
  return std::sqrt(std::max(0.0, largest));
}

namespace {

// The yaw bins yaw - 1, yaw, yaw + 1 (the yaw axis wraps around) as a bit mask.
uint64_t YawNeighbourhood(int yaw) {
  const int down = yaw == 0 ? kYawBins - 1 : yaw - 1;
  const int up = yaw + 1 == kYawBins ? 0 : yaw + 1;
  return (uint64_t{1} << down) | (uint64_t{1} << yaw) | (uint64_t{1} << up);
}

}  // namespace

int32_t ParticleClusterer::Root(int32_t b) {
  while (parent_[b] != b) {
    parent_[b] = parent_[parent_[b]];  // path halving
    b = parent_[b];
  }
  return b;
}

void ParticleClusterer::Cluster(const ParticleSet& particles,
                                std::vector<ParticleCluster>* clusters) {
  const size_t n = particles.size();
  clusters->clear();
  if (n == 0) return;

  // The occupied bins (ids in order of first appearance), each particle's bin, bin weights.
  double total = 0.0;
  for (size_t i = 0; i < n; ++i) total += particles.weight[i];
  const bool weighted = total > 0.0;  // else every particle counts 1
  bins_.Reset(n);
  particle_bin_.resize(n);
  bin_weight_.clear();
  for (size_t i = 0; i < n; ++i) {
    bool inserted;
    const int32_t b =
        bins_.Insert(PoseBin(particles.x_m[i], particles.y_m[i], particles.yaw_rad[i]), &inserted);
    if (inserted) bin_weight_.push_back(0.0);
    bin_weight_[static_cast<size_t>(b)] += weighted ? particles.weight[i] : 1.0;
    particle_bin_[i] = b;
  }
  const int32_t nbins = static_cast<int32_t>(bins_.size());

  // Core bins hold at least core_bin_share_ of the heaviest bin's weight.
  const double core_min =
      core_bin_share_ * *std::max_element(bin_weight_.begin(), bin_weight_.end());
  const int32_t ncols = static_cast<int32_t>(bins_.columns());
  core_mask_.assign(static_cast<size_t>(ncols), 0);
  for (int32_t b = 0; b < nbins; ++b) {
    if (bin_weight_[static_cast<size_t>(b)] >= core_min) {
      core_mask_[static_cast<size_t>(bins_.BinColumn(b))] |= uint64_t{1} << bins_.BinYaw(b);
    }
  }

  parent_.resize(static_cast<size_t>(nbins));
  std::iota(parent_.begin(), parent_.end(), 0);
  tree_size_.assign(static_cast<size_t>(nbins), 1);
  // Joins the trees of roots ra and rb (union by size keeps them shallow); the new root.
  const auto link = [&](int32_t ra, int32_t rb) {
    if (ra == rb) return ra;
    if (tree_size_[static_cast<size_t>(ra)] < tree_size_[static_cast<size_t>(rb)]) std::swap(ra, rb);
    parent_[static_cast<size_t>(rb)] = ra;
    tree_size_[static_cast<size_t>(ra)] += tree_size_[static_cast<size_t>(rb)];
    return ra;
  };
  // Union touching core bins, column by column. Adjacency is symmetric, so the yaw
  // neighbour above within the column and the four columns "after" this one (in x, then y
  // order) cover every adjacent pair once.
  constexpr int kForward[4][2] = {{0, 1}, {1, -1}, {1, 0}, {1, 1}};
  for (int32_t c = 0; c < ncols; ++c) {
    const uint64_t core = core_mask_[static_cast<size_t>(c)];
    if (!core) continue;
    for (uint64_t m = core; m; m &= m - 1) {
      const int yaw = std::countr_zero(m);
      const int up = yaw + 1 == kYawBins ? 0 : yaw + 1;
      if ((core >> up) & 1u) {
        link(Root(bins_.ColumnBin(c, yaw)), Root(bins_.ColumnBin(c, up)));
      }
    }
    const BinIndex k = bins_.ColumnIndex(c);
    for (const auto& d : kForward) {
      const int32_t c2 = bins_.FindColumn(k.ix + d[0], k.iy + d[1]);
      if (c2 < 0) continue;
      const uint64_t core2 = core_mask_[static_cast<size_t>(c2)];
      if (!core2) continue;
      for (uint64_t m = core; m; m &= m - 1) {
        const int yaw = std::countr_zero(m);
        int32_t root = Root(bins_.ColumnBin(c, yaw));
        for (uint64_t t = core2 & YawNeighbourhood(yaw); t; t &= t - 1) {
          root = link(root, Root(bins_.ColumnBin(c2, std::countr_zero(t))));
        }
      }
    }
  }
  // A fringe bin joins the cluster of its heaviest touching core bin, or stays alone; it
  // never links two clusters.
  for (int32_t c = 0; c < ncols; ++c) {
    const uint64_t fringe = bins_.ColumnMask(c) & ~core_mask_[static_cast<size_t>(c)];
    if (!fringe) continue;
    const BinIndex k = bins_.ColumnIndex(c);
    int32_t around[9];
    int count = 0;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        const int32_t c2 = dx == 0 && dy == 0 ? c : bins_.FindColumn(k.ix + dx, k.iy + dy);
        if (c2 >= 0 && core_mask_[static_cast<size_t>(c2)]) around[count++] = c2;
      }
    }
    for (uint64_t m = fringe; m; m &= m - 1) {
      const int yaw = std::countr_zero(m);
      int32_t best = -1;
      for (int j = 0; j < count; ++j) {
        for (uint64_t t = core_mask_[static_cast<size_t>(around[j])] & YawNeighbourhood(yaw); t;
             t &= t - 1) {
          const int32_t other = bins_.ColumnBin(around[j], std::countr_zero(t));
          const double wo = bin_weight_[static_cast<size_t>(other)];
          if (best < 0 || wo > bin_weight_[static_cast<size_t>(best)] ||
              (wo == bin_weight_[static_cast<size_t>(best)] && other < best)) {
            best = other;
          }
        }
      }
      if (best >= 0) parent_[static_cast<size_t>(bins_.ColumnBin(c, yaw))] = Root(best);
    }
  }

  // Cluster ids in order of first appearance along the particles (bin ids already are).
  bin_cluster_.assign(static_cast<size_t>(nbins), -1);
  int32_t nclusters = 0;
  for (int32_t b = 0; b < nbins; ++b) {
    int32_t& root_id = bin_cluster_[static_cast<size_t>(Root(b))];
    if (root_id < 0) root_id = nclusters++;
    bin_cluster_[static_cast<size_t>(b)] = root_id;
  }

  // First pass: weights, sums for the means.
  sums_.assign(static_cast<size_t>(nclusters), Sums{});
  for (size_t i = 0; i < n; ++i) {
    Sums& a = sums_[static_cast<size_t>(bin_cluster_[static_cast<size_t>(particle_bin_[i])])];
    const double w = weighted ? particles.weight[i] : 1.0;
    const double c = std::cos(particles.yaw_rad[i]);
    const double s = std::sin(particles.yaw_rad[i]);
    a.w += w;
    a.x += w * particles.x_m[i];
    a.y += w * particles.y_m[i];
    a.c += w * c;
    a.s += w * s;
    ++a.count;
  }
  for (Sums& a : sums_) {
    a.mx = a.w > 0.0 ? a.x / a.w : 0.0;
    a.my = a.w > 0.0 ? a.y / a.w : 0.0;
    a.myaw = std::atan2(a.s, a.c);
  }
  // Second pass: covariance about the means (stable where one-pass sums would cancel).
  for (size_t i = 0; i < n; ++i) {
    Sums& a = sums_[static_cast<size_t>(bin_cluster_[static_cast<size_t>(particle_bin_[i])])];
    const double w = weighted ? particles.weight[i] : 1.0;
    const double dx = particles.x_m[i] - a.mx;
    const double dy = particles.y_m[i] - a.my;
    double da = particles.yaw_rad[i] - a.myaw;  // both in [-pi, pi]: one wrap suffices
    da = da > M_PI ? da - 2.0 * M_PI : (da < -M_PI ? da + 2.0 * M_PI : da);
    a.xx += w * dx * dx;
    a.xy += w * dx * dy;
    a.xa += w * dx * da;
    a.yy += w * dy * dy;
    a.ya += w * dy * da;
    a.aa += w * da * da;
  }

  // Heaviest first; ties keep the order of first appearance.
  order_.resize(static_cast<size_t>(nclusters));
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int32_t a, int32_t b) {
    const double wa = sums_[static_cast<size_t>(a)].w, wb = sums_[static_cast<size_t>(b)].w;
    return wa > wb || (wa == wb && a < b);
  });
  clusters->resize(static_cast<size_t>(nclusters));
  for (size_t j = 0; j < order_.size(); ++j) {
    const Sums& a = sums_[static_cast<size_t>(order_[j])];
    ParticleCluster& cl = (*clusters)[j];
    const double norm = a.w > 0.0 ? 1.0 / a.w : 0.0;
    cl.weight = weighted ? a.w / total : a.w / static_cast<double>(n);
    cl.count = a.count;
    cl.mean = {a.mx, a.my, a.myaw};
    cl.covariance << a.xx, a.xy, a.xa, a.xy, a.yy, a.ya, a.xa, a.ya, a.aa;
    cl.covariance *= norm;
  }
}

}  // namespace semloc
