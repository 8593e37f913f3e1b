# io/'s suites: the readers and writers of every file format (the checksum
# trailer of io/framing/ too). They make their files with the generator
# (episodes, shards) and the simulator (scenes).
stowsim_glob_tests(DEPS stowsim::generator stowsim::io_framing)
