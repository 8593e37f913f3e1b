# Fixture: the project's table with one bad line, core may use sim (and sim
# may use core): a cycle the include check must refuse.
include(${CMAKE_CURRENT_LIST_DIR}/../../../cmake/StowsimModules.cmake)
set(STOWSIM_ALLOWED_DEPS_core sim)
