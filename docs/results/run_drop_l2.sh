#!/bin/bash
# The l = 2 mode of each surface-tension model (docs/surface_tension.md, "The l = 2 mode"):
# the drop at the paper's 0.2 mm, given Lamb's l = 2 straining flow of 0.03 m/s at 0.05 s, once
# the block has rounded. 2D (625 particles, to 0.3 s, one thread per run, two at a time); 3D
# (15,625 particles, to 0.25 s): `3d` runs the colour field and the normalised energy side by
# side on one thread each, `3d_shifted_grid` the shifted grid on the cubic lattice and on the
# face-centred one side by side on one thread each, `3d_grid` the fixed grid on two threads,
# `3d_coarse` the shifted grid at 0.5 and 0.33 mm.
# Writes docs/results/drop_l2/DIMd_MODEL[_SUFFIX].{txt,json}.
#   docs/results/run_drop_l2.sh [2d] [3d] [3d_shifted_grid] [3d_grid] [3d_coarse]  (default: all)
. "$(dirname "$0")/../../scripts/lib/preamble.sh" || exit 1
out=docs/results/drop_l2
mkdir -p "$out"
kick=(--l2-velocity 0.03 --l2-at 0.05)
one() { # dim model threads until [suffix [more validate drop arguments]]
    local name="${1}d_$2${5:+_$5}" dim=$1 model=$2 threads=$3 until=$4
    shift 4
    [ $# -gt 0 ] && shift
    "$BIN" --threads "$threads" validate drop --dim "$dim" --model "$model" --until "$until" \
        "${kick[@]}" "$@" --json "$out/$name.json" > "$out/$name.txt" 2>&1 || true
}
for part in ${@:-2d 3d 3d_shifted_grid 3d_grid 3d_coarse}; do
    case $part in
    2d)
        one 2 surface_energy_shifted_grid 1 0.3 & one 2 surface_energy_grid 1 0.3; wait
        one 2 surface_energy_normalised 1 0.3 & one 2 surface_energy 1 0.3; wait
        one 2 colour_field 1 0.3 &
        one 2 surface_energy_shifted_grid 1 0.3 face_centred --grid-lattice face_centred
        wait
        ;;
    3d) one 3 colour_field 1 0.25 & one 3 surface_energy_normalised 1 0.25; wait ;;
    3d_shifted_grid)
        one 3 surface_energy_shifted_grid 1 0.25 &
        one 3 surface_energy_shifted_grid 1 0.25 face_centred --grid-lattice face_centred
        wait
        ;;
    3d_grid) one 3 surface_energy_grid 2 0.25 ;;
    3d_coarse)
        one 3 surface_energy_shifted_grid 1 0.25 0.0005 --spacing 0.0005 &
        one 3 surface_energy_shifted_grid 1 0.25 0.00033 --spacing 0.00033
        wait
        ;;
    *) echo "unknown part $part (2d, 3d, 3d_shifted_grid, 3d_grid, 3d_coarse)" >&2; exit 1 ;;
    esac
done
# The table of docs/surface_tension.md from whatever JSON is there.
python3 - "$out" > "$out/table.md" <<'PY'
import json, os, re, sys
out = sys.argv[1]
def cell(dim, model, key, fmt):
    path = os.path.join(out, f"{dim}d_{model}.json")
    if not os.path.exists(path):
        return "not run"
    v = json.load(open(path)).get(key)
    return "—" if v is None else fmt(v)  # null: NaN in the report, or a key it predates
pct = lambda v: f"{100 * v:+.1f} %"
num = lambda v: f"{v:.2f}"
sci = lambda v: f"{v:.1e}"
print("| model | 2D period (rel. error) | 2D swing kept per half period | 2D settled quadrupole | 2D Laplace | 2D particles lost | 3D period | 3D swing kept | 3D settled quadrupole | 3D Laplace |")
print("|---|---|---|---|---|---|---|---|---|---|")
for m in ["surface_energy_shifted_grid", "surface_energy_grid", "surface_energy_normalised",
          "surface_energy", "colour_field"]:
    row = [f"`{m}`", cell(2, m, "l2_period_rel_error", pct), cell(2, m, "l2_half_period_ratio", num),
           cell(2, m, "l2_settled", sci), cell(2, m, "laplace_rel_error", pct),
           cell(2, m, "particles_lost", lambda v: f"{v:.0f}"),
           cell(3, m, "l2_period_rel_error", pct), cell(3, m, "l2_half_period_ratio", num),
           cell(3, m, "l2_settled", sci), cell(3, m, "laplace_rel_error", pct)]
    print("| " + " | ".join(row) + " |")
print()
print("| `surface_energy_shifted_grid`, 3D | particles | l = 2 period | swing kept | Laplace | energy injected (of σΔA) | particles lost |")
print("|---|---|---|---|---|---|---|")
for dx, suffix in [("0.5 mm", "_0.0005"), ("0.33 mm", "_0.00033"), ("0.2 mm", "")]:
    m = "surface_energy_shifted_grid" + suffix
    def share(v, m=m):
        path = os.path.join(out, f"3d_{m}.json")
        return f"{100 * v / json.load(open(path))['releasable_surface_energy_j']:.2f} %"
    row = [dx, cell(3, m, "particles", lambda v: f"{v:,}"), cell(3, m, "l2_period_rel_error", pct),
           cell(3, m, "l2_half_period_ratio", num), cell(3, m, "laplace_rel_error", pct),
           cell(3, m, "energy_injected_j", share), cell(3, m, "particles_lost", lambda v: f"{v:.0f}")]
    print("| " + " | ".join(row) + " |")
print()
print("| 3D shifted grid, 0.2 mm, side by side | lattice | l = 2 period | swing kept | Laplace | energy injected (of σΔA) | s/step (1 thread) |")
print("|---|---|---|---|---|---|---|")
for m, lattice in [("surface_energy_shifted_grid", "cubic"),
                  ("surface_energy_shifted_grid_face_centred", "face_centred")]:
    path = os.path.join(out, f"3d_{m}.json")
    if not os.path.exists(path):
        continue
    j = json.load(open(path))
    row = [f"`{m}`", lattice, pct(j["l2_period_rel_error"]),
           num(j["l2_half_period_ratio"]), pct(j["laplace_rel_error"]),
           f"{100 * j['energy_injected_j'] / j['releasable_surface_energy_j']:.2f} %",
           re.search(r"([0-9.e+-]+) s/step", open(path[:-5] + ".txt").read()).group(1)]
    print("| " + " | ".join(row) + " |")
PY
