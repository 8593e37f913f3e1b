#pragma once
/// @file Perception of an episode: from its stored observation alone (depth,
/// mask, K, X_BC, the pod's interior box) to fitted walls, reconstructed
/// objects and the voxel channels; the blade channel of the executed critical
/// pose is the training target.
///
/// Tested in tests/generator/policy_field_test.cc and dataset_test.cc; ObservationOf by every
/// perception test (tests/perception/testing/rendered_scene.h).

#include <opencv2/core.hpp>

#include "core/blade.h"
#include "io/dataset.h"
#include "io/episode.h"
#include "perception/reconstruct.h"
#include "validator/static_cost.h"

namespace stowsim::generator {

/// What perception reads of a simulated view: the view's depth and mask with
/// the scene's camera (intrinsics, X_BC) and pod. The one place a scene becomes
/// a perception::Observation (an episode's stored view, a freshly rendered one).
perception::Observation ObservationOf(const sim::Scene& scene, const cv::Mat& depth,
                                      const cv::Mat& mask);

/// The view of episode inputs read from a shard or an RGB-D folder: depth,
/// mask, intrinsics and X_BC. EpisodeInputs carries no pod, so `pod` is the
/// nominal one (core/pod_geometry.h): enough for perception::BackProject,
/// which reads none, not for perception::Reconstruct.
perception::Observation ObservationOf(const io::EpisodeInputs& inputs);

/// Runs perception::Reconstruct and voxelizes (core/voxel_grid.h). Never reads
/// the episode's true meshes. Deterministic. ReconstructEpisode then
/// SetBladeTarget for the episode's critical pose.
io::EpisodePerception Perceive(const io::Episode& episode, const BladeSpec& blade);

/// The perception of the episode's observation without the blade channel
/// (EpisodePerception::blade stays empty): what the production policy plans
/// on, before it has chosen a pose. Reads only the observation (depth, mask,
/// K, X_BC, the pod's interior box).
io::EpisodePerception ReconstructEpisode(const io::Episode& episode);

/// The perception settings ReconstructEpisode uses, those of this data
/// version (kDataVersion, io/dataset.h): perception::ReconstructOptions'
/// defaults.
perception::ReconstructOptions EpisodeReconstructOptions();

/// Sets perception->blade to the O_blade channel of `placement`.
void SetBladeTarget(const BladeSpec& blade, const BladePlacement& placement,
                    io::EpisodePerception* perception);

/// The metric's geometry from the reconstruction (the paper's protocol).
validator::CostGeometry CostGeometryFromPerception(const io::EpisodePerception& perception,
                                                   const PodGeometry& pod);

/// The item band of PolicyField (m): above the items' 1 cm margin, so the
/// policy's costs are the metric's (validator::CostField).
constexpr double kPolicyItemBand = 0.02;
/// The items' grid spacing in PolicyField (m). The reconstruction's items are
/// marching-cubes meshes of about 10,000 triangles whose facets make most
/// cells exact at any spacing, and the policy scores with bounded queries
/// (validator::CostTotal), so a coarse grid costs few queries and saves
/// most of the nodes.
constexpr double kPolicyItemSpacing = 0.024;
/// The walls' grid spacing in PolicyField (m), for the same reason.
constexpr double kPolicyWallSpacing = 0.024;

/// The cost field the production policy plans on: the reconstruction's
/// (CostGeometryFromPerception) with the items' SDFs exact within
/// kPolicyItemBand on a kPolicyItemSpacing grid (walls kPolicyWallSpacing), which builds several
/// times faster than the full band and gives the same costs (to the metric's 1 mm).
validator::CostField PolicyField(const io::EpisodePerception& perception, const PodGeometry& pod);

/// A picture of the voxel channels for people: rows O_occupy, O_object,
/// O_blade; columns 8 horizontal slices (z index 2, 6, ..., 30) seen from
/// above (back wall at the top, the pod's left on the left); 4x4 pixels per
/// voxel. CV_8UC3.
cv::Mat VoxelChannelsImage(const io::EpisodePerception& perception);

}  // namespace stowsim::generator
