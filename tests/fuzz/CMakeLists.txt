# tests/fuzz/: one fuzz target per reader of outside data (fuzz_target.h,
# docs/reliability.md). Each target's source <name>_fuzz.cc defines
# LLVMFuzzerTestOneInput; what it is linked with depends on the build:
#   - STOWSIM_FUZZ=ON (clang-14, with STOWSIM_SANITIZE=address,undefined): the
#     libFuzzer program fuzz_<name> (-fsanitize=fuzzer); every stowsim library
#     is instrumented for coverage (cmake/StowsimTargets.cmake). The target
#     stowsim_fuzzers builds them all.
#   - otherwise: fuzz_<name> is the target behind the plain driver
#     (driver_main.cc), and the test fuzz_<name>_corpus runs every seed of
#     corpus/<name>/ and every regression input of known/<name>/ through it once
#     (label "fuzz"), in the release and the sanitizer jobs alike.
# fuzz_make_corpus writes the seeds (make_corpus.cc).
set(STOWSIM_FUZZ_TARGETS_DEPS
    "shard=stowsim::io"
    "predictions=stowsim::io"
    "checkpoint=stowsim::model"
    "scene_config=stowsim::sim"
    "replay_config=stowsim::validator"
    "paper_production=stowsim::eval"
    "urdf=stowsim::sim"
    "mesh=stowsim::io_mesh"
    "depth_npy=stowsim::io"
    "rgbd_camera=stowsim::io")

add_library(stowsim_fuzz_support STATIC fuzz_target.cc)
target_link_libraries(stowsim_fuzz_support PUBLIC stowsim::core)
target_include_directories(stowsim_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
stowsim_target_options(stowsim_fuzz_support)
if(STOWSIM_FUZZ)
  add_custom_target(stowsim_fuzzers)
endif()

foreach(entry ${STOWSIM_FUZZ_TARGETS_DEPS})
  string(REPLACE "=" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 dep)
  set(target fuzz_${name})
  if(STOWSIM_FUZZ)
    add_executable(${target} ${name}_fuzz.cc)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    add_dependencies(stowsim_fuzzers ${target})
  elseif(target IN_LIST STOWSIM_SKIP_TESTS OR "fuzz" IN_LIST STOWSIM_SKIP_TEST_DIRS)
    add_executable(${target} EXCLUDE_FROM_ALL ${name}_fuzz.cc driver_main.cc)
  else()
    add_executable(${target} ${name}_fuzz.cc driver_main.cc)
    add_dependencies(stowsim_tests ${target})
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/known/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/known/${name})
    endif()
    add_test(NAME ${target}_corpus COMMAND ${target} ${inputs})
    set_tests_properties(${target}_corpus PROPERTIES LABELS "unit;fuzz")
  endif()
  target_link_libraries(${target} PRIVATE stowsim_fuzz_support ${dep})
  target_compile_definitions(${target} PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
  stowsim_target_options(${target})
endforeach()
target_link_libraries(fuzz_checkpoint PRIVATE stowsim::io_framing)

if(NOT STOWSIM_FUZZ)
  add_executable(fuzz_make_corpus EXCLUDE_FROM_ALL make_corpus.cc)
  target_link_libraries(fuzz_make_corpus PRIVATE stowsim::generator stowsim::model)
  target_compile_definitions(fuzz_make_corpus PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
  stowsim_target_options(fuzz_make_corpus)
endif()
