#!/bin/bash
# How few correction iterations a shot needs: each scene's preview run with its
# `[solver.correction] iterations` replaced by each count, one thread per run, two runs at a
# time; a row per run with its wall and CPU time, the volume per particle's peak and end change
# (`pcsph check`) and the largest density error of any step (stats.csv):
#   scripts/iterations_scan.sh "wetbed casa2009 terrain" "3 4 5 10" > docs/results/iterations_scan.txt
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
SCENES=${1:-"wetbed casa2009 terrain"}
COUNTS=${2:-"3 5 10"}
SIZE="--preview"; THREADS=1; PARALLEL=2
echo "# commit $(git rev-parse --short HEAD), $(date -u '+%F %H:%M'), $(nproc) cores, load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# pcsph --threads $THREADS run $SIZE SCENE (iterations = N); $PARALLEL run(s) at a time"
# The scene copies sit in a scenes/ beside a link to terrains/, so that their relative DEM paths
# still resolve.
mkdir "$TMP/scenes"
ln -s "$PWD/terrains" "$TMP/terrains"
for scene in $SCENES; do
  for n in $COUNTS; do
    sed -E "s/^iterations = [0-9]+/iterations = $n/" "scenes/$scene.toml" > "$TMP/scenes/${scene}_$n.toml"
    grep -q "^iterations = $n\$" "$TMP/scenes/${scene}_$n.toml" || { echo "scenes/$scene.toml has no 'iterations = ' line" >&2; exit 1; }
    echo "$scene $n"
  done
done | TMP=$TMP BIN=$BIN SIZE=$SIZE THREADS=$THREADS xargs -P "$PARALLEL" -n 2 bash -c '
  # $0: scene, $1: iteration count; a failed run is reported in the table from its log.
  /usr/bin/time -f "%e %U" -o "$TMP/$0_$1.time" "$BIN" --threads "$THREADS" run -q $SIZE \
    "$TMP/scenes/$0_$1.toml" --out "$TMP/$0_$1" 2> "$TMP/$0_$1.log" || true
'
printf "%-9s %10s %13s %6s %8s %8s %12s %11s %17s\n" scene iterations particles steps wall_s cpu_s "dV/V peak" "dV/V end" "max density err"
for scene in $SCENES; do
  for n in $COUNTS; do
    run="$TMP/${scene}_$n"
    if ! grep -q '^completed' "$run.log"; then
      printf "%-9s %10s   %s\n" "$scene" "$n" "$(grep -m1 -E 'error|stopped' "$run.log" || echo 'no result')"
      continue
    fi
    check=$("$BIN" check "$run")
    particles=$(echo "$check" | sed -E -n 's/.*particles ([0-9]+) → ([0-9]+);.*/\1->\2/p')
    vol=$(echo "$check" | sed -E -n 's/.*peak ([-+]?[0-9.]+ %).*end ([-+]?[0-9.]+ %).*/\1 \2/p')
    read -r wall cpu < "$run.time"
    awk -F, -v s="$scene" -v n="$n" -v p="$particles" -v w="$wall" -v c="$cpu" -v vol="$vol" '
      NR > 1 { if ($5 > e) e = $5; k++ }
      END { split(vol, v, " "); printf "%-9s %10s %13s %6d %8.1f %8.1f %10s %% %9s %% %17.4f\n", s, n, p, k, w, c, v[1], v[3], e }' "$run/stats.csv"
  done
done
echo "# load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
