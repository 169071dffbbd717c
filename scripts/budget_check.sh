#!/usr/bin/env bash
# The memory and output estimates of sphfem-run against what short runs measure
# (docs/reliability.md, "Memory and output estimates"): prints the table.
#   scripts/budget_check.sh [PROG]   (default build/examples/sphfem-run)
set -euo pipefail
cd "$(dirname "$0")/.."
prog=${1:-build/examples/sphfem-run}
work=out/budget_check
mkdir -p "$work"
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
s = json.load(open('examples/scenes/lobovsky_2014_h300.json'))
for dx in (0.002, 0.001):
    s['name'] = f'lobovsky_dx{dx}'; s['dx'] = dx
    json.dump(s, open(f'{w}/lobovsky_dx{dx}.json', 'w'))
p = json.load(open('examples/scenes/quick_plate.json'))
p['name'] = 'quick_plate_mesh_10x80'; p['plates'][0]['divisions'] = [10, 80]
json.dump(p, open(f'{w}/quick_plate_mesh_10x80.json', 'w'))
PY
runs=(
  "quick_plate_quick|examples/scenes/quick_plate.json --quick --end-time 0.02"
  "quick_plate|examples/scenes/quick_plate.json --end-time 0.005"
  "plate_10mm_damped|examples/scenes/plate_10mm_damped.json --end-time 0.003"
  "quick_plate_mesh_10x80|$work/quick_plate_mesh_10x80.json --end-time 0.005"
  "lobovsky_dx0.005|examples/scenes/lobovsky_2014_h300.json --end-time 0.003"
  "lobovsky_dx0.002|$work/lobovsky_dx0.002.json --end-time 0.002"
  "lobovsky_dx0.001|$work/lobovsky_dx0.001.json --end-time 0.001"
  "quick_plate_quick_checkpoint|examples/scenes/quick_plate.json --quick --end-time 0.02 --checkpoint-at 0.019"
  "lobovsky_dx0.001_checkpoint|$work/lobovsky_dx0.001.json --end-time 0.001 --checkpoint-at 0.0009"
)
echo "| run | particles | plate nodes | estimated memory, MB | peak resident, MB | estimate − peak | estimated output, MB | written, MB | estimate − written |"
echo "|---|---|---|---|---|---|---|---|---|"
for r in "${runs[@]}"; do
  name=${r%%|*}; args=${r#*|}
  # shellcheck disable=SC2086
  "$prog" $args --no-plots --out "$work/$name" > "$work/$name.log" 2>&1 || { echo "$name: sphfem-run failed (log $work/$name.log)" >&2; exit 1; }
  /usr/bin/python3 -c "
import json; s = json.load(open('$work/$name/summary.json'))
e, p, eo, o = s['estimated_memory_bytes'], s['peak_resident_bytes'], s['estimated_output_bytes'], s['output_bytes']
print('| $name | %d | %d | %.1f | %.1f | %+.0f %% | %.2f | %.2f | %+.0f %% |' % (s['particles'], s['nodes'], e / 1e6, p / 1e6, 100 * (e / p - 1), eo / 1e6, o / 1e6, 100 * (eo / o - 1)))"
done
