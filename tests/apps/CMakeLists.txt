# End-to-end tests of the stowsim program itself (run as a subprocess).
stowsim_test(${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cc DEPS stowsim::core)
add_dependencies(apps_cli_test stowsim)
stowsim_test(${CMAKE_CURRENT_SOURCE_DIR}/predict_cli_test.cc DEPS stowsim::core stowsim::generator)
add_dependencies(apps_predict_cli_test stowsim)
