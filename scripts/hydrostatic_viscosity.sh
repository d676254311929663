#!/bin/bash
# What holds the 2D tank at rest once its corners are quiet: the drift of `pcsph validate
# hydrostatic --dim 2` with the shot scenes' options (β = 1, δ = 0.1, the loop's wall average)
# against the artificial viscosity α and the boundary grid's node spacing, and whether the
# floor-layer instability of WCSPH (δ = 0.1, nodes at dx/4) follows the time step. One thread
# per run, two runs at a time:
#   scripts/hydrostatic_viscosity.sh > docs/results/hydrostatic_viscosity.txt
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
# shellcheck source=lib/two_at_a_time.sh
. scripts/lib/two_at_a_time.sh
echo "# commit $(git rev-parse --short HEAD), $(date -u +%F), 1 thread per run"
one() { # cell alpha
  "$BIN" --threads 1 validate hydrostatic --dim 2 --density-error 1 --density-diffusion 0.1 \
    --boundary-cell "$1" --artificial-viscosity "$2" 2> /dev/null > "$TMP/$1_$2.txt"
}
cases=()
for c in 0.5 0.25; do
  for a in 0.02 0.05 0.1; do cases+=("$c $a"); done
done
two_at_a_time one "${cases[@]}"
echo "== validate hydrostatic --dim 2 --density-error 1 --density-diffusion 0.1 --boundary-cell C --artificial-viscosity A"
printf '%-6s %-6s %s\n' cell alpha "run / p error / p bias / drift dx / mean dx / kinetic J / largest drift from (m)"
for c in "${cases[@]}"; do
  # shellcheck disable=SC2086
  set -- $c
  grep -E '^ +(true|false)' "$TMP/$1_$2.txt" | tr -s ' ' | while read -r line; do
    # shellcheck disable=SC2001
    printf '%-6s %-6s %s\n' "$1" "$2" "$(echo "$line" | sed -e 's/^true/corrected/' -e 's/^false/wcsph/')"
  done
done

# WCSPH with δ = 0.1 and nodes at dx/4 to 1.6 s at the scene's step and at half of it: the
# largest speed and the largest displacement (in dx) every 0.08 s.
S=scenes/hydrostatic2d.toml
for dt in 2e-4 1e-4; do
  sed -e 's/^method = "bao2009"$/method = "wcsph"/' \
    -e 's/^spacing = "0.02 m"$/spacing = "0.02 m"\nboundary_cell = 0.25/' \
    -e 's/^artificial_viscosity = 0.02$/artificial_viscosity = 0.02\ndensity_diffusion = 0.1/' \
    -e "s/^dt = \"2e-4 s\"$/dt = \"$dt s\"/" -e 's/^end = "1 s"$/end = "1.6 s"/' \
    -e 's/^fps = 50$/fps = 25/' "$S" > "$TMP/dt_$dt.toml"
  printf '\n[output]\nformats = ["ply"]\nfields = ["velocity", "id"]\n' >> "$TMP/dt_$dt.toml"
  grep -q "^dt = \"$dt s\"" "$TMP/dt_$dt.toml" && grep -q '^boundary_cell = 0.25' "$TMP/dt_$dt.toml"
  "$BIN" --threads 1 run "$TMP/dt_$dt.toml" --out "$TMP/dt_$dt" -q > /dev/null 2>&1 &
done
wait
for dt in 2e-4 1e-4; do
  echo "== wcsph, δ = 0.1, nodes at dx/4, dt = $dt s: $(grep -E '^(method|boundary_cell|density_diffusion|dt) ' "$TMP/dt_$dt.toml" | tr '\n' ' ')"
  python3 - "$TMP/dt_$dt" <<'PY'
import glob, math, sys
sys.path.insert(0, "scripts/lib")
from ply_frames import read_frame, start_positions
frames = sorted(glob.glob(sys.argv[1] + "/ply/*.ply"))
start = start_positions(frames[0])
dx = 0.02
print(f"{'t (s)':>6} {'max |v| (mm/s)':>15} {'largest displacement (dx)':>26}")
for f in frames[2::2]:
    t, c = read_frame(f)
    speed = max(math.hypot(vx, vy) for vx, vy in zip(c["vx"], c["vy"]))
    moved = max(math.hypot(x - start[i][0], y - start[i][1]) for i, x, y in zip(c["id"], c["x"], c["y"]))
    print(f"{t:6.2f} {speed * 1e3:15.2f} {moved / dx:26.3f}")
PY
done
