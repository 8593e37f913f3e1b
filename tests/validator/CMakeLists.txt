file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(t ${tests})
  stowsim_test(${t} DEPS stowsim::validator)
endforeach()
