#!/bin/bash
# How reproducible the kicked 2D drop's l = 2 measures are (docs/surface_tension.md, "How
# much a single run says"): the l = 2 straining flow of 0.03 m/s given at eight times from
# 0.050 to 0.085 s, 625 particles at 0.2 mm, to 0.3 s, one thread per run, two at a time.
# Writes docs/results/drop2d_l2_spread/MODEL_AT.{txt,json} and table.md.
#   docs/results/run_drop2d_l2_spread.sh [MODEL ...]   (default: surface_energy_shifted_grid)
. "$(dirname "$0")/../../scripts/lib/preamble.sh" || exit 1
out=docs/results/drop2d_l2_spread
mkdir -p "$out"
models=("${@:-surface_energy_shifted_grid}")
for model in "${models[@]}"; do
    for pair in "0.050 0.055" "0.060 0.065" "0.070 0.075" "0.080 0.085"; do
        for at in $pair; do
            "$BIN" --threads 1 validate drop --dim 2 --model "$model" --until 0.3 \
                --l2-velocity 0.03 --l2-at "$at" --json "$out/${model}_$at.json" \
                > "$out/${model}_$at.txt" 2>&1 &
        done
        wait
    done
done
python3 - "$out" > "$out/table.md" <<'PY'
import glob, json, os, statistics, sys
out = sys.argv[1]
keys = [("l2_period_rel_error", "l = 2 period", 100, "%+.1f %%"),
        ("l2_half_period_ratio", "swing kept", 1, "%.2f"),
        ("laplace_rel_error", "Laplace", 100, "%+.1f %%"),
        ("energy_injected_j", "energy injected (of σΔA)", 100, "%.2f %%")]
runs = {}
for path in sorted(glob.glob(os.path.join(out, "*.json"))):
    model, at = os.path.basename(path)[:-5].rsplit("_", 1)
    j = json.load(open(path))
    row = {k: j[k] * (1 / j["releasable_surface_energy_j"] if k == "energy_injected_j" else 1)
           for k, *_ in keys}
    runs.setdefault(model, []).append((at, row))
print("| model | kick at (s) | " + " | ".join(k[1] for k in keys) + " |")
print("|---" * (len(keys) + 2) + "|")
for model, rows in runs.items():
    for at, row in rows:
        cells = [k[3] % (row[k[0]] * k[2]) for k in keys]
        print(f"| `{model}` | {at} | " + " | ".join(cells) + " |")
    stats = []
    for k in keys:
        v = [r[k[0]] * k[2] for _, r in rows]
        stats.append((k[3] % statistics.mean(v)) + " ± " + (k[3] % statistics.stdev(v)).lstrip("+"))
    print(f"| `{model}` | mean ± sd of {len(rows)} | " + " | ".join(stats) + " |")
PY
cat "$out/table.md"
