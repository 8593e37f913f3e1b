# The Python package `stowsim` (pybind11 extension stowsim._core, docs/python.md),
# built into <build>/python/stowsim so that PYTHONPATH=<build>/python imports it.
# A shared module links the static module libraries it needs: those must be
# position-independent (the libtorch-bound model/ is not needed, so not rebuilt).
set_target_properties(stowsim_core stowsim_sim stowsim_perception stowsim_validator
                      stowsim_generator PROPERTIES POSITION_INDEPENDENT_CODE ON)
pybind11_add_module(stowsim_python MODULE stowsim_python.cc)
set_target_properties(stowsim_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/stowsim)
target_link_libraries(stowsim_python PRIVATE stowsim::generator)
target_include_directories(stowsim_python PRIVATE ${PROJECT_SOURCE_DIR})
configure_file(stowsim/__init__.py ${CMAKE_BINARY_DIR}/python/stowsim/__init__.py COPYONLY)
install(TARGETS stowsim_python LIBRARY DESTINATION ${STOWSIM_PYTHON_INSTALL_DIR}/stowsim)
install(FILES stowsim/__init__.py DESTINATION ${STOWSIM_PYTHON_INSTALL_DIR}/stowsim)
stowsim_target_options(stowsim_python)
