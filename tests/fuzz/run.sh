#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ into build-fuzz/, runs each over its regression
# inputs (tests/fuzz/regressions/<target>/), then fuzzes each for SECONDS_PER_TARGET seconds
# (default 30) from its seeds (tests/fuzz/seeds/<target>/, plus pieces of real recordings
# when ../shared/datasets is there). Prints the executions per target; fails on any crash,
# leak, timeout or sanitizer report. FUZZ_JOBS targets run at once (default: one per core).
#   tests/fuzz/run.sh [SECONDS_PER_TARGET]
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-30}
jobs=$(nproc)
parallel=${FUZZ_JOBS:-$jobs}
started=$SECONDS

nice cmake -S tests/fuzz -B build-fuzz > /dev/null
nice cmake --build build-fuzz -j "$jobs"

targets=()
for source in tests/fuzz/fuzz_*.cpp; do
  name=$(basename "$source" .cpp)
  targets+=("${name#fuzz_}")
done

# Everything a run makes (corpus, dataset pieces, logs, crash inputs) lives here, outside the
# project; it is removed after a clean run and kept for inspection after a failing one.
work=$(mktemp -d /tmp/pdrd-fuzz.XXXXXX)
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}

# Inputs longer than any seed are rarely worth their time. calibration: the JSON tree is
# copied and dumped recursively, so nesting deep enough to overflow the stack is refused
# before the parse (protocol::json_depth_at_most in server/rest_api.cpp), not here.
max_len() {
  case "$1" in
    calibration) echo 4096 ;;
    *) echo 8192 ;;
  esac
}

# Tokens of the input's language for the mutations (tests/fuzz/dicts/).
dict() {
  case "$1" in
    recording_file|tyrex_attitude|oxford_steps|mode_labels|hyperimu|config) echo tests/fuzz/dicts/text.dict ;;
    *) echo tests/fuzz/dicts/json.dict ;;
  esac
}

# Options of every run; -max_len is given to fuzzing only, as it would cut a regression input.
options() {
  echo "-timeout=10 -artifact_prefix=$work/$1/"
}

# A report can come without a crash exit (a sanitizer that only prints); either fails.
reported() {
  grep -q -E 'ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error:|fuzz invariant broken' "$1"
}

# Pieces of real recordings: the first few KB of some files, as the readers' seeds. Copied
# into $work only: the datasets are never copied into the project.
datasets=${PDR_DATASETS:-../shared/datasets}
cut_datasets() {
  local target=$1 out=$work/$1/datasets i=0
  mkdir -p "$out"
  case "$target" in
    recording_file)
      for f in $(ls "$datasets"/ipin2023-track3/*.txt 2> /dev/null | head -2) \
               $(ls "$datasets"/ms-indoor-site1/*/*.txt 2> /dev/null | head -2); do
        head -c 8192 "$f" > "$out/$((i++)).txt"
      done ;;
    tyrex_attitude)
      for d in $(ls -d "$datasets"/tyrex-attitude/*_Nexus5_* 2> /dev/null | head -2); do
        { printf '%s' "$(basename "$d")"
          for f in accelerometer.txt gyroscope-calibrated.txt magnetometer.txt groundtruth.csv record.properties; do
            printf '\0'; head -c 1536 "$d/$f" 2> /dev/null || true
          done; } > "$out/$((i++))"
      done ;;
    oxford_steps)
      for d in $(ls -d "$datasets"/oxford-steps/*_*_* 2> /dev/null | head -2); do
        { printf '%s' "$(basename "$d")"
          for f in accelerometer.csv stepcounter.csv metadata.txt; do
            printf '\0'; head -c 2048 "$d/$f" 2> /dev/null || true
          done; } > "$out/$((i++))"
      done ;;
  esac
}

for t in "${targets[@]}"; do mkdir -p "$work/$t/corpus"; done
if [ -d "$datasets" ]; then
  for t in "${targets[@]}"; do cut_datasets "$t"; done
else
  echo "fuzz: $datasets not found: seeding from tests/fuzz/seeds only"
fi

failed=()
broken=()  # targets whose regressions fail: fuzzed without them, to find other bugs meanwhile

# 1. Regressions: every saved input, run once, before any fuzzing.
for t in "${targets[@]}"; do
  dir=tests/fuzz/regressions/$t
  [ -n "$(ls -A "$dir" 2> /dev/null)" ] || continue
  # shellcheck disable=SC2046  # options are words
  if ! build-fuzz/fuzz_$t $(options "$t") "$dir"/* > "$work/$t/regressions.log" 2>&1 ||
     reported "$work/$t/regressions.log"; then
    echo "fuzz: $t: a regression input fails (log: $work/$t/regressions.log)"
    failed+=("$t (regression)")
    broken+=("$t")
  else
    echo "fuzz: $t: $(ls "$dir" | wc -l) regression inputs pass"
  fi
done

# 2. Fuzzing, $parallel targets at a time.
fuzz_one() {
  local t=$1 corpora=("$work/$1/corpus" "tests/fuzz/seeds/$1")
  # Past crashes, once fixed, are good starting points for finding their neighbours.
  local extras=("$work/$t/datasets")
  [[ " ${broken[*]} " == *" $t "* ]] || extras+=("tests/fuzz/regressions/$t")
  for extra in "${extras[@]}"; do
    [ -n "$(ls -A "$extra" 2> /dev/null)" ] && corpora+=("$extra")
  done
  local rc=0
  # shellcheck disable=SC2046
  nice build-fuzz/fuzz_$t $(options "$t") -max_len="$(max_len "$t")" -dict="$(dict "$t")" -max_total_time="$seconds" \
    -print_final_stats=1 "${corpora[@]}" > "$work/$t/fuzz.log" 2>&1 || rc=$?
  echo "$rc" > "$work/$t/fuzz.rc"
}
running=0
for t in "${targets[@]}"; do
  if [ "$running" -ge "$parallel" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  fuzz_one "$t" &
  running=$((running + 1))
done
wait || true

for t in "${targets[@]}"; do
  log=$work/$t/fuzz.log
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  if [ "$(cat "$work/$t/fuzz.rc")" != 0 ] || reported "$log"; then
    echo "fuzz: $t: FAILED after $runs executions (log: $log; input: $(ls "$work/$t"/{crash,leak,timeout,oom,slow-unit}-* 2> /dev/null | tr '\n' ' '))"
    failed+=("$t")
  else
    printf 'fuzz: %-16s %10s executions in %s s\n' "$t" "$runs" "$seconds"
  fi
done

echo "fuzz: ${#targets[@]} targets, $((SECONDS - started)) s in all (build included)"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (inputs and logs kept in $work; a fixed crash's input goes in tests/fuzz/regressions/<target>/)"
  exit 1
fi
rm -rf "$work"
