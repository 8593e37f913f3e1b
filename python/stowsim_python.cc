// The `stowsim._core` extension (pybind11): datasets, episodes and the static
// cost from Python, on the same C++ as the CLI (docs/python.md).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/blade.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/parallel.h"
#include "core/voxel_grid.h"
#include "generator/dataset.h"
#include "generator/episode.h"
#include "generator/perceive.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "validator/replay.h"
#include "validator/scene_geometry.h"
#include "validator/static_cost.h"

namespace py = pybind11;

namespace stowsim::python {
namespace {

using generator::Episode;

/// An episode read from a shard, with the cost fields built on first use.
struct PyEpisode {
  std::shared_ptr<const Episode> episode;
  std::string dataset;  ///< the directory it came from (for messages)
  std::mutex mutex;
  std::map<std::string, std::shared_ptr<validator::CostField>> fields;  ///< by `against`

  const Episode& ep() const { return *episode; }

  std::shared_ptr<validator::CostField> Field(const std::string& against) {
    std::lock_guard<std::mutex> lock(mutex);
    auto& f = fields[against];
    if (f) return f;
    if (against == "true") {
      f = std::make_shared<validator::CostField>(validator::CostGeometryFromScene(ep().scene));
    } else if (against == "reconstructed") {
      if (!ep().perception) {
        ThrowInputError(dataset, "episode " + std::to_string(ep().index) + ".perception",
                        "(missing)", "run `stowsim voxelize --data " + dataset + "` first");
      }
      f = std::make_shared<validator::CostField>(
          generator::CostGeometryFromPerception(*ep().perception, ep().scene.pod));
    } else {
      ThrowInputError("stowsim.cost", "against", against, "must be \"true\" or \"reconstructed\"");
    }
    return f;
  }
};

/// A read-only numpy view of `data` that keeps `owner` alive.
template <typename T>
py::array View(const T* data, std::vector<py::ssize_t> shape, py::object owner) {
  py::array a(py::dtype::of<T>(), shape, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array Matrix(const double* data, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<double> a({rows, cols});
  // Eigen is column-major; numpy rows are rows.
  auto m = a.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < rows; ++r)
    for (py::ssize_t c = 0; c < cols; ++c) m(r, c) = data[c * rows + r];
  return a;
}

py::array Pose7(const Eigen::Isometry3d& X) {
  const std::array<double, 7> p = PoseToArray(X);
  py::array_t<double> a(7);
  std::copy(p.begin(), p.end(), a.mutable_data());
  return a;
}

validator::Strategy ParseStrategy(const std::string& name) {
  for (int s = 0; s < validator::kNumStrategies; ++s) {
    std::string candidate = validator::StrategyName(static_cast<validator::Strategy>(s));
    std::transform(candidate.begin(), candidate.end(), candidate.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower == candidate) return static_cast<validator::Strategy>(s);
  }
  ThrowInputError("stowsim.cost", "strategy", name, "must be direct, corner or wall");
}

std::string Lower(const char* s) {
  std::string out = s;
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

/// The episodes of a dataset directory, read shard by shard on access.
class Dataset {
 public:
  explicit Dataset(std::string dir) : dir_(std::move(dir)) {
    shards_ = generator::ListShards(dir_);
    if (shards_.empty()) {
      ThrowInputError(dir_, "shards", "(none)",
                      "no complete shard-NNNNN-of-MMMMM.h5 in the directory");
    }
    for (size_t s = 0; s < shards_.size(); ++s) {
      const auto summary = generator::ReadShardSummary(shards_[s]);
      for (size_t i = 0; i < summary.size(); ++i) where_.push_back({s, i});
      summaries_.insert(summaries_.end(), summary.begin(), summary.end());
    }
  }

  size_t size() const { return where_.size(); }
  const std::string& dir() const { return dir_; }

  std::shared_ptr<PyEpisode> Get(py::ssize_t i) {
    const py::ssize_t n = static_cast<py::ssize_t>(size());
    if (i < 0) i += n;
    if (i < 0 || i >= n)
      throw py::index_error("episode " + std::to_string(i) + " of " + std::to_string(n));
    const auto [shard, at] = where_[static_cast<size_t>(i)];
    std::shared_ptr<std::vector<Episode>> episodes;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (cached_shard_ == shard) episodes = cached_;
    }
    if (!episodes) {
      py::gil_scoped_release release;
      episodes = std::make_shared<std::vector<Episode>>(generator::ReadShard(shards_[shard]));
      std::lock_guard<std::mutex> lock(mutex_);
      cached_shard_ = shard;
      cached_ = episodes;
    }
    auto out = std::make_shared<PyEpisode>();
    // Shares the shard's vector: the episode lives as long as any view of it.
    out->episode = std::shared_ptr<const Episode>(episodes, &(*episodes)[at]);
    out->dataset = dir_;
    return out;
  }

  const std::vector<generator::EpisodeSummary>& summaries() const { return summaries_; }

 private:
  std::string dir_;
  std::vector<std::string> shards_;
  std::vector<std::pair<size_t, size_t>> where_;
  std::vector<generator::EpisodeSummary> summaries_;
  std::mutex mutex_;
  size_t cached_shard_ = static_cast<size_t>(-1);
  std::shared_ptr<std::vector<Episode>> cached_;
};

py::dict CostAll(PyEpisode& e, py::array_t<double, py::array::c_style | py::array::forcecast> poses,
                 py::array_t<double, py::array::c_style | py::array::forcecast> extensions,
                 const std::string& against, py::object strategy_name, int threads) {
  const bool single = poses.ndim() == 1;
  if (!(poses.ndim() == 2 && poses.shape(1) == 7) && !(single && poses.shape(0) == 7)) {
    std::string shape = "(";
    for (py::ssize_t k = 0; k < poses.ndim(); ++k) {
      shape += (k ? ", " : "") + std::to_string(poses.shape(k));
    }
    ThrowInputError("stowsim.cost", "pose", "shape " + shape + ")",
                    "must be 7 numbers x y z qw qx qy qz, or N x 7");
  }
  const py::ssize_t n = single ? 1 : poses.shape(0);
  if (extensions.size() != n && extensions.size() != 1) {
    ThrowInputError("stowsim.cost", "extension", std::to_string(extensions.size()) + " values",
                    "must be one value or one per pose (" + std::to_string(n) + ")");
  }
  const validator::Strategy strategy =
      strategy_name.is_none() ? e.ep().strategy : ParseStrategy(py::str(strategy_name));
  std::vector<BladePlacement> placements(static_cast<size_t>(n));
  const double* p = poses.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    std::array<double, 7> a{};
    for (int k = 0; k < 7; ++k) {
      a[static_cast<size_t>(k)] = p[i * 7 + k];
      if (!std::isfinite(a[static_cast<size_t>(k)])) {
        ThrowInputError("stowsim.cost", "pose[" + std::to_string(i) + "]",
                        std::to_string(a[static_cast<size_t>(k)]), "must be finite numbers");
      }
    }
    const double qn = std::sqrt(a[3] * a[3] + a[4] * a[4] + a[5] * a[5] + a[6] * a[6]);
    if (std::abs(qn - 1.0) > 1e-3) {
      ThrowInputError("stowsim.cost", "pose[" + std::to_string(i) + "]", std::to_string(qn),
                      "quaternion must have unit norm");
    }
    const double b = extensions.data()[extensions.size() == 1 ? 0 : i];
    if (!(b >= 0) || !std::isfinite(b)) {
      ThrowInputError("stowsim.cost", "extension[" + std::to_string(i) + "]", std::to_string(b),
                      "must be a finite number >= 0");
    }
    placements[static_cast<size_t>(i)].X_BP = PoseFromArray(a);
    placements[static_cast<size_t>(i)].extension = b;
  }
  const std::shared_ptr<validator::CostField> field = e.Field(against);
  static const BladeSpec blade = LoadBladeSpec(sim::StowsimRoot() + "/assets/blade.urdf");
  std::vector<validator::CostBreakdown> out(static_cast<size_t>(n));
  {
    py::gil_scoped_release release;
    const int workers =
        threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    ParallelFor(static_cast<size_t>(n), workers, [&](size_t i, int) {
      out[i] = validator::EvaluateCost(*field, blade, placements[i], strategy);
    });
  }
  const py::ssize_t m = field->num_elements();
  py::array_t<double> total(n), collision(n), reach(n), element_cost({n, m}), phi({n, m});
  py::array_t<bool> valid(n), violation(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const validator::CostBreakdown& c = out[static_cast<size_t>(i)];
    total.mutable_at(i) = c.total;
    collision.mutable_at(i) = c.collision;
    reach.mutable_at(i) = c.reach;
    valid.mutable_at(i) = c.valid;
    violation.mutable_at(i) = c.violation;
    for (py::ssize_t k = 0; k < m; ++k) {
      element_cost.mutable_at(i, k) = c.elements[static_cast<size_t>(k)].cost;
      phi.mutable_at(i, k) = c.elements[static_cast<size_t>(k)].phi;
    }
  }
  std::vector<std::string> names;
  for (int k = 0; k < m; ++k) names.push_back(field->ElementName(k));
  py::dict d;
  auto pick = [&](py::array a) -> py::object {
    return single ? py::object(a[py::int_(0)]) : py::object(a);
  };
  d["total"] = pick(total);
  d["collision"] = pick(collision);
  d["reach"] = pick(reach);
  d["valid"] = pick(valid);
  d["violation"] = pick(violation);
  d["element_names"] = names;
  d["element_cost"] = pick(element_cost);
  d["element_phi"] = pick(phi);
  d["strategy"] = Lower(validator::StrategyName(strategy));
  d["against"] = against;
  return d;
}

/// One row of Episode.affordances (a numpy structured array).
struct AffordanceRow {
  char strategy[8];
  double y, z, roll, extension, extension_min, extension_max, cost;
  int32_t mode;
};

py::array AffordanceTable(const Episode& ep) {
  py::array_t<AffordanceRow> a(static_cast<py::ssize_t>(ep.affordances.size()));
  AffordanceRow* row = a.mutable_data();
  for (const generator::Affordance& f : ep.affordances) {
    std::memset(row, 0, sizeof *row);
    const std::string name = Lower(validator::StrategyName(f.strategy));
    std::strncpy(row->strategy, name.c_str(), sizeof row->strategy - 1);
    row->y = f.y;
    row->z = f.z;
    row->roll = f.roll;
    row->extension = f.extension;
    row->extension_min = f.extension_min;
    row->extension_max = f.extension_max;
    row->cost = f.cost;
    row->mode = f.mode;
    ++row;
  }
  return a;
}

}  // namespace

PYBIND11_MODULE(_core, module) {
  py::module_& m = module;
  m.doc() = "stowsim's C++ core (datasets, episodes, the static cost); see docs/python.md";
  PYBIND11_NUMPY_DTYPE(AffordanceRow, strategy, y, z, roll, extension, extension_min, extension_max,
                       cost, mode);
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      input_error(e.what());
    }
  });

  py::class_<Dataset, std::shared_ptr<Dataset>>(m, "Dataset")
      .def("__len__", &Dataset::size)
      .def("__getitem__", &Dataset::Get, py::arg("index"))
      .def_property_readonly("dir", &Dataset::dir)
      .def("__repr__", [](const Dataset& d) {
        return "<stowsim.Dataset " + d.dir() + ": " + std::to_string(d.size()) + " episodes>";
      });
  m.def(
      "open_dataset", [](const std::string& dir) { return std::make_shared<Dataset>(dir); },
      py::arg("dir"), "The episodes of a dataset directory (a sequence, read shard by shard).");

  py::class_<PyEpisode, std::shared_ptr<PyEpisode>>(m, "Episode")
      .def_property_readonly("index", [](const PyEpisode& e) { return e.ep().index; })
      .def_property_readonly("seed", [](const PyEpisode& e) { return e.ep().seed; })
      .def_property_readonly("family", [](const PyEpisode& e) { return e.ep().scene.family; })
      .def_property_readonly("content_hash", [](const PyEpisode& e) { return e.ep().content_hash; })
      .def_property_readonly("gcu", [](const PyEpisode& e) { return e.ep().scene.gcu; })
      .def_property_readonly(
          "strategy",
          [](const PyEpisode& e) { return Lower(validator::StrategyName(e.ep().strategy)); })
      .def_property_readonly("production_cost",
                             [](const PyEpisode& e) { return e.ep().production_cost; })
      .def_property_readonly(
          "rgb",
          [](py::object self) {
            // Stored BGR (OpenCV); numpy users expect RGB: a reversed-channel view.
            const cv::Mat& img = self.cast<PyEpisode&>().ep().rgb;
            py::array a(py::dtype::of<uint8_t>(), {img.rows, img.cols, 3},
                        {static_cast<py::ssize_t>(img.step[0]), py::ssize_t{3}, py::ssize_t{-1}},
                        img.data + 2, self);
            a.attr("setflags")(py::arg("write") = false);
            return a;
          },
          "H x W x 3 uint8, RGB (a read-only view of the episode's image)")
      .def_property_readonly(
          "depth",
          [](py::object self) {
            const cv::Mat& img = self.cast<PyEpisode&>().ep().depth;
            return View(reinterpret_cast<const float*>(img.data), {img.rows, img.cols}, self);
          },
          "H x W float32, metres along the optical axis (0 where nothing was seen)")
      .def_property_readonly(
          "mask",
          [](py::object self) {
            const cv::Mat& img = self.cast<PyEpisode&>().ep().mask;
            return View(img.data, {img.rows, img.cols}, self);
          },
          "H x W uint8 instance ids")
      .def_property_readonly("K",
                             [](const PyEpisode& e) {
                               const Eigen::Matrix3d k = e.ep().scene.intrinsics.K();
                               return Matrix(k.data(), 3, 3);
                             })
      .def_property_readonly("X_BC",
                             [](const PyEpisode& e) {
                               const Eigen::Matrix4d x = e.ep().scene.X_BC.matrix();
                               return Matrix(x.data(), 4, 4);
                             })
      .def_property_readonly(
          "items",
          [](const PyEpisode& e) {
            py::list out;
            for (const sim::SceneItem& it : e.ep().scene.items) {
              py::dict d;
              d["family"] = it.family;
              d["pose"] = Pose7(it.X_BI);
              d["scale"] = std::vector<double>{it.scale.x(), it.scale.y(), it.scale.z()};
              d["mass"] = it.mass;
              d["volume"] = it.volume;
              out.append(d);
            }
            return out;
          })
      .def_property_readonly(
          "trajectory",
          [](const PyEpisode& e) {
            const auto& t = e.ep().trajectory;
            py::array_t<double> pose({static_cast<py::ssize_t>(t.size()), py::ssize_t{7}});
            py::array_t<double> ext(static_cast<py::ssize_t>(t.size()));
            py::list primitive;
            for (size_t i = 0; i < t.size(); ++i) {
              const auto p = PoseToArray(t[i].placement.X_BP);
              std::copy(p.begin(), p.end(), pose.mutable_data() + 7 * i);
              ext.mutable_at(static_cast<py::ssize_t>(i)) = t[i].placement.extension;
              primitive.append(validator::PrimitiveName(t[i].primitive));
            }
            py::dict d;
            d["pose"] = pose;
            d["extension"] = ext;
            d["primitive"] = primitive;
            d["critical_step"] = e.ep().critical_step;
            return d;
          },
          "the executed trajectory: pose (T x 7), extension (T), primitive, critical_step")
      .def_property_readonly(
          "affordances", [](const PyEpisode& e) { return AffordanceTable(e.ep()); },
          "numpy structured array, one row per valid insertion")
      .def_property_readonly(
          "voxels",
          [](py::object self) -> py::object {
            const PyEpisode& e = self.cast<PyEpisode&>();
            if (!e.ep().perception) return py::none();
            py::dict d;
            const auto& p = *e.ep().perception;
            d["occupy"] = View(p.occupy.data(), {kVoxels, kVoxels, kVoxels}, self);
            d["object"] = View(p.object.data(), {kVoxels, kVoxels, kVoxels}, self);
            d["blade"] = View(p.blade.data(), {kVoxels, kVoxels, kVoxels}, self);
            return std::move(d);
          },
          "perception's 32^3 grids (occupy, object, blade; uint8, VoxelIndex order x, y, z) "
          "or None before `stowsim voxelize`")
      .def_property_readonly(
          "replay",
          [](const PyEpisode& e) -> py::object {
            if (!e.ep().replay) return py::none();
            const validator::ReplayResult& r = *e.ep().replay;
            py::dict d;
            d["success"] = r.success();
            d["verdict"] = validator::VerdictName(r.verdict);
            d["detail"] = r.detail;
            d["failed_step"] = r.failed_step;
            d["achieved_extension"] = r.achieved_extension;
            d["max_blade_force"] = r.max_blade_force;
            d["items_ejected"] = r.items_ejected;
            d["items_toppled"] = r.items_toppled;
            d["max_item_displacement"] = r.max_item_displacement;
            return std::move(d);
          },
          "the stored production replay's outcome, or None (generated with --no-replay)")
      .def("__repr__", [](const PyEpisode& e) {
        return "<stowsim.Episode " + std::to_string(e.ep().index) + " of " + e.dataset + ">";
      });

  m.def(
      "cost",
      [](std::shared_ptr<PyEpisode> e,
         py::array_t<double, py::array::c_style | py::array::forcecast> pose,
         py::array_t<double, py::array::c_style | py::array::forcecast> extension,
         const std::string& against, py::object strategy,
         int threads) { return CostAll(*e, pose, extension, against, strategy, threads); },
      py::arg("episode"), py::arg("pose"), py::arg("extension"), py::arg("against") = "true",
      py::arg("strategy") = py::none(), py::arg("threads") = 0,
      "C_total (cm) of one placement (pose: 7 numbers) or N (pose N x 7, extension N or one), "
      "with its per-element breakdown; the episode's cost field is built once and kept.");
}

}  // namespace stowsim::python
