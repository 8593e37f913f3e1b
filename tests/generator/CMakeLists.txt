stowsim_glob_tests(DEPS stowsim::generator SLOW stress_test)
