#!/bin/bash
# The l = 2 mode of each surface-tension model (docs/surface_tension.md, "The l = 2 mode"):
# the drop at the paper's 0.2 mm, given Lamb's l = 2 straining flow of 0.03 m/s at 0.05 s, once
# the block has rounded. 2D (625 particles, to 0.3 s, one thread per run, two at a time), then
# 3D (15,625 particles, to 0.25 s; colour field and normalised energy side by side on one thread
# each, then the grid energy on two). Writes docs/results/drop_l2/DIMd_MODEL.{txt,json}.
#   docs/results/run_drop_l2.sh [2d] [3d]     (default: both)
. "$(dirname "$0")/../../scripts/lib/preamble.sh" || exit 1
out=docs/results/drop_l2
mkdir -p "$out"
kick=(--l2-velocity 0.03 --l2-at 0.05)
one() { # dim model threads until
    "$BIN" --threads "$3" validate drop --dim "$1" --model "$2" --until "$4" "${kick[@]}" \
        --json "$out/${1}d_$2.json" > "$out/${1}d_$2.txt" 2>&1 || true
}
for part in ${@:-2d 3d}; do
    case $part in
    2d)
        one 2 surface_energy_grid 1 0.3 & one 2 surface_energy_normalised 1 0.3; wait
        one 2 surface_energy 1 0.3 & one 2 colour_field 1 0.3; wait
        ;;
    3d)
        one 3 colour_field 1 0.25 & one 3 surface_energy_normalised 1 0.25; wait
        one 3 surface_energy_grid 2 0.25
        ;;
    esac
done
