stowsim_glob_tests(DEPS stowsim::eval)
