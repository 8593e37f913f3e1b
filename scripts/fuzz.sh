#!/usr/bin/env bash
# The libFuzzer build and runs of tests/fuzz/ (docs/reliability.md).
#
#   scripts/fuzz.sh build               configures and builds build-fuzz/ with
#                                       clang-14, ASan + UBSan and libFuzzer
#                                       (STOWSIM_FUZZ=ON); installs clang-14
#                                       and libclang-rt-14-dev when missing
#   scripts/fuzz.sh run TARGET [SECONDS] [--keep-going]
#                                       fuzzes one target (default 600 s);
#                                       --keep-going: libFuzzer's fork mode,
#                                       which records each finding and goes on
#                                       (for the HDF5 readers, whose library
#                                       crashes on damaged files: see
#                                       docs/reliability.md)
#   scripts/fuzz.sh all [SECONDS]        fuzzes every target in turn
#   scripts/fuzz.sh list                 the targets
#
# A run starts from the seeds in tests/fuzz/corpus/TARGET (read only) and the
# inputs earlier runs found (build-fuzz/corpus/TARGET, where new ones go), with
# tests/fuzz/dict/TARGET.dict where there is one, and prints libFuzzer's final
# stats (-print_final_stats=1: executions, exec/s, coverage, peak RSS). A
# finding is written to build-fuzz/findings/TARGET/ (crash-*, leak-*, oom-*,
# timeout-*); keep it as a regression input in tests/fuzz/known/TARGET/ once
# fixed, where fuzz_TARGET_corpus runs it in CI.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${STOWSIM_FUZZ_BUILD:-build-fuzz}
TARGETS=(shard predictions checkpoint scene_config replay_config paper_production urdf mesh
         depth_npy rgbd_camera)

build() {
  # clang-14 and its libFuzzer runtime: not needed by the rest of stowsim, so
  # installed here (scripts/setup.sh installs the rest).
  local missing=()
  for p in clang-14 libclang-rt-14-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    echo "fuzz.sh: installing ${missing[*]}"
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
  bash scripts/setup.sh
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSTOWSIM_FUZZ=ON -DSTOWSIM_SANITIZE=address,undefined -DSTOWSIM_BUILD_PYTHON=OFF \
    -DSTOWSIM_BUILD_BENCH=OFF -DSTOWSIM_UNITY_TORCH=ON > /dev/null
  cmake --build "$BUILD" --target stowsim_fuzzers
}

run() {
  local target=$1 seconds=${2:-600} mode=()
  [[ ${3:-} == --keep-going ]] && mode=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  [[ " ${TARGETS[*]} " == *" $target "* ]] || { echo "fuzz.sh: no target $target (fuzz.sh list)" >&2; exit 2; }
  local work=$BUILD/corpus/$target findings=$BUILD/findings/$target
  mkdir -p "$work" "$findings"
  local dict=()
  [[ -f tests/fuzz/dict/$target.dict ]] && dict=(-dict=tests/fuzz/dict/$target.dict)
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1} \
  LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0} \
  UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
    "$BUILD/tests/fuzz/fuzz_$target" -max_total_time="$seconds" -print_final_stats=1 \
      -timeout=30 -rss_limit_mb=2048 -artifact_prefix="$findings/" "${dict[@]}" "${mode[@]}" \
      "$work" "tests/fuzz/corpus/$target"
}

case ${1:-} in
  build) build ;;
  run) shift; run "$@" ;;
  all) for t in "${TARGETS[@]}"; do run "$t" "${2:-600}"; done ;;
  list) printf '%s\n' "${TARGETS[@]}" ;;
  *) sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
