#!/usr/bin/env bash
# Every condition of E3 and E4 (issue 8), few episodes each: E3 at every object count from 6 to
# 15 (3 episodes), E4's eleven conditions for PaiP and both baselines (2 episodes).
# Results under out/wide/; wall times appended to out/wide/times.txt. About 40 minutes here.
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh > /dev/null
set +u; source env.sh; set -u  # colcon's setup scripts read unset variables
mkdir -p out/wide
start=$(date +%s)
paip experiment e3 --seed 0 --episodes 3 --workers 2 --budget 60 --out out/wide/e3
echo "e3 done $(( $(date +%s) - start )) s" >> out/wide/times.txt
for planner in paip model simulation; do
  paip experiment e4 --seed 0 --episodes 2 --workers 2 --budget 60 --planner "$planner" \
    --out "out/wide/e4_$planner"
  echo "e4 $planner done $(( $(date +%s) - start )) s" >> out/wide/times.txt
done
