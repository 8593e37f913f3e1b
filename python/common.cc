// The helpers both extensions share (python/common.h): the shipped blade,
// numpy conversions of poses and placements, and the strategy argument.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/share_dir.h"
#include "python/common.h"
#include "validator/static_cost.h"

namespace stowsim::python {

const BladeSpec& ShippedBlade() {
  static const BladeSpec blade = LoadBladeSpec(BladeUrdfPath());
  return blade;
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

validator::Strategy StrategyArg(const py::object& name, validator::Strategy fallback,
                                const std::string& where) {
  if (name.is_none()) return fallback;
  return Parse<validator::Strategy>(py::str(name), where, "strategy", NameCase::kAny);
}

std::vector<BladePlacement> Placements(const F64Array& poses, const F64Array& extensions,
                                       const std::string& where, bool* single_out) {
  const bool single = poses.ndim() == 1;
  if (!(poses.ndim() == 2 && poses.shape(1) == 7) && !(single && poses.shape(0) == 7)) {
    std::string shape = "(";
    for (py::ssize_t k = 0; k < poses.ndim(); ++k) {
      shape += (k ? ", " : "") + std::to_string(poses.shape(k));
    }
    ThrowInputError(where, "pose", "shape " + shape + ")",
                    "must be 7 numbers x y z qw qx qy qz, or N x 7");
  }
  if (single_out) *single_out = single;
  const py::ssize_t n = single ? 1 : poses.shape(0);
  if (extensions.size() != n && extensions.size() != 1) {
    ThrowInputError(where, "extension", std::to_string(extensions.size()) + " values",
                    "must be one value or one per pose (" + std::to_string(n) + ")");
  }
  std::vector<BladePlacement> placements(static_cast<size_t>(n));
  const double* p = poses.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    std::array<double, 7> a{};
    for (int k = 0; k < 7; ++k) {
      a[static_cast<size_t>(k)] = p[i * 7 + k];
      if (!std::isfinite(a[static_cast<size_t>(k)])) {
        ThrowInputError(where, "pose[" + std::to_string(i) + "]",
                        std::to_string(a[static_cast<size_t>(k)]), "must be finite numbers");
      }
    }
    const double qn = std::sqrt(a[3] * a[3] + a[4] * a[4] + a[5] * a[5] + a[6] * a[6]);
    if (std::abs(qn - 1.0) > 1e-3) {
      ThrowInputError(where, "pose[" + std::to_string(i) + "]", std::to_string(qn),
                      "quaternion must have unit norm");
    }
    const double b = extensions.data()[extensions.size() == 1 ? 0 : i];
    if (!(b >= 0) || !std::isfinite(b)) {
      ThrowInputError(where, "extension[" + std::to_string(i) + "]", std::to_string(b),
                      "must be a finite number >= 0");
    }
    placements[static_cast<size_t>(i)].X_BP = PoseFromArray(a);
    placements[static_cast<size_t>(i)].extension = b;
  }
  return placements;
}

py::array PoseRows(const std::vector<BladePlacement>& placements) {
  py::array_t<double> a({static_cast<py::ssize_t>(placements.size()), py::ssize_t{7}});
  for (size_t i = 0; i < placements.size(); ++i) {
    const auto p = PoseToArray(placements[i].X_BP);
    std::copy(p.begin(), p.end(), a.mutable_data() + 7 * i);
  }
  return a;
}

py::array Extensions(const std::vector<BladePlacement>& placements) {
  py::array_t<double> a(static_cast<py::ssize_t>(placements.size()));
  for (size_t i = 0; i < placements.size(); ++i) {
    a.mutable_at(static_cast<py::ssize_t>(i)) = placements[i].extension;
  }
  return a;
}

}  // namespace stowsim::python
