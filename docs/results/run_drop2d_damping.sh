#!/bin/sh
# What damps the 2D drop with surface_energy_grid (docs/surface_tension.md): the shipped
# scenes/drop2d.toml (the paper's correction, α = 0.02) against WCSPH, α = 0, both, and both with
# no laminar viscosity (ν = 0), to 0.25 s,
# one thread per run, all at once. Writes docs/results/drop2d_grid_damping/VARIANT.txt. Then the
# same variants (but ν = 0) with surface_energy_shifted_grid and the l = 2 flow of 0.03 m/s at
# 0.05 s, to 0.2 s: kicked_VARIANT.txt.
#   docs/results/run_drop2d_damping.sh
set -e
cd "$(dirname "$0")/../.."
out=docs/results/drop2d_grid_damping
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp scenes/drop2d.toml "$tmp/shipped.toml"
sed 's/^method = "bao2009"/method = "wcsph"/' scenes/drop2d.toml > "$tmp/wcsph.toml"
sed 's/^artificial_viscosity = 0.02/artificial_viscosity = 0.0/' scenes/drop2d.toml > "$tmp/alpha0.toml"
sed 's/^artificial_viscosity = 0.02/artificial_viscosity = 0.0/; s/^method = "bao2009"/method = "wcsph"/' \
    scenes/drop2d.toml > "$tmp/wcsph_alpha0.toml"
sed 's/^viscosity = 1e-6/viscosity = 0.0/' "$tmp/wcsph_alpha0.toml" > "$tmp/wcsph_alpha0_nu0.toml"
for v in shipped wcsph alpha0 wcsph_alpha0 wcsph_alpha0_nu0; do
    grep -q . "$tmp/$v.toml"
    "${PCSPH:-./target/release/pcsph}" --threads 1 validate drop --scene "$tmp/$v.toml" --dim 2 \
        --model surface_energy_grid --until 0.25 > "$out/$v.txt" 2>&1 &
done
wait
for v in shipped wcsph alpha0 wcsph_alpha0; do
    "${PCSPH:-./target/release/pcsph}" --threads 1 validate drop --scene "$tmp/$v.toml" --dim 2 \
        --model surface_energy_shifted_grid --until 0.2 --l2-velocity 0.03 --l2-at 0.05 \
        > "$out/kicked_$v.txt" 2>&1 &
done
wait
