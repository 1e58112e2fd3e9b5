#!/usr/bin/env bash
# Builds the libFuzzer targets (Clang, ASan + UBSan) in their own build
# directory and runs each for SECONDS, two at a time.
#   core/fuzz/run-fuzzers.sh SECONDS [reader...]     readers: obj ply off stl
# Needs Debian's clang and libclang-rt-14-dev. Findings (crash-*, timeout-*,
# oom-*, leak-*) land in $BUILD/findings/<reader>/; copy each into
# core/tests/data/regressions/ with a name saying reader and cause.
set -euo pipefail

SECONDS_EACH=${1:?usage: run-fuzzers.sh SECONDS [obj|ply|off|stl ...]}
shift
READERS=("$@")
[ ${#READERS[@]} -eq 0 ] && READERS=(obj ply off stl)

HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BUILD=${BMD_FUZZ_BUILD:-$ROOT/build-fuzz}
JOBS=${BMD_FUZZ_JOBS:-2}

cmake -S "$ROOT" -B "$BUILD" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBMD_FUZZ=ON -DBMD_SANITIZE=ON -DBMD_BUILD_VIEWER=OFF -DBMD_BUILD_TESTS=OFF >/dev/null
cmake --build "$BUILD" -j2 --target $(printf 'fuzz_%s ' "${READERS[@]}")

# Seeds: hand-made ones and slices of the test meshes (core/fuzz/seeds), the
# assimp samples if installed, and the regressions found so far.
ASSIMP=/usr/share/assimp/models
seed() {  # reader, corpus dir
  local r=$1 dir=$2 up
  up=$(echo "$r" | tr a-z A-Z)
  mkdir -p "$dir"
  cp -n "$HERE/seeds/$r"/* "$dir"/ 2>/dev/null || true
  if [ -d "$ASSIMP" ]; then
    find "$ASSIMP/$up" "$ASSIMP/invalid" -maxdepth 1 -type f -size -64k \
      \( -iname "*.$r" -o -name formatDetection -o -name 'malformed*' -o -name OutOfMemory.off \) 2>/dev/null |
      while read -r f; do cp -n "$f" "$dir/assimp-$(basename "$f")"; done
  fi
  find "$ROOT/core/tests/data/regressions" -maxdepth 1 -type f -iname "*.$r" -exec cp -n {} "$dir"/ \; 2>/dev/null || true
}

run_one() {
  local r=$1 corpus=$BUILD/corpus/$1 out=$BUILD/findings/$1
  seed "$r" "$corpus"
  mkdir -p "$out"
  local rc=0
  "$BUILD/core/fuzz/fuzz_$r" "$corpus" -max_total_time="$SECONDS_EACH" -timeout=1 \
    -rss_limit_mb=1024 -malloc_limit_mb=1024 -max_len=16384 -print_final_stats=1 \
    -artifact_prefix="$out/" >"$BUILD/fuzz-$r.log" 2>&1 || rc=$?
  local execs rate
  execs=$(grep -E '^stat::number_of_executed_units' "$BUILD/fuzz-$r.log" | awk '{print $2}' || true)
  rate=$(grep -E '^stat::average_exec_per_sec' "$BUILD/fuzz-$r.log" | awk '{print $2}' || true)
  echo "fuzz_$r: exit $rc, ${execs:-?} executions (${rate:-?}/s, limit ${SECONDS_EACH}s)," \
       "corpus $(ls "$corpus" | wc -l), findings $(ls "$out" | wc -l)"
  return $rc
}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
status=0
pids=()
for r in "${READERS[@]}"; do
  run_one "$r" & pids+=($!)
  if [ ${#pids[@]} -ge "$JOBS" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
[ $status -eq 0 ] && echo "no findings" || echo "findings: see $BUILD/findings and $BUILD/fuzz-*.log"
exit $status
