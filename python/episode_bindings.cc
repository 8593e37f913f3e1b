// stowsim._core: datasets, episodes and the static cost (docs/python.md).
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <thread>

#include "core/enum_names.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/parallel.h"
#include "core/pod_geometry.h"
#include "core/share_dir.h"
#include "core/voxel_grid.h"
#include "generator/perceive.h"
#include "io/dataset.h"
#include "python/common.h"
#include "sim/scene_config.h"
#include "validator/replay.h"
#include "validator/scene_geometry.h"

namespace stowsim::python {

using io::Episode;

std::shared_ptr<validator::CostField> PyEpisode::Field(eval::CostAgainst against) {
  std::lock_guard<std::mutex> lock(mutex);
  auto& f = fields[static_cast<int>(against)];
  if (f) return f;
  if (against == eval::CostAgainst::kTrue) {
    f = std::make_shared<validator::CostField>(validator::CostGeometryFromScene(ep().scene));
  } else {
    if (!ep().perception) {
      ThrowInputError(dataset, "episode " + std::to_string(ep().index) + ".perception", "(missing)",
                      "run `stowsim voxelize --data " + dataset + "` first");
    }
    f = std::make_shared<validator::CostField>(
        generator::CostGeometryFromPerception(*ep().perception, ep().scene.pod));
  }
  return f;
}

namespace {

/// The episodes of a dataset directory (io::OpenDatasets), read shard
/// by shard on access.
class Dataset {
 public:
  explicit Dataset(std::string dir) : dir_(std::move(dir)), index_(io::OpenDatasets({dir_})) {}

  size_t size() const { return index_.entries.size(); }
  const std::string& dir() const { return dir_; }

  std::shared_ptr<PyEpisode> Get(py::ssize_t i) {
    const py::ssize_t n = static_cast<py::ssize_t>(size());
    if (i < 0) i += n;
    if (i < 0 || i >= n)
      throw py::index_error("episode " + std::to_string(i) + " of " + std::to_string(n));
    const io::DatasetIndex::Entry& entry = index_.entries[static_cast<size_t>(i)];
    const size_t shard = entry.shard, at = entry.position;
    std::shared_ptr<std::vector<Episode>> episodes;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (cached_shard_ == shard) episodes = cached_;
    }
    if (!episodes) {
      py::gil_scoped_release release;
      episodes = std::make_shared<std::vector<Episode>>(io::ReadShard(index_.shards[shard].path));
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

 private:
  std::string dir_;
  io::DatasetIndex index_;
  std::mutex mutex_;
  size_t cached_shard_ = static_cast<size_t>(-1);
  std::shared_ptr<std::vector<Episode>> cached_;
};

py::dict CostAll(PyEpisode& e, const F64Array& poses, const F64Array& extensions,
                 const std::string& against, const py::object& strategy_name, int threads) {
  bool single = false;
  const std::vector<BladePlacement> placements =
      Placements(poses, extensions, "stowsim.cost", &single);
  const py::ssize_t n = static_cast<py::ssize_t>(placements.size());
  const validator::Strategy strategy = StrategyArg(strategy_name, e.ep().strategy, "stowsim.cost");
  const std::shared_ptr<validator::CostField> field =
      e.Field(Parse<eval::CostAgainst>(against, "stowsim.cost", "against"));
  const BladeSpec& blade = ShippedBlade();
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
  d["strategy"] = LowerName(strategy);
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
  for (const io::Affordance& f : ep.affordances) {
    std::memset(row, 0, sizeof *row);
    const std::string name = LowerName(f.strategy);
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

void BindEpisodes(py::module_& m) {
  PYBIND11_NUMPY_DTYPE(AffordanceRow, strategy, y, z, roll, extension, extension_min, extension_max,
                       cost, mode);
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
          "pod",
          [](const PyEpisode& e) {
            const PodGeometry& p = e.ep().scene.pod;
            py::dict d;
            d["width"] = p.width;
            d["height"] = p.height;
            d["depth"] = p.depth;
            d["wall_thickness"] = p.wall_thickness;
            d["lip_height"] = p.lip_height;
            d["lip_thickness"] = p.lip_thickness;
            return d;
          },
          "the pod's nominal interior (m): width (y), height (z), depth (x), walls and lip")
      .def_property_readonly("strategy",
                             [](const PyEpisode& e) { return LowerName(e.ep().strategy); })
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
          "walls",
          [](const PyEpisode& e) {
            const sim::Scene& scene = e.ep().scene;
            py::dict out;
            auto mesh = [](const TriangleMesh& surface) {
              py::array_t<double> v(
                  {static_cast<py::ssize_t>(surface.vertices.size()), py::ssize_t{3}});
              py::array_t<int32_t> t(
                  {static_cast<py::ssize_t>(surface.triangles.size()), py::ssize_t{3}});
              for (size_t i = 0; i < surface.vertices.size(); ++i)
                for (int k = 0; k < 3; ++k) v.mutable_at(i, k) = surface.vertices[i][k];
              for (size_t i = 0; i < surface.triangles.size(); ++i)
                for (int k = 0; k < 3; ++k) t.mutable_at(i, k) = surface.triangles[i][k];
              py::dict d;
              d["vertices"] = v;
              d["triangles"] = t;
              return d;
            };
            for (int f = 0; f < kNumWallFaces; ++f) {
              py::dict d = mesh(scene.walls[static_cast<size_t>(f)]);
              d["deviation"] = scene.wall_deviation[static_cast<size_t>(f)];
              out[Name(static_cast<WallFace>(f))] = d;
            }
            out["lip"] = mesh(scene.lip);
            return out;
          },
          "the settled fabric walls by face (vertices N x 3 in B, m; triangles facing into the "
          "bin; deviation: the largest distance of a node from its nominal plane, m) and the lip")
      .def_property_readonly(
          "trajectory",
          [](const PyEpisode& e) {
            const auto& t = e.ep().trajectory;
            std::vector<BladePlacement> placements;
            py::list primitive;
            for (const validator::TrajectoryStep& step : t) {
              placements.push_back(step.placement);
              primitive.append(Name(step.primitive));
            }
            py::dict d;
            d["pose"] = PoseRows(placements);
            d["extension"] = Extensions(placements);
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
            return ReplayDict(*e.ep().replay);
          },
          "the stored production replay's outcome, or None (generated with --no-replay)")
      .def("__repr__", [](const PyEpisode& e) {
        return "<stowsim.Episode " + std::to_string(e.ep().index) + " of " + e.dataset + ">";
      });

  m.def(
      "cost",
      [](const std::shared_ptr<PyEpisode>& e, const F64Array& pose, const F64Array& extension,
         const std::string& against, const py::object& strategy,
         int threads) { return CostAll(*e, pose, extension, against, strategy, threads); },
      py::arg("episode"), py::arg("pose"), py::arg("extension"), py::arg("against") = "true",
      py::arg("strategy") = py::none(), py::arg("threads") = 0,
      "C_total (cm) of one placement (pose: 7 numbers) or N (pose N x 7, extension N or one), "
      "with its per-element breakdown; the episode's cost field is built once and kept.");
}

}  // namespace stowsim::python
