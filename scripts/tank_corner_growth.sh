#!/bin/bash
# Where the 2D tank at rest starts to move: scenes/hydrostatic2d.toml with the shot scenes'
# options (β = 1, δ = 0.1) and with WCSPH (δ = 0.1), boundary nodes at dx/2 (the 2D default)
# and dx/4, to 1 s, one thread. For each run, every 0.04 s: the largest speed, the particle
# that has it (by its start position) and the RMS speed of the rest:
#   scripts/tank_corner_growth.sh > docs/results/tank_corner_growth.txt
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
echo "# commit $(git rev-parse --short HEAD), $(date -u +%F), 1 thread per run"
S=scenes/hydrostatic2d.toml
for method in bao2009 wcsph; do
  for cell in 0.5 0.25; do
    name="${method}_cell_$cell"
    sed -e "s/^method = \"bao2009\"$/method = \"$method\"/" \
      -e "s/^spacing = \"0.02 m\"$/spacing = \"0.02 m\"\nboundary_cell = $cell/" \
      -e 's/^artificial_viscosity = 0.02$/artificial_viscosity = 0.02\ndensity_diffusion = 0.1/' \
      -e 's/^iterations = 5$/iterations = 5\ndensity_error = 1.0/' "$S" > "$TMP/$name.toml"
    printf '\n[output]\nformats = ["ply"]\nfields = ["velocity", "id"]\n' >> "$TMP/$name.toml"
    grep -q "^boundary_cell = $cell" "$TMP/$name.toml" && grep -q "^method = \"$method\"" "$TMP/$name.toml"
    "$BIN" --threads 1 run "$TMP/$name.toml" --out "$TMP/$name" -q
    echo "== $name: $(grep -E '^(method|boundary_cell|density_error|density_diffusion) ' "$TMP/$name.toml" | tr '\n' ' ')"
    python3 - "$TMP/$name" <<'PY'
import glob, math, sys
sys.path.insert(0, "scripts/lib")
from ply_frames import read_frame, start_positions
frames = sorted(glob.glob(sys.argv[1] + "/ply/*.ply"))
start = start_positions(frames[0])
print(f"{'t (s)':>6} {'max |v| (mm/s)':>15} {'of the particle from (m)':>26} {'RMS of the rest (mm/s)':>23}")
for f in frames[2:51:2]:
    t, c = read_frame(f)
    speeds = [math.hypot(vx, vy) for vx, vy in zip(c["vx"], c["vy"])]
    k = max(range(len(speeds)), key=speeds.__getitem__)
    rest = [s for j, s in enumerate(speeds) if j != k]
    x, y = start[c["id"][k]]
    rms = math.sqrt(sum(s * s for s in rest) / len(rest))
    print(f"{t:6.2f} {speeds[k] * 1e3:15.2f} {f'({x:.2f}, {y:.2f})':>26} {rms * 1e3:23.2f}")
PY
  done
done
