# Compile options for our own targets only: warnings are errors here, never
# for third-party code (which is included as SYSTEM).
function(stowsim_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Werror)
  if(STOWSIM_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${STOWSIM_SANITIZE} -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=${STOWSIM_SANITIZE})
  endif()
endfunction()

# stowsim_module(name SOURCES ... DEPS ...): one library per module,
# aliased as stowsim::<name>, public headers at the module root.
function(stowsim_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(stowsim_${name} STATIC ${ARG_SOURCES})
  add_library(stowsim::${name} ALIAS stowsim_${name})
  target_include_directories(stowsim_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(stowsim_${name} PUBLIC ${ARG_DEPS})
  stowsim_target_options(stowsim_${name})
endfunction()

# stowsim_test(path/to/x_test.cc DEPS ... [LABELS ...]): one GoogleTest file,
# registered with CTest through gtest_discover_tests.
function(stowsim_test source)
  cmake_parse_arguments(ARG "" "" "DEPS;LABELS" ${ARGN})
  get_filename_component(test_name ${source} NAME_WE)
  get_filename_component(dir ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  set(target ${dir}_${test_name})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}"
                                               STOWSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  stowsim_target_options(${target})
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${target} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

# stowsim_glob_tests(DEPS ... [SLOW name ...]): every *_test.cc in the calling
# directory; those named in SLOW get the "slow" label that CI skips.
function(stowsim_glob_tests)
  cmake_parse_arguments(ARG "" "" "DEPS;SLOW" ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  foreach(t ${tests})
    get_filename_component(name ${t} NAME_WE)
    if(name IN_LIST ARG_SLOW)
      stowsim_test(${t} DEPS ${ARG_DEPS} LABELS slow)
    else()
      stowsim_test(${t} DEPS ${ARG_DEPS})
    endif()
  endforeach()
endfunction()
