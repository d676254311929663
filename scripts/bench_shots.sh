#!/bin/bash
# Whole shots at full size, timed one after the other by `pcsph bench --shot` on 2 threads
# (steps, mean iterations, s/step, wall time, the volume per particle's peak and end):
#   scripts/bench_shots.sh "wetbed terrain casa2009" > docs/results/bench_shots.txt
#   scripts/bench_shots.sh drop_settle > docs/results/bench_shot_drop.txt
# Extra arguments go to every `pcsph bench --shot` (e.g. --iterations 10 for the scenes'
# former count). Each shot's JSON goes to docs/results/bench_shot_SCENE.json unless JSON_DIR
# names another directory.
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
SCENES=${1:?usage: scripts/bench_shots.sh "SCENE..." [pcsph bench options]}
shift
JSON_DIR=${JSON_DIR:-docs/results}
echo "# commit $(git rev-parse --short HEAD), $(date -u '+%F %H:%M'), $(nproc) cores, load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
for scene in $SCENES; do
  echo "\$ pcsph bench --shot scenes/$scene.toml --threads 2 $*"
  "$BIN" bench --shot "scenes/$scene.toml" --threads 2 "$@" --json "$JSON_DIR/bench_shot_$scene.json" 2>&1
  echo "# load now: $(cut -d' ' -f1-3 /proc/loadavg)"
done
