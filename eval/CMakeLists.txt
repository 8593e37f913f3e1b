# Sources are globbed so that new files in eval/ and eval/internal/ join the module.
file(GLOB STOWSIM_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc)
stowsim_module(eval
  SOURCES ${STOWSIM_EVAL_SOURCES}
  DEPS stowsim::core stowsim::validator stowsim::generator)
