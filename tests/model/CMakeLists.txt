# model tests; the pose test links perception for VoxelizeBlade (a test may).
stowsim_glob_tests(DEPS stowsim::model stowsim::perception SLOW overfit_test baselines_overfit_test student_overfit_test
                   UNITY 5)
