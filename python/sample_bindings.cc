// stowsim._core.Samples: what stowsim.torch's datasets read (docs/python.md).
// The split, the epoch plan and the masked voxel input are the trainer's own
// (model/plan/epoch_plan.h), so VoxelDataset gives the C++ trainer's samples.
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/voxel_grid.h"
#include "io/dataset.h"
#include "model/plan/epoch_plan.h"
#include "python/common.h"

namespace stowsim::python {
namespace {

/// The episodes of dataset directories in the trainer's order (directories,
/// then shards, then episodes; one block per shard), each read on its own.
class Samples : public model::SampleSource {
 public:
  Samples(const std::vector<std::string>& dirs, bool images, bool voxels)
      : index_(io::OpenDatasets(dirs)) {
    parts_.images = images;
    parts_.voxels = voxels;
  }

  size_t size() const override { return index_.entries.size(); }
  uint64_t episode(size_t i) const override { return index_.entries.at(i).episode; }
  size_t block(size_t i) const override { return index_.entries.at(i).shard; }

  model::VoxelSample Get(size_t i) const override {
    const auto in = Inputs(i);
    model::VoxelSample s;
    s.episode = in->index;
    s.content_hash = in->content_hash;
    s.occupy = in->occupy;
    s.object = in->object;
    s.blade = in->blade;
    return s;
  }

  /// Entry i's stored inputs, read alone (ReadEpisodeInputs):
  /// measured faster per sample than reading its whole shard, and a DataLoader
  /// worker then reads only its own samples.
  std::shared_ptr<const io::EpisodeInputs> Inputs(size_t i) const {
    if (i >= index_.entries.size()) {
      throw py::index_error("sample " + std::to_string(i) + " of " +
                            std::to_string(index_.entries.size()));
    }
    const io::DatasetIndex::Entry& e = index_.entries[i];
    return std::make_shared<const io::EpisodeInputs>(
        io::ReadEpisodeInputs(index_.shards[e.shard].path, parts_, e.episode));
  }

 private:
  io::DatasetIndex index_;
  io::InputParts parts_;
};

/// Sample i's (input, target, mask) as the trainer makes them, in T.
template <typename T>
py::tuple VoxelArrays(const Samples& s, size_t i, int pattern, bool flip) {
  if (pattern < 1 || pattern > 7) {
    ThrowInputError("stowsim.torch", "pattern", std::to_string(pattern),
                    "must be 1..7 (bit 0 occupy, 1 object, 2 blade)");
  }
  py::array_t<T> input({kTensorChannels, kVoxels, kVoxels, kVoxels});
  py::array_t<T> target({3, kVoxels, kVoxels, kVoxels});
  py::array_t<T> mask(3);
  T *in = input.mutable_data(), *tg = target.mutable_data(), *mk = mask.mutable_data();
  {
    py::gil_scoped_release release;
    const model::VoxelSample sample = s.Get(i);
    if (sample.occupy.empty()) {
      ThrowInputError("stowsim.torch", "voxels", "(not read)", "Samples(voxels=True) reads them");
    }
    model::FillVoxelSample(sample, {pattern, flip}, in, tg, mk);
  }
  return py::make_tuple(input, target, mask);
}

py::array_t<int64_t> Int64s(const std::vector<size_t>& v) {
  py::array_t<int64_t> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace

void BindSamples(py::module_& m) {
  py::class_<Samples, std::shared_ptr<Samples>>(
      m, "Samples",
      "The episodes of dataset directories as the trainer reads them (stowsim.torch).")
      .def(py::init<const std::vector<std::string>&, bool, bool>(), py::arg("dirs"),
           py::arg("images") = false, py::arg("voxels") = true,
           py::call_guard<py::gil_scoped_release>())
      .def("__len__", &Samples::size)
      .def_property_readonly("episodes",
                             [](const Samples& s) {
                               py::array_t<uint64_t> a(static_cast<py::ssize_t>(s.size()));
                               for (size_t i = 0; i < s.size(); ++i) a.mutable_at(i) = s.episode(i);
                               return a;
                             })
      .def(
          "split",
          [](const Samples& s, double val_fraction) {
            if (!(val_fraction >= 0 && val_fraction < 1)) {
              ThrowInputError("stowsim.torch", "val_fraction", std::to_string(val_fraction),
                              "must be in [0, 1)");
            }
            const model::EpisodeSplit split = model::SplitEpisodes(s, val_fraction);
            return py::make_tuple(Int64s(split.train), Int64s(split.validation));
          },
          py::arg("val_fraction"),
          "(train, validation) sample indices, split by the trainer's episode hash")
      .def(
          "plan",
          [](const Samples& s, const std::vector<size_t>& indices, uint64_t seed, int epoch,
             bool all_patterns) {
            for (size_t i : indices) {
              if (i >= s.size()) {
                ThrowInputError("stowsim.torch", "indices", std::to_string(i),
                                "must be < " + std::to_string(s.size()));
              }
            }
            const std::vector<model::PlannedSample> plan =
                model::PlanEpoch(s, indices, seed, epoch, all_patterns);
            py::array_t<int64_t> index(static_cast<py::ssize_t>(plan.size()));
            py::array_t<int32_t> pattern(static_cast<py::ssize_t>(plan.size()));
            py::array_t<bool> flip(static_cast<py::ssize_t>(plan.size()));
            for (size_t k = 0; k < plan.size(); ++k) {
              index.mutable_at(k) = static_cast<int64_t>(plan[k].index);
              pattern.mutable_at(k) = plan[k].augment.pattern;
              flip.mutable_at(k) = plan[k].augment.flip;
            }
            return py::make_tuple(index, pattern, flip);
          },
          py::arg("indices"), py::arg("seed"), py::arg("epoch"), py::arg("all_patterns"),
          "The trainer's epoch plan over `indices`: (sample index, mask pattern 1..7, flip)")
      .def("voxel_sample", &VoxelArrays<float>, py::arg("index"), py::arg("pattern"),
           py::arg("flip"),
           "(input 6x32^3, target 3x32^3, mask 3) float32, as the trainer's MakeBatch row")
      .def("voxel_sample_uint8", &VoxelArrays<uint8_t>, py::arg("index"), py::arg("pattern"),
           py::arg("flip"), "the same 0 / 1 values as voxel_sample, uint8")
      .def(
          "rgbd",
          [](const Samples& s, size_t i) {
            std::shared_ptr<const io::EpisodeInputs> in;
            {
              py::gil_scoped_release release;
              in = s.Inputs(i);
            }
            if (in->rgb.empty()) {
              ThrowInputError("stowsim.torch", "images", "(not read)",
                              "Samples(images=True) reads them");
            }
            const int h = in->rgb.rows, w = in->rgb.cols;
            py::array_t<uint8_t> rgb({h, w, 3});
            uint8_t* out = rgb.mutable_data();
            for (int r = 0; r < h; ++r) {
              const uint8_t* row = in->rgb.ptr<uint8_t>(r);
              for (int c = 0; c < w; ++c) {
                for (int ch = 0; ch < 3; ++ch) out[(r * w + c) * 3 + ch] = row[c * 3 + 2 - ch];
              }
            }
            py::array_t<float> depth({h, w});
            for (int r = 0; r < h; ++r) {
              std::copy(in->depth.ptr<float>(r), in->depth.ptr<float>(r) + w,
                        depth.mutable_data() + static_cast<size_t>(r) * w);
            }
            py::array_t<uint8_t> mask({h, w});
            for (int r = 0; r < h; ++r) {
              std::copy(in->mask.ptr<uint8_t>(r), in->mask.ptr<uint8_t>(r) + w,
                        mask.mutable_data() + static_cast<size_t>(r) * w);
            }
            const Eigen::Matrix3d K = in->intrinsics.K();
            const Eigen::Matrix4d X = in->X_BC.matrix();
            py::dict d;
            d["episode"] = in->index;
            d["rgb"] = rgb;
            d["depth"] = depth;
            d["mask"] = mask;
            d["K"] = Matrix(K.data(), 3, 3);
            d["X_BC"] = Matrix(X.data(), 4, 4);
            d["pose"] = Pose7(in->critical.X_BP);
            d["extension"] = in->critical.extension;
            d["strategy"] = LowerName(in->strategy);
            return d;
          },
          py::arg("index"),
          "rgb (H x W x 3 RGB uint8), depth (m), mask, K, X_BC, the production pose and "
          "extension, strategy of sample `index`");
}

}  // namespace stowsim::python
