#!/bin/bash
# How long a step each shot's preview takes: `pcsph bench --shot --preview --dt DT` for each
# scene and each step (the full-size step, scaled to the preview's spacing as the scene's own),
# one thread per run, two runs at a time; a row per run with its steps, wall time and the volume
# per particle's peak and end change, or the diagnostic that stopped it:
#   scripts/dt_scan.sh "wetbed:5e-4,7.5e-4,8.75e-4,1e-3 terrain:1e-3,1.5e-3" > docs/results/dt_scan.txt
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
. scripts/lib/two_at_a_time.sh
CASES=${1:?usage: scripts/dt_scan.sh "SCENE:DT,DT,... SCENE:DT,..."}
echo "# commit $(git rev-parse --short HEAD), $(date -u '+%F %H:%M'), $(nproc) cores, load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# pcsph bench --shot scenes/SCENE.toml --preview --threads 1 --dt DT (DT: the full-size step); two runs at a time"
runs=()
for case in $CASES; do
  for dt in $(echo "${case#*:}" | tr ',' ' '); do runs+=("${case%%:*} $dt"); done
done
one() {
  "$BIN" bench --shot "scenes/$1.toml" --preview --threads 1 --dt "$2" > "$TMP/$1_$2.txt" 2>&1 || true
}
two_at_a_time one "${runs[@]}"
printf "%-9s %9s %6s %9s %11s %10s\n" scene dt steps wall_s "dV/V peak" "dV/V end"
for r in "${runs[@]}"; do
  read -r scene dt <<< "$r"
  out="$TMP/${scene}_$dt.txt"
  if ! grep -q '^steps:' "$out"; then
    printf "%-9s %9s   %s\n" "$scene" "$dt" "$(grep -m1 -E 'error' "$out" || echo 'no result')"
    continue
  fi
  steps=$(awk '/^steps:/ {print $2}' "$out")
  wall=$(sed -E -n 's/.*wall: ([0-9.]+) s.*/\1/p' "$out")
  vol=$(sed -E -n 's/^volume per particle: peak ([-+0-9.]+ %), end ([-+0-9.]+ %).*/\1 \2/p' "$out")
  read -r peak pu end eu <<< "$vol"
  printf "%-9s %9s %6s %9s %9s %s %8s %s\n" "$scene" "$dt" "$steps" "$wall" "$peak" "$pu" "$end" "$eu"
done
echo "# load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
