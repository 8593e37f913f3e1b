// The `stowsim._models` extension (pybind11): a trained model applied to an
// episode from Python, on the CLI's own code (apps/episode_predictor.h), so
// that `stowsim.load_model(...).predict(episode)` equals `stowsim predict`'s
// file for that episode (docs/python.md, Models). It links libtorch, which
// `stowsim._core` does not: importing stowsim does not load it, `stowsim.models`
// does. Episodes come from stowsim._core (the type is registered there).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "apps/episode_predictor.h"
#include "apps/method_inputs.h"
#include "core/errors.h"
#include "core/voxel_grid.h"
#include "python/common.h"

namespace py = pybind11;

namespace stowsim::python {
namespace {

using namespace pybind11::literals;

/// Placements as {"pose": N x 7, "extension": N, "score": N}.
py::dict PlacementsDict(const std::vector<io::PredictedPlacement>& placements) {
  std::vector<BladePlacement> p;
  py::array_t<double> score(static_cast<py::ssize_t>(placements.size()));
  for (size_t i = 0; i < placements.size(); ++i) {
    p.push_back(placements[i].placement);
    score.mutable_at(static_cast<py::ssize_t>(i)) = placements[i].score;
  }
  return py::dict("pose"_a = PoseRows(p), "extension"_a = Extensions(p), "score"_a = score);
}

class Model {
 public:
  Model(const std::string& path, const std::string& device)
      : path_(path), predictor_(path, device, apps::PredictionSettings{}) {}

  const model::MethodInfo& info() const { return predictor_.info(); }
  const std::string& path() const { return path_; }

  py::dict TrainedOn() const {
    const model::CheckpointMeta& m = predictor_.predictor().meta();
    return py::dict("data_versions"_a = m.data.data_versions, "voxel_grid"_a = m.data.voxel_grid,
                    "voxel_channels"_a = m.data.voxel_channels, "perception"_a = m.data.perception,
                    "epochs"_a = m.epochs_done, "seed"_a = m.seed,
                    "weights_only"_a = m.weights_only);
  }

  py::dict Predict(const std::shared_ptr<PyEpisode>& episode, int k, int candidates, int samples,
                   int steps, uint64_t seed) {
    if (k < 1 || candidates < 0 || samples < 0 || steps < 0) {
      ThrowInputError("Model.predict", "k, candidates, samples, steps",
                      std::to_string(k) + ", " + std::to_string(candidates) + ", " +
                          std::to_string(samples) + ", " + std::to_string(steps),
                      "k must be >= 1 and the others >= 0");
    }
    const io::Episode& ep = episode->ep();
    const std::string where = episode->dataset + " episode " + std::to_string(ep.index);
    if ((info().voxels || info().teacher) && !ep.perception) {
      ThrowInputError(where, "perception", "(missing)",
                      std::string(info().name) +
                          " reads the perception voxels: run `stowsim voxelize` on the dataset");
    }
    if ((info().rgb || info().points) && ep.rgb.empty()) {
      ThrowInputError(where, "rgb", "(missing)",
                      std::string(info().name) + " reads the images, which this episode lacks");
    }
    const io::EpisodeInputs in = apps::InputsOf(ep);
    std::vector<float> probability;
    io::EpisodePrediction p;
    double seconds = 0;
    {
      py::gil_scoped_release release;
      predictor_.set_settings({k, candidates, samples, steps, seed, ""});
      p = predictor_.Predict(in, &seconds, &probability);
    }
    py::object blade_probability = py::none(), blade_occupancy = py::none();
    if (!probability.empty()) {
      const std::vector<py::ssize_t> shape = {kVoxels, kVoxels, kVoxels};
      py::array_t<float> prob(shape);
      std::copy(probability.begin(), probability.end(), prob.mutable_data());
      py::array_t<uint8_t> occ(shape);
      std::copy(p.blade_occupancy.begin(), p.blade_occupancy.end(), occ.mutable_data());
      blade_probability = prob;
      blade_occupancy = occ;
    }
    return py::dict(
        "method"_a = info().name, "episode"_a = p.episode, "top_k"_a = PlacementsDict(p.top_k),
        "candidates"_a = PlacementsDict(p.candidates), "blade_probability"_a = blade_probability,
        "blade_occupancy"_a = blade_occupancy, "inference_ms"_a = 1000 * seconds);
  }

 private:
  std::string path_;
  apps::EpisodePredictor predictor_;
};

}  // namespace
}  // namespace stowsim::python

PYBIND11_MODULE(_models, m) {
  using namespace stowsim::python;
  m.doc() = "stowsim's trained models from Python (links libtorch); see docs/python.md, Models";
  py::class_<Model, std::shared_ptr<Model>>(m, "Model")
      .def(py::init<const std::string&, const std::string&>(), "path"_a, "device"_a = "cpu",
           "A checkpoint file or a run / exported model directory (its checkpoint.vvckpt)")
      .def_property_readonly("method", [](const Model& x) { return std::string(x.info().name); })
      .def_property_readonly("cli", [](const Model& x) { return std::string(x.info().cli); })
      .def_property_readonly("inputs", [](const Model& x) { return std::string(x.info().inputs); })
      .def_property_readonly("path", &Model::path)
      .def_property_readonly("trained_on", &Model::TrainedOn,
                             "data versions, voxel grid and channels, perception, epochs, seed, "
                             "weights_only (docs/model.md, Exported models)")
      .def("predict", &Model::Predict, "episode"_a, "k"_a = 5, "candidates"_a = 100,
           "samples"_a = 0, "steps"_a = 0, "seed"_a = 0,
           "Top-k placements and candidates of one episode (a stowsim.Episode), as `stowsim "
           "predict` with the same options writes them: {'method', 'episode', 'top_k': "
           "{'pose' (k x 7), 'extension', 'score'}, 'candidates': {...}, 'blade_probability' "
           "(32^3 float32, the occupancy methods; else None), 'blade_occupancy' (the same "
           "thresholded at 0.5, uint8), 'inference_ms'}")
      .def("__repr__", [](const Model& x) {
        return "<stowsim Model " + std::string(x.info().name) + " from " + x.path() + ">";
      });
}
