# The Python package `stowsim` (pybind11 extension stowsim._core, docs/python.md),
# built into <build>/python/stowsim so that PYTHONPATH=<build>/python imports it.
# A shared module links the static module libraries it needs: those must be
# position-independent. The libtorch-bound model/ is not needed (the
# trainer's sample code is model_plan, which is libtorch-free).
set(STOWSIM_PYTHON_LIBS stowsim_core stowsim_io_mesh stowsim_sim stowsim_perception
    stowsim_validator stowsim_io stowsim_generator stowsim_eval stowsim_model_plan)
set_target_properties(${STOWSIM_PYTHON_LIBS} PROPERTIES POSITION_INDEPENDENT_CODE ON)
# models_bindings.cc is the libtorch-bound stowsim._models below, not part of _core.
pybind11_add_module(stowsim_python MODULE
  common.cc episode_bindings.cc prediction_bindings.cc run_bindings.cc sample_bindings.cc
  stowsim_python.cc)
set_target_properties(stowsim_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/stowsim)
target_link_libraries(stowsim_python PRIVATE stowsim::eval stowsim::generator stowsim::model_plan)
target_include_directories(stowsim_python PRIVATE ${PROJECT_SOURCE_DIR})
set(STOWSIM_PYTHON_PACKAGE stowsim/__init__.py stowsim/cli.py stowsim/models.py stowsim/torch.py)
list(TRANSFORM STOWSIM_PYTHON_PACKAGE PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
foreach(file ${STOWSIM_PYTHON_PACKAGE})
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${CMAKE_BINARY_DIR}/python/stowsim/${name} COPYONLY)
endforeach()
# stowsim._models (stowsim.models, docs/python.md "Models"): trained models on the
# CLI's own prediction code (apps/episode_predictor.cc, apps/method_inputs.cc); it
# links model/ and so libtorch, which _core does not.
set_target_properties(stowsim_model stowsim_io_framing PROPERTIES POSITION_INDEPENDENT_CODE ON)
pybind11_add_module(stowsim_models MODULE ${CMAKE_CURRENT_SOURCE_DIR}/models_bindings.cc
                    ${CMAKE_CURRENT_SOURCE_DIR}/common.cc
                    ${PROJECT_SOURCE_DIR}/apps/episode_predictor.cc
                    ${PROJECT_SOURCE_DIR}/apps/method_inputs.cc)
set_target_properties(stowsim_models PROPERTIES OUTPUT_NAME _models
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/stowsim)
target_link_libraries(stowsim_models PRIVATE stowsim::generator stowsim::model stowsim::opencv)
target_include_directories(stowsim_models PRIVATE ${PROJECT_SOURCE_DIR})
stowsim_target_options(stowsim_models)
install(TARGETS stowsim_python stowsim_models LIBRARY DESTINATION ${STOWSIM_PYTHON_INSTALL_DIR}/stowsim)
install(FILES ${STOWSIM_PYTHON_PACKAGE} DESTINATION ${STOWSIM_PYTHON_INSTALL_DIR}/stowsim)
stowsim_target_options(stowsim_python)
# The shipped blade, pod, item meshes, replay config and scene families, so an
# installed package runs without the source tree: StowsimRoot() (core/share_dir.h)
# finds <package>/stowsim/share from the extension's own path.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets ${PROJECT_SOURCE_DIR}/config
                  ${PROJECT_SOURCE_DIR}/scenes
        DESTINATION ${STOWSIM_PYTHON_INSTALL_DIR}/stowsim/share)
