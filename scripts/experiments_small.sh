#!/usr/bin/env bash
# The small E5 / E3 / E4 runs whose tables are in the README (3 to 4 episodes per condition).
# Results under out/; wall times appended to out/experiments_times.txt.
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh > /dev/null
set +u; source env.sh; set -u  # colcon's setup scripts read unset variables
mkdir -p out
start=$(date +%s)
paip experiment e5 --seed 0 --episodes 1 --workers 1 --out out/e5
echo "e5 done $(( $(date +%s) - start )) s" >> out/experiments_times.txt
paip experiment e3 --seed 0 --episodes 4 --workers 2 --budget 60 --condition objects_6 \
  --condition objects_10 --condition objects_15 --out out/e3
echo "e3 done $(( $(date +%s) - start )) s" >> out/experiments_times.txt
for planner in paip model simulation; do
  paip experiment e4 --seed 0 --episodes 3 --workers 2 --budget 60 --planner "$planner" \
    --condition objects_3 --condition fixed_0.2 --out "out/e4_$planner"
  echo "e4 $planner done $(( $(date +%s) - start )) s" >> out/experiments_times.txt
done
