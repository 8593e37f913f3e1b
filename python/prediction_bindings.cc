// stowsim._core: write_predictions and read_predictions (docs/predictions.md, docs/python.md).
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/errors.h"
#include "core/voxel_grid.h"
#include "io/predictions.h"
#include "python/common.h"

namespace stowsim::python {
namespace {

using io::EpisodePrediction;
using io::PredictedPlacement;
using io::PredictionFile;

const char* const kWhere = "stowsim.write_predictions";

/// Placements from d[pose], d[extension] and d[score] (a descending rank when absent).
std::vector<PredictedPlacement> Ranked(const py::dict& d, const std::string& prefix,
                                       const std::string& where) {
  const std::string pose_key = prefix + "pose", ext_key = prefix + "extension",
                    score_key = prefix + "score";
  if (!d.contains(pose_key.c_str())) return {};
  if (!d.contains(ext_key.c_str())) {
    ThrowInputError(where, ext_key, "(missing)", "the placements of " + pose_key + " need it");
  }
  const F64Array poses = d[pose_key.c_str()].cast<F64Array>();
  const F64Array ext = d[ext_key.c_str()].cast<F64Array>();
  std::vector<BladePlacement> placements;
  if (poses.size() > 0 || ext.size() > 0)
    placements = Placements(poses, ext, prefix.empty() ? where : where + " candidates");
  std::vector<PredictedPlacement> out(placements.size());
  const bool has_score = d.contains(score_key.c_str());
  F64Array scores;
  if (has_score) {
    scores = d[score_key.c_str()].cast<F64Array>();
    if (static_cast<size_t>(scores.size()) != placements.size()) {
      ThrowInputError(where, score_key, std::to_string(scores.size()) + " values",
                      "must be one per pose (" + std::to_string(placements.size()) + ")");
    }
  }
  for (size_t i = 0; i < placements.size(); ++i) {
    out[i].placement = placements[i];
    out[i].score = has_score ? scores.data()[i] : static_cast<double>(placements.size() - i);
    if (!std::isfinite(out[i].score)) {
      ThrowInputError(where, score_key + "[" + std::to_string(i) + "]",
                      std::to_string(out[i].score), "must be a finite number");
    }
  }
  return out;
}

EpisodePrediction EpisodeFrom(const py::handle& item, size_t j) {
  const std::string where = std::string(kWhere) + " episodes[" + std::to_string(j) + "]";
  if (!py::isinstance<py::dict>(item)) {
    ThrowInputError(kWhere, "episodes[" + std::to_string(j) + "]",
                    py::str(py::type::of(item).attr("__name__")),
                    "must be a dict with episode, pose, extension (docs/python.md)");
  }
  const py::dict d = py::reinterpret_borrow<py::dict>(item);
  EpisodePrediction e;
  if (!d.contains("episode")) ThrowInputError(where, "episode", "(missing)", "must be given");
  const py::object episode = d["episode"];
  if (py::isinstance<PyEpisode>(episode)) {
    const PyEpisode& source = episode.cast<const PyEpisode&>();
    e.episode = source.ep().index;
    e.content_hash = source.ep().content_hash;
  } else {
    e.episode = episode.cast<uint64_t>();
  }
  if (d.contains("content_hash")) e.content_hash = py::str(d["content_hash"]);
  e.top_k = Ranked(d, "", where);
  e.candidates = Ranked(d, "candidate_", where);
  if (d.contains("blade_occupancy") && !d["blade_occupancy"].is_none()) {
    const auto occ = d["blade_occupancy"]
                         .cast<py::array_t<uint8_t, py::array::c_style | py::array::forcecast>>();
    if (occ.size() != kVoxelCount) {
      ThrowInputError(where, "blade_occupancy", std::to_string(occ.size()) + " values",
                      "must be 32 x 32 x 32 (VoxelIndex order)");
    }
    e.blade_occupancy.assign(occ.data(), occ.data() + occ.size());
  }
  return e;
}

py::dict EpisodeDict(const EpisodePrediction& e) {
  auto columns = [](const std::vector<PredictedPlacement>& v, py::dict* d, const char* prefix) {
    std::vector<BladePlacement> placements;
    py::array_t<double> scores(static_cast<py::ssize_t>(v.size()));
    for (size_t i = 0; i < v.size(); ++i) {
      placements.push_back(v[i].placement);
      scores.mutable_at(static_cast<py::ssize_t>(i)) = v[i].score;
    }
    (*d)[(std::string(prefix) + "pose").c_str()] = PoseRows(placements);
    (*d)[(std::string(prefix) + "extension").c_str()] = Extensions(placements);
    (*d)[(std::string(prefix) + "score").c_str()] = scores;
  };
  py::dict d;
  d["episode"] = e.episode;
  d["content_hash"] = e.content_hash;
  columns(e.top_k, &d, "");
  columns(e.candidates, &d, "candidate_");
  if (e.blade_occupancy.empty()) {
    d["blade_occupancy"] = py::none();
  } else {
    py::array_t<uint8_t> occ({kVoxels, kVoxels, kVoxels});
    std::copy(e.blade_occupancy.begin(), e.blade_occupancy.end(), occ.mutable_data());
    d["blade_occupancy"] = occ;
  }
  return d;
}

}  // namespace

void BindPredictions(py::module_& m) {
  m.def(
      "write_predictions",
      [](const std::string& path, const std::string& method, const py::iterable& episodes, int k,
         int candidates, const std::string& dataset, const std::string& inputs,
         const py::object& inference_ms, const std::string& teacher) {
        PredictionFile f;
        f.method = method;
        f.k = k;
        f.candidates = candidates;
        f.dataset = dataset;
        f.inputs = inputs;
        f.teacher = teacher;
        f.inference_ms = inference_ms.is_none() ? std::numeric_limits<double>::quiet_NaN()
                                                : inference_ms.cast<double>();
        size_t j = 0;
        for (const py::handle item : episodes) f.episodes.push_back(EpisodeFrom(item, j++));
        std::stable_sort(f.episodes.begin(), f.episodes.end(),
                         [](const EpisodePrediction& a, const EpisodePrediction& b) {
                           return a.episode < b.episode;
                         });
        py::gil_scoped_release release;
        try {
          io::WritePredictions(path, f);
        } catch (const std::invalid_argument& e) {
          // WritePredictions reports the file's invalidity as "WritePredictions: <one line>".
          std::string message = e.what();
          const std::string prefix = "WritePredictions: ";
          if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
          throw InputError(message);
        }
      },
      py::arg("path"), py::arg("method"), py::arg("episodes"), py::arg("k") = 5,
      py::arg("candidates") = 100, py::arg("dataset") = "", py::arg("inputs") = "",
      py::arg("inference_ms") = py::none(), py::arg("teacher") = "",
      "Writes a prediction file (docs/predictions.md) atomically. `episodes`: dicts with "
      "episode (an index, or an Episode: its index and content hash), pose (K x 7, best "
      "first), extension (K), optionally score (K; default K, K-1, ...), candidate_pose / "
      "candidate_extension / candidate_score, content_hash, blade_occupancy (32^3 of 0/1).");
  m.def(
      "read_predictions",
      [](const std::string& path) {
        PredictionFile f;
        {
          py::gil_scoped_release release;
          f = io::ReadPredictions(path);
        }
        py::dict d;
        d["method"] = f.method;
        d["k"] = f.k;
        d["candidates"] = f.candidates;
        d["dataset"] = f.dataset;
        d["inputs"] = f.inputs;
        d["inference_ms"] =
            std::isnan(f.inference_ms) ? py::object(py::none()) : py::float_(f.inference_ms);
        d["teacher"] = f.teacher;
        py::list episodes;
        for (const EpisodePrediction& e : f.episodes) episodes.append(EpisodeDict(e));
        d["episodes"] = episodes;
        return d;
      },
      py::arg("path"),
      "Reads and validates a prediction file: a dict of method, k, candidates, dataset, inputs, "
      "inference_ms (None: unknown), teacher and episodes (dicts as write_predictions takes).");
}

}  // namespace stowsim::python
