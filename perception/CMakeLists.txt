# Perception works from images alone: core and OpenCV, never sim.
stowsim_module(perception
  SOURCES backproject.cc field_of_view.cc internal/p2_mc_tables.cc internal/p2_wall_field.cc
          marching_cubes.cc observation.cc reconstruct.cc segmentation.cc tsdf.cc voxelize.cc
          wall_fit.cc
  DEPS stowsim::core stowsim::opencv)
