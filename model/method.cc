#include "model/method.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "core/errors.h"
#include "core/voxel_grid.h"
#include "model/flow_matching.h"
#include "model/flow_nets.h"
#include "model/internal/init.h"
#include "model/loss.h"
#include "model/pose_codec.h"
#include "model/student.h"

namespace stowsim::model {
namespace {

// Seeds of the weights by method (any fixed distinct streams).
constexpr uint64_t kWeightStream = 0x666d;
/// KDE bandwidth of the pose methods' density score, in pose_codec units
/// (0.2 = 3 cm of translation, about 11° of rotation, 3 cm of extension).
constexpr double kDensityBandwidth = 0.2;

const std::vector<MethodInfo> kMethods = {
    {MethodId::kVulcanVoxel, "vulcanvoxel", "VulcanVoxel",
     "6 × 32³ voxels → O_blade (masked autoencoder) → pose", true, false, false, false, true, 0, 0},
    {MethodId::kRgbFm, "rgb-fm", "RGB FM", "RGB (128² crop) → pose (flow matching)", false, true,
     false, true, false, 100, 100},
    {MethodId::kPcFm, "pc-fm", "PC FM", "point cloud (2,048 points) → pose (flow matching)", false,
     false, true, true, false, 100, 100},
    {MethodId::kVoxelFmPose, "voxel-fm-pose", "Voxel FM Pose",
     "6 × 32³ voxels → pose (flow matching)", true, false, false, true, false, 100, 100},
    {MethodId::kVoxelFmVoxel, "voxel-fm-voxel", "Voxel FM Voxel",
     "6 × 32³ voxels → O_blade (flow matching) → pose", true, false, false, false, false, 16, 20},
    {MethodId::kVoxelFmVoxelBce, "voxel-fm-voxel-bce", "Voxel FM Voxel (BCE)",
     "6 × 32³ voxels → O_blade (flow matching, BCE) → pose", true, false, false, false, false, 16,
     20},
    {MethodId::kVvDistill, "vv-distill", "VV Distill",
     "RGB (128² crop) → O_blade (geometric lifting, distilled) → pose", false, true, false, false,
     false, 0, 0, true, true},
};

std::vector<float> ToVector(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kCPU, torch::kFloat32).contiguous();
  const float* d = c.data_ptr<float>();
  return std::vector<float>(d, d + c.numel());
}

ExtractionOptions ExtractionOf(const InferenceOptions& o) {
  ExtractionOptions e;
  e.k = o.k;
  e.candidates = o.candidates;
  return e;
}

/// The architecture descriptor of each method, stored in its checkpoints.
std::string DescriptorOf(MethodId id) {
  const std::string pose_velocity =
      " | pose10(t3,r6,b1) velocity mlp-unet(film,silu,skip-add)256-128-64-128-256 t-emb64 "
      "cond256 rectified-flow";
  switch (id) {
    case MethodId::kVulcanVoxel:
      return VulcanVoxelImpl::Descriptor();
    case MethodId::kRgbFm:
      return "RGB-FM/v1 rgb128 enc2d(k3s2,relu)32-64-128-128-128 fc2048-256" + pose_velocity;
    case MethodId::kPcFm:
      return "PC-FM/v1 points2048 pointnet(mlp)64-128-256 max fc256" + pose_velocity;
    case MethodId::kVoxelFmPose:
      return "Voxel-FM-Pose/v1 in6 enc3d(k3s2,relu)32-64-128-128 fc1024-256" + pose_velocity;
    case MethodId::kVoxelFmVoxel:
      return "Voxel-FM-Voxel/v3 in6 x_t1 | cond enc3d(k3s2,relu)32-64-128-128 fc1024-256 t-emb64 | "
             "end-point-logits unet3d(film,relu)7-16-32-64-128 up2+skip-add cat-input "
             "head(k1)23-16-1 rectified-flow x1=2*O_blade-1 x1hat=tanh(l/2) loss focal+3dice "
             "v=(x1hat-x_t)/(1-t)";
    case MethodId::kVoxelFmVoxelBce:  // the v2 of Voxel FM Voxel: its checkpoints load as this
      return "Voxel-FM-Voxel/v2 in6 x_t1 | cond enc3d(k3s2,relu)32-64-128-128 fc1024-256 t-emb64 | "
             "end-point-logits unet3d(film,relu)7-16-32-64-128 up2+skip-add cat-input "
             "head(k1)23-16-1 rectified-flow x1=2*O_blade-1 x1hat=tanh(l/2) loss bce "
             "v=(x1hat-x_t)/(1-t)";
    case MethodId::kVvDistill:
      return "VV-Distill/v2 rgb128 enc2d(k3,relu)24s2-48s2-48-96s2-96-k1:32 tokens16x16 "
             "lift16^3(ray-patch,outside-token)+geometry16(k1) dec3d(k3,relu)64s2-64 "
             "up2+skip-add(lifted) 32 up2:16 head(k1)1 loss 0.7*teacher+0.3*truth focal+3dice";
  }
  throw std::logic_error("DescriptorOf: unknown MethodId");
}

/// The blade voxels of predicted logits [N, 32, 32, 32] thresholded at 0
/// against the truth (0/1, same shape), into v.
void CountBladeVoxels(const torch::Tensor& logits, const torch::Tensor& truth, ValidationTerms* v) {
  const torch::Tensor pred = (logits > 0).to(torch::kFloat32);
  v->tp = (pred * truth).sum().item<double>();
  v->fp = (pred * (1 - truth)).sum().item<double>();
  v->fn = ((1 - pred) * truth).sum().item<double>();
  v->blade_metrics = true;
}

// ---------------------------------------------------------------- VulcanVoxel

class VulcanVoxelMethod : public MethodModel {
 public:
  explicit VulcanVoxelMethod(uint64_t seed) : net_(seed) {}
  const MethodInfo& info() const override { return Info(MethodId::kVulcanVoxel); }
  std::string Descriptor() const override { return DescriptorOf(MethodId::kVulcanVoxel); }
  torch::nn::Module& weights() override { return *net_; }

  torch::Tensor Loss(const Batch& b, Rng*, ConvPath path) override {
    return MaskedLoss(net_->forward(b.input, path), b.target, b.mask);
  }
  // MaskedLoss averages over the masked (sample, channel) pairs.
  double LossWeight(const Batch& b) const override { return b.mask.sum().item<double>(); }

  ValidationTerms Validate(const Batch& b, Rng*, ConvPath path) override {
    torch::NoGradGuard no_grad;
    const torch::Tensor logits = net_->forward(b.input, path);
    ValidationTerms v;
    v.loss_sum = MaskedLoss(logits, b.target, b.mask).item<double>() * b.input.size(0);
    CountBladeVoxels(logits.select(1, 2), b.target.select(1, 2), &v);
    return v;
  }

  std::vector<float> BladeProbability(const Batch& scene, const InferenceOptions& o) override {
    torch::NoGradGuard no_grad;
    return ToVector(torch::sigmoid(net_->forward(scene.input, o.path).select(1, 2)));
  }

  ExtractedPoses Predict(const Batch& scene, const BladeSpec& spec,
                         const InferenceOptions& o) override {
    return ExtractPoses(BladeProbability(scene, o), spec, ExtractionOf(o));
  }

  VulcanVoxel net_;
};

// ------------------------------------------------------- flow-matching poses

class PoseFlowNetImpl : public torch::nn::Module {
 public:
  explicit PoseFlowNetImpl(MethodId id) : id_(id) {
    if (id == MethodId::kRgbFm) rgb_ = register_module("encoder", RgbEncoder());
    if (id == MethodId::kPcFm) points_ = register_module("encoder", PointEncoder());
    if (id == MethodId::kVoxelFmPose) voxels_ = register_module("encoder", VoxelEncoder());
    velocity_ = register_module("velocity", PoseVelocityNet());
  }
  torch::Tensor Encode(const Batch& b, ConvPath path) {
    if (id_ == MethodId::kRgbFm) return rgb_(b.rgb);
    if (id_ == MethodId::kPcFm) return points_(b.points);
    return voxels_(b.input, path);
  }
  MethodId id_;
  RgbEncoder rgb_{nullptr};
  PointEncoder points_{nullptr};
  VoxelEncoder voxels_{nullptr};
  PoseVelocityNet velocity_{nullptr};
};
TORCH_MODULE(PoseFlowNet);

class PoseFlowMethod : public MethodModel {
 public:
  PoseFlowMethod(MethodId id, uint64_t seed) : id_(id), net_(id) {
    internal::InitParameters(*net_, Rng::DeriveSeed(seed, kWeightStream + static_cast<int>(id)));
  }
  const MethodInfo& info() const override { return Info(id_); }
  std::string Descriptor() const override { return DescriptorOf(id_); }
  torch::nn::Module& weights() override { return *net_; }

  torch::Tensor Loss(const Batch& b, Rng* rng, ConvPath path) override {
    const FlowPair pair = DrawFlowPair(b.pose, rng, b.first_row, b.global_rows);
    const torch::Tensor v = net_->velocity_(pair.xt, pair.t, net_->Encode(b, path));
    return torch::mse_loss(v.to(torch::kFloat32), pair.velocity);  // float32 (model/precision.h)
  }

  ValidationTerms Validate(const Batch& b, Rng* rng, ConvPath path) override {
    torch::NoGradGuard no_grad;
    ValidationTerms v;
    v.loss_sum = Loss(b, rng, path).item<double>() * b.pose.size(0);
    return v;
  }

  std::vector<float> BladeProbability(const Batch&, const InferenceOptions&) override { return {}; }

  ExtractedPoses Predict(const Batch& scene, const BladeSpec&, const InferenceOptions& o) override {
    torch::NoGradGuard no_grad;
    const int n = SamplesOf(info(), o);
    // Every sample shares the observation and, at a step, t: the condition
    // (and each FiLM's gamma and beta) is computed once and broadcast.
    const torch::Tensor condition = net_->Encode(scene, o.path);
    Rng rng(o.seed);
    const torch::Tensor x0 = GaussianNoise({n, kPoseDims}, &rng).to(condition.device());
    const torch::Tensor x1 = IntegrateEuler(
        [&](const torch::Tensor& x, const torch::Tensor& t) {
          return net_->velocity_(x, t.slice(0, 0, 1), condition);
        },
        x0, StepsOf(info(), o));
    const std::vector<double> density = KernelDensityScores(x1, kDensityBandwidth);
    const torch::Tensor poses = x1.to(torch::kCPU).contiguous();
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return density[a] > density[b]; });
    ExtractedPoses out;
    for (int i : order) {
      ScoredPlacement p;
      p.placement = DecodePose(poses.data_ptr<float>() + i * kPoseDims);
      p.score = density[i];
      if (static_cast<int>(out.top_k.size()) < o.k) out.top_k.push_back(p);
      if (static_cast<int>(out.candidates.size()) < o.candidates) out.candidates.push_back(p);
    }
    return out;
  }

  MethodId id_;
  PoseFlowNet net_;
};

// ------------------------------------------------------ flow-matching voxels

class VoxelFlowNetImpl : public torch::nn::Module {
 public:
  VoxelFlowNetImpl() {
    encoder_ = register_module("encoder", VoxelEncoder());
    velocity_ = register_module("velocity", VoxelVelocityNet());
  }
  VoxelEncoder encoder_{nullptr};
  VoxelVelocityNet velocity_{nullptr};
};
TORCH_MODULE(VoxelFlowNet);

/// Voxel FM Voxel (focal + Dice) and its BCE variant: one network, one
/// sampler, one weight seed (so a BCE run repeats a Voxel-FM-Voxel/v2 run).
class VoxelFlowMethod : public MethodModel {
 public:
  VoxelFlowMethod(MethodId id, uint64_t seed) : id_(id) {
    internal::InitParameters(
        *net_, Rng::DeriveSeed(seed, kWeightStream + static_cast<int>(MethodId::kVoxelFmVoxel)));
  }
  const MethodInfo& info() const override { return Info(id_); }
  std::string Descriptor() const override { return DescriptorOf(id_); }
  torch::nn::Module& weights() override { return *net_; }

  /// The U-Net predicts the flow's end point as per-voxel logits l: x̂1 =
  /// 2 sigmoid(l) - 1 = tanh(l / 2), trained with VulcanVoxel's loss (focal α
  /// 0.85, γ 2, + 3 · Dice) against O_blade, so Voxel FM Voxel and VulcanVoxel
  /// differ in the objective alone (denoising from noise against masked
  /// reconstruction). The sampler's velocity is (x̂1 - x_t) / (1 - t). Under
  /// BCE x̂1 would be exactly E[x1 | x_t]; focal + Dice sharpens it, and only
  /// with it did the 8-scene overfit pass: BCE missed 3 of 8 scenes at 2,500
  /// steps (the blade one voxel too long at the tip) and 5 at 5,000
  /// (docs/baselines.md "Checks"). A velocity head under MSE did not fit (v1).
  torch::Tensor Loss(const Batch& b, Rng* rng, ConvPath path) override {
    const torch::Tensor blade = b.target.select(1, 2).unsqueeze(1);
    const FlowPair pair = DrawFlowPair(2 * blade - 1, rng, b.first_row, b.global_rows);
    const torch::Tensor logits =
        net_->velocity_(pair.xt, pair.t, b.input, net_->encoder_(b.input, path), path);
    // BCE: sigmoid(l) = P(blade | x_t, t, observation) at its minimum, so x̂1 = E[x1 | x_t]
    // and the sampler follows the rectified flow's velocity exactly.
    if (id_ == MethodId::kVoxelFmVoxelBce) {
      return torch::binary_cross_entropy_with_logits(logits.to(torch::kFloat32), blade);
    }
    // VulcanVoxel's MaskedLoss over the one channel, every sample masked.
    return MaskedLoss(logits, blade, torch::ones({logits.size(0), 1}, logits.options()));
  }

  ValidationTerms Validate(const Batch& b, Rng* rng, ConvPath path) override {
    torch::NoGradGuard no_grad;
    ValidationTerms v;
    v.loss_sum = Loss(b, rng, path).item<double>() * b.input.size(0);
    return v;
  }

  /// The final flow samples [S, 1, 32, 32, 32] for the scene.
  torch::Tensor Sample(const Batch& scene, const InferenceOptions& o) {
    torch::NoGradGuard no_grad;
    const int n = SamplesOf(info(), o);
    const torch::Tensor obs = scene.input.expand({n, kTensorChannels, kVoxels, kVoxels, kVoxels});
    const torch::Tensor features = net_->encoder_(scene.input, o.path);  // broadcast, like t
    Rng rng(o.seed);
    const torch::Tensor x0 =
        GaussianNoise({n, 1, kVoxels, kVoxels, kVoxels}, &rng).to(scene.input.device());
    return IntegrateEuler(
        [&](const torch::Tensor& x, const torch::Tensor& t) {
          // t <= 1 - 1/steps at every step start: no division by zero.
          const double rest = 1 - t[0].item<double>();
          const torch::Tensor end =
              torch::tanh(net_->velocity_(x, t.slice(0, 0, 1), obs, features, o.path) / 2);
          return (end - x) / rest;
        },
        x0, StepsOf(info(), o));
  }

  std::vector<float> BladeProbability(const Batch& scene, const InferenceOptions& o) override {
    return ToVector((Sample(scene, o) > 0).to(torch::kFloat32).mean(0));
  }

  /// Every sample's own extraction (its x mapped to [0, 1]), pooled and
  /// rescored by the fraction of samples occupying the plate's voxels.
  ExtractedPoses Predict(const Batch& scene, const BladeSpec& spec,
                         const InferenceOptions& o) override {
    const torch::Tensor x = Sample(scene, o).to(torch::kCPU);
    const int n = static_cast<int>(x.size(0));
    const std::vector<float> agreement = ToVector((x > 0).to(torch::kFloat32).mean(0));
    ExtractionOptions per_sample = ExtractionOf(o);
    per_sample.candidates = std::max(o.k, (o.candidates + n - 1) / n);
    std::vector<ScoredPlacement> pool;
    std::set<std::tuple<long, long, long, long>> seen;
    for (int s = 0; s < n; ++s) {
      const std::vector<float> p = ToVector(((x[s][0] + 1) / 2).clamp(0, 1));
      const ExtractedPoses e = ExtractPoses(p, spec, per_sample);
      for (const auto* list : {&e.top_k, &e.candidates}) {
        for (ScoredPlacement c : *list) {
          const Eigen::Vector3d tip = c.placement.TipInB();
          const auto key = std::make_tuple(std::lround(tip.y() * 1e5), std::lround(tip.z() * 1e5),
                                           std::lround(tip.x() * 1e5), std::lround(c.roll * 1e5));
          if (!seen.insert(key).second) continue;
          double score = 0;
          for (int v : StraightPlateFootprint(spec, c.placement)) score += agreement[v];
          c.score = score;
          c.component = -1;
          pool.push_back(c);
        }
      }
    }
    std::stable_sort(
        pool.begin(), pool.end(),
        [](const ScoredPlacement& a, const ScoredPlacement& b) { return a.score > b.score; });
    ExtractedPoses out;
    for (const ScoredPlacement& p : pool) {
      if (static_cast<int>(out.top_k.size()) < o.k) out.top_k.push_back(p);
      if (static_cast<int>(out.candidates.size()) < o.candidates) out.candidates.push_back(p);
    }
    return out;
  }

  MethodId id_;
  VoxelFlowNet net_;
};

// ------------------------------------------------------------ the student

class StudentMethod : public MethodModel {
 public:
  explicit StudentMethod(uint64_t seed) {
    internal::InitParameters(*net_, Rng::DeriveSeed(seed, kWeightStream + 0x5d));
  }
  const MethodInfo& info() const override { return Info(MethodId::kVvDistill); }
  std::string Descriptor() const override { return DescriptorOf(MethodId::kVvDistill); }
  torch::nn::Module& weights() override { return *net_; }

  torch::Tensor Logits(const Batch& b, ConvPath path) {
    if (!b.rgb.defined() || !b.lift.defined()) {
      throw std::invalid_argument("VV Distill: the batch needs the RGB crop and the camera");
    }
    return net_->forward(b.rgb, b.lift, b.lift_features, path);
  }

  torch::Tensor Loss(const Batch& b, Rng*, ConvPath path) override {
    if (!b.teacher.defined() || !b.target.defined()) {
      throw std::invalid_argument(
          "VV Distill: training needs the teacher's Ô_blade and the true O_blade (stowsim "
          "distill supplies both)");
    }
    return DistillLoss(Logits(b, path), b.teacher, b.target.select(1, 2).unsqueeze(1));
  }

  ValidationTerms Validate(const Batch& b, Rng*, ConvPath path) override {
    torch::NoGradGuard no_grad;
    ValidationTerms v;
    const torch::Tensor logits = Logits(b, path);
    v.loss_sum = DistillLoss(logits, b.teacher, b.target.select(1, 2).unsqueeze(1)).item<double>() *
                 b.rgb.size(0);
    CountBladeVoxels(logits.select(1, 0), b.target.select(1, 2), &v);
    return v;
  }

  std::vector<float> BladeProbability(const Batch& scene, const InferenceOptions& o) override {
    torch::NoGradGuard no_grad;
    return ToVector(torch::sigmoid(Logits(scene, o.path)));
  }

  ExtractedPoses Predict(const Batch& scene, const BladeSpec& spec,
                         const InferenceOptions& o) override {
    return ExtractPoses(BladeProbability(scene, o), spec, ExtractionOf(o));
  }

 private:
  StudentNet net_;
};

}  // namespace

const std::vector<MethodInfo>& Methods() { return kMethods; }

const MethodInfo& Info(MethodId id) {
  for (const MethodInfo& m : kMethods) {
    if (m.id == id) return m;
  }
  throw std::logic_error("Info: unknown MethodId");
}

std::string MethodChoices() {
  std::string out;
  for (const MethodInfo& m : kMethods) out += (out.empty() ? "" : "|") + std::string(m.cli);
  return out;
}

int SamplesOf(const MethodInfo& info, const InferenceOptions& o) {
  return o.samples > 0 ? o.samples : info.samples;
}

int StepsOf(const MethodInfo& info, const InferenceOptions& o) {
  return o.steps > 0 ? o.steps : info.steps;
}

const MethodInfo& MethodByCli(const std::string& cli) {
  for (const MethodInfo& m : kMethods) {
    if (cli == m.cli) return m;
  }
  ThrowInputError("command line", "--method", cli, "must be one of " + MethodChoices());
}

std::unique_ptr<MethodModel> MakeMethodModel(MethodId id, uint64_t seed) {
  switch (id) {
    case MethodId::kVulcanVoxel:
      return std::make_unique<VulcanVoxelMethod>(seed);
    case MethodId::kVoxelFmVoxel:
    case MethodId::kVoxelFmVoxelBce:
      return std::make_unique<VoxelFlowMethod>(id, seed);
    case MethodId::kVvDistill:
      return std::make_unique<StudentMethod>(seed);
    default:
      return std::make_unique<PoseFlowMethod>(id, seed);
  }
}

const MethodInfo* MethodOfDescriptor(const std::string& descriptor) {
  for (const MethodInfo& m : kMethods) {
    if (DescriptorOf(m.id) == descriptor) return &m;
  }
  return nullptr;
}

}  // namespace stowsim::model
