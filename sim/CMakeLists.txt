# Sources are globbed so that new files in sim/ and sim/internal/ join the module.
file(GLOB STOWSIM_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc)
stowsim_module(sim
  SOURCES ${STOWSIM_SIM_SOURCES}
  DEPS stowsim::core PkgConfig::BULLET PkgConfig::OSMESA assimp::assimp stowsim::opencv
       Threads::Threads)
target_compile_definitions(stowsim_sim PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
