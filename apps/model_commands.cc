// `stowsim train` and `stowsim predict`: VulcanVoxel (model/) on a dataset of
// HDF5 shards (generator/dataset.h), predictions written in the format of
// docs/predictions.md.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/training_plot.h"
#include "core/blade.h"
#include "core/errors.h"
#include "core/progress.h"
#include "generator/dataset.h"
#include "generator/predictions.h"
#include "model/pose_extraction.h"
#include "model/predictor.h"
#include "model/sample_source.h"
#include "model/trainer.h"
#include "sim/scene_config.h"

namespace stowsim::apps {
namespace {

/// The episodes of one or more dataset directories as a model::SampleSource:
/// indexed once with ReadShardSummary, read one shard at a time with
/// ReadShardVoxels (the last shard read is cached; the trainer visits a
/// shard's samples together). Datasets made with different seeds reuse episode
/// indices; the validation split hashes the index, so such episodes share
/// their side of the split, and the split stays disjoint.
class ShardSampleSource : public model::SampleSource {
 public:
  explicit ShardSampleSource(const std::vector<std::string>& dirs) {
    for (const std::string& dir : dirs) {
      const std::vector<std::string> shards = generator::ListShards(dir);
      if (shards.empty()) {
        ThrowInputError(dir, "shards", "(none)", "must hold at least one complete shard-*-of-*.h5");
      }
      shards_.insert(shards_.end(), shards.begin(), shards.end());
    }
    for (size_t s = 0; s < shards_.size(); ++s) {
      const auto summary = generator::ReadShardSummary(shards_[s]);
      for (size_t j = 0; j < summary.size(); ++j) entries_.push_back({s, j, summary[j].index});
    }
  }
  size_t size() const override { return entries_.size(); }
  uint64_t episode(size_t i) const override { return entries_.at(i).episode; }
  size_t block(size_t i) const override { return entries_.at(i).shard; }
  model::VoxelSample Get(size_t i) const override {
    const Entry& e = entries_.at(i);
    std::lock_guard<std::mutex> lock(mutex_);
    if (cached_shard_ != e.shard) {
      cached_ = generator::ReadShardVoxels(shards_[e.shard]);
      cached_shard_ = e.shard;
    }
    if (e.position >= cached_.size() || cached_[e.position].index != e.episode) {
      ThrowInputError(shards_[e.shard], "episodes", std::to_string(e.episode),
                      "the shard changed while training read it");
    }
    const generator::EpisodeVoxels& v = cached_[e.position];
    model::VoxelSample s;
    s.episode = v.index;
    s.content_hash = v.content_hash;
    s.occupy = v.occupy;
    s.object = v.object;
    s.blade = v.blade;
    return s;
  }

 private:
  struct Entry {
    size_t shard, position;
    uint64_t episode;
  };
  std::vector<std::string> shards_;
  std::vector<Entry> entries_;
  mutable std::mutex mutex_;
  mutable size_t cached_shard_ = static_cast<size_t>(-1);
  mutable std::vector<generator::EpisodeVoxels> cached_;
};

struct PredictOptions {
  std::string model, data, out, device = "cpu";
  int k = 5, candidates = 100, threads = 0;
  bool quiet = false;
};

}  // namespace

Command AddTrainCommand(CLI::App& root) {
  auto opt = std::make_shared<model::TrainOptions>();
  auto data = std::make_shared<std::vector<std::string>>();
  auto quiet = std::make_shared<bool>(false);
  auto fresh = std::make_shared<bool>(false);
  opt->out_dir = "runs/vv";
  CLI::App* cmd = root.add_subcommand(
      "train",
      "Train VulcanVoxel on a dataset's perception voxels. Writes <out>/checkpoint.vvckpt after "
      "every epoch and <out>/log.csv, and <out>/log.png when the run ends; continues from the "
      "checkpoint when <out> has one.");
  cmd->add_option(
         "--data", *data,
         "dataset directory (complete shards); repeat to train on several datasets together")
      ->required();
  cmd->add_option("--out", opt->out_dir, "run directory (created if missing)")
      ->capture_default_str();
  cmd->add_option("--epochs", opt->epochs, "total epochs (a resumed run continues up to this)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--batch", opt->batch, "batch size")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--lr", opt->lr, "Adam learning rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", opt->threads,
                  "libtorch threads (0 = libtorch's default); results are "
                  "reproducible for a given seed and thread count")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  cmd->add_option("--device", opt->device, "cpu, or cuda when this libtorch has CUDA")
      ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "seed of the weights, the order, the masks and the flips")
      ->capture_default_str();
  cmd->add_option(
         "--val-fraction", opt->val_fraction,
         "fraction of episodes held out for validation (a fixed hash of the episode index)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.99));
  cmd->add_flag("--no-resume", *fresh,
                "refuse to continue: fail if <out> already has a checkpoint");
  cmd->add_flag("--quiet", *quiet, "no progress bar");
  return {cmd, [=] {
            if (*fresh && std::filesystem::exists(model::CheckpointPath(opt->out_dir))) {
              ThrowInputError(model::CheckpointPath(opt->out_dir), "checkpoint", "(exists)",
                              "--no-resume given; use another --out or drop the flag to continue");
            }
            model::ParseDevice(opt->device);
            const ShardSampleSource source(*data);
            const model::EpisodeSplit split = model::SplitEpisodes(source, opt->val_fraction);
            std::printf(
                "train: %zu episodes from %zu dataset(s): %zu for training, %zu for validation\n",
                source.size(), data->size(), split.train.size(), split.validation.size());
            std::fflush(stdout);
            // One bar, started over at each epoch; its tail carries the ETA of the whole run.
            ProgressBar bar("", "samples", 0, !*quiet);
            int bar_epoch = 0;
            model::TrainCallbacks callbacks;
            if (!*quiet) {
              callbacks.progress = [&](const model::TrainProgress& p) {
                if (p.epoch != bar_epoch) {
                  bar.Reset("epoch " + std::to_string(p.epoch) + "/" + std::to_string(p.epochs),
                            p.total);
                  bar_epoch = p.epoch;
                }
                char tail[128];
                std::snprintf(tail, sizeof tail, "loss %.4f  %.1f samples/s  ETA %s", p.loss,
                              p.samples_per_s, FormatDuration(p.eta_s).c_str());
                bar.Update(p.done, tail);
              };
            }
            std::vector<model::EpochStats> history;
            callbacks.epoch_end = [&](const model::EpochStats& e) {
              history.push_back(e);
              if (!*quiet) {
                bar.Finish();
                std::fprintf(
                    stderr,
                    "epoch %d: train loss %.4f, val loss %.4f, val blade Dice %.3f, IoU %.3f, "
                    "%.1f samples/s\n",
                    e.epoch, e.train_loss, e.val_loss, e.val_blade_dice, e.val_blade_iou,
                    e.samples_per_s);
              }
            };
            const auto all = model::Train(source, *opt, callbacks);
            WriteTrainingPlot(opt->out_dir + "/log.png", all);
            std::printf("%s: %zu epochs, checkpoint %s\n", opt->out_dir.c_str(), all.size(),
                        model::CheckpointPath(opt->out_dir).c_str());
            return 0;
          }};
}

Command AddPredictCommand(CLI::App& root) {
  auto opt = std::make_shared<PredictOptions>();
  CLI::App* cmd = root.add_subcommand(
      "predict",
      "Predict blade placements with a trained VulcanVoxel: blade channel masked, Ô_blade "
      "thresholded at 0.5, 26-connected components, 18 rolls at 20° scored by the predicted "
      "occupancy inside the plate (docs/model.md). Writes a prediction file "
      "(docs/predictions.md).");
  cmd->add_option("--model", opt->model, "run directory of `stowsim train`, or a checkpoint file")
      ->required();
  cmd->add_option("--data", opt->data, "dataset directory (complete shards)")->required();
  cmd->add_option("--out", opt->out, "prediction file to write (HDF5)")->required();
  cmd->add_option("--k", opt->k, "top placements per episode")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--candidates", opt->candidates,
                  "candidate placements per episode (multi-modality metrics)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--threads", opt->threads, "libtorch threads (0 = libtorch's default)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  cmd->add_option("--device", opt->device, "cpu, or cuda when this libtorch has CUDA")
      ->capture_default_str();
  cmd->add_flag("--quiet", opt->quiet, "no progress bar");
  return {
      cmd, [=] {
        if (opt->threads > 0) torch::set_num_threads(opt->threads);
        model::Predictor predictor(opt->model, opt->device);
        const std::vector<std::string> shards = generator::ListShards(opt->data);
        if (shards.empty()) {
          ThrowInputError(opt->data, "shards", "(none)",
                          "must hold at least one complete shard-*-of-*.h5");
        }
        size_t total = 0;
        for (const std::string& s : shards) total += generator::ReadShardSummary(s).size();
        generator::PredictionFile file;
        file.method = "VulcanVoxel";
        file.k = opt->k;
        file.candidates = opt->candidates;
        file.dataset = opt->data;
        file.inputs = "6 × 32³ voxels → O_blade (masked autoencoder) → pose";
        double inference_s = 0;  // PredictBlade + ExtractPoses, no shard reads or writing
        model::ExtractionOptions extraction;
        extraction.k = opt->k;
        extraction.candidates = opt->candidates;
        const BladeSpec spec = LoadBladeSpec(sim::StowsimRoot() + "/assets/blade.urdf");
        ProgressBar bar("predict", "episodes", total, !opt->quiet);
        for (const std::string& shard : shards) {
          for (const generator::EpisodeVoxels& v : generator::ReadShardVoxels(shard)) {
            const auto start = std::chrono::steady_clock::now();
            const model::ExtractedPoses poses =
                model::ExtractPoses(predictor.PredictBlade(v.occupy, v.object), spec, extraction);
            inference_s +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            generator::EpisodePrediction e;
            e.episode = v.index;
            e.content_hash = v.content_hash;
            for (const auto& p : poses.top_k) e.top_k.push_back({p.placement, p.score});
            for (const auto& p : poses.candidates) e.candidates.push_back({p.placement, p.score});
            file.episodes.push_back(std::move(e));
            const double s = bar.elapsed_s(), done = static_cast<double>(file.episodes.size());
            char tail[96];
            std::snprintf(tail, sizeof tail, "%.1f ms/episode  ETA %s", 1000 * s / done,
                          FormatDuration(s / done * (static_cast<double>(total) - done)).c_str());
            bar.Update(file.episodes.size(), tail);
          }
        }
        bar.Finish();
        if (!file.episodes.empty())
          file.inference_ms = 1000 * inference_s / static_cast<double>(file.episodes.size());
        std::sort(file.episodes.begin(), file.episodes.end(),
                  [](const auto& a, const auto& b) { return a.episode < b.episode; });
        generator::WritePredictions(opt->out, file);
        std::printf("%s: %zu episodes, top %d and up to %d candidates each\n", opt->out.c_str(),
                    file.episodes.size(), opt->k, opt->candidates);
        return 0;
      }};
}

}  // namespace stowsim::apps
