#include "model/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include <xxhash.h>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/output_lock.h"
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

/// What one training run's steps share: the options, the process group, the
/// episode split, the model with its optimizer and the checkpoint's record.
struct TrainRun {
  TrainRun(const SampleSource& s, const TrainOptions& o, const TrainCallbacks& c, torch::Device d)
      : source(s), options(o), callbacks(c), device(d) {}

  const SampleSource& source;
  const TrainOptions& options;
  const TrainCallbacks& callbacks;
  torch::Device device;
  int rank = 0, world = 1;
  std::unique_ptr<ProcessGroup> group;  // only when world > 1
  EpisodeSplit split;
  const MethodInfo* info = nullptr;
  std::unique_ptr<MethodModel> method;
  std::unique_ptr<torch::optim::Adam> optimizer;
  std::string checkpoint;
  CheckpointMeta meta;
  Clock::time_point start;  // of the run, for the ETA
  size_t samples = 0;       // trained on so far in this run, for the ETA
};

/// The episode split, refusing one that leaves nothing to train on, or no
/// validation episode for --patience to watch.
EpisodeSplit SplitForTraining(const SampleSource& source, const TrainOptions& options) {
  EpisodeSplit split = SplitEpisodes(source, options.val_fraction);
  if (split.train.empty()) {
    ThrowInputError("command line", "--data", std::to_string(source.size()) + " episodes",
                    "no training episodes after the validation split (need more data or a "
                    "smaller --val-fraction)");
  }
  if (options.schedule.patience > 0 && split.validation.empty()) {
    ThrowInputError("command line", "--patience", std::to_string(options.schedule.patience),
                    "stops on the validation loss, and --val-fraction " +
                        std::to_string(options.val_fraction) + " leaves no validation episode of " +
                        std::to_string(source.size()) + " (need more data or a larger fraction)");
  }
  return split;
}

/// The checkpoint record of a run that starts from epoch 0.
CheckpointMeta FreshMeta(const TrainOptions& options) {
  CheckpointMeta meta;
  meta.seed = options.seed;
  meta.batch = options.batch;
  meta.lr = options.lr;
  meta.val_fraction = options.val_fraction;
  meta.schedule = ScheduleName(options.schedule.schedule);
  meta.patience = options.schedule.patience;
  meta.lr_patience = options.schedule.lr_patience;
  meta.lr_factor = options.schedule.lr_factor;
  meta.min_lr_fraction = options.schedule.min_lr_fraction;
  meta.max_epochs = options.epochs;
  meta.precision = PrecisionName(options.precision);
  meta.data = options.data;
  return meta;
}

/// Refuses to resume with a schedule that would give the epochs already
/// trained other learning rates than they had (TrainOptions::schedule).
void CheckResumedSchedule(const std::string& checkpoint, const TrainOptions& options,
                          const CheckpointMeta& old) {
  auto differs = [&](const std::string& field, const std::string& was, const std::string& now,
                     const std::string& flag) {
    if (was != now) {
      ThrowInputError(checkpoint, field, was,
                      "the run in " + options.out_dir + " was started with it, not " + flag + " " +
                          now + "; its learning rates depend on it (use a new --out)");
    }
  };
  const ScheduleOptions& s = options.schedule;
  differs("schedule", old.schedule, ScheduleName(s.schedule), "--schedule");
  if (old.schedule == "plateau") {
    differs("lr_patience", std::to_string(old.lr_patience), std::to_string(s.lr_patience),
            "--lr-patience");
    differs("lr_factor", std::to_string(old.lr_factor), std::to_string(s.lr_factor), "--lr-factor");
  }
  if (old.schedule != "constant") {
    differs("min_lr_fraction", std::to_string(old.min_lr_fraction),
            std::to_string(s.min_lr_fraction), "--min-lr-fraction");
  }
  if (old.schedule == "cosine" && old.max_epochs != 0) {
    differs("max_epochs", std::to_string(old.max_epochs), std::to_string(options.epochs),
            "--max-epochs");
  }
}

/// Loads `run->checkpoint` into the model and optimizer and takes its epochs and
/// history, refusing a checkpoint of another method, an exported model, or one
/// started with other options or (see CheckResumedData) on other data.
void Resume(TrainRun* run) {
  const TrainOptions& options = run->options;
  const std::string& checkpoint = run->checkpoint;
  const std::string architecture = ReadCheckpointArchitecture(checkpoint);
  if (architecture != run->method->Descriptor()) {
    const MethodInfo* was = MethodOfDescriptor(architecture);
    ThrowInputError(checkpoint, "architecture",
                    was ? std::string(was->cli) : "\"" + architecture + "\"",
                    "the run in " + options.out_dir + " was trained with " +
                        (was ? "--method " + std::string(was->cli) : "another stowsim") +
                        ", not --method " + run->info->cli + "; use a new --out");
  }
  const CheckpointMeta old =
      LoadCheckpoint(checkpoint, run->method->weights(), architecture, run->optimizer.get());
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
  differs("precision", old.precision, PrecisionName(options.precision));
  CheckResumedSchedule(checkpoint, options, old);
  CheckResumedData(checkpoint, options, old.data.data_versions, &run->meta.data.data_versions);
  run->meta.epochs_done = old.epochs_done;
  run->meta.history = old.history;
  run->method->weights().to(run->device);
}

/// Refuses ranks that found different numbers of epochs done in --out.
void CheckRanksResumeTogether(const TrainRun& run) {
  const std::vector<int64_t> done = run.group->AllGather(run.meta.epochs_done, "the resume check");
  for (int q = 1; q < run.world; ++q) {
    if (done[static_cast<size_t>(q)] != done[0]) {
      ThrowInputError(run.checkpoint, "epochs done", std::to_string(done[static_cast<size_t>(q)]),
                      "rank " + std::to_string(q) + " found that many, rank 0 found " +
                          std::to_string(done[0]) +
                          ": every rank must see the same --out (a shared directory)");
    }
  }
}

/// One epoch's running totals.
struct EpochTally {
  Clock::time_point start;
  double loss_sum = 0, allreduce_s = 0;
  size_t done = 0, batches = 0;
};

/// The method's loss on `b`, its forward pass in the run's precision.
torch::Tensor StepLoss(TrainRun& run, const Batch& b, Rng* noise) {
  return TrainingLoss(*run.method, b, noise, run.options.precision, run.options.path, run.device);
}

/// Forward and backward on this rank's rows of one batch; with several ranks,
/// then the gradient all-reduce. Returns the (global) batch's loss.
double TrainStep(TrainRun& run, const Batch& b, Rng* noise, int epoch, size_t step,
                 EpochTally* tally) {
  MethodModel& method = *run.method;
  if (!run.group) {
    const torch::Tensor loss = StepLoss(run, ToDevice(b, run.device), noise);
    loss.backward();
    return loss.item<double>();
  }
  double weight = 0, weighted = 0;
  if (BatchRows(b) > 0) {
    const Batch on = ToDevice(b, run.device);
    const torch::Tensor loss = StepLoss(run, on, noise);
    loss.backward();
    weight = method.LossWeight(on);
    weighted = weight * loss.item<double>();
  }  // else: only a last batch shorter than the world leaves a rank empty,
     // and the noise stream ends with the epoch

  const Clock::time_point reduce = Clock::now();
  const double loss =
      AllReduceGradients(method.weights(), weight, weighted, *run.group,
                         "the gradient all-reduce of epoch " + std::to_string(epoch) + ", step " +
                             std::to_string(step + 1));
  tally->allreduce_s += std::chrono::duration<double>(Clock::now() - reduce).count();
  return loss;
}

void ReportProgress(const TrainRun& run, int epoch, const EpochTally& tally) {
  const size_t train = run.split.train.size(), val = run.split.validation.size();
  TrainProgress p;
  p.epoch = epoch;
  p.epochs = run.options.epochs;
  p.done = tally.done;
  p.steps = tally.batches;
  p.allreduce_s = tally.allreduce_s;
  p.total = train;
  p.loss = tally.loss_sum / tally.batches;
  const double secs = std::chrono::duration<double>(Clock::now() - tally.start).count();
  p.samples_per_s = tally.done / std::max(secs, 1e-9);
  const double run_rate =
      run.samples / std::max(std::chrono::duration<double>(Clock::now() - run.start).count(), 1e-9);
  const double left =
      (train - tally.done) + static_cast<double>(run.options.epochs - epoch) * (train + val);
  p.eta_s = left / std::max(run_rate, 1e-9);
  run.callbacks.progress(p);
}

/// Trains one epoch on this rank's rows of each batch; returns its epoch,
/// train loss and throughput.
EpochStats TrainEpoch(TrainRun& run, int epoch) {
  const TrainOptions& options = run.options;
  run.method->weights().train();
  // Every rank plans the whole epoch and reads its rows of each batch.
  RankPlan mine = SliceForRank(
      PlanEpoch(run.source, run.split.train, options.seed, epoch, run.info->all_mask_patterns),
      static_cast<size_t>(options.batch), run.rank, run.world);
  BatchLoader loader(run.source, std::move(mine.samples), mine.sizes);
  Rng noise(Rng::DeriveSeed(options.seed, 5000 + static_cast<uint64_t>(epoch)));
  EpochTally tally;
  tally.start = Clock::now();
  Batch b;
  for (size_t step = 0; step < mine.sizes.size(); ++step) {
    if (!loader.Next(&b)) throw std::logic_error("the batch loader ended early");
    b.first_row = mine.first_row[step];
    b.global_rows = mine.global_rows[step];
    run.optimizer->zero_grad();
    const double step_loss = TrainStep(run, b, &noise, epoch, step, &tally);
    run.optimizer->step();
    tally.loss_sum += step_loss;
    ++tally.batches;
    const size_t n =
        run.world > 1 ? static_cast<size_t>(b.global_rows) : static_cast<size_t>(BatchRows(b));
    tally.done += n;
    run.samples += n;
    if (run.callbacks.progress) ReportProgress(run, epoch, tally);
  }
  EpochStats stats;
  stats.epoch = epoch;
  stats.train_loss = tally.loss_sum / std::max<size_t>(tally.batches, 1);
  stats.samples_per_s =
      tally.done /
      std::max(std::chrono::duration<double>(Clock::now() - tally.start).count(), 1e-9);
  return stats;
}

/// Rank 0's validation of the epoch's weights into `stats`; NaN on the others.
void ValidateEpoch(TrainRun& run, EpochStats* stats) {
  run.method->weights().eval();
  if (run.rank == 0) {
    const ValResult v = Evaluate(*run.method, run.source, run.split.validation,
                                 static_cast<size_t>(run.options.batch), run.device,
                                 run.options.path, run.options.seed);
    stats->val_loss = v.loss;
    stats->val_blade_dice = v.dice;
    stats->val_blade_iou = v.iou;
  } else {
    stats->val_loss = stats->val_blade_dice = stats->val_blade_iou =
        std::numeric_limits<double>::quiet_NaN();
  }
}

/// Data-parallel runs: every rank takes rank 0's validation loss (its exact
/// bits), so that all of them follow the same schedule and stop together.
void ShareValidationLoss(TrainRun& run, int epoch, EpochStats* stats) {
  int64_t bits = 0;
  std::memcpy(&bits, &stats->val_loss, sizeof bits);
  const std::vector<int64_t> all =
      run.group->AllGather(bits, "the validation loss of epoch " + std::to_string(epoch));
  std::memcpy(&stats->val_loss, &all[0], sizeof bits);
}

/// Sets every parameter group's learning rate to that of `epoch`; returns it.
double ScheduleEpoch(TrainRun& run, int epoch) {
  const double lr = EpochLearningRate(run.options.schedule, run.options.lr, epoch,
                                      run.options.epochs, run.meta.history);
  for (torch::optim::OptimizerParamGroup& group : run.optimizer->param_groups()) {
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
  }
  return lr;
}

/// After rank 0 has written the checkpoint: throws unless every rank holds the
/// same weights, then tells callbacks.ranks_agree.
void CheckRanksAgree(TrainRun& run, int epoch) {
  const std::string what = "the end of epoch " + std::to_string(epoch);
  run.group->Barrier(what + " (rank 0 validating and writing " + run.checkpoint + ")");
  const uint64_t digest = WeightsDigest(run.method->weights());
  const std::vector<int64_t> all = run.group->AllGather(static_cast<int64_t>(digest), what);
  for (int q = 0; q < run.world; ++q) {
    if (static_cast<uint64_t>(all[static_cast<size_t>(q)]) != digest) {
      throw DistributedError("rank " + std::to_string(run.rank) + " of " +
                             std::to_string(run.world) + ": the weights of rank " +
                             std::to_string(q) + " differ from this rank's after epoch " +
                             std::to_string(epoch));
    }
  }
  if (run.callbacks.ranks_agree) run.callbacks.ranks_agree(epoch, digest);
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
  const ScheduleOptions& s = o.schedule;
  checks.Require(s.patience >= 0, "--patience", s.patience, "must be >= 0 (0: no early stopping)");
  checks.Require(s.patience == 0 || o.val_fraction > 0, "--patience", s.patience,
                 "stops on the validation loss, so it needs --val-fraction > 0");
  checks.Require(s.lr_patience >= 1, "--lr-patience", s.lr_patience, "must be >= 1");
  checks.Require(s.lr_factor > 0 && s.lr_factor < 1, "--lr-factor", std::to_string(s.lr_factor),
                 "must be in (0, 1)");
  checks.Require(s.min_lr_fraction >= 0 && s.min_lr_fraction <= 1, "--min-lr-fraction",
                 std::to_string(s.min_lr_fraction), "must be in [0, 1]");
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

std::string BestCheckpointPath(const std::string& out_dir) { return out_dir + "/best.vvckpt"; }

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
  TrainRun run(source, options, callbacks, ParseDevice(options.device));
  const DistributedOptions dist = ResolveDistributed(options.distributed);
  run.rank = dist.rank;
  run.world = dist.world_size;
  CheckGlobalBatch(options.batch, run.world);
  if (run.world > 1) run.group = std::make_unique<ProcessGroup>(dist);
  KeepTensorMemoryInHeap();
  if (options.threads > 0) torch::set_num_threads(options.threads);
  run.split = SplitForTraining(source, options);

  run.info = &Info(options.method);
  run.method = MakeMethodModel(options.method, options.seed);
  torch::nn::Module& net = run.method->weights();
  net.to(run.device);
  run.optimizer =
      std::make_unique<torch::optim::Adam>(net.parameters(), torch::optim::AdamOptions(options.lr));
  run.meta = FreshMeta(options);
  // One run per run directory: rank 0, which writes it, holds its lock
  // (core/output_lock.h); a second run there refuses before it reads the
  // checkpoint to resume.
  std::optional<OutputLock> lock;
  if (run.rank == 0) lock.emplace(options.out_dir, "train");
  std::filesystem::create_directories(options.out_dir);
  run.checkpoint = CheckpointPath(options.out_dir);
  if (options.resume && std::filesystem::exists(run.checkpoint)) {
    Resume(&run);
    // The log follows the checkpoint it resumes: a run killed between its last
    // checkpoint and that epoch's log.csv would otherwise keep a log an epoch
    // short (tests/faults/kill_sweep_cli.cc).
    if (run.rank == 0) {
      WriteTextAtomically(options.out_dir + "/log.csv", HistoryCsv(run.meta.history));
    }
  }
  if (run.group) CheckRanksResumeTogether(run);

  run.start = Clock::now();
  for (int epoch = run.meta.epochs_done + 1;
       !DecideStop(options.schedule, options.epochs, run.meta.history).stop; ++epoch) {
    const double lr = ScheduleEpoch(run, epoch);
    EpochStats stats = TrainEpoch(run, epoch);
    stats.lr = lr;
    ValidateEpoch(run, &stats);
    if (run.group) ShareValidationLoss(run, epoch, &stats);
    run.meta.history.push_back(stats);
    run.meta.epochs_done = epoch;
    if (run.rank == 0) {
      // The best weights before the checkpoint: a run killed between the two
      // redoes this epoch and writes the same best.vvckpt again.
      if (BestEpoch(run.meta.history) == epoch) {
        CheckpointMeta best = run.meta;
        best.weights_only = true;
        SaveCheckpoint(BestCheckpointPath(options.out_dir), net, run.method->Descriptor(), nullptr,
                       best);
      }
      SaveCheckpoint(run.checkpoint, net, run.method->Descriptor(), run.optimizer.get(), run.meta);
      WriteTextAtomically(options.out_dir + "/log.csv", HistoryCsv(run.meta.history));
    }
    if (run.group) CheckRanksAgree(run, epoch);
    if (callbacks.epoch_end) callbacks.epoch_end(stats);
  }
  return run.meta.history;
}

}  // namespace stowsim::model
