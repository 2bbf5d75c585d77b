#!/usr/bin/env bash
# Runs the accuracy evaluations on the shared datasets and writes the results as data:
# docs/results.json (every evaluation's --json output, keyed by its command line), then
# docs/accuracy.md, rendered from that file alone by docs/accuracy_md.py.
#
#   bash docs/make-results.sh                       # build/dev/pdr, ../shared/datasets
#   PDR=/tmp/pdr DATASETS=/data/shared bash docs/make-results.sh
#
# Relative PDR= and DATASETS= paths are taken from the project root. Commit the two
# generated files with the change that moves them, so a change in behaviour shows as
# their diff. Each evaluation runs at nice 19 and its time goes to stderr, not into
# the results (it depends on the machine).
set -euo pipefail
cd "$(dirname "$0")/.."

PDR=${PDR:-build/pdr}
DATASETS=${DATASETS:-../shared/datasets}
[ -x "$PDR" ] || { echo "make-results: no pdr binary at $PDR (build it, or set PDR=)" >&2; exit 1; }
[ -d "$DATASETS" ] || { echo "make-results: no datasets folder at $DATASETS (set DATASETS=)" >&2; exit 1; }

# The evaluations, in the order docs/accuracy.md shows them: the default run (no
# calibration, what a user gets) before the tuned one (the phone's own calibration).
# heading and steps take the datasets only from PDR_DATASETS, so every run gets it.
evaluations=(
  "eval track --datasets $DATASETS --json"
  "eval track --datasets $DATASETS --phone-calibration --json"
  "eval heading --json"
  "eval heading --phone-calibration --json"
  "eval steps --json"
  "eval modes --datasets $DATASETS --json"
  "eval floors --datasets $DATASETS --json"
)

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
i=0
for evaluation in "${evaluations[@]}"; do
  i=$((i + 1))
  echo "PDR_DATASETS=$DATASETS pdr $evaluation" > "$out/$i.command"
  start=$(date +%s)
  # shellcheck disable=SC2086  # the words of $evaluation are the arguments
  if ! PDR_DATASETS=$DATASETS nice -n 19 "$PDR" $evaluation > "$out/$i.json" 2> "$out/$i.log"; then
    echo "make-results: pdr $evaluation failed:" >&2
    cat "$out/$i.log" >&2
    exit 1
  fi
  echo "make-results: pdr $evaluation: $(( $(date +%s) - start )) s" >&2
done

python3 - "$out" "$i" > docs/results.json <<'PY'
import json, sys
folder, count = sys.argv[1], int(sys.argv[2])
results = {
    "generated_by": "bash docs/make-results.sh (do not edit: regenerate)",
    "command_lines": [],
    "evaluations": {},
}
for i in range(1, count + 1):
    with open(f"{folder}/{i}.command") as f:
        command = f.read().strip()
    with open(f"{folder}/{i}.json") as f:
        output = json.load(f)
    # Every stride's error, sorted, is raw material for the percentiles the output already
    # has: kept, it would make each change a diff of thousands of lines.
    def drop_raw(x):
        if isinstance(x, dict):
            x.pop("sorted_abs_errors_deg", None)
            for v in x.values():
                drop_raw(v)
        elif isinstance(x, list):
            for v in x:
                drop_raw(v)
    drop_raw(output)
    results["command_lines"].append(command)
    results["evaluations"][command] = output
json.dump(results, sys.stdout, indent=1, sort_keys=False)
print()
PY
python3 docs/accuracy_md.py docs/results.json > docs/accuracy.md
echo "make-results: wrote docs/results.json and docs/accuracy.md" >&2
