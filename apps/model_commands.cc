// `stowsim train` and `stowsim predict`: VulcanVoxel and the flow-matching
// baselines (model/method.h) on a dataset of HDF5 shards (io/dataset.h),
// predictions written in the format of docs/predictions.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/commands.h"
#include "apps/episode_predictor.h"
#include "apps/method_inputs.h"
#include "apps/output_path.h"
#include "apps/training_plot.h"
#include "apps/training_run.h"
#include "core/atomic_file.h"
#include "core/blade.h"
#include "core/errors.h"
#include "core/progress.h"
#include "core/rng.h"
#include "core/share_dir.h"
#include "core/voxel_grid.h"
#include "generator/perceive.h"
#include "io/dataset.h"
#include "io/image_file.h"
#include "io/predictions.h"
#include "io/rgbd_view.h"
#include "model/method.h"
#include "model/plan/sample_source.h"
#include "model/pose_extraction.h"
#include "model/predictor.h"
#include "model/trainer.h"
#include "perception/observation.h"
#include "perception/reconstruct.h"
#include "perception/segmentation.h"
#include "sim/scene_config.h"

namespace stowsim::apps {
namespace {

struct PredictOptions {
  std::string model, data, rgbd, out, device = "cpu";
  std::string name;  ///< PredictionSettings::name
  int k = 5, candidates = 100, threads = 0, samples = 0, steps = 0;
  uint64_t seed = 0;
  bool quiet = false;
};

/// One line on stderr when `dataset` holds data versions the model was not
/// trained on (docs/model.md, Exported models): its predictions are then of a
/// model that never saw such episodes, not wrong input.
void WarnOnOtherDataVersions(const model::Predictor& predictor, const std::string& dataset,
                             const std::vector<int64_t>& versions) {
  const std::vector<int64_t>& trained = predictor.meta().data.data_versions;
  std::string other;
  for (int64_t v : versions) {
    if (!trained.empty() && std::find(trained.begin(), trained.end(), v) == trained.end()) {
      other += (other.empty() ? "" : ", ") + std::to_string(v);
    }
  }
  if (other.empty()) return;
  std::string was;
  for (int64_t v : trained) was += (was.empty() ? "" : ", ") + std::to_string(v);
  std::fprintf(stderr,
               "warning: %s holds data version %s; the model was trained on data version %s "
               "(docs/dataset.md, Data version)\n",
               dataset.c_str(), other.c_str(), was.c_str());
}

/// "runs/vv" for VulcanVoxel, "runs/<method>" for a baseline.
std::string DefaultRunDir(const model::MethodInfo& method) {
  return method.id == model::MethodId::kVulcanVoxel ? "runs/vv" : "runs/" + std::string(method.cli);
}

int PredictDataset(EpisodePredictor& episodes, const PredictOptions& opt) {
  const io::DatasetIndex dataset = io::OpenDatasets({opt.data});
  CreateOutputDirectory(opt.out, "--out");
  const size_t total = dataset.entries.size();
  std::vector<int64_t> versions;  // the dataset's, each once
  for (const io::DatasetIndex::Shard& shard : dataset.shards) {
    const int64_t v = shard.info.data_version;
    if (std::find(versions.begin(), versions.end(), v) == versions.end()) versions.push_back(v);
  }
  WarnOnOtherDataVersions(episodes.predictor(), opt.data, versions);
  io::PredictionFile file = episodes.FileFor(opt.data);
  ProgressBar bar("predict", "episodes", total, !opt.quiet);
  double inference_s = 0;
  for (const io::DatasetIndex::Shard& shard : dataset.shards) {
    for (const io::EpisodeInputs& in : io::ReadShardInputs(shard.path, PartsFor(episodes.info()))) {
      file.episodes.push_back(episodes.Predict(in, &inference_s));
      const double s = bar.elapsed_s(), done = static_cast<double>(file.episodes.size());
      char tail[96];
      std::snprintf(tail, sizeof tail, "%.1f ms/episode  ETA %s", 1000 * s / done,
                    FormatDuration(s / done * (static_cast<double>(total) - done)).c_str());
      bar.Update(file.episodes.size(), tail);
    }
  }
  bar.Finish();
  file.inference_ms = 1000 * inference_s / std::max<size_t>(file.episodes.size(), 1);
  std::sort(file.episodes.begin(), file.episodes.end(),
            [](const auto& a, const auto& b) { return a.episode < b.episode; });
  io::WritePredictions(opt.out, file);
  std::printf("%s: %zu episodes, top %d and up to %d candidates each (%s, %.1f ms/episode)\n",
              opt.out.c_str(), file.episodes.size(), opt.k, opt.candidates, episodes.info().name,
              file.inference_ms);
  return 0;
}

/// OUT with ".png" for its ".h5" (or appended).
std::string OverlayPath(const std::string& out) {
  const std::filesystem::path p(out);
  return p.extension() == ".h5" ? std::filesystem::path(p).replace_extension(".png").string()
                                : out + ".png";
}

/// The top placements drawn on the view: each plate's outline (the convex
/// hull of its projected corners) in its rank's colour, best first, and its
/// rank at the tip; corners behind the camera are left out.
cv::Mat DrawPlacements(const io::RgbdView& view, const BladeSpec& spec,
                       const std::vector<io::PredictedPlacement>& top) {
  cv::Mat out = view.rgb.clone();
  const cv::Scalar colours[] = {{0, 220, 0},   {0, 200, 255}, {255, 160, 0},
                                {255, 0, 200}, {0, 80, 255},  {200, 200, 200}};
  const Eigen::Isometry3d X_CB = view.X_BC.inverse();
  for (int rank = static_cast<int>(top.size()) - 1; rank >= 0; --rank) {
    const BladePlacement& p = top[static_cast<size_t>(rank)].placement;
    std::vector<cv::Point> corners;
    for (const Eigen::Vector3d& v_B : PlateMesh(spec, p).vertices) {
      const Eigen::Vector3d v_C = X_CB * v_B;
      if (v_C.z() <= 1e-3) continue;
      const Eigen::Vector2d uv = view.intrinsics.Project(v_C);
      corners.emplace_back(static_cast<int>(std::lround(uv.x())),
                           static_cast<int>(std::lround(uv.y())));
    }
    if (corners.size() < 3) continue;
    std::vector<cv::Point> hull;
    cv::convexHull(corners, hull);
    const cv::Scalar& colour = colours[std::min(rank, 5)];
    cv::polylines(out, hull, true, colour, 2, cv::LINE_AA);
    const Eigen::Vector3d tip_C = X_CB * p.TipInB();
    if (tip_C.z() > 1e-3) {
      const Eigen::Vector2d uv = view.intrinsics.Project(tip_C);
      cv::putText(out, std::to_string(rank + 1),
                  cv::Point(static_cast<int>(uv.x()) + 4, static_cast<int>(uv.y()) - 4),
                  cv::FONT_HERSHEY_SIMPLEX, 0.6, colour, 2, cv::LINE_AA);
    }
  }
  return out;
}

int PredictView(EpisodePredictor& episodes, const PredictOptions& opt) {
  io::RgbdView view = io::ReadRgbdFolder(opt.rgbd);
  if (view.mask.empty()) {
    view.mask = perception::SegmentByGeometry(view.depth, view.intrinsics, view.X_BC, view.pod);
    std::fprintf(stderr,
                 "note: %s has no mask.png: objects segmented from the depth alone "
                 "(perception::SegmentByGeometry; touching items may merge)\n",
                 opt.rgbd.c_str());
  }
  perception::CheckObservation({view.depth, view.mask, view.intrinsics, view.X_BC, view.pod})
      .ThrowInputErrorIfAny(opt.rgbd);
  CreateOutputDirectory(opt.out, "--out");
  io::EpisodeInputs in;
  in.rgb = view.rgb;
  in.depth = view.depth;
  in.mask = view.mask;
  in.intrinsics = view.intrinsics;
  in.X_BC = view.X_BC;
  if (episodes.info().voxels) {
    // The voxels exactly as `generate` perceives an episode from its view.
    io::Episode ep;
    ep.depth = view.depth;
    ep.mask = view.mask;
    ep.scene.intrinsics = view.intrinsics;
    ep.scene.X_BC = view.X_BC;
    ep.scene.pod = view.pod;
    const io::EpisodePerception p = generator::ReconstructEpisode(ep);
    in.occupy = p.occupy;
    in.object = p.object;
  }
  io::PredictionFile file = episodes.FileFor(opt.rgbd);
  double inference_s = 0;
  file.episodes.push_back(episodes.Predict(in, &inference_s));
  file.inference_ms = 1000 * inference_s;
  io::WritePredictions(opt.out, file);
  const std::string overlay = OverlayPath(opt.out);
  const cv::Mat drawn = DrawPlacements(view, episodes.spec(), file.episodes[0].top_k);
  io::WriteImageAtomically(overlay, drawn);
  std::printf("%s: 1 view, top %d and up to %d candidates (%s, %.1f ms); overlay %s\n",
              opt.out.c_str(), opt.k, opt.candidates, episodes.info().name, file.inference_ms,
              overlay.c_str());
  return 0;
}

}  // namespace

void AddTrainingOptions(CLI::App* cmd, model::TrainOptions* opt, TrainingFlags* flags) {
  cmd->add_option("--epochs,--max-epochs", opt->epochs,
                  "the most epochs to train (a resumed run continues up to this; --patience "
                  "may stop it earlier)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option_function<std::string>(
         "--schedule",
         [opt](const std::string& name) { opt->schedule.schedule = *model::ParseSchedule(name); },
         "learning rate per epoch: constant (--lr), cosine (from --lr down to --lr x "
         "--min-lr-fraction over --max-epochs) or plateau (x --lr-factor after --lr-patience "
         "epochs without a lower validation loss); docs/model.md, Convergence")
      ->check(CLI::IsMember({"constant", "cosine", "plateau"}))
      ->default_str("constant");
  cmd->add_option("--patience", opt->schedule.patience,
                  "stop early once this many epochs in a row bring no lower validation loss "
                  "(0: train --max-epochs); <out>/best.vvckpt keeps the best epoch's weights")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--lr-patience", opt->schedule.lr_patience,
                  "plateau: epochs without a lower validation loss before each cut")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--lr-factor", opt->schedule.lr_factor, "plateau: the cut (in (0, 1))")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.999999));
  cmd->add_option("--min-lr-fraction", opt->schedule.min_lr_fraction,
                  "cosine and plateau: the lowest learning rate, as a fraction of --lr")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option_function<std::string>(
         "--precision",
         [opt](const std::string& name) { opt->precision = *model::ParsePrecision(name); },
         "the training steps' arithmetic: fp32, or bf16 (bfloat16 autocast of the forward "
         "pass; weights, gradients, validation and inference stay float32); docs/model.md, "
         "Precision")
      ->check(CLI::IsMember({"fp32", "bf16"}))
      ->default_str("fp32");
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
  cmd->add_flag("--no-resume", flags->fresh,
                "refuse to continue: fail if <out> already has a checkpoint");
  cmd->add_flag("--quiet", flags->quiet, "no progress bar");
  cmd->add_flag("--allow-mixed-versions", flags->allow_mixed_versions,
                "train on datasets (or shards) of different data versions (docs/dataset.md) "
                "together, with a note, instead of refusing them");
  // Data-parallel training (docs/training.md), torchrun's names and variables.
  opt->distributed.world_size = 0;  // unset: WORLD_SIZE, else 1
  opt->distributed.rank = -1;       // unset: RANK, else 0
  cmd->add_option("--world-size", opt->distributed.world_size,
                  "processes training together, data-parallel (default: $WORLD_SIZE, else 1); "
                  "--batch is the global batch, split over them")
      ->check(CLI::Range(1, 1 << 16));
  cmd->add_option("--rank", opt->distributed.rank,
                  "this process's rank in [0, world size) (default: $RANK, else 0); rank 0 "
                  "validates and writes <out>")
      ->check(CLI::Range(0, 1 << 16));
  cmd->add_option("--rendezvous", opt->distributed.rendezvous,
                  "where the ranks meet: tcp://HOST:PORT (rank 0 listens there) or "
                  "file:///PATH on a shared file system, a new file per run (default: "
                  "tcp://$MASTER_ADDR:$MASTER_PORT)");
  cmd->add_option("--timeout", opt->distributed.timeout_s,
                  "seconds any rank waits for the others (joining, each all-reduce, rank 0's "
                  "validation) before it exits with an error")
      ->capture_default_str();
}

void CheckTrainingStart(const model::TrainOptions& opt, const TrainingFlags& flags) {
  model::CheckTrainOptions(opt).ThrowInputErrorIfAny(kCommandLine);
  if (flags.fresh && std::filesystem::exists(model::CheckpointPath(opt.out_dir))) {
    ThrowInputError(model::CheckpointPath(opt.out_dir), "checkpoint", "(exists)",
                    "--no-resume given; use another --out or drop the flag to continue");
  }
  model::ParseDevice(opt.device);
  const model::DistributedOptions d = model::ResolveDistributed(opt.distributed);
  model::CheckGlobalBatch(opt.batch, d.world_size);
  if (d.world_size > 1 && !model::DistributedAvailable()) {
    ThrowInputError("command line", "--world-size", std::to_string(d.world_size),
                    "this stowsim was built without Gloo (apt-get install libgloo-dev, then "
                    "rebuild) and trains in one process only");
  }
}

model::TrainingData CheckTrainingData(const io::DatasetIndex& index, const TrainingFlags& flags) {
  const std::vector<io::ShardVersion> versions = index.versions();
  const std::string note = io::CheckDataVersions(versions, flags.allow_mixed_versions);
  if (!note.empty()) std::printf("note: %s\n", note.c_str());
  model::TrainingData data;
  for (const io::ShardVersion& s : versions) {
    data.data_versions.push_back(s.data_version);
  }
  std::sort(data.data_versions.begin(), data.data_versions.end());
  data.data_versions.erase(std::unique(data.data_versions.begin(), data.data_versions.end()),
                           data.data_versions.end());
  data.voxel_grid = VoxelGridDescriptor();
  data.voxel_channels = VoxelChannelsDescriptor();
  data.perception = perception::DescribeOptions(generator::EpisodeReconstructOptions());
  return data;
}

int RunTraining(const model::SampleSource& source, const model::MethodInfo& info,
                const model::TrainOptions& opt, size_t datasets, const TrainingFlags& flags) {
  const model::EpisodeSplit split = model::SplitEpisodes(source, opt.val_fraction);
  const model::DistributedOptions dist = model::ResolveDistributed(opt.distributed);
  const bool lead = dist.rank == 0;
  if (lead) {
    std::printf(
        "train %s: %zu episodes from %zu dataset(s): %zu for training, %zu for validation%s\n",
        info.name, source.size(), datasets, split.train.size(), split.validation.size(),
        opt.precision == model::Precision::kBFloat16 ? " (bf16 training steps)" : "");
  }
  if (dist.world_size > 1) {
    std::printf("rank %d of %d: joining %s (batch %d over %d ranks)\n", dist.rank, dist.world_size,
                dist.rendezvous.c_str(), opt.batch, dist.world_size);
  }
  std::fflush(stdout);
  TrainingFlags shown = flags;
  if (!lead) shown.quiet = true;
  // One bar, started over at each epoch; its tail carries the ETA of the whole run.
  ProgressBar bar("", "samples", 0, !shown.quiet);
  int bar_epoch = 0;
  model::TrainCallbacks callbacks;
  if (!shown.quiet) {
    callbacks.progress = [&](const model::TrainProgress& p) {
      if (p.epoch != bar_epoch) {
        bar.Reset("epoch " + std::to_string(p.epoch) + "/" + std::to_string(p.epochs), p.total);
        bar_epoch = p.epoch;
      }
      char tail[128];
      std::snprintf(tail, sizeof tail, "loss %.4f  %.1f samples/s  ETA %s", p.loss, p.samples_per_s,
                    FormatDuration(p.eta_s).c_str());
      bar.Update(p.done, tail);
    };
  }
  callbacks.epoch_end = [&](const model::EpochStats& e) {
    if (shown.quiet) return;
    bar.Finish();
    if (std::isnan(e.val_blade_dice)) {
      std::fprintf(stderr, "epoch %d: train loss %.4f, val loss %.4f, %.1f samples/s\n", e.epoch,
                   e.train_loss, e.val_loss, e.samples_per_s);
    } else {
      std::fprintf(stderr,
                   "epoch %d: train loss %.4f, val loss %.4f, val blade Dice %.3f, IoU %.3f, "
                   "%.1f samples/s\n",
                   e.epoch, e.train_loss, e.val_loss, e.val_blade_dice, e.val_blade_iou,
                   e.samples_per_s);
    }
  };
  if (dist.world_size > 1) {
    callbacks.ranks_agree = [&](int epoch, uint64_t digest) {
      bar.Finish();
      std::printf("rank %d of %d: epoch %d, weights digest %016llx (all ranks agree)\n", dist.rank,
                  dist.world_size, epoch, static_cast<unsigned long long>(digest));
      std::fflush(stdout);
    };
  }
  model::TrainOptions run = opt;
  run.method = info.id;
  run.distributed = dist;
  const auto all = model::Train(source, run, callbacks);
  if (!lead) return 0;
  const model::StopDecision stop = model::DecideStop(opt.schedule, opt.epochs, all);
  WriteTrainingPlot(opt.out_dir + "/log.png", all, stop.best_epoch);
  std::printf("%s: %zu epochs, %s; checkpoint %s", opt.out_dir.c_str(), all.size(),
              stop.reason.c_str(), model::CheckpointPath(opt.out_dir).c_str());
  if (stop.best_epoch > 0) {
    std::printf(", best (epoch %d, val loss %.4f) %s", stop.best_epoch,
                all[static_cast<size_t>(stop.best_epoch - 1)].val_loss,
                model::BestCheckpointPath(opt.out_dir).c_str());
  }
  std::printf("\n");
  return 0;
}

Command AddTrainCommand(CLI::App& root) {
  auto opt = std::make_shared<model::TrainOptions>();
  auto data = std::make_shared<std::vector<std::string>>();
  auto flags = std::make_shared<TrainingFlags>();
  auto method = std::make_shared<std::string>("vulcanvoxel");
  CLI::App* cmd = root.add_subcommand(
      "train",
      "Train VulcanVoxel, or one of the paper's flow-matching baselines, on a dataset (the "
      "voxel methods read the perception voxels, RGB FM the image, PC FM the depth; the "
      "baselines learn the production pose, docs/baselines.md). Writes "
      "<out>/checkpoint.vvckpt after every epoch, <out>/best.vvckpt (the epoch with the lowest "
      "validation loss) and <out>/log.csv, and <out>/log.png when the run ends; continues from "
      "the checkpoint when <out> has one; --schedule and --patience: docs/model.md, "
      "Convergence. The VV Distill student is "
      "trained by `stowsim distill`.");
  cmd->add_option("--method", *method,
                  "vulcanvoxel, rgb-fm, pc-fm, voxel-fm-pose, voxel-fm-voxel or voxel-fm-voxel-bce "
                  "(docs/baselines.md)")
      ->capture_default_str();
  cmd->add_option(
         "--data", *data,
         "dataset directory (complete shards); repeat to train on several datasets together")
      ->required();
  cmd->add_option("--out", opt->out_dir,
                  "run directory (created if missing; default runs/vv for vulcanvoxel, "
                  "runs/<method> for a baseline)");
  AddTrainingOptions(cmd, opt.get(), flags.get());
  return {cmd, [=] {
            const model::MethodInfo& info = model::MethodByCli(*method);
            if (info.teacher) {
              ThrowInputError("command line", "--method", *method,
                              "is trained by stowsim distill --teacher <VulcanVoxel run>, which "
                              "supplies its teacher");
            }
            if (opt->out_dir.empty()) opt->out_dir = DefaultRunDir(info);
            CheckTrainingStart(*opt, *flags);
            const ShardSampleSource source(*data, info);
            opt->data = CheckTrainingData(source.index(), *flags);
            opt->allow_mixed_versions = flags->allow_mixed_versions;
            return RunTraining(source, info, *opt, data->size(), *flags);
          }};
}

Command AddPredictCommand(CLI::App& root) {
  auto opt = std::make_shared<PredictOptions>();
  CLI::App* cmd = root.add_subcommand(
      "predict",
      "Predict blade placements with a trained method (the checkpoint says which). "
      "VulcanVoxel: blade channel masked, Ô_blade thresholded at 0.5, 26-connected components, "
      "18 rolls at 20° scored by the predicted occupancy inside the plate (docs/model.md). The "
      "flow-matching baselines: noise-initialised samples integrated by Euler steps, ranked by "
      "their own score (docs/baselines.md). VV Distill: Ô_blade from the RGB image alone, then "
      "VulcanVoxel's extraction (docs/distill.md). Writes a prediction file "
      "(docs/predictions.md) named after the method, with its mean inference time per episode "
      "and, for VulcanVoxel and VV Distill, the thresholded Ô_blade of each episode (the "
      "report's distillation table). With --rgbd instead of --data: one view of a real cell "
      "(rgb.png, depth.npy or depth.png, optional mask.png, camera.yaml with K, X_BC and the "
      "pod; docs/predictions.md, \"Your own images\"), perceived as `generate` perceives "
      "episodes, and beside the file an overlay PNG of the top placements drawn on the image.");
  cmd->add_option("--model", opt->model, "run directory of `stowsim train`, or a checkpoint file")
      ->required();
  CLI::Option* data = cmd->add_option("--data", opt->data, "dataset directory (complete shards)");
  cmd->add_option("--rgbd", opt->rgbd,
                  "instead of --data: a folder holding one RGB-D view (what `stowsim "
                  "export-episode` writes, or a real cell's images)")
      ->excludes(data);
  cmd->add_option("--out", opt->out,
                  "prediction file to write (HDF5; its directory is created if missing); with "
                  "--rgbd also OUT with .png for .h5: the overlay")
      ->required();
  cmd->add_option("--name", opt->name,
                  "the method name the file gives its row in `stowsim evaluate` (default: the "
                  "model's method, e.g. VulcanVoxel); name two models of one method apart");
  cmd->add_option("--k", opt->k, "top placements per episode")
      ->capture_default_str()
      ->check(CLI::Range(1, io::kMaxPredictionK));
  cmd->add_option("--candidates", opt->candidates,
                  "candidate placements per episode (multi-modality metrics)")
      ->capture_default_str()
      ->check(CLI::Range(0, io::kMaxPredictionCandidates));
  cmd->add_option("--samples", opt->samples,
                  "flow samples per episode (0 = the method's default: 100, or 16 for "
                  "voxel-fm-voxel and voxel-fm-voxel-bce; ignored by vulcanvoxel)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--steps", opt->steps,
                  "Euler steps per sample (0 = the method's default: 100, or 20 for "
                  "voxel-fm-voxel and voxel-fm-voxel-bce; ignored by vulcanvoxel)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--seed", opt->seed,
                  "noise seed of the flow samples (each episode's derives from it and its index)")
      ->capture_default_str();
  cmd->add_option("--threads", opt->threads, "libtorch threads (0 = libtorch's default)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  cmd->add_option("--device", opt->device, "cpu, or cuda when this libtorch has CUDA")
      ->capture_default_str();
  cmd->add_flag("--quiet", opt->quiet, "no progress bar");
  return {cmd, [=] {
            if (opt->data.empty() == opt->rgbd.empty()) {
              ThrowInputError("command line", "--data", "(none)",
                              "give a dataset with --data or one view with --rgbd");
            }
            if (opt->threads > 0) torch::set_num_threads(opt->threads);
            EpisodePredictor episodes(
                opt->model, opt->device,
                {opt->k, opt->candidates, opt->samples, opt->steps, opt->seed, opt->name});
            return opt->rgbd.empty() ? PredictDataset(episodes, *opt) : PredictView(episodes, *opt);
          }};
}

Command AddExportModelCommand(CLI::App& root) {
  auto run = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = root.add_subcommand(
      "export-model",
      "Write a trained model weights-only, to ship or share: OUT/checkpoint.vvckpt keeps the "
      "architecture, the training state and history and what the model was trained on (data "
      "versions, voxel grid and channels, perception settings), drops the optimizer state, "
      "and holds bit-for-bit the run's weights; OUT/log.csv and OUT/log.png are its training "
      "curve. `predict --model OUT` reads it; training cannot continue from it (docs/model.md, "
      "Exported models).");
  cmd->add_option("run", *run,
                  "run directory of `stowsim train` or `stowsim distill`, or a "
                  "checkpoint file")
      ->required();
  cmd->add_option("--out", *out, "directory to write (created if missing)")->required();
  return {cmd, [=] {
            const std::string from =
                std::filesystem::is_directory(*run) ? model::CheckpointPath(*run) : *run;
            if (!std::filesystem::exists(from)) {
              ThrowInputError(*run, "checkpoint", "(missing)",
                              "must be a checkpoint file or a run directory holding "
                              "checkpoint.vvckpt");
            }
            const std::string to = model::CheckpointPath(*out);
            std::error_code same_error;
            if (std::filesystem::exists(to) && std::filesystem::equivalent(from, to, same_error)) {
              ThrowInputError("command line", "--out", *out,
                              "is the run's own directory; exporting there would replace the "
                              "checkpoint training continues from");
            }
            CreateOutputDirectory(to, "--out");
            const model::MethodInfo& info = model::CheckpointMethod(from);
            const model::CheckpointMeta meta = model::ExportWeightsOnly(from, to);
            WriteTextAtomically(*out + "/log.csv", model::HistoryCsv(meta.history));
            const int best = model::BestEpoch(meta.history);
            if (!meta.history.empty()) WriteTrainingPlot(*out + "/log.png", meta.history, best);
            std::string versions;
            for (int64_t v : meta.data.data_versions) {
              versions += (versions.empty() ? "" : ", ") + std::to_string(v);
            }
            const auto mb = [](const std::string& path) {
              return static_cast<double>(std::filesystem::file_size(path)) / (1 << 20);
            };
            std::printf(
                "%s: %s, %d epochs (%s), data version %s, %.1f MB (the run's checkpoint "
                "%.1f MB)\n",
                to.c_str(), info.name, meta.epochs_done,
                best ? ("lowest validation loss at epoch " + std::to_string(best)).c_str()
                     : "no validation loss",
                versions.empty() ? "(not recorded)" : versions.c_str(), mb(to), mb(from));
            return 0;
          }};
}

}  // namespace stowsim::apps
