#!/usr/bin/env bash
# The README's headline results: E5, E3 at every count (seeds 0 to 5), E4 every condition
# for the three planners (seeds 0 to 5) and their comparison. About 2 h 15 min on the 2-core
# machine with nothing else running. Results under out/full/; wall times appended to
# out/full/times.txt.
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh > /dev/null
set +u; source env.sh; set -u  # colcon's setup scripts read unset variables
out=out/full
mkdir -p "$out"
timed() {  # timed NAME COMMAND...: run it, append its wall time
  local name=$1 start
  shift
  start=$(date +%s)
  "$@"
  echo "$name rc $? wall $(( $(date +%s) - start )) s" >> "$out/times.txt"
}
timed e5 paip experiment e5 --seed 0 --episodes 1 --workers 1 --out "$out/e5"
timed e3 paip experiment e3 --seed 0 --episodes 6 --workers 2 --budget 60 --out "$out/e3"
for planner in paip model simulation; do
  timed "e4 $planner" paip experiment e4 --seed 0 --episodes 6 --workers 2 --budget 60 \
    --planner "$planner" --out "$out/e4_$planner"
done
paip compare "$out/e4_paip" "$out/e4_model" "$out/e4_simulation" --out "$out/e4_comparison.md"
