stowsim_module(generator
  SOURCES affordances.cc episode_builder.cc generate.cc internal/in_order_writer.cc perceive.cc
          production_policy.cc replay_frames.cc
  DEPS stowsim::core stowsim::sim stowsim::perception stowsim::validator stowsim::io)
