# Asset generators are Python (tools/make_assets.py); their outputs are committed.
# settle_probe: a development aid that settles scenes and prints timings.
add_executable(settle_probe settle_probe.cc)
target_link_libraries(settle_probe PRIVATE stowsim::sim)
stowsim_target_options(settle_probe)
# policy_probe: calibration aid for the production policy.
add_executable(policy_probe policy_probe.cc)
target_link_libraries(policy_probe PRIVATE stowsim::generator)
stowsim_target_options(policy_probe)
# iou_probe: where the reconstruction's occupancy misses and false hits are.
add_executable(iou_probe iou_probe.cc)
target_link_libraries(iou_probe PRIVATE stowsim::generator)
stowsim_target_options(iou_probe)
# calibration_probe: the production statistics of a family against the
# reconstruction, for several policy variants at once (docs/generating.md).
add_executable(calibration_probe calibration_probe.cc)
target_link_libraries(calibration_probe PRIVATE stowsim::generator)
stowsim_target_options(calibration_probe)
