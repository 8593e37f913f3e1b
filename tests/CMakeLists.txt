# The one place that globs: in each tests/<module>/ folder stowsim_glob_tests
# (cmake/StowsimTargets.cmake) makes every *_test.cc a test; the libraries and
# programs name their sources. A suite should include only the module under
# test, what that module may use (cmake/StowsimModules.cmake) and tests/testing/;
# the include check does not enforce it here (perception's suites render with
# sim, model's voxelize with perception, eval's calibration test reads a sim
# scene config).
add_subdirectory(cmake)
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(validator)
add_subdirectory(io)
add_subdirectory(generator)
add_subdirectory(eval)
add_subdirectory(model)
add_subdirectory(apps)
add_subdirectory(fuzz)
add_subdirectory(faults)
# The Python package (python/): pytest with the package's interpreter
# (Python3_EXECUTABLE, by default Debian's: the top-level CMakeLists.txt).
if(STOWSIM_BUILD_PYTHON)
  # The C++ trainer's first rows of an epoch, for the VoxelDataset comparison.
  add_executable(python_trainer_batches python/trainer_batches.cc
                 ${PROJECT_SOURCE_DIR}/apps/method_inputs.cc)
  target_link_libraries(python_trainer_batches PRIVATE stowsim::generator stowsim::model)
  target_include_directories(python_trainer_batches PRIVATE ${PROJECT_SOURCE_DIR})
  stowsim_target_options(python_trainer_batches)
  add_dependencies(stowsim_tests python_trainer_batches stowsim_python stowsim)
  add_test(NAME python_stowsim_test
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python/test_stowsim.py)
  set_tests_properties(python_stowsim_test PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;STOWSIM_BINARY=${CMAKE_BINARY_DIR}/apps/stowsim;STOWSIM_SOURCE_ROOT=${PROJECT_SOURCE_DIR};STOWSIM_TRAINER_BATCHES=$<TARGET_FILE:python_trainer_batches>;STOWSIM_BUILD_DIR=${CMAKE_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND}"
    TIMEOUT 900)
  # The wheel built with pip and installed into a fresh venv (scripts/wheel_check.sh):
  # a Release build of its own in build-wheel/, so slow.
  if(STOWSIM_BUILD_SLOW_TESTS)
    add_test(NAME python_wheel_slow_test COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/wheel_check.sh)
    set_tests_properties(python_wheel_slow_test PROPERTIES LABELS slow TIMEOUT 3600
      ENVIRONMENT "STOWSIM_WHEEL_BUILD=${CMAKE_BINARY_DIR}/wheel-build")
  endif()
endif()
# scripts/paper_scale.sh at 1/100 of its episodes, twice, and its hash check
# (tests/scripts/paper_scale_test.sh): minutes, so slow.
if(STOWSIM_BUILD_SLOW_TESTS)
  add_test(NAME paper_scale_tiny_slow_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/paper_scale_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(paper_scale_tiny_slow_test PROPERTIES LABELS slow TIMEOUT 3600)
endif()
