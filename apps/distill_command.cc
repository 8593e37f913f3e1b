// `stowsim distill`: the VV Distill student (model/student.h) learns Ô_blade
// from the RGB crop, taught by a trained VulcanVoxel (docs/distill.md). The
// teacher's Ô_blade of every training episode is computed once and cached in
// <out>/teacher.h5 (io/teacher_cache.h), reused while the teacher and
// the episodes are the same.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/method_inputs.h"
#include "apps/training_run.h"
#include "core/errors.h"
#include "core/progress.h"
#include "core/voxel_grid.h"
#include "io/teacher_cache.h"
#include "model/checkpoint.h"
#include "model/predictor.h"

namespace stowsim::apps {
namespace {

/// A source's samples with the teacher's Ô_blade of each.
class TaughtSampleSource : public model::SampleSource {
 public:
  TaughtSampleSource(const model::SampleSource& base, const io::TeacherCache& cache)
      : base_(base), cache_(cache) {}
  size_t size() const override { return base_.size(); }
  uint64_t episode(size_t i) const override { return base_.episode(i); }
  size_t block(size_t i) const override { return base_.block(i); }
  model::VoxelSample Get(size_t i) const override {
    model::VoxelSample s = base_.Get(i);
    const uint8_t* o = cache_.occupancy.data() + i * kVoxelCount;
    s.teacher.assign(o, o + kVoxelCount);
    return s;
  }

 private:
  const model::SampleSource& base_;
  const io::TeacherCache& cache_;
};

/// Whether `cache` holds `teacher`'s Ô_blade for exactly the episodes of `source`.
bool CacheFits(const io::TeacherCache& cache, const std::string& teacher,
               const model::SampleSource& source, std::string* why) {
  if (cache.teacher != teacher) {
    *why = "made by another teacher";
    return false;
  }
  if (cache.episodes.size() != source.size()) {
    *why = "holds " + std::to_string(cache.episodes.size()) + " episodes, the data " +
           std::to_string(source.size());
    return false;
  }
  for (size_t i = 0; i < source.size(); ++i) {
    if (cache.episodes[i] != source.episode(i) ||
        cache.content_hashes[i] != source.Get(i).content_hash) {
      *why = "its episodes differ from the data's";
      return false;
    }
  }
  return true;
}

}  // namespace

Command AddDistillCommand(CLI::App& root) {
  auto opt = std::make_shared<model::TrainOptions>();
  opt->out_dir = "runs/student";
  auto data = std::make_shared<std::vector<std::string>>();
  auto flags = std::make_shared<TrainingFlags>();
  auto teacher = std::make_shared<std::string>();
  CLI::App* cmd = root.add_subcommand(
      "distill",
      "Train the VV Distill student (paper §3.4): RGB crop → Ô_blade through the camera's "
      "geometric lifting, taught by a trained VulcanVoxel with the loss 0.7·L(student, teacher) "
      "+ 0.3·L(student, true O_blade), L = Focal + 3·Dice (docs/distill.md). The teacher's "
      "Ô_blade of every episode is computed once into <out>/teacher.h5. Writes "
      "<out>/checkpoint.vvckpt after every epoch, <out>/best.vvckpt (the lowest validation loss), "
      "<out>/log.csv and <out>/log.png; continues "
      "from the checkpoint when <out> has one. Predict with `stowsim predict --model <out>`.");
  cmd->add_option("--teacher", *teacher, "VulcanVoxel run directory or checkpoint (the teacher)")
      ->required();
  cmd->add_option("--data", *data,
                  "dataset directory (complete shards, with perception); repeat for several")
      ->required();
  cmd->add_option("--out", opt->out_dir, "run directory (created if missing)")
      ->capture_default_str();
  AddTrainingOptions(cmd, opt.get(), flags.get());
  return {cmd, [=] {
            const model::MethodInfo& info = model::Info(model::MethodId::kVvDistill);
            CheckTrainingStart(*opt, *flags);
            model::Predictor teach(*teacher, opt->device);
            if (teach.method().id != model::MethodId::kVulcanVoxel) {
              const std::string file = std::filesystem::is_directory(*teacher)
                                           ? model::CheckpointPath(*teacher)
                                           : *teacher;
              ThrowInputError(file, "architecture", teach.method().name,
                              "the teacher must be a VulcanVoxel checkpoint");
            }
            const ShardSampleSource source(*data, info, /*training=*/true);
            opt->data = CheckTrainingData(source.index(), *flags);
            opt->allow_mixed_versions = flags->allow_mixed_versions;
            std::filesystem::create_directories(opt->out_dir);
            const std::string cache_path = opt->out_dir + "/teacher.h5";
            io::TeacherCache cache;
            std::string why = "absent";
            if (std::filesystem::exists(cache_path)) {
              cache = io::ReadTeacherCache(cache_path);
              if (CacheFits(cache, teach.fingerprint(), source, &why)) why.clear();
            }
            if (!why.empty()) {
              std::printf("teacher %s: Ô_blade of %zu episodes into %s (cache %s)\n",
                          teacher->c_str(), source.size(), cache_path.c_str(), why.c_str());
              std::fflush(stdout);
              cache = {};
              cache.teacher = teach.fingerprint();
              cache.occupancy.reserve(source.size() * kVoxelCount);
              ProgressBar bar("teacher", "episodes", source.size(), !flags->quiet);
              for (size_t i = 0; i < source.size(); ++i) {
                const model::VoxelSample s = source.Get(i);
                const std::vector<float> p = teach.PredictBlade(s.occupy, s.object);
                for (float v : p)
                  cache.occupancy.push_back(static_cast<uint8_t>(std::lround(v * 255)));
                cache.episodes.push_back(s.episode);
                cache.content_hashes.push_back(s.content_hash);
                bar.Update(i + 1);
              }
              bar.Finish();
              io::WriteTeacherCache(cache_path, cache);
            } else {
              std::printf("teacher %s: cached Ô_blade of %zu episodes in %s\n", teacher->c_str(),
                          source.size(), cache_path.c_str());
            }
            const TaughtSampleSource taught(source, cache);
            return RunTraining(taught, info, *opt, data->size(), *flags);
          }};
}

}  // namespace stowsim::apps
