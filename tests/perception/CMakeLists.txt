stowsim_glob_tests(DEPS stowsim::perception stowsim::sim stowsim::generator)
