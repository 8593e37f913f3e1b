#!/usr/bin/env bash
# The test command (README; CI runs exactly this through .ci/run):
#   1. installs what is missing (scripts/setup.sh);
#   2. checks the formatting of every tracked C++ file (scripts/check_format.sh),
#      first, because it takes seconds;
#   3. builds everything in Release (warnings are errors) in build/ and runs the
#      tests; tests labelled "slow" are neither built nor run unless
#      STOWSIM_SLOW_TESTS=1. The libtorch-bound targets are unity-built
#      (STOWSIM_UNITY_TORCH, cmake/StowsimTargets.cmake): on the 2-core machine
#      that cut model/, the stowsim program and the model tests from 425 s to
#      168 s of the clean build;
#   4. the sanitizer job: builds the test suites and the libraries they need
#      again in build-asan/ with AddressSanitizer + UndefinedBehaviorSanitizer at
#      -O1 with asserts on (Debug, no NDEBUG), and runs their fast tests. Any
#      sanitizer report fails its test. The tests/ folders in
#      STOWSIM_SANITIZER_SKIP (default "model;apps") and the three heaviest
#      suites (STOWSIM_SANITIZER_SKIP_TESTS, see below) are left out.
#      STOWSIM_SANITIZER_JOB=0 skips the job locally; CI always runs it.
# Each step prints how long it took.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}
LABELS=(-LE slow)
SLOW_BUILD=OFF  # the slow tests are not even built unless they run (CI minutes)
[ "${STOWSIM_SLOW_TESTS:-0}" = "1" ] && LABELS=() && SLOW_BUILD=ON

step_start=$SECONDS
step() {  # step NAME COMMAND...: runs the command and reports its wall time
  local name=$1 start=$SECONDS
  shift
  "$@"
  echo "test.sh: $name took $((SECONDS - start)) s"
}

step setup bash scripts/setup.sh
step format-check bash scripts/check_format.sh

step release-build sh -c "cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DSTOWSIM_UNITY_TORCH=ON -DSTOWSIM_BUILD_SLOW_TESTS=$SLOW_BUILD > /dev/null &&
  cmake --build build -j $JOBS"
step release-tests ctest --test-dir build --output-on-failure -j "$JOBS" "${LABELS[@]}"

if [ "${STOWSIM_SANITIZER_JOB:-1}" != "0" ]; then
  # Sanitizer options; exported before the build because gtest_discover_tests
  # runs each test binary (--gtest_list_tests) at build time. Leak reports from
  # third-party libraries are suppressed one by one, each with its reason, in
  # scripts/lsan.supp; reports from our code are never suppressed.
  export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:halt_on_error=1:abort_on_error=0"
  export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  # -O1: at -O0 the physics and perception tests run several times slower
  # under ASan; -O1 keeps line-accurate reports. -g1 (line tables only) is
  # enough for symbolized stack traces and compiles and links faster than -g.
  # One CTest test per test executable (STOWSIM_TEST_PER_EXECUTABLE): ASan
  # makes each process start cost about a CPU second.
  # Only the test suites are built (target stowsim_tests: no bench/, tools/,
  # no Python package, whose extension could not load the ASan runtime),
  # without the tests/ folders in STOWSIM_SANITIZER_SKIP: by default model/
  # and apps/, whose libtorch-bound builds (model/, the stowsim program) would
  # take most of the job's time while their heavy lifting runs inside
  # uninstrumented libtorch.
  SKIP=${STOWSIM_SANITIZER_SKIP-model;apps}
  # Not built either (STOWSIM_SANITIZER_SKIP_TESTS, test executables): the four
  # heaviest suites under ASan, in CPU seconds: eval_evaluate_test 394,
  # eval_calibration_dataset_test 188 (2026-12-25; it generates 8 episodes
  # with perception and replay), affordances_test 169 and
  # production_policy_test 103 (generate_test and dataset_test run the same
  # generation, affordance and policy code; the calibration rules run in
  # eval_calibration_test; the rest of the run takes about 370 in all). They run
  # in the release job.
  # fuzz_checkpoint (its corpus run, tests/fuzz) links model/ and libtorch,
  # whose sanitized build alone would add minutes; it runs in the release job,
  # and its libFuzzer build is instrumented (scripts/fuzz.sh).
  SKIP_TESTS=${STOWSIM_SANITIZER_SKIP_TESTS-eval_evaluate_test;eval_calibration_dataset_test;generator_affordances_test;generator_production_policy_test;fuzz_checkpoint}
  step sanitizer-build sh -c "cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug \
    '-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1' '-DCMAKE_C_FLAGS_DEBUG=-O1 -g1' \
    -DSTOWSIM_SANITIZE=address,undefined -DSTOWSIM_BUILD_BENCH=OFF -DSTOWSIM_BUILD_PYTHON=OFF \
    -DSTOWSIM_BUILD_SLOW_TESTS=$SLOW_BUILD \
    '-DSTOWSIM_SKIP_TEST_DIRS=$SKIP' '-DSTOWSIM_SKIP_TESTS=$SKIP_TESTS' \
    -DSTOWSIM_TEST_PER_EXECUTABLE=ON > /dev/null &&
    cmake --build build-asan -j $JOBS --target stowsim_tests"
  # STOWSIM_SANITIZER_EXCLUDE: a ctest -E regex of further tests to leave out.
  EXCLUDE=${STOWSIM_SANITIZER_EXCLUDE-}
  EXCLUDE_ARGS=()
  [ -n "$EXCLUDE" ] && EXCLUDE_ARGS=(-E "$EXCLUDE")
  # The scene-family property tests run 50 seeds per family in the release run
  # and 10 here (STOWSIM_TEST_SEEDS): the same code, a fifth of the physics.
  step sanitizer-tests env STOWSIM_TEST_SEEDS="${STOWSIM_SANITIZER_SEEDS:-10}" \
    ctest --test-dir build-asan --output-on-failure -j "$JOBS" \
    --timeout 1200 "${LABELS[@]}" "${EXCLUDE_ARGS[@]}"
fi
echo "test.sh: all steps passed in $((SECONDS - step_start)) s"
