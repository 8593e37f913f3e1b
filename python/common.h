#pragma once
// What the binding files of the `stowsim._core` extension share
// (docs/python.md): the episode object, numpy views and placement parsing.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/blade.h"
#include "eval/evaluation.h"
#include "io/episode.h"
#include "validator/replay.h"
#include "validator/static_cost.h"

namespace stowsim::python {

namespace py = pybind11;

using F64Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// An episode read from a shard (or built by stowsim.scene), with the cost
/// fields built on first use.
struct PyEpisode {
  std::shared_ptr<const io::Episode> episode;
  std::string dataset;  ///< where it came from (for messages)
  std::mutex mutex;
  /// By eval::CostAgainst.
  std::array<std::shared_ptr<validator::CostField>, eval::kNumCostAgainst> fields;

  const io::Episode& ep() const { return *episode; }
  /// The cost field against the true or the reconstructed meshes, built once.
  /// Throws InputError for the reconstructed meshes of an episode without perception.
  std::shared_ptr<validator::CostField> Field(eval::CostAgainst against);
};

/// The shipped blade (assets/blade.urdf), loaded once.
const BladeSpec& ShippedBlade();

/// A read-only numpy view of `data` that keeps `owner` alive.
template <typename T>
py::array View(const T* data, std::vector<py::ssize_t> shape, py::object owner) {
  py::array a(py::dtype::of<T>(), shape, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

/// A copy of a column-major Eigen matrix as a rows x cols array.
py::array Matrix(const double* data, py::ssize_t rows, py::ssize_t cols);
/// [x, y, z, qw, qx, qy, qz].
py::array Pose7(const Eigen::Isometry3d& X);

/// The strategy named `name` (any case), or the episode's when `name` is None.
/// Throws InputError("<where>: strategy = …, must be one of direct, corner, wall").
validator::Strategy StrategyArg(const py::object& name, validator::Strategy fallback,
                                const std::string& where);

/// Placements from poses (7 numbers, or N x 7) and extensions (one value or
/// N). Throws InputError naming `where` and the field ("pose[i]",
/// "extension[i]") for a bad shape, a number that is not finite, a quaternion
/// whose norm is not within 1e-3 of 1, or a negative extension. `single` is
/// set when `poses` was one pose.
std::vector<BladePlacement> Placements(const F64Array& poses, const F64Array& extensions,
                                       const std::string& where, bool* single = nullptr);

/// N x 7 poses and N extensions of placements.
py::array PoseRows(const std::vector<BladePlacement>& placements);
py::array Extensions(const std::vector<BladePlacement>& placements);

/// A replay's outcome as a dict (verdict, detail, extensions, forces, deflections, items).
py::dict ReplayDict(const validator::ReplayResult& result);

/// Binds open_dataset, Dataset, Episode and cost (episode_bindings.cc).
void BindEpisodes(py::module_& m);
/// Binds replay, generate, scene, episode_seed and evaluate (run_bindings.cc).
void BindRuns(py::module_& m);
/// Binds write_predictions and read_predictions (prediction_bindings.cc).
void BindPredictions(py::module_& m);
/// Binds Samples, what stowsim.torch reads (sample_bindings.cc).
void BindSamples(py::module_& m);

}  // namespace stowsim::python
