#include "localization/semantic_initialization.h"

#include <cassert>
#include <cmath>

namespace semloc {

SemanticInitialization SampleInitialBelief(const LandmarkRingProposal& proposal, const AmclMap& map,
                                           int particles, double epsilon, Rng& rng) {
  assert(particles >= 1 && epsilon >= 0.0 && epsilon <= 1.0);
  SemanticInitialization out;
  out.poses.reserve(static_cast<size_t>(particles));
  // Line 1: N = epsilon M.
  const int n = proposal.empty() ? 0 : static_cast<int>(std::lround(epsilon * particles));
  // Lines 4-16: round robin over the pairs until N landmark particles (lambda_t). A pair that
  // (c) rejects outright is skipped; a pass in which every pair fails ends the loop.
  const size_t pairs = proposal.PairCount();
  size_t pair = 0, failures_in_a_row = 0;
  while (static_cast<int>(out.poses.size()) < n && failures_in_a_row < pairs) {
    if (const std::optional<Pose2> p = proposal.SamplePair(pair, rng)) {
      out.poses.push_back(*p);
      failures_in_a_row = 0;
    } else {
      ++failures_in_a_row;
    }
    pair = (pair + 1) % pairs;
  }
  out.landmark_count = static_cast<int>(out.poses.size());
  out.fallback_uniform = out.landmark_count == 0;
  // gamma_t: the rest uniform over the free space, as plain AMCL's initial belief.
  while (static_cast<int>(out.poses.size()) < particles) {
    out.poses.push_back(SampleFreePose(map, rng));
  }
  out.uniform_count = particles - out.landmark_count;
  return out;
}

}  // namespace semloc
