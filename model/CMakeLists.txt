# model/: VulcanVoxel (libtorch). Depends on core, io/framing/ (the checkpoint
# file's checksum trailer) and libtorch only (DESIGN.md §2); xxHash for the
# parameter digest of data-parallel runs.
# model/plan/: what the trainer feeds a network, without libtorch (the sample
# type and its sources, the split, the epoch plan, the masked voxel input), a
# library of its own so that the Python package gives the trainer's samples
# from the same code.
stowsim_module(model_plan SOURCES plan/epoch_plan.cc DEPS stowsim::core)
# The order of the sources is the unity batches' order (stowsim_unity_torch).
stowsim_module(model
  SOURCES batch.cc checkpoint.cc distributed.cc flow_matching.cc flow_nets.cc heap.cc
          internal/batch_loader.cc internal/init.cc lifting.cc loss.cc method.cc pose_codec.cc
          pose_extraction.cc precision.cc predictor.cc schedule.cc student.cc trainer.cc vulcan_voxel.cc
  DEPS stowsim::core stowsim::model_plan stowsim::io_framing stowsim::torch PkgConfig::XXHASH
       Threads::Threads)
stowsim_unity_torch(stowsim_model 8)
# Data-parallel training (model/distributed.h) uses libtorch's c10d Gloo
# process group, whose headers include Gloo's (Debian libgloo-dev). Without
# them stowsim trains in one process and --world-size > 1 is refused.
# Gloo headers that came with the libtorch found (a PyTorch installation)
# first: they must match the Gloo that libtorch was built with.
find_path(STOWSIM_GLOO_INCLUDE_DIR gloo/config.h HINTS ${TORCH_INCLUDE_DIRS})
if(STOWSIM_GLOO_INCLUDE_DIR)
  target_compile_definitions(stowsim_model PRIVATE STOWSIM_HAVE_GLOO USE_C10D_GLOO)
  target_include_directories(stowsim_model PRIVATE ${STOWSIM_GLOO_INCLUDE_DIR})
else()
  message(STATUS "Gloo headers not found (apt-get install libgloo-dev): training runs in one process only")
endif()
