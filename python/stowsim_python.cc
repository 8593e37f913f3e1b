// The `stowsim._core` extension (pybind11): datasets, episodes, the static
// cost, replay, predictions, evaluation, generation and the trainer's samples
// from Python, on the same C++ as the CLI (docs/python.md). The bindings live
// in the *_bindings.cc files; this one makes the module and its exception.
#include "core/errors.h"
#include "core/share_dir.h"
#include "python/common.h"
#include "sim/scene_config.h"

namespace py = pybind11;

PYBIND11_MODULE(_core, module) {
  using namespace stowsim::python;
  py::module_& m = module;
  m.doc() = "stowsim's C++ core; see docs/python.md";
  static py::exception<stowsim::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const stowsim::InputError& e) {
      input_error(e.what());
    }
  });
  m.def("root", &stowsim::StowsimRoot,
        "The directory blade, pod, configs and scene families are read from (STOWSIM_ROOT, "
        "else the package's share/ or the source tree it was built from).");
  BindEpisodes(m);
  BindRuns(m);
  BindPredictions(m);
  BindSamples(m);
}
