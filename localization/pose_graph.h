// SE(2) pose graph optimisation: Grisetti, Kuemmerle, Stachniss and Burgard 2010, "A tutorial
// on graph-based SLAM" (IEEE ITS Magazine), section IV. Nodes are robot poses x_i = (t_i,
// theta_i); an edge <i, j> holds a measured relative pose z_ij of j seen from i and its
// information matrix Omega_ij. The error of an edge (Eq. 30) is
//     e_ij = t2v(Z_ij^-1 (X_i^-1 X_j)),
// and the graph minimises F(x) = sum e_ij^T Omega_ij e_ij (Eq. 4) by Levenberg-Marquardt on
// the linearised system (Eq. 12-16): with the Jacobians A_ij = de_ij/dx_i and B_ij =
// de_ij/dx_j of Eq. 32-33, H and b accumulate per edge (Eq. 34)
//     H_ii += A^T Omega A, H_ij += A^T Omega B, H_jj += B^T Omega B,
//     b_i  += A^T Omega e, b_j  += B^T Omega e,
// and (H + lambda I) dx = -b is solved with Eigen's sparse Cholesky (SimplicialLDLT), the
// first node held fixed (the gauge freedom, section IV-C). Edges marked robust (loop
// closures, which can be wrong) are weighted by the Huber kernel (Hartley and Zisserman,
// appendix A6.8) through iteratively reweighted least squares: weight 1 within huber_delta
// of the whitened residual, delta / |e|_Omega beyond.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "worlds/geometry.h"

namespace semloc {

struct PoseGraphParams {
  // Levenberg-Marquardt iterations: g2o's default for 2D SLAM datasets is 10-20; a graph
  // built from a drifting front end converges in 3-8 from its odometry chain.
  int max_iterations = 20;
  // Initial damping (Nielsen 1999 start tau 1e-3 of max diag H; a small absolute value here:
  // the chain is close to its optimum).
  double initial_lambda = 1e-4;
  // Stop when the relative decrease of F is below this (g2o's default epsilon 1e-5, tighter).
  double min_relative_decrease = 1e-6;
  // Huber threshold in units of the whitened residual sqrt(e^T Omega e): 1.345 is the
  // classical 95 % efficiency constant for Gaussian residuals (Huber 1981); a loop closure
  // farther than that from the chain's consensus is down-weighted.
  double huber_delta = 1.345;
};

// Throws InputError naming `source` and the field: iterations < 0, a damping or a decrease
// that is negative or not finite, a Huber threshold that is not positive.
void CheckPoseGraphParams(const PoseGraphParams& params, const std::string& source);

// The information matrix Omega = diag(1/sigma_t^2, 1/sigma_t^2, 1/sigma_r^2) of an edge whose
// translation and rotation errors are independent with these standard deviations.
Eigen::Matrix3d EdgeInformation(double sigma_translation_m, double sigma_rotation_rad);

struct PoseGraphEdge {
  int from = 0, to = 0;
  Pose2 measurement;  // z_ij: the pose of `to` in the frame of `from`
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  // Omega_ij (x, y, theta)
  bool robust = false;                                        // Huber-weighted (loop closures)
};

struct PoseGraphSummary {
  double initial_chi2 = 0.0;  // F(x) before, Huber-weighted
  double final_chi2 = 0.0;
  int iterations = 0;
  int downweighted_edges = 0;  // robust edges beyond huber_delta at the end
};

class PoseGraph2D {
 public:
  // Returns the node's index.
  int AddNode(const Pose2& initial);
  // Both ends must be existing nodes, the information matrix symmetric positive definite
  // (the core asserts the indices).
  void AddEdge(const PoseGraphEdge& edge);

  PoseGraphSummary Optimize(const PoseGraphParams& params = {});

  // e_ij of Eq. 30 for an edge at the current poses.
  Eigen::Vector3d EdgeError(const PoseGraphEdge& edge) const;

  const std::vector<Pose2>& Poses() const { return poses_; }
  const std::vector<PoseGraphEdge>& Edges() const { return edges_; }

 private:
  double Chi2(const PoseGraphParams& params, int* downweighted) const;

  std::vector<Pose2> poses_;
  std::vector<PoseGraphEdge> edges_;
};

}  // namespace semloc
