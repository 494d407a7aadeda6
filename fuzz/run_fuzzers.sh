#!/usr/bin/env bash
# Runs the fuzz targets of a build made with -DISOMATCH_FUZZ=ON, each for a bounded time on its
# corpus, and fails if any of them finds something.
#
#   fuzz/run_fuzzers.sh <build folder> [seconds per target] [target ...]
#
# seconds: default $ISOMATCH_FUZZ_SECONDS, else 30. targets: off ply obj stl xyz compressed isod csv
# (default: all). $ISOMATCH_FUZZ_JOBS targets run at a time (default 1), each on one core.
# Each target keeps the inputs it finds in <build>/fuzz/corpus/<target> (reused by the next run)
# and starts from it and from the generated seeds <build>/fuzz/seeds/<target>. A crashing input
# is saved as <build>/fuzz/artifacts/<target>/crash-<sha1> (or leak-, oom-, timeout-); replay it
# with  <build>/fuzz/fuzz_<target> <that file>.
set -euo pipefail
if [[ $# -lt 1 ]]; then
  echo "usage: $0 <build folder> [seconds per target] [target ...]" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
seconds=${2:-${ISOMATCH_FUZZ_SECONDS:-30}}
shift $(($# >= 2 ? 2 : 1))
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(off ply obj stl xyz compressed isod csv)
jobs=${ISOMATCH_FUZZ_JOBS:-1}
dictionaries=$(cd "$(dirname "$0")" && pwd)/dict

# Any sanitizer report ends the run with an error; libFuzzer then saves the input.
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:print_stacktrace=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

for target in "${targets[@]}"; do
  [[ -x $build/fuzz/fuzz_$target ]] || { echo "$build/fuzz/fuzz_$target is missing (build with -DISOMATCH_FUZZ=ON)" >&2; exit 2; }
done

# One target: its exit status goes to <log>.status.
fuzz_one() {
  local target=$1 corpus=$build/fuzz/corpus/$1 artifacts=$build/fuzz/artifacts/$1 log=$build/fuzz/logs/$1.log
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  local dictionary=()
  [[ -f $dictionaries/$target.dict ]] && dictionary=(-dict="$dictionaries/$target.dict")
  # -rss_limit_mb / -malloc_limit_mb: a reader must not allocate for a size a small file only
  # declares; -timeout: nor loop on one input; -max_len: room for the seeds and a few more faces.
  local status=0
  "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 \
    -max_len=16384 -print_final_stats=1 -artifact_prefix="$artifacts/" "${dictionary[@]}" \
    "$corpus" "$build/fuzz/seeds/$target" >"$log" 2>&1 || status=$?
  echo "$status" >"$log.status"
}

running=0
for target in "${targets[@]}"; do
  if [[ $running -ge $jobs ]]; then
    wait -n || true
    running=$((running - 1))
  fi
  fuzz_one "$target" &
  running=$((running + 1))
done
wait

failed=()
printf '%-12s %12s %10s %8s %s\n' target executions exec/s corpus result
for target in "${targets[@]}"; do
  log=$build/fuzz/logs/$target.log
  status=$(cat "$log.status")
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  units=$(find "$build/fuzz/corpus/$target" -type f | wc -l)
  result=ok
  if [[ $status -ne 0 ]]; then
    result="FINDING (exit $status, log $log)"
    failed+=("$target")
  fi
  printf '%-12s %12s %10s %8s %s\n' "$target" "${executions:-?}" "${rate:-?}" "$units" "$result"
done
if [[ ${#failed[@]} -gt 0 ]]; then
  for target in "${failed[@]}"; do
    echo "---- fuzz_$target: end of $build/fuzz/logs/$target.log" >&2
    tail -n 60 "$build/fuzz/logs/$target.log" >&2
  done
  echo "fuzzing found problems in: ${failed[*]} (inputs in $build/fuzz/artifacts/)" >&2
  exit 1
fi
