stowsim_module(sim
  SOURCES bullet_bodies.cc depth_noise.cc internal/gl_camera.cc internal/gl_context.cc
          internal/item_library.cc internal/settle.cc internal/spawner.cc internal/wall_bulge.cc
          pod.cc renderer.cc scene.cc scene_config.cc scene_generator.cc
  DEPS stowsim::core stowsim::io_mesh PkgConfig::BULLET PkgConfig::OSMESA stowsim::opencv
       Threads::Threads)
target_compile_definitions(stowsim_sim PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
