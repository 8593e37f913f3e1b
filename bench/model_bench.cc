// VulcanVoxel speed on this machine: forward ms at batch 1, pose extraction ms,
// training samples/s at batch 32, with glibc malloc's default heap and with the
// heap kept (model/heap.h), each for the oneDNN-direct path (ConvPath::kOneDnn)
// and for the straightforward torch path (ConvPath::kReference, the default: at::conv3d and
// at::conv_transpose3d, what torch::nn::Conv3d / ConvTranspose3d call) in the
// same run, same weights, plus their ratio. One JSON object per result
// (DESIGN.md §8); timings are min and median of several repetitions.
// Then every method of model/method.h (VulcanVoxel, the four flow-matching
// baselines and the VV Distill student): training samples/s at batch 32 (float32
// and bf16 steps, model/precision.h, alternating, and their ratio) and
// inference ms per scene (each method times at least 10 training steps, whatever
// --train-steps says); and the student's pipeline from the RGB image against
// its teacher's from the depth image, stage by stage (BenchDistill).
//   build/bench/model_bench [--threads 2] [--repeats 20] [--train-steps 3] [--no-train]
//                           [--no-methods] [--no-inference] [--no-distill] [--student CKPT]
//                           [--teacher CKPT]
// (--no-inference: the methods' training rates only)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "bench/voxel_scene.h"
#include "core/blade.h"
#include "core/rng.h"
#include "generator/perceive.h"
#include "model/batch.h"
#include "model/checkpoint.h"
#include "model/heap.h"
#include "model/loss.h"
#include "model/method.h"
#include "model/pose_extraction.h"
#include "model/precision.h"
#include "model/predictor.h"
#include "model/vulcan_voxel.h"
#include "perception/field_of_view.h"
#include "perception/reconstruct.h"
#include "perception/voxelize.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace {

using stowsim::bench::Scene;

using Clock = std::chrono::steady_clock;
using stowsim::model::ConvPath;

/// Wall-clock min and median, and the median process CPU time (all threads):
/// on a shared, overloaded machine the CPU time is the steadier number.
struct Timing {
  double min, median, cpu_median;
};

double CpuMs() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

/// The timings of `steps` calls of each of `fs`, called in turn (one warm-up
/// call each first: oneDNN primitive creation, allocator): alternating keeps a
/// drifting machine's speed out of their ratio.
std::vector<Timing> TimeAlternating(int steps, const std::vector<std::function<void()>>& fs) {
  std::vector<std::vector<double>> ms(fs.size()), cpu(fs.size());
  for (const auto& f : fs) f();
  for (int i = 0; i < steps; ++i) {
    for (size_t k = 0; k < fs.size(); ++k) {
      const double cpu_start = CpuMs();
      const auto start = Clock::now();
      fs[k]();
      ms[k].push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
      cpu[k].push_back(CpuMs() - cpu_start);
    }
  }
  std::vector<Timing> out;
  for (size_t k = 0; k < fs.size(); ++k) {
    std::sort(ms[k].begin(), ms[k].end());
    std::sort(cpu[k].begin(), cpu[k].end());
    out.push_back({ms[k].front(), ms[k][ms[k].size() / 2], cpu[k][cpu[k].size() / 2]});
  }
  return out;
}

Timing Time(int repeats, const std::function<void()>& f) {
  return TimeAlternating(repeats, {f})[0];
}

void Print(const std::string& name, double value, const std::string& unit,
           const std::string& conditions) {
  std::printf("{\"name\": \"%s\", \"value\": %.4g, \"unit\": \"%s\", \"conditions\": {%s}}\n",
              name.c_str(), value, unit.c_str(), conditions.c_str());
  std::fflush(stdout);
}

/// Forward ms at batch 1 (median) for one path.
double ForwardMedian(stowsim::model::VulcanVoxel& net, ConvPath path, int repeats,
                     const std::string& name, const std::string& cond) {
  const stowsim::model::Batch one = stowsim::model::MakeBatch(
      {Scene(7)}, {stowsim::model::SampleAugment{stowsim::model::kBladeOnly, false}});
  torch::NoGradGuard no_grad;
  const Timing t = Time(repeats, [&] { net->forward(one.input, path); });
  Print(name + "_min", t.min, "ms", cond);
  Print(name + "_median", t.median, "ms", cond);
  Print(name + "_cpu_median", t.cpu_median, "ms", cond + ", \"clock\": \"process cpu\"");
  return t.median;
}

/// Training samples/s at batch 32 with Adam (median step) for one path.
double TrainRate(ConvPath path, int steps, const std::string& name, const std::string& cond) {
  stowsim::model::VulcanVoxel tnet(2);
  torch::optim::Adam adam(tnet->parameters(), torch::optim::AdamOptions(1e-4));
  std::vector<stowsim::model::VoxelSample> samples;
  std::vector<stowsim::model::SampleAugment> augment;
  stowsim::Rng rng(5);
  for (int i = 0; i < 32; ++i) {
    samples.push_back(Scene(100 + i));
    augment.push_back(stowsim::model::DrawAugment(&rng));
  }
  const stowsim::model::Batch b = stowsim::model::MakeBatch(samples, augment);
  const Timing t = Time(steps, [&] {
    adam.zero_grad();
    const torch::Tensor loss =
        stowsim::model::MaskedLoss(tnet->forward(b.input, path), b.target, b.mask);
    loss.backward();
    adam.step();
  });
  Print(name + "_cpu", 32 * 1000.0 / t.cpu_median, "samples/cpu-s",
        cond + ", \"clock\": \"process cpu\"");
  Print(name, 32 * 1000.0 / t.median, "samples/s",
        cond + ", \"batch\": 32, \"steps\": " + std::to_string(steps) +
            ", \"stat\": \"median step\"");
  return 32 * 1000.0 / t.median;
}

/// A VoxelSample with every modality: Scene's voxels, a random RGB crop,
/// random points in the voxel box and the plate as the production pose.
stowsim::model::VoxelSample FullScene(uint64_t seed) {
  using namespace stowsim;
  model::VoxelSample s = Scene(seed);
  Rng rng(seed + 1);
  s.rgb.resize(model::kRgbCropSize * model::kRgbCropSize * 3);
  for (uint8_t& b : s.rgb) b = static_cast<uint8_t>(rng.UniformInt(0, 255));
  for (int i = 0; i < model::kPointCount * 3; ++i) {
    s.points.push_back(static_cast<float>(rng.Uniform(0, 0.3) - (i % 3 == 1 ? 0.15 : 0)));
  }
  s.production = StraightPlacement(kRootX, 0.02, 0.1, 0.3, 0.2);
  s.has_production = true;
  s.camera_B = Eigen::Vector3d(-0.45, 0.0, 0.2);
  s.has_camera = true;
  for (uint8_t b : s.blade) s.teacher.push_back(b ? 240 : 8);
  return s;
}

/// VV Distill against its teacher on a rendered default scene, batch 1, one
/// stage at a time (median ms): the student from the RGB image (the
/// field-of-view crop, the batch with its lifting, the network, pose
/// extraction) and the teacher from the depth image (reconstruction and
/// voxelisation, VulcanVoxel, extraction); then their ratio. The networks are
/// the given checkpoints, or fresh weights (extraction then sees an untrained
/// Ô, so its time is not a trained model's).
void BenchDistill(int repeats, const std::string& base, const std::string& student_ckpt,
                  const std::string& teacher_ckpt) {
  using namespace stowsim;
  namespace p = stowsim::perception;
  const std::string dir = std::filesystem::temp_directory_path() / "stowsim_model_bench";
  std::filesystem::create_directories(dir);
  auto checkpoint = [&](const std::string& given, model::MethodId id) {
    if (!given.empty()) return given;
    const auto m = model::MakeMethodModel(id, 1);
    const std::string path = dir + "/" + model::Info(id).cli + ".vvckpt";
    model::SaveCheckpoint(path, m->weights(), m->Descriptor(), nullptr, {});
    return path;
  };
  model::Predictor student(checkpoint(student_ckpt, model::MethodId::kVvDistill));
  model::Predictor teacher(checkpoint(teacher_ckpt, model::MethodId::kVulcanVoxel));
  const std::string weights = student_ckpt.empty() ? "fresh" : "trained";
  const sim::SceneConfig config =
      sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml");
  const sim::Scene scene = sim::GenerateScene(config, 3);
  sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  const sim::RenderOutput view = sim::RenderScene(scene, &renderer, config.depth_noise, true);
  const BladeSpec spec;
  // The crop takes 0.1 ms on one thread; OpenCV's own pool woken beside
  // libtorch's still-spinning OpenMP workers cost several ms per scene.
  cv::setNumThreads(1);

  model::VoxelSample rgb_in;
  rgb_in.camera_B = scene.X_BC.translation();
  rgb_in.has_camera = true;
  auto crop = [&] {
    cv::Mat c = p::FieldOfViewCrop(view.rgb, scene.intrinsics, scene.X_BC, model::kRgbCropSize), r;
    cv::cvtColor(c, r, cv::COLOR_BGR2RGB);
    rgb_in.rgb.assign(r.data, r.data + r.total() * 3);
  };
  crop();
  std::vector<float> o_student = student.BladeProbability(rgb_in, {});
  const Timing t_crop = Time(repeats, crop);
  const Timing t_batch = Time(repeats, [&] {
    model::MakeBatch({rgb_in}, {{model::kBladeOnly, false}});
  });
  const Timing t_net = Time(repeats, [&] { o_student = student.BladeProbability(rgb_in, {}); });
  const Timing t_extract = Time(repeats, [&] { model::ExtractPoses(o_student, spec); });
  const Timing t_no_crop =
      Time(repeats, [&] { model::ExtractPoses(student.BladeProbability(rgb_in, {}), spec); });
  const Timing t_student = Time(repeats, [&] {
    crop();
    model::ExtractPoses(student.BladeProbability(rgb_in, {}), spec);
  });

  const p::Observation obs = generator::ObservationOf(scene, view.depth, view.mask);
  p::OccupancyGrid occupy, object;
  auto perceive = [&] {
    const p::Reconstruction rec = p::Reconstruct(obs);
    occupy = p::VoxelizeMeshes(rec.walls, rec.lip, rec.objects, false);
    object = p::VoxelizeMeshes(rec.walls, rec.lip, rec.objects, true);
  };
  perceive();
  std::vector<float> o_teacher = teacher.PredictBlade(occupy, object);
  const Timing t_perceive = Time(std::max(3, repeats / 2), perceive);
  const Timing t_vv = Time(repeats, [&] { o_teacher = teacher.PredictBlade(occupy, object); });
  const Timing t_vv_extract = Time(repeats, [&] { model::ExtractPoses(o_teacher, spec); });
  const double teacher_total = t_perceive.median + t_vv.median + t_vv_extract.median;

  const std::string cond = base + ", \"weights\": \"" + weights + "\", \"batch\": 1";
  Print("distill_student_crop_ms", t_crop.median, "ms",
        cond + ", \"stage\": \"field-of-view crop 128\"");
  Print("distill_student_batch_ms", t_batch.median, "ms",
        cond + ", \"stage\": \"tensor and lifting\"");
  Print("distill_student_network_ms", t_net.median - t_batch.median, "ms",
        cond + ", \"stage\": \"network (student forward and sigmoid)\"");
  Print("distill_student_extraction_ms", t_extract.median, "ms",
        cond + ", \"stage\": \"top-5 and 100 candidates\"");
  Print("distill_student_after_crop_ms", t_no_crop.median, "ms",
        cond + ", \"from\": \"the crop (network and extraction)\"");
  Print("distill_student_total_ms", t_student.median, "ms", cond + ", \"from\": \"RGB image\"");
  Print("distill_teacher_perception_ms", t_perceive.median, "ms",
        cond + ", \"stage\": \"depth to reconstruction to voxels\"");
  Print("distill_teacher_network_ms", t_vv.median, "ms", cond + ", \"stage\": \"VulcanVoxel\"");
  Print("distill_teacher_extraction_ms", t_vv_extract.median, "ms",
        cond + ", \"stage\": \"top-5 and 100 candidates\"");
  Print("distill_teacher_total_ms", teacher_total, "ms", cond + ", \"from\": \"depth image\"");
  Print("distill_teacher_vs_student_time", teacher_total / t_student.median, "x", cond);
}

/// One Adam step of `m` on `batch` in `precision`, as Train takes it (the
/// noise stream and the optimizer live as long as the returned function).
std::function<void()> TrainStep(stowsim::model::MethodModel* m, const stowsim::model::Batch& batch,
                                stowsim::model::Precision precision) {
  auto adam = std::make_shared<torch::optim::Adam>(m->weights().parameters(),
                                                   torch::optim::AdamOptions(1e-4));
  auto noise = std::make_shared<stowsim::Rng>(9);
  return [=, &batch] {
    adam->zero_grad();
    stowsim::model::TrainingLoss(*m, batch, noise.get(), precision, ConvPath::kReference,
                                 torch::kCPU)
        .backward();
    adam->step();
  };
}

/// Training steps every method times at least (see main).
constexpr int kMinMethodSteps = 10;

/// Per method: training samples/s at batch 32 (median Adam step) and inference
/// ms per scene with the method's default sampling (median), plus the
/// baselines' training rate relative to VulcanVoxel's. Voxel FM Voxel at the
/// paper's 100 samples x 100 steps is estimated from one Euler step at batch 100.
void BenchMethods(int repeats, int train_steps, bool inference, const std::string& base) {
  using namespace stowsim;
  std::vector<model::VoxelSample> samples;
  std::vector<model::SampleAugment> augment;
  Rng rng(5);
  for (int i = 0; i < 32; ++i) {
    samples.push_back(FullScene(100 + i));
    augment.push_back({model::kBladeOnly, rng.Bernoulli(0.5)});
  }
  const model::Batch batch = model::MakeBatch(samples, augment);
  const model::Batch one = model::MakeBatch({FullScene(7)}, {{model::kBladeOnly, false}});
  double vv_rate = 0;
  for (const model::MethodInfo& info : model::Methods()) {
    const std::string name = info.cli;
    const std::string cond = base + ", \"method\": \"" + name + "\"";
    // float32 and bf16 (model/precision.h) steps alternate, so that both see
    // the same machine; the bf16 model's own weights (same seed) train apart.
    auto m = model::MakeMethodModel(info.id, 1);
    auto m16 = model::MakeMethodModel(info.id, 1);
    const std::vector<Timing> t =
        TimeAlternating(train_steps, {TrainStep(m.get(), batch, model::Precision::kFloat32),
                                      TrainStep(m16.get(), batch, model::Precision::kBFloat16)});
    const double rate = 32 * 1000.0 / t[0].median, rate16 = 32 * 1000.0 / t[1].median;
    if (info.id == model::MethodId::kVulcanVoxel) vv_rate = rate;
    Print("method_train_samples_per_s", rate, "samples/s",
          cond + ", \"batch\": 32, \"steps\": " + std::to_string(train_steps));
    Print("method_train_rate_vs_vulcanvoxel", rate / vv_rate, "x", cond + ", \"batch\": 32");
    Print("method_train_samples_per_s_bf16", rate16, "samples/s",
          cond + ", \"batch\": 32, \"steps\": " + std::to_string(train_steps) +
              ", \"precision\": \"bf16\"");
    Print("method_train_speedup_bf16_vs_fp32", rate16 / rate, "x",
          cond + ", \"batch\": 32, \"stat\": \"median step, alternating\"");
    if (!inference) continue;
    m->weights().eval();
    torch::NoGradGuard no_grad;
    model::InferenceOptions o;
    const bool voxel_flow =
        info.id == model::MethodId::kVoxelFmVoxel || info.id == model::MethodId::kVoxelFmVoxelBce;
    const int reps = voxel_flow ? std::max(3, repeats / 5) : repeats;
    const Timing p = Time(reps, [&] { m->Predict(one, BladeSpec{}, o); });
    Print("method_inference_ms_per_scene", p.median, "ms",
          cond + ", \"samples\": " + std::to_string(info.samples) +
              ", \"steps\": " + std::to_string(info.steps) + ", \"k\": 5, \"candidates\": 100");
    if (info.id == model::MethodId::kVoxelFmVoxel) {
      o.path = ConvPath::kReference;
      const Timing r = Time(reps, [&] { m->Predict(one, BladeSpec{}, o); });
      Print("method_inference_ms_per_scene_reference_path", r.median, "ms",
            cond + ", \"samples\": 16, \"steps\": 20");
      o.path = ConvPath::kOneDnn;
      o.samples = 100;
      o.steps = 1;
      const Timing step = Time(3, [&] { m->BladeProbability(one, o); });
      Print("method_inference_ms_per_scene_100x100_estimated", 100 * step.median, "ms",
            cond + ", \"samples\": 100, \"steps\": 100, \"from\": \"one step at batch 100\"");
    }
  }
}

const char* PathName(ConvPath path) { return path == ConvPath::kOneDnn ? "onednn" : "reference"; }

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, repeats = 20, train_steps = 3;
  bool skip_train = false, skip_methods = false, skip_distill = false, skip_inference = false;
  std::string student_ckpt, teacher_ckpt;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (!std::strcmp(argv[i], "--no-train")) {
      skip_train = true;
    } else if (!std::strcmp(argv[i], "--no-methods")) {
      skip_methods = true;
    } else if (!std::strcmp(argv[i], "--no-inference")) {
      skip_inference = true;
    } else if (!std::strcmp(argv[i], "--no-distill")) {
      skip_distill = true;
    } else if (has_value && !std::strcmp(argv[i], "--student")) {
      student_ckpt = argv[++i];
    } else if (has_value && !std::strcmp(argv[i], "--teacher")) {
      teacher_ckpt = argv[++i];
    } else if (has_value && !std::strcmp(argv[i], "--threads")) {
      threads = std::atoi(argv[++i]);
    } else if (has_value && !std::strcmp(argv[i], "--repeats")) {
      repeats = std::atoi(argv[++i]);
    } else if (has_value && !std::strcmp(argv[i], "--train-steps")) {
      train_steps = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "model_bench: unknown argument %s (flags: --threads N, --repeats N, "
                   "--train-steps N, --no-train, --no-methods, --no-inference, --no-distill, "
                   "--student CKPT, "
                   "--teacher CKPT)\n",
                   argv[i]);
      return 2;
    }
  }
  torch::set_num_threads(threads);
  const std::string base = "\"threads\": " + std::to_string(threads) + ", \"torch\": \"" +
                           TORCH_VERSION + "\", \"repeats\": " + std::to_string(repeats);
  stowsim::model::VulcanVoxel net(1);
  net->eval();

  // Everything twice: first with glibc malloc's defaults, then with the heap
  // setting Train() and Predictor use (model/heap.h). The setting cannot be
  // undone, so the default-heap run comes first.
  double forward[2][2] = {}, train[2][2] = {};  // [heap kept][path: 0 reference, 1 oneDNN]
  for (int kept = 0; kept < 2; ++kept) {
    if (kept) stowsim::model::KeepTensorMemoryInHeap();
    const std::string heap = kept ? "kept" : "default";
    const std::string cond = base + ", \"heap\": \"" + heap + "\"";
    for (const ConvPath path : {ConvPath::kOneDnn, ConvPath::kReference}) {
      forward[kept][path == ConvPath::kOneDnn] = ForwardMedian(
          net, path, repeats,
          std::string("forward_ms_batch1_") + PathName(path) + (kept ? "" : "_default_heap"), cond);
    }
    if (skip_train) continue;
    for (const ConvPath path : {ConvPath::kOneDnn, ConvPath::kReference}) {
      train[kept][path == ConvPath::kOneDnn] = TrainRate(
          path, train_steps,
          std::string("train_samples_per_s_") + PathName(path) + (kept ? "" : "_default_heap"),
          cond);
    }
  }
  Print("forward_speedup_onednn_vs_reference", forward[1][0] / forward[1][1], "x",
        base + ", \"stat\": \"median\"");
  Print("forward_speedup_kept_vs_default_heap_onednn", forward[0][1] / forward[1][1], "x", base);
  if (!skip_train) {
    Print("train_speedup_onednn_vs_reference", train[1][1] / train[1][0], "x",
          base + ", \"batch\": 32");
    Print("train_speedup_kept_vs_default_heap_reference", train[1][0] / train[0][0], "x",
          base + ", \"batch\": 32");
  }

  // Pose extraction on a predicted-looking Ô: the plate at 0.9, a blurred halo at 0.3.
  {
    const stowsim::model::VoxelSample s = Scene(11);
    std::vector<float> o(stowsim::kVoxelCount, 0.02f);
    for (int v = 0; v < stowsim::kVoxelCount; ++v) {
      if (s.blade[v])
        o[v] = 0.9f;
      else if (v + 32 < stowsim::kVoxelCount && s.blade[v + 32])
        o[v] = 0.3f;
    }
    const Timing t =
        Time(repeats * 5, [&] { stowsim::model::ExtractPoses(o, stowsim::BladeSpec{}); });
    Print("extraction_ms_min", t.min, "ms", base + ", \"k\": 5, \"candidates\": 100");
    Print("extraction_ms_median", t.median, "ms", base + ", \"k\": 5, \"candidates\": 100");
    Print("extraction_ms_cpu_median", t.cpu_median, "ms", base + ", \"clock\": \"process cpu\"");
  }
  // At least 10 timed steps per method: with 3, one run gave Voxel FM Voxel 0.54 x
  // VulcanVoxel's rate where 10-step runs gave 0.95-1.12 x (docs/baselines.md).
  if (!skip_methods)
    BenchMethods(repeats, std::max(train_steps, kMinMethodSteps), !skip_inference, base);
  if (!skip_distill) BenchDistill(repeats, base, student_ckpt, teacher_ckpt);
  return 0;
}
