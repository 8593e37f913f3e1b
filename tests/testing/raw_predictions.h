#pragma once
/// @file Test support: a prediction file (docs/predictions.md) written field by
/// field with raw numbers, bypassing io::WritePredictions' checks, so
/// tests can hand readers and commands files a user could write with h5py
/// (NaNs, non-unit quaternions, unknown episodes).

#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/internal/hdf5_file.h"

namespace stowsim::testing {

/// K = 1, no candidates, method "raw", empty content hashes (not checked);
/// episode i gets the top-1 pose poses[i] ([x, y, z, qw, qx, qy, qz] in B)
/// with extension `extension` (m) and score 1. `more_root`, when given, adds
/// to the root (e.g. the optional attributes) before the file is closed.
inline void WriteRawPredictions(
    const std::string& path, const std::vector<uint64_t>& episodes,
    const std::vector<std::array<double, 7>>& poses, double extension,
    const std::function<void(const io::internal::Node& root)>& more_root = nullptr) {
  if (poses.size() != episodes.size()) {
    throw std::invalid_argument("WriteRawPredictions: one pose per episode");
  }
  using io::internal::Node;
  io::internal::Hdf5Session session;
  const Node root = Node::CreateFile(path);
  root.SetAttribute("format", "stowsim-predictions");
  root.SetAttribute("stowsim_schema_version", static_cast<int32_t>(1));
  root.SetAttribute("method", "raw");
  root.SetAttribute("dataset", "");
  root.SetAttribute("k", static_cast<int32_t>(1));
  root.SetAttribute("candidates", static_cast<int32_t>(0));
  const hsize_t n = episodes.size();
  root.WriteArray("episode", {n}, episodes.data());
  root.WriteStrings("content_hash", std::vector<std::string>(n, ""));
  std::vector<int32_t> ones(n, 1), zeros(n, 0);
  std::vector<double> flat, ext(n, extension), score(n, 1.0);
  for (const auto& pose : poses) flat.insert(flat.end(), pose.begin(), pose.end());
  root.WriteArray("top_k_count", {n}, ones.data());
  root.WriteArray("top_k_pose", {n, 1, 7}, flat.data());
  root.WriteArray("top_k_extension", {n, 1}, ext.data());
  root.WriteArray("top_k_score", {n, 1}, score.data());
  root.WriteArray("candidate_count", {n}, zeros.data());
  root.WriteArray("candidate_pose", {n, 0, 7}, flat.data());
  root.WriteArray("candidate_extension", {n, 0}, ext.data());
  root.WriteArray("candidate_score", {n, 0}, score.data());
  if (more_root) more_root(root);
}

}  // namespace stowsim::testing
