# Perception works from images alone: core and OpenCV, never sim.
file(GLOB STOWSIM_PERCEPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc)
stowsim_module(perception
  SOURCES ${STOWSIM_PERCEPTION_SOURCES}
  DEPS stowsim::core stowsim::opencv)
