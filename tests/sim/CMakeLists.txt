# Tests listed in SLOW_TESTS carry the "slow" label, which CI skips
# (ctest -LE slow); everything else is labelled "unit".
set(SLOW_TESTS)
file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(t ${tests})
  get_filename_component(name ${t} NAME_WE)
  if(name IN_LIST SLOW_TESTS)
    stowsim_test(${t} DEPS stowsim::sim LABELS slow)
  else()
    stowsim_test(${t} DEPS stowsim::sim)
  endif()
endforeach()
