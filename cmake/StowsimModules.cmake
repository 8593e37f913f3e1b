# The module dependency table of DESIGN.md §2, the one place it is written
# down. Read by stowsim_check_module_dependencies() (what each module target
# links, cmake/StowsimTargets.cmake) and by the include check (what each
# module's sources and headers #include, cmake/StowsimIncludeCheck.cmake), at
# configure time and, in script mode (cmake -P), by the build's re-check and the
# include check's test (tests/cmake/).
#
# One line per module: STOWSIM_ALLOWED_DEPS_<module> lists the stowsim modules
# <module> may use; a module may always use itself. The direction is
# core <- io_mesh <- sim <- validator <- io <- generator <- eval; perception sits
# on core alone, model on core and io_framing (model: "never sim, so it builds on
# a machine with only libtorch"). io/ is one folder of three libraries: io_mesh
# (io/mesh/, meshes through assimp, which sim reads items with), io_framing
# (io/framing/, the checkpoint's checksum trailer) and io (every other format).
# A module's folder is its name with "_" read as "/" (model_plan is model/plan/,
# inside model/; a file belongs to the deepest module folder that holds it).
# The table must be acyclic (the include check asserts it). Third-party
# libraries (stowsim::opencv, stowsim::torch, Eigen, ...) are not modules and
# are not checked. The order of the lines does not matter. A new module is one
# line here (say set(STOWSIM_ALLOWED_DEPS_export core io)), plus its name
# in the lines of the modules that may use it.
set(STOWSIM_ALLOWED_DEPS_core "")
set(STOWSIM_ALLOWED_DEPS_io_mesh core)
set(STOWSIM_ALLOWED_DEPS_io_framing core)
set(STOWSIM_ALLOWED_DEPS_sim core io_mesh)
set(STOWSIM_ALLOWED_DEPS_perception core)
set(STOWSIM_ALLOWED_DEPS_validator core sim)
set(STOWSIM_ALLOWED_DEPS_io core sim validator io_mesh)
set(STOWSIM_ALLOWED_DEPS_generator core sim perception validator io)
set(STOWSIM_ALLOWED_DEPS_eval core validator io generator)
set(STOWSIM_ALLOWED_DEPS_model_plan core)
set(STOWSIM_ALLOWED_DEPS_model core model_plan io_framing)

# Every module of the table (from the STOWSIM_ALLOWED_DEPS_* lines above).
get_cmake_property(_stowsim_variables VARIABLES)
set(STOWSIM_CHECKED_MODULES "")
foreach(_stowsim_variable ${_stowsim_variables})
  if(_stowsim_variable MATCHES "^STOWSIM_ALLOWED_DEPS_(.+)$")
    list(APPEND STOWSIM_CHECKED_MODULES ${CMAKE_MATCH_1})
  endif()
endforeach()
unset(_stowsim_variables)
unset(_stowsim_variable)

# Includes that break the table today, each waived by name ("<file> -> <include>",
# the file relative to the source root) until the code moves; nothing else is.
# Every waived include is listed at configure time; a waiver whose include is
# gone fails the check, so the list only shrinks. A waiver cannot hide a cycle.
#  - eval -> sim: the report gallery renders its scenes with sim::Renderer and
#    sim::Scene's wall colours (eval/internal/gallery.cc); DESIGN.md §2 gives
#    eval core, validator and generator only (issue 36).
set(STOWSIM_INCLUDE_WAIVERS
    "eval/internal/gallery.cc -> sim/renderer.h"
    "eval/internal/gallery.cc -> sim/scene.h")
