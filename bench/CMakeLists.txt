# Benchmarks print one JSON object per result (DESIGN.md §8).
add_executable(scene_bench scene_bench.cc)
target_link_libraries(scene_bench PRIVATE stowsim::sim benchmark::benchmark)
target_compile_definitions(scene_bench PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
stowsim_target_options(scene_bench)

add_executable(generator_bench generator_bench.cc)
target_link_libraries(generator_bench PRIVATE stowsim::generator)
target_compile_definitions(generator_bench PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
stowsim_target_options(generator_bench)

add_executable(validator_bench validator_bench.cc)
target_link_libraries(validator_bench PRIVATE stowsim::validator benchmark::benchmark)
target_compile_definitions(validator_bench PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
stowsim_target_options(validator_bench)
target_include_directories(scene_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(validator_bench PRIVATE ${PROJECT_SOURCE_DIR})

add_executable(perception_bench perception_bench.cc)
target_link_libraries(perception_bench PRIVATE stowsim::perception stowsim::sim)
target_compile_definitions(perception_bench PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
target_include_directories(perception_bench PRIVATE ${PROJECT_SOURCE_DIR})
stowsim_target_options(perception_bench)

add_executable(model_bench model_bench.cc)
target_link_libraries(model_bench PRIVATE stowsim::model)
target_include_directories(model_bench PRIVATE ${PROJECT_SOURCE_DIR})
stowsim_target_options(model_bench)

add_executable(replay_bench replay_bench.cc)
target_link_libraries(replay_bench PRIVATE stowsim::generator)
target_compile_definitions(replay_bench PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
target_include_directories(replay_bench PRIVATE ${PROJECT_SOURCE_DIR})
stowsim_target_options(replay_bench)
