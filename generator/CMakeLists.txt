# Sources are globbed so that new files in generator/ and generator/internal/ join the module.
file(GLOB STOWSIM_GENERATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc)
stowsim_module(generator
  SOURCES ${STOWSIM_GENERATOR_SOURCES}
  DEPS stowsim::core stowsim::sim stowsim::perception stowsim::validator stowsim::hdf5 PkgConfig::XXHASH)
