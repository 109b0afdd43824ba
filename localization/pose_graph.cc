#include "localization/pose_graph.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cassert>
#include <cmath>

#include "worlds/input_error.h"

namespace semloc {

Eigen::Matrix3d EdgeInformation(double sigma_translation_m, double sigma_rotation_rad) {
  Eigen::Matrix3d omega = Eigen::Matrix3d::Zero();
  omega(0, 0) = omega(1, 1) = 1.0 / (sigma_translation_m * sigma_translation_m);
  omega(2, 2) = 1.0 / (sigma_rotation_rad * sigma_rotation_rad);
  return omega;
}

void CheckPoseGraphParams(const PoseGraphParams& p, const std::string& source) {
  auto fail = [&](const char* field, const std::string& what) {
    throw InputError(source, 0, field, what);
  };
  if (p.max_iterations < 0) fail("max_iterations", "must be >= 0");
  if (!(std::isfinite(p.initial_lambda) && p.initial_lambda >= 0.0)) {
    fail("initial_lambda", "must be a finite number >= 0");
  }
  if (!(std::isfinite(p.min_relative_decrease) && p.min_relative_decrease >= 0.0)) {
    fail("min_relative_decrease", "must be a finite number >= 0");
  }
  if (!(std::isfinite(p.huber_delta) && p.huber_delta > 0.0)) {
    fail("huber_delta", "must be a finite number > 0");
  }
}

int PoseGraph2D::AddNode(const Pose2& initial) {
  poses_.push_back(initial);
  return static_cast<int>(poses_.size()) - 1;
}

void PoseGraph2D::AddEdge(const PoseGraphEdge& edge) {
  assert(edge.from >= 0 && edge.to >= 0 && edge.from < static_cast<int>(poses_.size()) &&
         edge.to < static_cast<int>(poses_.size()) && edge.from != edge.to);
  edges_.push_back(edge);
}

Eigen::Vector3d PoseGraph2D::EdgeError(const PoseGraphEdge& edge) const {
  // Eq. 30: e = t2v(Z^-1 (X_i^-1 X_j)); X_i^-1 X_j is RelativePose(x_i, x_j).
  const Pose2& xi = poses_[static_cast<size_t>(edge.from)];
  const Pose2& xj = poses_[static_cast<size_t>(edge.to)];
  const double ci = std::cos(xi.yaw_rad), si = std::sin(xi.yaw_rad);
  const double dx = xj.x - xi.x, dy = xj.y - xi.y;
  const double rx = ci * dx + si * dy, ry = -si * dx + ci * dy;  // R_i^T (t_j - t_i)
  const Pose2& z = edge.measurement;
  const double cz = std::cos(z.yaw_rad), sz = std::sin(z.yaw_rad);
  const double ex = rx - z.x, ey = ry - z.y;
  return {cz * ex + sz * ey, -sz * ex + cz * ey,
          NormalizeAngle(xj.yaw_rad - xi.yaw_rad - z.yaw_rad)};
}

double PoseGraph2D::Chi2(const PoseGraphParams& params, int* downweighted) const {
  // The Huber-weighted F(x): rho(s) = s for sqrt(s) <= delta, 2 delta sqrt(s) - delta^2 beyond.
  double sum = 0.0;
  int far = 0;
  const double d = params.huber_delta;
  for (const PoseGraphEdge& edge : edges_) {
    const Eigen::Vector3d e = EdgeError(edge);
    const double s = e.dot(edge.information * e);
    if (edge.robust && s > d * d) {
      sum += 2.0 * d * std::sqrt(s) - d * d;
      ++far;
    } else {
      sum += s;
    }
  }
  if (downweighted != nullptr) *downweighted = far;
  return sum;
}

PoseGraphSummary PoseGraph2D::Optimize(const PoseGraphParams& params) {
  PoseGraphSummary summary;
  summary.initial_chi2 = Chi2(params, nullptr);
  summary.final_chi2 = summary.initial_chi2;
  const int n = static_cast<int>(poses_.size());
  if (n < 2 || edges_.empty()) return summary;
  // Node 0 is fixed: the unknowns are nodes 1..n-1, three each.
  const int dim = 3 * (n - 1);
  double lambda = params.initial_lambda;
  double chi2 = summary.initial_chi2;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(edges_.size() * 36 + static_cast<size_t>(dim));
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  bool analysed = false;
  for (int it = 0; it < params.max_iterations; ++it) {
    triplets.clear();
    Eigen::VectorXd b = Eigen::VectorXd::Zero(dim);
    for (const PoseGraphEdge& edge : edges_) {
      const Pose2& xi = poses_[static_cast<size_t>(edge.from)];
      const Pose2& xj = poses_[static_cast<size_t>(edge.to)];
      const double ci = std::cos(xi.yaw_rad), si = std::sin(xi.yaw_rad);
      const double cz = std::cos(edge.measurement.yaw_rad), sz = std::sin(edge.measurement.yaw_rad);
      Eigen::Matrix2d rz_t;  // R_z^T
      rz_t << cz, sz, -sz, cz;
      Eigen::Matrix2d ri_t;  // R_i^T
      ri_t << ci, si, -si, ci;
      Eigen::Matrix2d dri_t;  // d R_i^T / d theta_i
      dri_t << -si, ci, -ci, -si;
      const Eigen::Vector2d dt(xj.x - xi.x, xj.y - xi.y);
      // Eq. 32-33.
      Eigen::Matrix3d a = Eigen::Matrix3d::Zero(), bj = Eigen::Matrix3d::Zero();
      a.block<2, 2>(0, 0) = -rz_t * ri_t;
      a.block<2, 1>(0, 2) = rz_t * dri_t * dt;
      a(2, 2) = -1.0;
      bj.block<2, 2>(0, 0) = rz_t * ri_t;
      bj(2, 2) = 1.0;
      const Eigen::Vector3d e = EdgeError(edge);
      Eigen::Matrix3d omega = edge.information;
      if (edge.robust) {
        const double s = std::sqrt(std::max(0.0, e.dot(omega * e)));
        if (s > params.huber_delta) omega *= params.huber_delta / s;  // IRLS Huber weight
      }
      // Eq. 34, node 0's rows and columns left out.
      const int i = edge.from - 1, j = edge.to - 1;
      const Eigen::Matrix3d blocks[2][2] = {
          {a.transpose() * omega * a, a.transpose() * omega * bj},
          {bj.transpose() * omega * a, bj.transpose() * omega * bj}};
      const int index[2] = {i, j};
      for (int u = 0; u < 2; ++u) {
        if (index[u] < 0) continue;
        const Eigen::Vector3d g = (u == 0 ? a : bj).transpose() * omega * e;
        b.segment<3>(3 * index[u]) += g;
        for (int v = 0; v < 2; ++v) {
          if (index[v] < 0) continue;
          for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) {
              triplets.emplace_back(3 * index[u] + r, 3 * index[v] + c, blocks[u][v](r, c));
            }
          }
        }
      }
    }
    const size_t structure = triplets.size();
    bool accepted = false;
    while (!accepted && it < params.max_iterations) {
      triplets.resize(structure);
      // Levenberg's damping on the diagonal (Eq. 16 with lambda I); a small floor keeps a
      // node seen by no edge solvable.
      for (int k = 0; k < dim; ++k) triplets.emplace_back(k, k, lambda + 1e-9);
      Eigen::SparseMatrix<double> h(dim, dim);
      h.setFromTriplets(triplets.begin(), triplets.end());
      if (!analysed) {
        solver.analyzePattern(h);
        analysed = true;
      }
      solver.factorize(h);
      if (solver.info() != Eigen::Success) {
        lambda = std::max(1e-6, lambda * 10.0);
        ++it;
        continue;
      }
      const Eigen::VectorXd dx = solver.solve(-b);
      const std::vector<Pose2> saved = poses_;
      for (int k = 1; k < n; ++k) {
        Pose2& p = poses_[static_cast<size_t>(k)];
        p.x += dx(3 * (k - 1));
        p.y += dx(3 * (k - 1) + 1);
        p.yaw_rad = NormalizeAngle(p.yaw_rad + dx(3 * (k - 1) + 2));
      }
      const double next = Chi2(params, nullptr);
      if (next < chi2) {
        accepted = true;
        const double decrease = (chi2 - next) / std::max(chi2, 1e-300);
        chi2 = next;
        lambda = std::max(1e-12, lambda * 0.1);
        summary.iterations = it + 1;
        if (decrease < params.min_relative_decrease) it = params.max_iterations;
      } else {
        poses_ = saved;
        lambda = std::max(1e-6, lambda * 10.0);
        ++it;
      }
    }
  }
  summary.final_chi2 = Chi2(params, &summary.downweighted_edges);
  return summary;
}

}  // namespace semloc
