#!/bin/bash
# The tanks of `validate hydrostatic` (2D 625 particles, 3D 1000, 2 s) with the shot scenes'
# options (β = 1, δ = 0.1), with and without `no_tension`, one thread:
#   scripts/hydrostatic_no_tension.sh > docs/results/hydrostatic_no_tension.txt
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${PCSPH:-target/release/pcsph}
[ -x "$BIN" ] || cargo build --release --quiet
echo "# commit $(git rev-parse --short HEAD), $(date -u +%F), 1 thread"
for dim in 3 2; do
  for nt in "" "--no-tension"; do
    echo "\$ pcsph --threads 1 validate hydrostatic --dim $dim --density-error 1 --density-diffusion 0.1 $nt"
    "$BIN" --threads 1 validate hydrostatic --dim $dim --density-error 1 --density-diffusion 0.1 $nt 2> /dev/null
  done
done
