# End-to-end tests of the stowsim program itself (run as a subprocess).
# cli_test rewrites shard attributes (generator, HDF5) to make a dataset of another data version.
stowsim_test(${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cc DEPS stowsim::core stowsim::generator)
add_dependencies(apps_cli_test stowsim)
# `stowsim evaluate` end to end; writes its prediction files with the generator library.
stowsim_test(${CMAKE_CURRENT_SOURCE_DIR}/evaluate_cli_test.cc DEPS stowsim::generator)
add_dependencies(apps_evaluate_cli_test stowsim)
# `stowsim calibrate` end to end: a tiny default dataset, good, failing and refused runs.
stowsim_test(${CMAKE_CURRENT_SOURCE_DIR}/calibrate_cli_test.cc DEPS stowsim::generator)
add_dependencies(apps_calibrate_cli_test stowsim)
# `stowsim predict` end to end: a tiny dataset, a 1-epoch model, good and refused runs.
stowsim_test(${CMAKE_CURRENT_SOURCE_DIR}/predict_cli_test.cc DEPS stowsim::core stowsim::generator)
add_dependencies(apps_predict_cli_test stowsim)
# replay_cli_test reads shard summaries and writes raw prediction files (generator).
stowsim_test(${CMAKE_CURRENT_SOURCE_DIR}/replay_cli_test.cc DEPS stowsim::generator)
add_dependencies(apps_replay_cli_test stowsim)
# `stowsim train` over 2 processes on loopback; loads checkpoints (model).
stowsim_test(${CMAKE_CURRENT_SOURCE_DIR}/train_distributed_test.cc DEPS stowsim::model)
add_dependencies(apps_train_distributed_test stowsim)
# `stowsim export-coco` end to end: a tiny dataset exported, refused directories.
stowsim_test(${CMAKE_CURRENT_SOURCE_DIR}/coco_cli_test.cc DEPS stowsim::generator)
add_dependencies(apps_coco_cli_test stowsim)
