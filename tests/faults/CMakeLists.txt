# Faults (docs/reliability.md). The *_test.cc suites (writers on a full disk,
# killed writers, huge claims) call the libraries in-process and run in the
# release and the sanitizer jobs;
# those that need libtorch (a checkpoint on a full disk) live in tests/model/.
stowsim_glob_tests(DEPS stowsim::generator stowsim::io)
# kill_points_test links the fault shim in (fault_shim.cc, below): the writers
# it kills run inside it, instrumented in the sanitizer job.
if(TARGET faults_kill_points_test)
  target_sources(faults_kill_points_test PRIVATE fault_shim.cc)
  target_link_libraries(faults_kill_points_test PRIVATE ${CMAKE_DL_LIBS})
endif()

# The fault shim (fault_shim.cc): put in front of libc with LD_PRELOAD, it
# counts the calls by which a process changes files and kills the process at
# the n-th, or fails its writes with ENOSPC from the n-th on. Plain C++ with no
# stowsim code and no sanitizer (it is preloaded into the Release program).
add_library(stowsim_fault_shim SHARED fault_shim.cc)
target_link_libraries(stowsim_fault_shim PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(stowsim_fault_shim PRIVATE -Wall -Wextra -Werror)

# The seeded kill sweep of every command that writes (kill_sweep_cli.cc) runs
# the stowsim program and compares checkpoints (model/), so it is built where
# the program is: not in the sanitizer job, which builds neither. One process
# runs every writer (the inputs they share are made once): faults_kill_sweep
# with one kill point per writer in CI, faults_kill_sweep_slow with 20.
if(TARGET stowsim AND NOT "apps" IN_LIST STOWSIM_SKIP_TEST_DIRS)
  add_executable(faults_kill_sweep kill_sweep_cli.cc)
  target_link_libraries(faults_kill_sweep PRIVATE stowsim::model stowsim::io GTest::gtest GTest::gtest_main)
  target_compile_definitions(faults_kill_sweep PRIVATE
    STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}" STOWSIM_BINARY_DIR="${PROJECT_BINARY_DIR}"
    STOWSIM_FAULT_SHIM="$<TARGET_FILE:stowsim_fault_shim>")
  stowsim_target_options(faults_kill_sweep)
  add_dependencies(faults_kill_sweep stowsim stowsim_fault_shim)
  add_dependencies(stowsim_tests faults_kill_sweep)
  add_test(NAME faults_kill_sweep COMMAND faults_kill_sweep)
  # COST: started first (a clean build tree has no timings for CTest to order
  # by), so that its minute runs beside the short tests instead of after them.
  set_tests_properties(faults_kill_sweep PROPERTIES LABELS fault TIMEOUT 1200 COST 1000
                       ENVIRONMENT "STOWSIM_KILL_POINTS=1")
  if(STOWSIM_BUILD_SLOW_TESTS)
    add_test(NAME faults_kill_sweep_slow COMMAND faults_kill_sweep)
    set_tests_properties(faults_kill_sweep_slow PROPERTIES LABELS slow TIMEOUT 14400
                         ENVIRONMENT "STOWSIM_KILL_POINTS=20")
  endif()
endif()
