#!/usr/bin/env bash
# Wall times of the Snakemake workflow against pcsph in one process, written as a Markdown
# table (docs/workflow_engine_bench.md is this script's output):
#   * a tiny sweep (hydrostatic tank, 2 methods x 2 c, 100 particles, 250 steps a cell):
#     `pcsph sweep` in-process (--jobs 1 and 2) against the workflow at -j 1 and -j 2; the
#     difference over the workflow's jobs is its overhead per job;
#   * rendering 20 POV-Ray frames (W x H, default 160x90) of a 125-particle shot: render.sh in
#     one process against the workflow's chunk jobs (10 frames each) at -j 1 and -j 2.
#
#   workflow/bench.sh [OUT.md]        # PCSPH (default target/release/pcsph), PCSPH_SNAKEMAKE,
#                                     # W, H (render size) from the environment
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
PCSPH=${PCSPH:-$REPO/target/release/pcsph}
SM=${PCSPH_SNAKEMAKE:-snakemake}
OUT=${1:-$REPO/docs/workflow_engine_bench.md}
W=${W:-160}; H=${H:-90}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"

seconds() { # run "$@" quietly, print its wall seconds
  local t0=$EPOCHREALTIME
  "$@" >"$T/last.log" 2>&1 || { cat "$T/last.log" >&2; exit 1; }
  awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }'
}
wf() { "$SM" --snakefile "$REPO/workflow/Snakefile" --configfile "$T/config.yaml" --scheduler greedy "$@"; }
jobs_run() { grep -o '[0-9]* of [0-9]* steps' "$T/last.log" | tail -1 | cut -d' ' -f3; }

GRID="--methods wcsph,bao2009 --c 20,30 --dt 4e-4 --spacing 0.05 --until 0.1"
SCENE=$REPO/scenes/hydrostatic2d.toml
cat > config.yaml <<CFG
pcsph: $PCSPH
results: res
sweeps:
  tank:
    scene: $SCENE
    methods: [wcsph, bao2009]
    c: [20, 30]
    dt: [4e-4]
    spacing: 0.05
    until: 0.1
CFG
in1=$(seconds "$PCSPH" sweep "$SCENE" $GRID --jobs 1 --out direct)
in2=$(seconds "$PCSPH" sweep "$SCENE" $GRID --jobs 2 --out direct)
rm -rf res .snakemake; wf1=$(seconds wf -j 1); n=$(jobs_run)
rm -rf res .snakemake; wf2=$(seconds wf -j 2)

cat > config.yaml <<CFG
pcsph: $PCSPH
results: res
shots:
  s:
    scene: $REPO/scenes/tank3d_tiny.toml
    threads: 1
    links: 2
    render: true
render: {width: $W, height: $H, chunk: 10, threads: 1, seconds_per_frame: 10}
CFG
rm -rf res .snakemake
wf -j 2 res/shots/s/check.txt >"$T/last.log" 2>&1 || { cat "$T/last.log" >&2; exit 1; }
RUN=res/shots/s/run
r1=$(seconds bash "$REPO/render/render.sh" "$RUN" --width "$W" --height "$H" --threads 1 --no-video)
rm -rf "$RUN/render"; rj1=$(seconds wf -j 1)
rm -rf "$RUN/render" res/shots/s/render; rj2=$(seconds wf -j 2)
frames=$(ls "$RUN"/render/frame_*.png | wc -l)

per_job() { awk -v w="$1" -v i="$2" -v n="$3" 'BEGIN { printf "%.2f", (w - i) / n }'; }
{
  echo "Measured by \`workflow/bench.sh\` ($(date -u +%Y-%m-%d), commit $(git -C "$REPO" rev-parse --short HEAD),"
  echo "$(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at the end: the machine was shared;"
  echo "snakemake $("$SM" --version), $(povray --version 2>&1 | grep -m1 -o 'POV-Ray [0-9.]*'))."
  echo
  echo "| what | command | wall s |"
  echo "|---|---|---|"
  echo "| tiny sweep, in-process, 1 worker | \`pcsph sweep scenes/hydrostatic2d.toml $GRID --jobs 1\` | $in1 |"
  echo "| tiny sweep, in-process, 2 workers | same, \`--jobs 2\` | $in2 |"
  echo "| tiny sweep, workflow, -j 1 | \`snakemake -j 1\`: $n jobs (plan, cost, 4 cells, merge, all) | $wf1 |"
  echo "| tiny sweep, workflow, -j 2 | \`snakemake -j 2\` | $wf2 |"
  echo "| $frames frames ${W}x${H}, render.sh, 1 process | \`render/render.sh RUN --threads 1\` | $r1 |"
  echo "| $frames frames, workflow, -j 1 (2 chunk jobs, 1 povray thread each) | \`snakemake -j 1\` | $rj1 |"
  echo "| $frames frames, workflow, -j 2 | \`snakemake -j 2\` | $rj2 |"
  echo
  echo "Workflow overhead per job (sweep, -j 1): ($wf1 − $in1) / $n = $(per_job "$wf1" "$in1" "$n") s."
  echo "Render speed-up of 2 parallel chunk jobs over 1: $(awk -v a="$rj1" -v b="$rj2" 'BEGIN { printf "%.2f", a / b }')×."
} > "$OUT"
cat "$OUT"
