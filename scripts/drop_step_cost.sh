#!/bin/bash
# What the cube drop needs per step: the shipped scenes against fewer correction iterations and,
# for the settling drop, a longer step (still within the capillary bound, docs/surface_tension.md).
# Each pair of runs side by side, one thread each, to 0.25 s (`settle_2s`: to the shot's 2 s) with
# `pcsph validate drop`:
#   scripts/drop_step_cost.sh [paper] [settle] > docs/results/drop_step_cost.txt
#   scripts/drop_step_cost.sh settle_2s > docs/results/drop_settle_2s.txt
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
. scripts/lib/two_at_a_time.sh
echo "# commit $(git rev-parse --short HEAD), $(date -u '+%F %H:%M'), $(nproc) cores, load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
# case NAME SCENE ITERATIONS DT: the scene with its iterations and dt replaced.
make_case() {
  sed -E "s/^iterations = [0-9]+/iterations = $3/; s/^dt = .*/dt = \"$4 s\"/" "scenes/$2.toml" > "$TMP/$1.toml"
  grep -q "^iterations = $3\$" "$TMP/$1.toml" && grep -q "^dt = \"$4 s\"\$" "$TMP/$1.toml" ||
    { echo "scenes/$2.toml has no 'iterations = ' or 'dt = ' line" >&2; exit 1; }
}
UNTIL=0.25
one() { # NAME
  /usr/bin/time -f "%e s wall, %U s cpu" -o "$TMP/$1.time" "$BIN" --threads 1 validate drop \
    --scene "$TMP/$1.toml" --until "$UNTIL" > "$TMP/$1.txt" 2>&1 || true
}
report() { # NAME DESCRIPTION
  echo "## $2"
  echo "\$ pcsph --threads 1 validate drop --scene $1.toml --until $UNTIL"
  cat "$TMP/$1.txt" "$TMP/$1.time"
}
for part in ${@:-paper settle}; do
  case $part in
  paper)
    make_case drop_10 drop 10 5e-5; make_case drop_5 drop 5 5e-5
    two_at_a_time one drop_10 drop_5
    report drop_10 "scenes/drop.toml as shipped: 10 iterations, dt 5e-5 s"
    report drop_5 "scenes/drop.toml with 5 iterations, dt 5e-5 s"
    ;;
  settle)
    make_case settle_5 drop_settle 5 5e-5; make_case settle_5_long drop_settle 5 7.5e-5
    two_at_a_time one settle_5 settle_5_long
    report settle_5 "scenes/drop_settle.toml with 5 iterations, dt 5e-5 s"
    report settle_5_long "scenes/drop_settle.toml with 5 iterations, dt 7.5e-5 s"
    ;;
  settle_2s)
    UNTIL=2
    make_case settle_10 drop_settle 10 5e-5; make_case settle_5_long drop_settle 5 7.5e-5
    two_at_a_time one settle_10 settle_5_long
    report settle_10 "scenes/drop_settle.toml with 10 iterations, dt 5e-5 s"
    report settle_5_long "scenes/drop_settle.toml with 5 iterations, dt 7.5e-5 s"
    ;;
  *) echo "unknown part $part (paper, settle, settle_2s)" >&2; exit 1 ;;
  esac
done
echo "# load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
