// The paper's Algorithm 2, "Particles Initial State Landmark Sampling": the initial belief of
// AMCL split into N = epsilon M particles drawn from the landmark proposal (Eq. 11-12) and
// M - N uniform over the free space, chi = lambda U gamma (Eq. 13). The N landmark particles
// go round robin over the (observation, same-label landmark) pairs (lines 4-15: "while s <= N,
// for i = 1:k"), so every landmark the label could be gets the same share. A frame with no
// usable observation (nothing in view, only people, only labels the map lacks) gives the
// uniform belief of plain AMCL: the fallback.
#pragma once

#include <vector>

#include "localization/amcl_map.h"
#include "localization/landmark_ring_proposal.h"
#include "worlds/random.h"

namespace semloc {

struct SemanticInitialization {
  std::vector<Pose2> poses;  // M poses: the landmark part first, then the uniform part
  int landmark_count = 0;    // N actually drawn (less than epsilon M when (c) rejected pairs)
  int uniform_count = 0;
  bool fallback_uniform = false;  // no pair: every pose uniform
};

// M = particles poses. `proposal` holds the frame's observations.
SemanticInitialization SampleInitialBelief(const LandmarkRingProposal& proposal, const AmclMap& map,
                                           int particles, double epsilon, Rng& rng);

}  // namespace semloc
