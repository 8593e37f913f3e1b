#include "model/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include <xxhash.h>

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

/// One rank's share of the epoch: its rows of each global batch (a rank
/// takes rows [m r / W, m (r + 1) / W) of a batch of m), in order.
struct RankPlan {
  std::vector<PlannedSample> samples;
  std::vector<size_t> sizes;
  std::vector<int64_t> first_row, global_rows;
};

RankPlan SliceForRank(const std::vector<PlannedSample>& plan, size_t batch, int rank, int world) {
  RankPlan out;
  for (size_t start = 0; start < plan.size(); start += batch) {
    const size_t m = std::min(batch, plan.size() - start);
    const size_t lo = m * static_cast<size_t>(rank) / static_cast<size_t>(world);
    const size_t hi = m * static_cast<size_t>(rank + 1) / static_cast<size_t>(world);
    out.samples.insert(out.samples.end(), plan.begin() + static_cast<long>(start + lo),
                       plan.begin() + static_cast<long>(start + hi));
    out.sizes.push_back(hi - lo);
    out.first_row.push_back(static_cast<int64_t>(lo));
    out.global_rows.push_back(world > 1 ? static_cast<int64_t>(m) : 0);
  }
  return out;
}

/// Replaces every gradient by the ranks' loss-weighted mean: sum_r w_r g_r /
/// sum_r w_r, in one bucketed all-reduce that also carries w_r and w_r loss_r.
/// Returns the global batch's loss.
double AllReduceGradients(torch::nn::Module& net, double weight, double weighted_loss,
                          ProcessGroup& group, const std::string& what) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  const std::vector<torch::Tensor> params = net.parameters();
  for (const torch::Tensor& p : params) {
    const torch::Tensor g = p.grad().defined() ? p.grad() : torch::zeros_like(p);
    parts.push_back((g.to(torch::kCPU, torch::kFloat32) * weight).reshape({-1}));
  }
  parts.push_back(torch::tensor({static_cast<float>(weight), static_cast<float>(weighted_loss)}));
  torch::Tensor flat = torch::cat(parts).contiguous();
  group.AllReduceSum(flat, what);
  const int64_t n = flat.numel();
  const double total = flat[n - 2].item<double>();
  if (!(total > 0)) throw std::logic_error("data-parallel step with no samples on any rank");
  int64_t offset = 0;
  for (const torch::Tensor& p : params) {
    const torch::Tensor mean =
        (flat.slice(0, offset, offset + p.numel()) / total).view(p.sizes()).to(p.options());
    offset += p.numel();
    if (p.grad().defined()) {
      p.mutable_grad().copy_(mean);
    } else {
      p.mutable_grad() = mean.clone();
    }
  }
  return flat[n - 1].item<double>() / total;
}

std::string VersionList(const std::vector<int64_t>& versions) {
  std::string out;
  for (int64_t v : versions) out += (out.empty() ? "" : ", ") + std::to_string(v);
  return out;
}

/// Refuses to resume a run recorded on other data versions than `options.data`'s
/// (both recorded), unless allow_mixed_versions: then `versions` becomes both.
void CheckResumedData(const std::string& checkpoint, const TrainOptions& options,
                      const std::vector<int64_t>& was, std::vector<int64_t>* versions) {
  const std::vector<int64_t>& now = options.data.data_versions;
  if (was.empty() || now.empty() || was == now) return;
  if (!options.allow_mixed_versions) {
    ThrowInputError(checkpoint, "data_versions", VersionList(was),
                    "the run in " + options.out_dir + " was trained on that data, this data is " +
                        VersionList(now) +
                        "; use a new --out, or --allow-mixed-versions to continue on it");
  }
  std::vector<int64_t> both = was;
  both.insert(both.end(), now.begin(), now.end());
  std::sort(both.begin(), both.end());
  both.erase(std::unique(both.begin(), both.end()), both.end());
  *versions = both;
}

}  // namespace

uint64_t WeightsDigest(torch::nn::Module& net) {
  XXH64_state_t* state = XXH64_createState();
  XXH64_reset(state, 0);
  auto add = [&](const torch::Tensor& t) {
    const torch::Tensor c = t.detach().to(torch::kCPU).contiguous();
    XXH64_update(state, c.data_ptr(), c.numel() * c.element_size());
  };
  for (const torch::Tensor& p : net.parameters()) add(p);
  for (const torch::Tensor& b : net.buffers()) add(b);
  const uint64_t digest = XXH64_digest(state);
  XXH64_freeState(state);
  return digest;
}

OptionChecks CheckTrainOptions(const TrainOptions& o) {
  OptionChecks checks;
  checks.Require(!o.out_dir.empty(), "--out", "\"\"", "must name the run directory");
  checks.Require(o.epochs >= 1, "--epochs", o.epochs, "must be >= 1");
  checks.Require(o.batch >= 1, "--batch", o.batch, "must be >= 1");
  checks.Require(o.lr > 0 && std::isfinite(o.lr), "--lr", std::to_string(o.lr), "must be > 0");
  checks.Require(o.threads >= 0, "--threads", o.threads, "must be >= 0");
  checks.Require(o.val_fraction >= 0 && o.val_fraction < 1, "--val-fraction",
                 std::to_string(o.val_fraction), "must be in [0, 1)");
  return checks;
}

void CheckGlobalBatch(int batch, int world_size) {
  if (batch < world_size) {
    ThrowInputError("command line", "--batch", std::to_string(batch),
                    "must be >= the world size (" + std::to_string(world_size) +
                        "): --batch is the global batch, split over the ranks");
  }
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
  CheckTrainOptions(options).ThrowInputErrorIfAny(kCommandLine);
  const torch::Device device = ParseDevice(options.device);
  const DistributedOptions dist = ResolveDistributed(options.distributed);
  const int rank = dist.rank, world = dist.world_size;
  CheckGlobalBatch(options.batch, world);
  std::unique_ptr<ProcessGroup> group;
  if (world > 1) group = std::make_unique<ProcessGroup>(dist);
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
  meta.data = options.data;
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
    if (old.weights_only) {
      ThrowInputError(checkpoint, "weights_only", "true",
                      "an exported model (stowsim export-model) holds no optimizer state to "
                      "continue training from; train into a new --out");
    }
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
    CheckResumedData(checkpoint, options, old.data.data_versions, &meta.data.data_versions);
    meta.epochs_done = old.epochs_done;
    meta.history = old.history;
    net.to(device);
  }
  if (group) {
    const std::vector<int64_t> done = group->AllGather(meta.epochs_done, "the resume check");
    for (int q = 1; q < world; ++q) {
      if (done[static_cast<size_t>(q)] != done[0]) {
        ThrowInputError(checkpoint, "epochs done", std::to_string(done[static_cast<size_t>(q)]),
                        "rank " + std::to_string(q) + " found that many, rank 0 found " +
                            std::to_string(done[0]) +
                            ": every rank must see the same --out (a shared directory)");
      }
    }
  }

  const Clock::time_point run_start = Clock::now();
  size_t run_samples = 0;
  for (int epoch = meta.epochs_done + 1; epoch <= options.epochs; ++epoch) {
    net.train();
    // Every rank plans the whole epoch and reads its rows of each batch.
    RankPlan mine =
        SliceForRank(PlanEpoch(source, train, options.seed, epoch, info.all_mask_patterns),
                     static_cast<size_t>(options.batch), rank, world);
    BatchLoader loader(source, std::move(mine.samples), mine.sizes);
    Rng noise(Rng::DeriveSeed(options.seed, 5000 + static_cast<uint64_t>(epoch)));
    const Clock::time_point start = Clock::now();
    double loss_sum = 0, allreduce_s = 0;
    size_t done = 0, batches = 0;
    Batch b;
    for (size_t step = 0; step < mine.sizes.size(); ++step) {
      if (!loader.Next(&b)) throw std::logic_error("the batch loader ended early");
      b.first_row = mine.first_row[step];
      b.global_rows = mine.global_rows[step];
      optimizer.zero_grad();
      double step_loss = 0;
      if (!group) {
        const torch::Tensor loss = method->Loss(ToDevice(b, device), &noise, options.path);
        loss.backward();
        step_loss = loss.item<double>();
      } else {
        double weight = 0, weighted = 0;
        if (BatchRows(b) > 0) {
          const Batch on = ToDevice(b, device);
          const torch::Tensor loss = method->Loss(on, &noise, options.path);
          loss.backward();
          weight = method->LossWeight(on);
          weighted = weight * loss.item<double>();
        }  // else: only a last batch shorter than the world leaves a rank empty,
           // and the noise stream ends with the epoch

        const Clock::time_point reduce = Clock::now();
        step_loss = AllReduceGradients(net, weight, weighted, *group,
                                       "the gradient all-reduce of epoch " + std::to_string(epoch) +
                                           ", step " + std::to_string(step + 1));
        allreduce_s += std::chrono::duration<double>(Clock::now() - reduce).count();
      }
      optimizer.step();
      loss_sum += step_loss;
      ++batches;
      const size_t n =
          world > 1 ? static_cast<size_t>(b.global_rows) : static_cast<size_t>(BatchRows(b));
      done += n;
      run_samples += n;
      if (callbacks.progress) {
        TrainProgress p;
        p.epoch = epoch;
        p.epochs = options.epochs;
        p.done = done;
        p.steps = batches;
        p.allreduce_s = allreduce_s;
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
    if (rank == 0) {
      const ValResult v = Evaluate(*method, source, val, static_cast<size_t>(options.batch), device,
                                   options.path, options.seed);
      stats.val_loss = v.loss;
      stats.val_blade_dice = v.dice;
      stats.val_blade_iou = v.iou;
    } else {
      stats.val_loss = stats.val_blade_dice = stats.val_blade_iou =
          std::numeric_limits<double>::quiet_NaN();
    }
    meta.history.push_back(stats);
    meta.epochs_done = epoch;
    if (rank == 0) {
      SaveCheckpoint(checkpoint, net, method->Descriptor(), &optimizer, meta);
      WriteTextAtomically(options.out_dir + "/log.csv", HistoryCsv(meta.history));
    }
    if (group) {
      const std::string what = "the end of epoch " + std::to_string(epoch);
      group->Barrier(what + " (rank 0 validating and writing " + checkpoint + ")");
      const uint64_t digest = WeightsDigest(net);
      const std::vector<int64_t> all = group->AllGather(static_cast<int64_t>(digest), what);
      for (int q = 0; q < world; ++q) {
        if (static_cast<uint64_t>(all[static_cast<size_t>(q)]) != digest) {
          throw DistributedError("rank " + std::to_string(rank) + " of " + std::to_string(world) +
                                 ": the weights of rank " + std::to_string(q) +
                                 " differ from this rank's after epoch " + std::to_string(epoch));
        }
      }
      if (callbacks.ranks_agree) callbacks.ranks_agree(epoch, digest);
    }
    if (callbacks.epoch_end) callbacks.epoch_end(stats);
  }
  return meta.history;
}

}  // namespace stowsim::model
