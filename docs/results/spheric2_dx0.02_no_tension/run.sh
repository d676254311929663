#!/bin/bash
# SPHERIC Test 2 at the scene's 0.02 m (85,400 particles) to 0.7 s with the shipped options and
# `no_tension = true` (spheric2_no_tension.toml beside this file); writes spheric2.txt (the
# command, the commit and the output), spheric2.json, spheric2.png and probes.csv here.
set -euo pipefail
cd "$(dirname "$0")/../../.."
D=docs/results/spheric2_dx0.02_no_tension
BIN=${PCSPH:-target/release/pcsph}
CMD="pcsph --threads 2 validate spheric2 --scene $D/spheric2_no_tension.toml --spacing 0.02 --until 0.7 --json spheric2.json --png spheric2.png --series probes.csv"
{
  echo "\$ $CMD"
  echo "# commit $(git rev-parse --short HEAD), $(date -u +%F), $(nproc) cores shared with other work"
  # A run the stability guard stops keeps its diagnostic (the error line) in the output.
  "$BIN" --threads 2 validate spheric2 --scene $D/spheric2_no_tension.toml --spacing 0.02 --until 0.7 \
    --json $D/spheric2.json --png $D/spheric2.png --series $D/probes.csv 2>&1 | grep -v '^frame' || true
} > $D/spheric2.txt
