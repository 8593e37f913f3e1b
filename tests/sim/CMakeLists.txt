# sim's suites. The scene generator's check that a generated scene survives
# scene.json and back (scene_generator_test) reads and writes it with io/.
stowsim_glob_tests(DEPS stowsim::sim stowsim::io)
