#!/bin/bash
# The 2D drops of the tests at seven Verlet skins. The skin changes only when the particles
# are re-sorted, so the lists hold the same pairs and the sums the same terms in another order:
# the spread of a measure over the skins is how much rounding alone moves it, the noise that
# one run's value carries. Cases (the tests' runs, `pcsph validate drop --dim 2` with):
#   grid:       --model surface_energy_grid --until 0.15
#               (the_grid_square_holds_laplaces_jump_and_the_circles_energy)
#   normalised: --model surface_energy_normalised --until 0.2 --l2-velocity 0.03 --l2-at 0.05
#               (a_kicked_2d_drop_oscillates_at_its_measured_l2_period)
#   colour:     --spacing 0.0005 --until 0.5, the colour field
#               (validate_drop_in_2d_reports_period_energy_and_losses)
# Usage: scripts/drop2d_rounding_spread.sh > docs/results/drop2d_rounding_spread.txt
. "$(dirname "$0")/lib/preamble.sh" || exit 1
. scripts/lib/two_at_a_time.sh
echo "# checkout at commit $(git rev-parse --short HEAD), binary $BIN, $(date -u '+%Y-%m-%d %H:%M'), $(nproc) cores, 1 thread per run"
declare -A ARGS=(
  [grid]="--model surface_energy_grid --until 0.15"
  [normalised]="--model surface_energy_normalised --until 0.2 --l2-velocity 0.03 --l2-at 0.05"
  [colour]="--spacing 0.0005 --until 0.5"
)
SKINS="0 0.2 0.25 0.3 0.35 0.4 0.5"
for s in $SKINS; do
  sed "s/^\[solver\]$/[solver]\nverlet_skin = $s/" scenes/drop2d.toml > "$TMP/skin$s.toml"
done
one() { # SKIN, for $case
  # shellcheck disable=SC2086 # the arguments are words
  "$BIN" validate drop --threads 1 --scene "$TMP/skin$1.toml" --dim 2 ${ARGS[$case]} \
    --json "$TMP/$case$1.json" > /dev/null
}
for case in grid normalised colour; do
  echo "## $case: pcsph validate drop --dim 2 ${ARGS[$case]} (scenes/drop2d.toml, [solver] verlet_skin = S)"
  printf '%-6s %10s %10s %10s %10s %10s %6s\n' skin laplace l2_period quadr_max kept_half injected lost
  # shellcheck disable=SC2086 # the skins are words
  two_at_a_time one $SKINS
  for s in $SKINS; do
    python3 - "$TMP/$case$s.json" "$s" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
g = lambda k, scale=1.0: None if d.get(k) is None else scale * d[k]
f = lambda v, fmt: ('%10s' % '-') if v is None else (fmt % v)
print('%-6s %s %s %s %s %s %6d' % (sys.argv[2],
    f(g('laplace_rel_error', 100), '%+9.2f%%'), f(g('l2_period_rel_error', 100), '%+9.2f%%'),
    f(g('quadrupole_max'), '%10.4f'), f(g('l2_half_period_ratio'), '%10.3f'),
    f(g('energy_injected_j', 100 / d['releasable_surface_energy_j']), '%9.2f%%'),
    d['particles_lost']))
PY
  done
done
