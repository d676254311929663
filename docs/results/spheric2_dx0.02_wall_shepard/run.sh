#!/bin/bash
# SPHERIC Test 2 at the scene's 0.02 m (85,400 particles) to 0.7 s with scenes/spheric2.toml as
# shipped (β = 1, δ = 0.1, no tension, the loop's wall term the neighbourhood's average); writes
# spheric2.txt (the command, the commit and the output), spheric2.json, spheric2.png and
# probes.csv here.
set -euo pipefail
cd "$(dirname "$0")/../../.."
D=docs/results/spheric2_dx0.02_wall_shepard
BIN=${PCSPH:-target/release/pcsph}
ARGS=(validate spheric2 --scene scenes/spheric2.toml --spacing 0.02 --until 0.7 --json "$D/spheric2.json" --png "$D/spheric2.png" --series "$D/probes.csv")
{
  echo "\$ pcsph --threads 2 ${ARGS[*]}"
  echo "# commit $(git rev-parse --short HEAD), $(date -u +%F), $(nproc) cores shared with other work"
  # A run the stability guard stops keeps its diagnostic (the error line) in the output.
  "$BIN" --threads 2 "${ARGS[@]}" 2>&1 | grep -v '^frame' || true
} > "$D/spheric2.txt"
