#!/bin/sh
# Regenerates docs/results/drop_*.json and .txt (docs/surface_tension.md): the cube drop at three
# spacings with both surface-tension models, to 0.25 s, one thread per run, two runs at a time.
set -e
cd "$(dirname "$0")/../.."
one() { # model spacing
    nice -n 10 "${PCSPH:-./target/release/pcsph}" --threads 1 validate drop --model "$1" --spacing "$2" \
        --until 0.25 --json "docs/results/drop_$1_$2.json" > "docs/results/drop_$1_$2.txt" 2>&1 || true
}
(one colour_field 0.0002; one colour_field 0.0005; one surface_energy 0.0005) &
(one surface_energy 0.0002; one colour_field 0.00033; one surface_energy 0.00033) &
wait
