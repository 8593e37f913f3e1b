stowsim_module(generator
  SOURCES affordances.cc coco.cc dataset.cc episode_builder.cc generate.cc
          internal/content_hash.cc internal/field_table.cc internal/hdf5_file.cc
          internal/in_order_writer.cc internal/shard_schema.cc internal/stored_episode.cc
          perceive.cc predictions.cc production_policy.cc replay_frames.cc rgbd_view.cc
          teacher_cache.cc
  DEPS stowsim::core stowsim::sim stowsim::perception stowsim::validator stowsim::hdf5 PkgConfig::XXHASH)
