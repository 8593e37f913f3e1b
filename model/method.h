#pragma once
/// @file The seven learned methods behind one interface (paper §4 "Methods",
/// docs/baselines.md, docs/distill.md): VulcanVoxel, the four flow-matching
/// baselines, Voxel FM Voxel's BCE variant and the VV Distill student. The
/// trainer (model/trainer.h), checkpoints (model/checkpoint.h) and the
/// predictor (model/predictor.h) work through it, so every method shares them.
///
///   vulcanvoxel    6 x 32^3 voxels -> O_blade (masked autoencoder) -> pose
///   rgb-fm         RGB crop -> pose by flow matching
///   pc-fm          point cloud -> pose by flow matching
///   voxel-fm-pose  6 x 32^3 voxels (blade masked) -> pose by flow matching
///   voxel-fm-voxel 6 x 32^3 voxels (blade masked) -> O_blade by flow matching
///                  -> pose (VulcanVoxel's extraction, model/pose_extraction.h);
///                  its end-point logits trained by VulcanVoxel's focal + Dice
///   voxel-fm-voxel-bce  the same network and sampler, the logits trained by
///                  binary cross-entropy (Voxel-FM-Voxel/v2, docs/baselines.md)
///   vv-distill     RGB crop -> O_blade (the student distilled from VulcanVoxel,
///                  model/student.h) -> pose (the same extraction)
///
/// Pose targets are the production label (the executed critical pose),
/// encoded by model/pose_codec.h; the voxel methods learn O_blade, the
/// perception voxelisation of that same pose.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/blade.h"
#include "core/rng.h"
#include "model/batch.h"
#include "model/pose_extraction.h"
#include "model/vulcan_voxel.h"

namespace stowsim::model {

/// New methods go last: a method's weight seed derives from its value.
enum class MethodId {
  kVulcanVoxel,
  kRgbFm,
  kPcFm,
  kVoxelFmPose,
  kVoxelFmVoxel,
  kVvDistill,
  kVoxelFmVoxelBce
};

struct MethodInfo {
  MethodId id;
  const char* cli;           ///< --method value, e.g. "rgb-fm"
  const char* name;          ///< the report's row name, e.g. "RGB FM"
  const char* inputs;        ///< "input → output" for the methods table
  bool voxels, rgb, points;  ///< which modalities of a VoxelSample it reads
  bool pose_target;          ///< learns the encoded production pose
  bool all_mask_patterns;    ///< trains on the 7 mask patterns (else blade-only)
  int samples, steps;        ///< default samples per scene and Euler steps (0: no sampling)
  bool camera = false;       ///< reads the camera centre (the student's lifting)
  /// Learns from a teacher's Ô_blade (and the true O_blade): trained by
  /// `stowsim distill`, which supplies both, not by `stowsim train`.
  bool teacher = false;
};

/// All seven, in the order of the tables.
const std::vector<MethodInfo>& Methods();
const MethodInfo& Info(MethodId id);
/// The method of a --method value; throws InputError("command line",
/// "--method", value, "must be one of …").
const MethodInfo& MethodByCli(const std::string& cli);
/// "vulcanvoxel|rgb-fm|…".
std::string MethodChoices();

/// How a method turns one scene into placements.
struct InferenceOptions {
  int k = 5;
  int candidates = 100;
  int samples = 0;    ///< flow samples per scene; 0 = the method's default
  int steps = 0;      ///< Euler steps; 0 = the method's default
  uint64_t seed = 0;  ///< noise seed of this scene (the predictor derives it per episode)
  ConvPath path = ConvPath::kOneDnn;
};

/// The flow samples and Euler steps `o` asks of the method: its own default
/// where `o` says 0 (0 for VulcanVoxel, which samples nothing).
int SamplesOf(const MethodInfo& info, const InferenceOptions& o);
int StepsOf(const MethodInfo& info, const InferenceOptions& o);

/// Per-batch validation terms.
struct ValidationTerms {
  double loss_sum = 0;            ///< the batch loss times the batch size
  double tp = 0, fp = 0, fn = 0;  ///< blade voxels at threshold 0.5 (occupancy methods only)
  bool blade_metrics = false;
};

class MethodModel {
 public:
  virtual ~MethodModel() = default;
  virtual const MethodInfo& info() const = 0;
  /// The architecture descriptor stored in checkpoints.
  virtual std::string Descriptor() const = 0;
  /// The module whose parameters are trained and stored.
  virtual torch::nn::Module& weights() = 0;
  /// The training loss of a batch (already on the model's device); flow
  /// methods draw noise and times from `rng`.
  virtual torch::Tensor Loss(const Batch& batch, Rng* rng, ConvPath path) = 0;
  /// What Loss averages over: the loss is a sum over units divided by their
  /// count, and this returns the count (samples; VulcanVoxel: masked
  /// (sample, channel) pairs). Data-parallel training weights each rank's
  /// gradient by it, which makes the step the whole batch's.
  virtual double LossWeight(const Batch& batch) const {
    return static_cast<double>(BatchRows(batch));
  }
  /// Loss (and blade counts where the method predicts occupancy) without gradients.
  virtual ValidationTerms Validate(const Batch& batch, Rng* rng, ConvPath path) = 0;
  /// Top-K and candidates for the single scene of `scene` (a batch of 1 on
  /// the model's device, no flip, blade masked).
  virtual ExtractedPoses Predict(const Batch& scene, const BladeSpec& spec,
                                 const InferenceOptions& options) = 0;
  /// Ô_blade of that scene as kVoxelCount probabilities (VoxelIndex order) for
  /// the occupancy methods (for voxel-fm-voxel: the fraction of flow samples
  /// occupying each voxel); an empty vector for the pose methods.
  virtual std::vector<float> BladeProbability(const Batch& scene,
                                              const InferenceOptions& options) = 0;
};

/// A fresh model with weights from `seed`.
std::unique_ptr<MethodModel> MakeMethodModel(MethodId id, uint64_t seed);

/// The method whose descriptor is `descriptor`, or nullptr.
const MethodInfo* MethodOfDescriptor(const std::string& descriptor);

}  // namespace stowsim::model
