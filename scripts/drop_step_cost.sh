#!/bin/bash
# What the cube drop needs per step: the shipped scenes against fewer correction iterations and,
# for the settling drop, a longer step (still within the capillary bound, docs/surface_tension.md).
# Each pair of runs side by side, one thread each, to 0.25 s (`settle_2s`: to the shot's 2 s) with
# `pcsph validate drop`:
#   scripts/drop_step_cost.sh [paper] [settle] > docs/results/drop_step_cost.txt
#   scripts/drop_step_cost.sh settle_2s > docs/results/drop_settle_2s.txt
#   scripts/drop_step_cost.sh settle_8e-5_2s > docs/results/drop_settle_8e-5_2s.txt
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
one() { # NAME UNTIL
  /usr/bin/time -f "%e s wall, %U s cpu" -o "$TMP/$1.time" "$BIN" --threads 1 validate drop \
    --scene "$TMP/$1.toml" --until "$2" > "$TMP/$1.txt" 2>&1 || true
}
report() { # NAME SCENE ITERATIONS DT UNTIL
  local how="with $3 iterations"
  if grep -q "^iterations = $3\$" "scenes/$2.toml" && grep -q "^dt = \"$4 s\"\$" "scenes/$2.toml"; then
    how="as shipped: $3 iterations"
  fi
  echo "## scenes/$2.toml $how, dt $4 s"
  echo "\$ pcsph --threads 1 validate drop --scene $1.toml --until $5"
  cat "$TMP/$1.txt" "$TMP/$1.time"
}
# pair UNTIL A B: the cases A and B (each "NAME SCENE ITERATIONS DT") side by side to UNTIL,
# then their reports.
# shellcheck disable=SC2086
pair() {
  local until=$1
  shift
  make_case $1
  make_case $2
  two_at_a_time one "${1%% *} $until" "${2%% *} $until"
  report $1 "$until"
  report $2 "$until"
}
for part in ${@:-paper settle}; do
  case $part in
  paper) pair 0.25 "drop_10 drop 10 5e-5" "drop_5 drop 5 5e-5" ;;
  settle) pair 0.25 "settle_5 drop_settle 5 5e-5" "settle_5_long drop_settle 5 7.5e-5" ;;
  settle_2s) pair 2 "settle_10 drop_settle 10 5e-5" "settle_5_long drop_settle 5 7.5e-5" ;;
  settle_8e-5_2s) pair 2 "settle_4_8 drop_settle 4 8e-5" "settle_5_8 drop_settle 5 8e-5" ;;
  *) echo "unknown part $part (paper, settle, settle_2s, settle_8e-5_2s)" >&2; exit 1 ;;
  esac
done
echo "# load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
