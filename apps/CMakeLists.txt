# The order of the sources is the unity batches' order (stowsim_unity_torch).
add_executable(stowsim
  calibrate_command.cc coco_command.cc dataset_commands.cc demo_command.cc distill_command.cc
  episode_predictor.cc evaluate_command.cc method_inputs.cc model_commands.cc output_path.cc
  replay_command.cc scene_command.cc stowsim_main.cc training_plot.cc)
target_link_libraries(stowsim PRIVATE stowsim::eval stowsim::generator stowsim::model stowsim::opencv CLI11::CLI11)
target_include_directories(stowsim PRIVATE ${PROJECT_SOURCE_DIR})
stowsim_target_options(stowsim)
stowsim_unity_torch(stowsim 5)
# `cmake --install`: the CLI in <prefix>/bin and its data in <prefix>/share/stowsim, where
# StowsimRoot() (core/share_dir.h) finds it from the installed binary.
include(GNUInstallDirs)
install(TARGETS stowsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets ${PROJECT_SOURCE_DIR}/config
                  ${PROJECT_SOURCE_DIR}/scenes
        DESTINATION ${CMAKE_INSTALL_DATADIR}/stowsim)
