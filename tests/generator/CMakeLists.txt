stowsim_glob_tests(DEPS stowsim::generator SLOW stress_test policy_mix_slow_test)
