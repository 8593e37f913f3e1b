#include "model/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/rng.h"
#include "model/batch.h"
#include "model/heap.h"
#include "model/internal/batch_loader.h"
#include "model/method.h"

namespace stowsim::model {
namespace {

using internal::BatchLoader;
using internal::PlannedSample;
using Clock = std::chrono::steady_clock;

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

void Validate(const TrainOptions& o) {
  auto bad = [](const std::string& flag, const std::string& value, const std::string& rule) {
    ThrowInputError("command line", flag, value, rule);
  };
  if (o.out_dir.empty()) bad("--out", "\"\"", "must name the run directory");
  if (o.epochs < 1) bad("--epochs", std::to_string(o.epochs), "must be >= 1");
  if (o.batch < 1) bad("--batch", std::to_string(o.batch), "must be >= 1");
  if (!(o.lr > 0) || !std::isfinite(o.lr)) bad("--lr", std::to_string(o.lr), "must be > 0");
  if (o.threads < 0) bad("--threads", std::to_string(o.threads), "must be >= 0");
  if (!(o.val_fraction >= 0 && o.val_fraction < 1))
    bad("--val-fraction", std::to_string(o.val_fraction), "must be in [0, 1)");
}

/// The epoch's sample order: blocks shuffled, the samples of each block
/// shuffled and kept together; one augmentation per sample. All from Rng(seed, epoch).
std::vector<PlannedSample> PlanEpoch(const SampleSource& source, const std::vector<size_t>& train,
                                     uint64_t seed, int epoch, bool all_patterns) {
  Rng rng(Rng::DeriveSeed(seed, 1000 + static_cast<uint64_t>(epoch)));
  std::map<size_t, std::vector<size_t>> blocks;
  for (size_t i : train) blocks[source.block(i)].push_back(i);
  std::vector<std::vector<size_t>> order;
  for (auto& [block, members] : blocks) order.push_back(std::move(members));
  auto shuffle = [&](auto* v) {
    for (size_t i = v->size(); i > 1; --i) {
      std::swap((*v)[i - 1],
                (*v)[static_cast<size_t>(rng.UniformInt(0, static_cast<int64_t>(i) - 1))]);
    }
  };
  shuffle(&order);
  std::vector<PlannedSample> plan;
  for (auto& members : order) {
    shuffle(&members);
    for (size_t i : members) {
      SampleAugment a = DrawAugment(&rng);
      if (!all_patterns) a.pattern = kBladeOnly;
      plan.push_back({i, a});
    }
  }
  return plan;
}

struct ValResult {
  double loss = std::numeric_limits<double>::quiet_NaN();
  double dice = std::numeric_limits<double>::quiet_NaN();
  double iou = std::numeric_limits<double>::quiet_NaN();
};

/// Blade-only masking, no flip: loss (mean over samples) and, for the
/// occupancy methods, thresholded blade Dice and IoU over all validation
/// voxels together. Flow noise from one fixed stream, so epochs compare.
ValResult Evaluate(MethodModel& method, const SampleSource& source, const std::vector<size_t>& val,
                   size_t batch, const torch::Device& device, ConvPath path, uint64_t seed) {
  ValResult r;
  if (val.empty()) return r;
  std::vector<PlannedSample> plan;
  for (size_t i : val) plan.push_back({i, SampleAugment{kBladeOnly, false}});
  torch::NoGradGuard no_grad;
  BatchLoader loader(source, plan, batch);
  Rng rng(Rng::DeriveSeed(seed, 0x76616c));
  Batch b;
  double loss_sum = 0, tp = 0, fp = 0, fn = 0;
  bool blade = false;
  while (loader.Next(&b)) {
    const ValidationTerms v = method.Validate(ToDevice(b, device), &rng, path);
    loss_sum += v.loss_sum;
    tp += v.tp;
    fp += v.fp;
    fn += v.fn;
    blade = v.blade_metrics;
  }
  r.loss = loss_sum / val.size();
  if (blade) {
    r.dice = (tp + fp + fn) > 0 ? 2 * tp / (2 * tp + fp + fn) : 1.0;
    r.iou = (tp + fp + fn) > 0 ? tp / (tp + fp + fn) : 1.0;
  }
  return r;
}

std::string LogCsv(const std::vector<EpochStats>& history) {
  std::ostringstream out;
  out.precision(6);
  out << "epoch,train_loss,val_loss,val_blade_dice,val_blade_iou,samples_per_s\n";
  for (const EpochStats& e : history) {
    out << e.epoch << "," << e.train_loss << "," << e.val_loss << "," << e.val_blade_dice << ","
        << e.val_blade_iou << "," << e.samples_per_s << "\n";
  }
  return out.str();
}

}  // namespace

bool IsValidationEpisode(uint64_t episode, double fraction) {
  return static_cast<double>(SplitMix64(episode ^ 0x73706c6974ull) >> 11) * 0x1.0p-53 < fraction;
}

EpisodeSplit SplitEpisodes(const SampleSource& source, double val_fraction) {
  EpisodeSplit split;
  for (size_t i = 0; i < source.size(); ++i) {
    (IsValidationEpisode(source.episode(i), val_fraction) ? split.validation : split.train)
        .push_back(i);
  }
  return split;
}

std::string CheckpointPath(const std::string& out_dir) { return out_dir + "/checkpoint.vvckpt"; }

torch::Device ParseDevice(const std::string& device) {
  if (device == "cpu") return torch::Device(torch::kCPU);
  if (device == "cuda") {
    if (!torch::cuda::is_available()) {
      ThrowInputError("command line", "--device", "cuda",
                      "CUDA is not available to this libtorch build; use --device cpu");
    }
    return torch::Device(torch::kCUDA);
  }
  ThrowInputError("command line", "--device", device, "must be cpu or cuda");
}

std::vector<EpochStats> Train(const SampleSource& source, const TrainOptions& options,
                              const TrainCallbacks& callbacks) {
  Validate(options);
  const torch::Device device = ParseDevice(options.device);
  KeepTensorMemoryInHeap();
  if (options.threads > 0) torch::set_num_threads(options.threads);

  const EpisodeSplit split = SplitEpisodes(source, options.val_fraction);
  const std::vector<size_t>& train = split.train;
  const std::vector<size_t>& val = split.validation;
  if (train.empty()) {
    ThrowInputError("command line", "--data", std::to_string(source.size()) + " episodes",
                    "no training episodes after the validation split (need more data or a "
                    "smaller --val-fraction)");
  }

  const MethodInfo& info = Info(options.method);
  const std::unique_ptr<MethodModel> method = MakeMethodModel(options.method, options.seed);
  torch::nn::Module& net = method->weights();
  net.to(device);
  torch::optim::Adam optimizer(net.parameters(), torch::optim::AdamOptions(options.lr));
  CheckpointMeta meta;
  meta.seed = options.seed;
  meta.batch = options.batch;
  meta.lr = options.lr;
  meta.val_fraction = options.val_fraction;
  std::filesystem::create_directories(options.out_dir);
  const std::string checkpoint = CheckpointPath(options.out_dir);
  if (options.resume && std::filesystem::exists(checkpoint)) {
    const std::string architecture = ReadCheckpointArchitecture(checkpoint);
    if (architecture != method->Descriptor()) {
      const MethodInfo* was = MethodOfDescriptor(architecture);
      ThrowInputError(checkpoint, "architecture",
                      was ? std::string(was->cli) : "\"" + architecture + "\"",
                      "the run in " + options.out_dir + " was trained with " +
                          (was ? "--method " + std::string(was->cli) : "another stowsim") +
                          ", not --method " + info.cli + "; use a new --out");
    }
    const CheckpointMeta old = LoadCheckpoint(checkpoint, net, architecture, &optimizer);
    auto differs = [&](const std::string& field, const std::string& was, const std::string& now) {
      if (was != now) {
        ThrowInputError(checkpoint, field, was,
                        "the run in " + options.out_dir + " was started with it, not " + now +
                            "; use the same options or a new --out");
      }
    };
    differs("seed", std::to_string(old.seed), std::to_string(options.seed));
    differs("batch", std::to_string(old.batch), std::to_string(options.batch));
    differs("lr", std::to_string(old.lr), std::to_string(options.lr));
    differs("val_fraction", std::to_string(old.val_fraction), std::to_string(options.val_fraction));
    meta.epochs_done = old.epochs_done;
    meta.history = old.history;
    net.to(device);
  }

  const Clock::time_point run_start = Clock::now();
  size_t run_samples = 0;
  for (int epoch = meta.epochs_done + 1; epoch <= options.epochs; ++epoch) {
    net.train();
    BatchLoader loader(source,
                       PlanEpoch(source, train, options.seed, epoch, info.all_mask_patterns),
                       static_cast<size_t>(options.batch));
    Rng noise(Rng::DeriveSeed(options.seed, 5000 + static_cast<uint64_t>(epoch)));
    const Clock::time_point start = Clock::now();
    double loss_sum = 0;
    size_t done = 0, batches = 0;
    Batch b;
    while (loader.Next(&b)) {
      optimizer.zero_grad();
      const torch::Tensor loss = method->Loss(ToDevice(b, device), &noise, options.path);
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
      ++batches;
      const size_t n = static_cast<size_t>(b.mask.defined() ? b.mask.size(0) : b.pose.size(0));
      done += n;
      run_samples += n;
      if (callbacks.progress) {
        TrainProgress p;
        p.epoch = epoch;
        p.epochs = options.epochs;
        p.done = done;
        p.total = train.size();
        p.loss = loss_sum / batches;
        const double secs = std::chrono::duration<double>(Clock::now() - start).count();
        p.samples_per_s = done / std::max(secs, 1e-9);
        const double run_rate =
            run_samples /
            std::max(std::chrono::duration<double>(Clock::now() - run_start).count(), 1e-9);
        const double left = (train.size() - done) + static_cast<double>(options.epochs - epoch) *
                                                        (train.size() + val.size());
        p.eta_s = left / std::max(run_rate, 1e-9);
        callbacks.progress(p);
      }
    }
    EpochStats stats;
    stats.epoch = epoch;
    stats.train_loss = loss_sum / std::max<size_t>(batches, 1);
    stats.samples_per_s =
        done / std::max(std::chrono::duration<double>(Clock::now() - start).count(), 1e-9);
    net.eval();
    const ValResult v = Evaluate(*method, source, val, static_cast<size_t>(options.batch), device,
                                 options.path, options.seed);
    stats.val_loss = v.loss;
    stats.val_blade_dice = v.dice;
    stats.val_blade_iou = v.iou;
    meta.history.push_back(stats);
    meta.epochs_done = epoch;
    SaveCheckpoint(checkpoint, net, method->Descriptor(), &optimizer, meta);
    WriteTextAtomically(options.out_dir + "/log.csv", LogCsv(meta.history));
    if (callbacks.epoch_end) callbacks.epoch_end(stats);
  }
  return meta.history;
}

}  // namespace stowsim::model
