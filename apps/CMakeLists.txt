add_executable(stowsim stowsim_main.cc)
target_link_libraries(stowsim PRIVATE stowsim::sim CLI11::CLI11)
stowsim_target_options(stowsim)
