#!/bin/sh
# Regenerates docs/results/drop_*.json and .txt (docs/surface_tension.md): the cube drop at three
# spacings and the 2D square at the paper's spacing, to 0.25 s, one thread per run, for the
# surface-tension models given (default: all three that the table compares), one run at a time.
#   docs/results/run_drop_table.sh [MODEL...]
set -e
cd "$(dirname "$0")/../.."
one() { # model spacing [dim]
    name="drop_$1_$2${3:+_${3}d}"
    nice -n 10 "${PCSPH:-./target/release/pcsph}" --threads 1 validate drop --model "$1" --spacing "$2" \
        ${3:+--dim "$3"} --until 0.25 --json "docs/results/$name.json" > "docs/results/$name.txt" 2>&1 || true
}
for model in ${@:-colour_field surface_energy surface_energy_normalised}; do
    one "$model" 0.0002 2
    one "$model" 0.0005
    one "$model" 0.00033
    one "$model" 0.0002
done
