#!/bin/bash
# SPHERIC Test 2 at 0.02 m to 0.7 s with the shipped options and `no_tension = true`
# (spheric2_no_tension.toml beside this file, the paper's mirrored wall term); outputs here.
set -euo pipefail
cd "$(dirname "$0")/../../.."
D=docs/results/spheric2_dx0.02_no_tension
exec scripts/spheric2_fine.sh $D $D/spheric2_no_tension.toml
