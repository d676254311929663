#!/bin/bash
# SPHERIC Test 2 at one spacing, the pressure options side by side: the paper's correction,
# + density diffusion (the shipped scene), + the density term (β = 0.5, 1), a doubled sound
# speed and a larger artificial viscosity. Writes docs/results/spheric2_variants/NAME.json and
# prints the table of docs/results/spheric2_variants.md:
#   scripts/spheric2_variants.sh [SPACING] [UNTIL] > docs/results/spheric2_variants.md
# With TABLE_ONLY=1 it prints the table from the JSON files already there.
set -euo pipefail
cd "$(dirname "$0")/.."
DX=${1:-0.04}
UNTIL=${2:-1.0}
OUT=docs/results/spheric2_variants
mkdir -p "$OUT"
if [ -z "${TABLE_ONLY:-}" ]; then
BIN=${PCSPH:-target/release/pcsph}
[ -x "$BIN" ] || cargo build --release --quiet
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
sed 's/sound_speed = "20 m\/s"/sound_speed = "40 m\/s"/; s/dt = "4e-4 s"/dt = "2e-4 s"/' scenes/spheric2.toml > "$TMP/c40.toml"
sed 's/artificial_viscosity = 0.02/artificial_viscosity = 0.1/' scenes/spheric2.toml > "$TMP/av01.toml"
grep -q 'sound_speed = "40 m/s"' "$TMP/c40.toml" && grep -q 'artificial_viscosity = 0.1' "$TMP/av01.toml"
run() {
  local name=$1
  shift
  "$BIN" --threads 1 validate spheric2 --spacing "$DX" --until "$UNTIL" "$@" \
    --json "$OUT/$name.json" > "$OUT/$name.txt" 2> /dev/null
}
# Two runs at a time, one thread each.
run paper --density-diffusion 0 --density-error 0 &
run diffusion --density-error 0 &
wait
run diffusion_beta1 --density-error 1 &
run diffusion_beta05 --density-error 0.5 &
wait
run diffusion_c40 --scene "$TMP/c40.toml" --density-error 0 &
run diffusion_av01 --scene "$TMP/av01.toml" --density-error 0 &
wait
fi
python3 - "$OUT" "$DX" "$UNTIL" <<'PY'
import json, sys, os
out, dx, until = sys.argv[1:4]
rows = [
    ("paper", "the paper's correction (c = 20 m/s, α = 0.02)"),
    ("diffusion", "+ density diffusion δ = 0.1"),
    ("diffusion_beta05", "+ δ = 0.1, density term β = 0.5"),
    ("diffusion_beta1", "+ δ = 0.1, density term β = 1 (shipped)"),
    ("diffusion_c40", "δ = 0.1, c = 40 m/s, dt halved"),
    ("diffusion_av01", "δ = 0.1, α = 0.1"),
]
first = json.load(open(os.path.join(out, rows[0][0] + ".json")))["pressures"]["P1"]
print(f"SPHERIC Test 2, dx = {dx} m, to {until} s, 1 thread per run, two runs at a time "
      f"(`scripts/spheric2_variants.sh {dx} {until}`). Measured P1: peak {first['exp_peak_pa']:.0f} Pa "
      f"at {first['exp_peak_t']:.3f} s, {first['exp_spikes']} spike(s) above half of it.\n")
print("| variant | particles | H1 / H2 / H3 / H4 RMS (m) | P1 RMS (Pa) | P1 peak (Pa) | P1 peak t (s) | P1 spikes | P3 peak (Pa) | ΔV/V | wall s |")
print("|---|---|---|---|---|---|---|---|---|---|")
for name, what in rows:
    r = json.load(open(os.path.join(out, name + ".json")))
    h = " / ".join(f"{r['levels'][k]['rms_m']:.3f}" for k in ("H1", "H2", "H3", "H4"))
    p1, p3 = r["pressures"]["P1"], r["pressures"]["P3"]
    print(f"| {what} | {r['particles']} | {h} | {p1['rms_pa']:.0f} | {p1['sim_peak_pa']:.0f} | "
          f"{p1['sim_peak_t']:.3f} | {p1['sim_spikes']} | {p3['sim_peak_pa']:.0f} | "
          f"{r['volume_change']:+.2%} | {r['wall_s']:.0f} |")
PY
