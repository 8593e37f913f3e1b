# model/: VulcanVoxel (libtorch). Depends on core and libtorch only (DESIGN.md §2);
# xxHash for the checkpoint checksum.
file(GLOB STOWSIM_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc)
stowsim_module(model
  SOURCES ${STOWSIM_MODEL_SOURCES}
  DEPS stowsim::core stowsim::torch PkgConfig::XXHASH Threads::Threads)
stowsim_unity_torch(stowsim_model 8)
