#pragma once
/// @file Test support: a prediction file that predicts each episode's executed
/// production critical pose as its only top-1 placement and only candidate
/// (score 1), with the episode's content hash, so it matches the dataset.

#include <string>
#include <vector>

#include "io/episode.h"
#include "io/predictions.h"

namespace stowsim::testing {

/// K = 5 (one placement given), `candidates` the file's declared candidate count.
inline io::PredictionFile ProductionPredictions(const std::vector<io::Episode>& episodes,
                                                const std::string& method, int candidates) {
  io::PredictionFile f;
  f.method = method;
  f.k = 5;
  f.candidates = candidates;
  for (const io::Episode& ep : episodes) {
    io::EpisodePrediction p;
    p.episode = ep.index;
    p.content_hash = ep.content_hash;
    p.top_k = {{ep.critical().placement, 1.0}};
    p.candidates = p.top_k;
    f.episodes.push_back(p);
  }
  return f;
}

}  // namespace stowsim::testing
