#!/bin/sh
# Regenerates docs/results/drop_*.json and .txt (docs/surface_tension.md): the cube drop at three
# spacings and the 2D square at the paper's spacing, to 0.25 s, one thread per run, for the
# surface-tension models given (default: all three that the table compares), one run at a time.
#   docs/results/run_drop_table.sh [MODEL...]
set -e
cd "$(dirname "$0")/../.."
one() { # model spacing [dim [until]]
    name="drop_$1_$2${3:+_${3}d}${4:+_${4}s}"
    nice -n 10 "${PCSPH:-./target/release/pcsph}" --threads 1 validate drop --model "$1" --spacing "$2" \
        ${3:+--dim "$3"} --until "${4:-0.25}" --json "docs/results/$name.json" > "docs/results/$name.txt" 2>&1 || true
}
for model in ${@:-colour_field surface_energy surface_energy_normalised}; do
    one "$model" 0.0002 2
    one "$model" 0.0005
    one "$model" 0.00033
    one "$model" 0.0002
done
# The settling run to 2 s at the preview spacing (1,000 particles; 40,000 steps).
one surface_energy_normalised 0.0005 3 2
