# Sources are globbed so that new files in validator/ and validator/internal/ join the module.
file(GLOB STOWSIM_VALIDATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc)
stowsim_module(validator
  SOURCES ${STOWSIM_VALIDATOR_SOURCES}
  DEPS stowsim::core stowsim::sim)
