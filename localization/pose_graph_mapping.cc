#include "localization/pose_graph_mapping.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "worlds/input_error.h"

namespace semloc {

void CheckPoseGraphMappingParams(const PoseGraphMappingParams& p, const std::string& source) {
  CheckLoopClosureParams(p.closure, source);
  CheckPoseGraphParams(p.graph, source);
  auto fail = [&](const char* field, const std::string& what) {
    throw InputError(source, 0, field, what);
  };
  if (p.rounds < 1) fail("rounds", "must be at least 1");
  if (!(std::isfinite(p.chain_sigma_translation_m) && p.chain_sigma_translation_m > 0.0)) {
    fail("chain_sigma_translation_m", "must be a finite distance > 0");
  }
  if (!(std::isfinite(p.chain_sigma_rotation_rad) && p.chain_sigma_rotation_rad > 0.0)) {
    fail("chain_sigma_rotation_rad", "must be a finite angle > 0");
  }
}

namespace {}  // namespace

PoseGraphMappingResult OptimizeTrajectory(const std::vector<MappedScan>& trajectory,
                                          const std::vector<LaserScan>& scans,
                                          const PoseGraphMappingParams& params,
                                          const OccupancyMapperParams& mapper) {
  if (scans.size() != trajectory.size()) {
    throw std::logic_error("OptimizeTrajectory: one scan per trajectory entry expected");
  }
  const auto t0 = std::chrono::steady_clock::now();
  PoseGraphMappingResult result;
  std::vector<double> stamps;
  for (const MappedScan& m : trajectory) {
    result.poses.push_back(m.pose);
    stamps.push_back(m.stamp_s);
  }
  if (trajectory.size() < 2) return result;
  // The chain: the front end's relative poses, which the optimisation keeps where no closure
  // disagrees with them.
  std::vector<PoseGraphEdge> chain;
  const Eigen::Matrix3d chain_omega =
      EdgeInformation(params.chain_sigma_translation_m, params.chain_sigma_rotation_rad);
  for (size_t k = 1; k < trajectory.size(); ++k) {
    PoseGraphEdge e;
    e.from = static_cast<int>(k - 1);
    e.to = static_cast<int>(k);
    e.measurement = RelativePose(trajectory[k - 1].pose, trajectory[k].pose);
    e.information = chain_omega;
    chain.push_back(e);
  }
  const Eigen::Matrix3d closure_omega =
      EdgeInformation(params.closure.sigma_translation_m, params.closure.sigma_rotation_rad);
  LoopClosureDetector detector(params.closure, mapper);
  for (int round = 0; round < params.rounds; ++round) {
    const std::vector<LoopClosure> closures = detector.Find(result.poses, stamps, scans);
    PoseGraph2D graph;
    for (const Pose2& p : result.poses) graph.AddNode(p);
    for (const PoseGraphEdge& e : chain) graph.AddEdge(e);
    for (const LoopClosure& c : closures) {
      PoseGraphEdge e;
      e.from = c.from;
      e.to = c.to;
      e.measurement = c.relative;
      e.information = closure_omega;
      e.robust = true;
      graph.AddEdge(e);
    }
    result.summary = graph.Optimize(params.graph);
    result.poses = graph.Poses();
    result.closures = static_cast<int>(closures.size());
    result.downweighted = result.summary.downweighted_edges;
    if (closures.empty()) break;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace semloc
