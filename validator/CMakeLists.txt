stowsim_module(validator
  SOURCES agreement.cc dbscan.cc internal/blade_controller.cc internal/blade_plate.cc
          internal/element_field.cc internal/fabric_wall.cc internal/mesh_distance.cc
          internal/motion_profile.cc internal/replay_verdict.cc internal/replay_world.cc
          internal/sampled_sdf.cc metrics.cc replay.cc replay_config.cc scene_geometry.cc
          static_cost.cc trajectory.cc
  DEPS stowsim::core stowsim::sim)
