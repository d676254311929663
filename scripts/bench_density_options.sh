#!/bin/bash
# The wet bed at full size (334,224 particles) from rest, `pcsph bench` on 2 threads, 5 steps
# after 2 warm-up, for the shipped options (β = 1, δ = 0.1, the loop's wall average), the same
# with the paper's mirrored wall term, and the paper's form (β = 0, δ = 0); ROUNDS rounds
# (default 3), the order rotated each round so that the machine's drift spreads over all three:
#   scripts/bench_density_options.sh [ROUNDS] > docs/results/bench_density_options.txt
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
. scripts/lib/bench_rounds.sh
ROUNDS=${1:-3}
cp scenes/wetbed.toml "$TMP/shipped.toml"
sed 's/^density_error = 1.0$/density_error = 1.0\nwall_pressure = "mirrored"/' scenes/wetbed.toml > "$TMP/mirrored.toml"
sed 's/^density_error = 1.0$/density_error = 0.0/; s/^density_diffusion = 0.1$/density_diffusion = 0.0/' \
  scenes/wetbed.toml > "$TMP/paper.toml"
grep -q 'wall_pressure = "mirrored"' "$TMP/mirrored.toml"
grep -q '^density_error = 0.0' "$TMP/paper.toml" && grep -q '^density_diffusion = 0.0' "$TMP/paper.toml"
echo "# commit $(git rev-parse --short HEAD), $(date -u '+%F %H:%M'), $(nproc) cores, load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
bench_rounds "$ROUNDS" 's/step|correction_per_iteration|peak RSS' \
  "shipped $BIN $TMP/shipped.toml" "mirrored $BIN $TMP/mirrored.toml" "paper $BIN $TMP/paper.toml"
echo "# load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
