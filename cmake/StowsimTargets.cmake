# Compile options for our own targets only: warnings are errors here, never
# for third-party code (which is included as SYSTEM).
# ON: the libFuzzer build of tests/fuzz/ (docs/reliability.md), with clang
# only: every stowsim target is instrumented for coverage
# (-fsanitize=fuzzer-no-link) and the fuzz targets link libFuzzer. Warnings
# stay warnings there (clang's differ from GCC's, which CI holds as errors).
# Off by default; CI runs the fuzz corpora through the plain driver instead.
option(STOWSIM_FUZZ "Build the libFuzzer programs of tests/fuzz (clang)" OFF)
if(STOWSIM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STOWSIM_FUZZ needs clang (CC=clang-14 CXX=clang++-14; "
          "apt-get install clang-14); the compiler is ${CMAKE_CXX_COMPILER_ID}")
endif()

function(stowsim_target_options target)
  if(STOWSIM_FUZZ)
    target_compile_options(${target} PRIVATE -Wall -Wextra -fsanitize=fuzzer-no-link)
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Werror)
  endif()
  if(STOWSIM_SANITIZE)
    # Every sanitizer report is fatal, so a finding fails its test instead of
    # scrolling past in the log (UBSan would otherwise print and carry on).
    # -Wno-maybe-uninitialized: with -fsanitize=address GCC 12 reports false
    # maybe-uninitialized warnings inside libstdc++ (std::regex's std::function
    # moves, from io/dataset.cc); GCC's manual warns that sanitizers raise
    # this warning's false-positive rate. The Release build keeps it an error.
    target_compile_options(${target} PRIVATE -fsanitize=${STOWSIM_SANITIZE}
                                             -fno-sanitize-recover=all -fno-omit-frame-pointer)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
    target_link_options(${target} PRIVATE -fsanitize=${STOWSIM_SANITIZE})
  endif()
endfunction()

# ON: the libtorch-bound targets (model/, the stowsim program and the model
# tests) compile as unity builds, a few sources per translation unit, so the
# libtorch headers (about 16 s per translation unit) are parsed a few times
# instead of once per source. The test command (scripts/test.sh) turns it on
# for CI's clean builds; it is off by default because one edited source then
# recompiles its whole batch.
option(STOWSIM_UNITY_TORCH "Unity-build the libtorch-bound targets" OFF)
function(stowsim_unity_torch target batch)
  if(STOWSIM_UNITY_TORCH)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch})
  endif()
endfunction()

# stowsim_module(name SOURCES ... DEPS ...): one library per module,
# aliased as stowsim::<name>, public headers at the module root.
# The rule for sources: every library and program names its sources (SOURCES,
# relative to its folder), so a new file joins a target by a line in that
# folder's CMakeLists.txt; only the test folders glob (stowsim_glob_tests below:
# every *_test.cc there is a test).
# ON: precompiled headers. Every module library but model/ (unity-built on
# libtorch) precompiles the Eigen and standard headers nearly all its sources
# include, and every test suite reuses one precompiled header of GoogleTest,
# gmock, Eigen and the standard library (stowsim_test_pch below): on the
# 2-core machine those headers took about 4 of a suite's 5.5 s of compiling
# (README, "What the test command checks"). A header listed here is seen by
# every source of the target, so a missing include goes unnoticed there; a
# build with -DSTOWSIM_PCH=OFF finds it.
option(STOWSIM_PCH "Precompile the common headers of the libraries and test suites" ON)
set(STOWSIM_PCH_HEADERS <Eigen/Dense> <Eigen/Geometry> <algorithm> <array> <cmath> <cstdint>
    <filesystem> <functional> <map> <memory> <sstream> <stdexcept> <string> <utility> <vector>)

function(stowsim_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(stowsim_${name} STATIC ${ARG_SOURCES})
  add_library(stowsim::${name} ALIAS stowsim_${name})
  target_include_directories(stowsim_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(stowsim_${name} PUBLIC ${ARG_DEPS})
  stowsim_target_options(stowsim_${name})
  list(LENGTH ARG_SOURCES sources)
  if(STOWSIM_PCH AND NOT name STREQUAL "model" AND sources GREATER 2)
    target_precompile_headers(stowsim_${name} PRIVATE ${STOWSIM_PCH_HEADERS})
  endif()
  set_property(GLOBAL APPEND PROPERTY STOWSIM_MODULES ${name})
endfunction()

# Which stowsim modules each module may link and include (DESIGN.md §2):
# STOWSIM_ALLOWED_DEPS_<module> and STOWSIM_CHECKED_MODULES.
include(StowsimModules)

# stowsim_check_module_dependencies(): fails the configure step if a module
# target links (PUBLIC, PRIVATE or INTERFACE) a stowsim module that the table
# above does not allow, or if a module made with stowsim_module() is missing
# from the table. Modules whose target does not exist (yet) are skipped. Call
# once, after every module's add_subdirectory().
function(stowsim_check_module_dependencies)
  get_property(made GLOBAL PROPERTY STOWSIM_MODULES)
  set(errors "")
  foreach(module ${made})
    if(NOT module IN_LIST STOWSIM_CHECKED_MODULES)
      string(APPEND errors "  stowsim_${module}: not in the dependency table; add it to "
             "STOWSIM_ALLOWED_DEPS_* in cmake/StowsimModules.cmake as DESIGN.md §2 says\n")
    endif()
  endforeach()
  foreach(module ${STOWSIM_CHECKED_MODULES})
    if(NOT TARGET stowsim_${module})
      continue()
    endif()
    get_target_property(direct stowsim_${module} LINK_LIBRARIES)
    get_target_property(interface stowsim_${module} INTERFACE_LINK_LIBRARIES)
    set(linked "")
    foreach(lib IN LISTS direct interface)
      # Entries may be aliases (stowsim::sim), real names (stowsim_sim) or
      # wrapped in generator expressions ($<LINK_ONLY:stowsim::sim>).
      string(REGEX MATCHALL "stowsim(::|_)[A-Za-z0-9_]+" names "${lib}")
      foreach(name ${names})
        string(REGEX REPLACE "^stowsim(::|_)" "" dep "${name}")
        if(dep IN_LIST STOWSIM_CHECKED_MODULES AND NOT dep STREQUAL module)
          list(APPEND linked ${dep})
        endif()
      endforeach()
    endforeach()
    list(REMOVE_DUPLICATES linked)
    foreach(dep ${linked})
      if(NOT dep IN_LIST STOWSIM_ALLOWED_DEPS_${module})
        string(REPLACE ";" ", " allowed "${STOWSIM_ALLOWED_DEPS_${module}}")
        if(allowed STREQUAL "")
          set(allowed "no other stowsim module")
        endif()
        string(APPEND errors "  stowsim_${module} links stowsim::${dep}; ${module}/ may depend on "
               "${allowed} only\n")
      endif()
    endforeach()
  endforeach()
  if(errors)
    message(FATAL_ERROR "Module dependency check (DESIGN.md §2) failed:\n${errors}"
            "An arrow that points the other way is a design bug: move the code, don't add "
            "the dependency.")
  endif()
endfunction()

# Test folders (tests/<dir>) whose suites are left out of this build tree: not
# built by default and not registered with CTest (their targets still exist, so
# add_dependencies on them keeps working). The sanitizer job in scripts/test.sh
# leaves out the libtorch-bound suites this way.
set(STOWSIM_SKIP_TEST_DIRS "" CACHE STRING "tests/ folders whose suites are not built or run")
set(STOWSIM_SKIP_TESTS "" CACHE STRING "test executables (e.g. eval_evaluate_test) not built or run")
# ON: one CTest test per test executable (all its TESTs in one process) instead
# of one per TEST through gtest_discover_tests. The sanitizer job uses it: under
# ASan every process start (loading Mesa, Bullet, OpenCV, HDF5 instrumented)
# costs about a CPU second, which per TEST would be several minutes.
option(STOWSIM_TEST_PER_EXECUTABLE "One CTest test per test executable" OFF)
# stowsim_tests builds every test that is not left out (and what it needs).
add_custom_target(stowsim_tests)

# The precompiled header every test suite reuses (STOWSIM_PCH): built once,
# with the suites' own options and definitions, so that GCC accepts it for
# each of them. Suites on libtorch (`deps` holding stowsim::model) do without:
# libtorch defines _GLIBCXX_USE_CXX11_ABI on their command line, for which GCC
# refuses the header (-Winvalid-pch, an error here).
function(stowsim_test_pch target deps)
  if(NOT STOWSIM_PCH OR "stowsim::model" IN_LIST deps)
    return()
  endif()
  if(NOT TARGET stowsim_test_pch)
    set(source ${PROJECT_BINARY_DIR}/stowsim_test_pch.cc)
    if(NOT EXISTS ${source})
      file(WRITE ${source} "// The translation unit stowsim_test_pch precompiles its headers for.\n")
    endif()
    add_library(stowsim_test_pch STATIC EXCLUDE_FROM_ALL ${source})
    target_link_libraries(stowsim_test_pch PRIVATE Eigen3::Eigen GTest::gtest)
    target_compile_definitions(stowsim_test_pch PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}"
                                                        STOWSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
    stowsim_target_options(stowsim_test_pch)
    target_precompile_headers(stowsim_test_pch PRIVATE <gtest/gtest.h> <gmock/gmock.h>
                              ${STOWSIM_PCH_HEADERS})
  endif()
  target_precompile_headers(${target} REUSE_FROM stowsim_test_pch)
endfunction()

# stowsim_test(path/to/x_test.cc ... DEPS ... [LABELS ...] [NAME target]): one
# test executable from one or more GoogleTest files (named after the first
# unless NAME is given), registered with CTest through gtest_discover_tests.
function(stowsim_test source)
  cmake_parse_arguments(ARG "" "NAME" "DEPS;LABELS" ${ARGN})
  set(sources ${source} ${ARG_UNPARSED_ARGUMENTS})
  get_filename_component(test_name ${source} NAME_WE)
  get_filename_component(dir ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  set(target ${dir}_${test_name})
  if(ARG_NAME)
    set(target ${ARG_NAME})
  endif()
  set(skipped FALSE)
  if(dir IN_LIST STOWSIM_SKIP_TEST_DIRS OR target IN_LIST STOWSIM_SKIP_TESTS)
    set(skipped TRUE)
  endif()
  if(skipped)
    add_executable(${target} EXCLUDE_FROM_ALL ${sources})  # still buildable by name
  else()
    add_executable(${target} ${sources})
    add_dependencies(stowsim_tests ${target})
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}"
                                               STOWSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  stowsim_target_options(${target})
  stowsim_test_pch(${target} "${ARG_DEPS}")
  if(skipped)
    return()
  endif()
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  if(STOWSIM_TEST_PER_EXECUTABLE)
    add_test(NAME ${target} COMMAND ${target})
    set_tests_properties(${target} PROPERTIES LABELS "${labels}")
  else()
    gtest_discover_tests(${target} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# stowsim_glob_tests(DEPS ... [SLOW name ...] [UNITY batch]): every *_test.cc in
# the calling directory; those named in SLOW get the "slow" label that CI
# skips, and are not even built with STOWSIM_BUILD_SLOW_TESTS=OFF
# (scripts/test.sh sets it unless STOWSIM_SLOW_TESTS=1: their libtorch and
# physics builds cost CI minutes). With UNITY and STOWSIM_UNITY_TORCH on, the
# fast ones form one executable <dir>_tests, unity-built `batch` files per
# translation unit (libtorch-bound suites: one link and a few header parses
# instead of one per file); otherwise one executable per file.
option(STOWSIM_BUILD_SLOW_TESTS "Build the tests labelled slow" ON)
function(stowsim_glob_tests)
  cmake_parse_arguments(ARG "" "UNITY" "DEPS;SLOW" ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  set(fast)
  foreach(t ${tests})
    get_filename_component(name ${t} NAME_WE)
    if(name IN_LIST ARG_SLOW)
      if(STOWSIM_BUILD_SLOW_TESTS)
        stowsim_test(${t} DEPS ${ARG_DEPS} LABELS slow)
      endif()
    elseif(ARG_UNITY AND STOWSIM_UNITY_TORCH)
      list(APPEND fast ${t})
    else()
      stowsim_test(${t} DEPS ${ARG_DEPS})
    endif()
  endforeach()
  if(fast)
    get_filename_component(dir ${CMAKE_CURRENT_SOURCE_DIR} NAME)
    stowsim_test(${fast} NAME ${dir}_tests DEPS ${ARG_DEPS})
    stowsim_unity_torch(${dir}_tests ${ARG_UNITY})
  endif()
endfunction()
