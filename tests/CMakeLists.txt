add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(validator)
add_subdirectory(generator)
add_subdirectory(eval)
add_subdirectory(model)
add_subdirectory(apps)
# The Python package (python/): pytest with Debian's interpreter and pytest.
if(STOWSIM_BUILD_PYTHON)
  add_test(NAME python_stowsim_test
           COMMAND ${STOWSIM_PYTHON} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python/test_stowsim.py)
  set_tests_properties(python_stowsim_test PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;STOWSIM_BINARY=${CMAKE_BINARY_DIR}/apps/stowsim;STOWSIM_SOURCE_ROOT=${PROJECT_SOURCE_DIR}"
    TIMEOUT 600)
endif()
