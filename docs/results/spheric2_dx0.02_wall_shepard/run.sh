#!/bin/bash
# SPHERIC Test 2 at 0.02 m to 0.7 s with scenes/spheric2.toml as shipped (β = 1, δ = 0.1, no
# tension, the loop's wall term the neighbourhood's average); outputs here.
set -euo pipefail
cd "$(dirname "$0")/../../.."
exec scripts/spheric2_fine.sh docs/results/spheric2_dx0.02_wall_shepard scenes/spheric2.toml
