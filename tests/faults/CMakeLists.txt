# Faults (docs/reliability.md): writers on a full disk. The suites run in the
# release and the sanitizer jobs; those that need libtorch (a checkpoint on a
# full disk) live in tests/model/.
stowsim_glob_tests(DEPS stowsim::generator stowsim::io)
