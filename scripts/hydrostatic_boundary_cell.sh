#!/bin/bash
# The tanks at rest of `pcsph validate hydrostatic` with the shot scenes' options (β = 1,
# δ = 0.1, the loop's wall average) against the boundary grid's node spacing and the
# hydrostatic density difference the diffusion subtracts, one thread per run, two runs at a time:
#   scripts/hydrostatic_boundary_cell.sh > docs/results/hydrostatic_boundary_cell.txt
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
# shellcheck source=lib/two_at_a_time.sh
. scripts/lib/two_at_a_time.sh
echo "# commit $(git rev-parse --short HEAD), $(date -u +%F), 1 thread per run"
one() { # dim cell hydrostatic
  "$BIN" --threads 1 validate hydrostatic --dim "$1" --density-error 1 --density-diffusion 0.1 \
    --boundary-cell "$2" --diffusion-hydrostatic "$3" 2> /dev/null > "$TMP/$1_$2_$3.txt"
}
cases=()
for d in 2 3; do
  for c in 0.5 0.25; do
    for h in equation_of_state correction; do cases+=("$d $c $h"); done
  done
done
for h in equation_of_state correction; do cases+=("2 0.125 $h"); done
two_at_a_time one "${cases[@]}"
printf '%-4s %-6s %-18s %s\n' dim cell hydrostatic "corrected / p error / p bias / drift dx / mean dx / kinetic J / largest drift from (m)"
for c in "${cases[@]}"; do
  # shellcheck disable=SC2086
  set -- $c
  printf '%-4s %-6s %-18s %s\n' "$1" "$2" "$3" "$(grep -E '^ +true' "$TMP/$1_$2_$3.txt" | tr -s ' ')"
done
