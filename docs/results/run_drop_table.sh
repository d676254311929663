#!/bin/sh
# Regenerates docs/results/drop_*.json and .txt (docs/surface_tension.md): the cube drop at three
# spacings and the 2D square at the paper's spacing, with both surface-tension models, to 0.25 s,
# one thread per run, two runs at a time.
set -e
cd "$(dirname "$0")/../.."
one() { # model spacing [dim]
    name="drop_$1_$2${3:+_${3}d}"
    nice -n 10 "${PCSPH:-./target/release/pcsph}" --threads 1 validate drop --model "$1" --spacing "$2" \
        ${3:+--dim "$3"} --until 0.25 --json "docs/results/$name.json" > "docs/results/$name.txt" 2>&1 || true
}
(one colour_field 0.0002; one colour_field 0.0005; one surface_energy 0.0005; one colour_field 0.0002 2) &
(one surface_energy 0.0002; one colour_field 0.00033; one surface_energy 0.00033; one surface_energy 0.0002 2) &
wait
