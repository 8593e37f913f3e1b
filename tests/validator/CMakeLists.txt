stowsim_glob_tests(DEPS stowsim::validator SLOW replay_slow_test)
