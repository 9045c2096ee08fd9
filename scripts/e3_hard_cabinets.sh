#!/usr/bin/env bash
# The E3 cabinets that failed in earlier full runs (README, "E3, stress"), each one episode,
# two side by side: a quick check of a change aimed at them before a full E3 sweep.
# Usage: scripts/e3_hard_cabinets.sh OUT [paip experiment options, e.g. --params-file F]
# Writes OUT/<objects_N-seedS>/ per cabinet, OUT/episodes.jsonl (all of them) and prints
# one line per cabinet. About 40 minutes on the 2-core machine on a slow day.
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out=${1:?usage: scripts/e3_hard_cabinets.sh OUT [options]}
shift
set +u; source env.sh; set -u  # colcon's setup scripts read unset variables
mkdir -p "$out"
cabinets=${CABINETS:-"9:5 11:2 12:1 12:2 14:3 14:4 15:5"}   # CABINETS="N:S ..." picks others
for c in $cabinets; do echo "$c"; done | xargs -P 2 -I{} bash -c '
  n=${1%%:*}; s=${1##*:}; shift
  paip experiment e3 --seed "$s" --episodes 1 --workers 1 --budget 60 \
    --condition "objects_$n" --out "$0/objects_$n-seed$s" "$@" > "$0/objects_$n-seed$s.log" 2>&1
' "$out" {} "$@"
cat "$out"/objects_*/episodes.jsonl > "$out/episodes.jsonl"
python - "$out/episodes.jsonl" <<'PY'
import json, sys
lines = [json.loads(x) for x in open(sys.argv[1])]
for ln in sorted(lines, key=lambda d: (int(d['condition'].split('_')[1]), d['seed'])):
    print(f"{ln['condition']} seed {ln['seed']}: {ln['outcome']} at {ln['sim_time_s']:.1f} s"
          f" (catastrophic {ln['catastrophic']})")
print(f"{sum(ln['success'] for ln in lines)} of {len(lines)} solved")
PY
