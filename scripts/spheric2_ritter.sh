#!/bin/bash
# SPHERIC Test 2's water levels H2 and H3 against Ritter's (1892) ideal dam break (an
# instantaneous release over a dry, frictionless bed: h = (2√(gH) − x/t)² / 9g at a distance x
# downstream of the dam), the measured series and the simulated ones, over the time windows in
# which the ideal solution holds at each gauge (after the front has passed, before the wave the
# box reflects comes back). Reads the committed probe series, runs nothing:
#   scripts/spheric2_ritter.sh > docs/results/spheric2_ritter.txt
set -euo pipefail
cd "$(dirname "$0")/.."
python3 - docs/results/spheric2_dx0.02_wall_shepard/probes.csv \
  docs/results/spheric2_dx0.02_no_tension/probes.csv \
  docs/results/spheric2_variants/beta1_no_tension.csv \
  docs/results/spheric2_variants/paper.csv \
  docs/results/spheric2_variants/diffusion.csv <<'PY'
import bisect, csv, math, sys

G, DEPTH, DAM_X = 9.81, 0.55, 1.992   # the scene: 0.55 m of water from x = 1.992 m to the end wall
LABELS = {
    "spheric2_dx0.02_wall_shepard": "0.02 m, shipped options (β = 1, δ = 0.1, no tension, wall average)",
    "spheric2_dx0.02_no_tension": "0.02 m, the same with the mirrored wall term",
    "beta1_no_tension": "0.04 m, β = 1, δ = 0.1, no tension, mirrored wall term",
    "paper": "0.04 m, the paper's correction alone",
    "diffusion": "0.04 m, δ = 0.1 alone (mirrored wall term)",
}
# Gauge x (m) and the window (s): the front passes H3 by 0.3 s, and the bore the box
# reflects at 0.41 s reaches H2 (0.17 m upstream of the face) by 0.45 s and H3 later than 0.8 s.
GAUGES = {"H2": (0.992, 0.35, 0.45), "H3": (1.488, 0.30, 0.80)}


def ritter(x, t):
    c0 = math.sqrt(G * DEPTH)
    xi = (DAM_X - x) / t
    if xi >= 2 * c0:
        return 0.0
    if xi <= -c0:
        return DEPTH
    return (2 * c0 - xi) ** 2 / (9 * G)


def rms(a, b):
    return math.sqrt(sum((p - q) ** 2 for p, q in zip(a, b)) / len(a))


rows = [r for r in csv.reader(open("data/reference/spheric_test2_kleefsman_water_level.csv"))
        if r and not r[0].startswith("#")]
head, rows = rows[0], rows[1:]
runs = []
for path in sys.argv[1:]:
    r = list(csv.reader(open(path)))
    name = path.split("/")[-1][:-4]
    if name == "probes":
        name = path.split("/")[-2]
    runs.append((LABELS[name], path, r[0], [float(x[0]) for x in r[1:]], r[1:]))
print("SPHERIC Test 2 water levels against Ritter's ideal dam break (H = 0.55 m, dam at x = 1.992 m)")
print("measured: data/reference/spheric_test2_kleefsman_water_level.csv (1 kHz)")
for gauge, (x, t0, t1) in GAUGES.items():
    k = head.index(gauge + "_m")
    pts = [(float(r[0]), float(r[k])) for r in rows if t0 <= float(r[0]) <= t1]
    ts = [t for t, _ in pts]
    exp = [h for _, h in pts]
    ideal = [ritter(x, t) for t in ts]
    print(f"\n{gauge} (x = {x} m), {t0}-{t1} s, {len(pts)} samples: mean level measured "
          f"{sum(exp) / len(exp):.3f} m, Ritter {sum(ideal) / len(ideal):.3f} m; "
          f"measured vs Ritter RMS {rms(exp, ideal):.4f} m")
    print("| run | series | mean (m) | vs Ritter RMS (m) | vs measured RMS (m) |")
    print("|---|---|---|---|---|")
    for label, path, sh, st, sr in runs:
        j = sh.index(gauge)
        sim = []
        for t in ts:
            i = min(max(bisect.bisect_left(st, t), 1), len(st) - 1)
            a = (t - st[i - 1]) / (st[i] - st[i - 1])
            sim.append(float(sr[i - 1][j]) * (1 - a) + float(sr[i][j]) * a)
        print(f"| {label} | `{path}` | {sum(sim) / len(sim):.3f} | {rms(sim, ideal):.4f} "
              f"| {rms(sim, exp):.4f} |")
PY
