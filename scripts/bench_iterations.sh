#!/bin/bash
# The cost of a step against the correction's iteration count: the wet bed at full size
# (334,224 particles) from rest, `pcsph bench --iterations N`, 5 steps after 2 warm-up. The
# counts run at the same time, one thread each, so that the machine's speed, which drifts by
# up to 2× between minutes here, is the same for all of them; ROUNDS rounds (default 2):
#   scripts/bench_iterations.sh "5 10" [ROUNDS] > docs/results/bench_iterations.txt
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
read -r -a counts <<< "${1:-5 10}"
ROUNDS=${2:-2}
echo "# commit $(git rev-parse --short HEAD), $(date -u '+%F %H:%M'), $(nproc) cores, load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$ROUNDS"); do
  for n in "${counts[@]}"; do
    "$BIN" bench scenes/wetbed.toml --iterations "$n" --threads 1 --steps 5 --no-export \
      > "$TMP/$n.txt" 2>&1 &
  done
  wait
  for n in "${counts[@]}"; do
    grep -E 's/step|correction_per_iteration' "$TMP/$n.txt" | sed "s/^ */$n iterations, round $r: /"
  done
done
echo "# load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
