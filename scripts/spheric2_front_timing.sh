#!/bin/bash
# When the dam-break front reaches the level gauges of SPHERIC Test 2, by solver option: the
# shipped scene and variants of it (each with one change), `pcsph validate spheric2 --spacing DX
# --until T --series`, one thread per run, two at a time. Prints per run the first time H3
# (0.504 m downstream of the dam) and H2 (1.000 m) read above 5 mm, against the measured, and
# P1's peak and its separate rises (validate's own report):
#   scripts/spheric2_front_timing.sh [DX] [UNTIL] > docs/results/spheric2_front_timing.txt
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
. scripts/lib/two_at_a_time.sh
DX=${1:-0.04}
UNTIL=${2:-0.7}
S=scenes/spheric2.toml
echo "# commit $(git rev-parse --short HEAD), $(date -u '+%F %H:%M'), $(nproc) cores, load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# pcsph validate spheric2 --scene VARIANT --threads 1 --spacing $DX --until $UNTIL --series; two runs at a time"
cp "$S" "$TMP/shipped.toml"
sed 's/^max = \[3.22, 1.0, 0.55\]$/max = [3.22, 1.0, 0.55]\njitter = 0.2/' "$S" > "$TMP/jitter_0.2.toml"
sed 's/^no_tension = true$/no_tension = false/' "$S" > "$TMP/with_tension.toml"
sed 's/^density_error = 1.0$/density_error = 0.0/' "$S" > "$TMP/beta_0.toml"
sed 's/^artificial_viscosity = 0.02$/artificial_viscosity = 0.0/' "$S" > "$TMP/alpha_0.toml"
sed 's/^density_diffusion = 0.1$/density_diffusion = 0.0/' "$S" > "$TMP/delta_0.toml"
sed 's/^method = "bao2009"$/method = "wcsph"/; s/^density_error = 1.0$/density_error = 0.0/' "$S" > "$TMP/wcsph.toml"
sed 's/^dt = "4e-4 s"$/dt = "2e-4 s"/' "$S" > "$TMP/dt_half.toml"
sed 's/^dt = "4e-4 s"$/dt = "4e-4 s"\nboundary_cell = 0.5/' "$S" > "$TMP/boundary_cell_0.5.toml"
VARIANTS="shipped jitter_0.2 with_tension beta_0 alpha_0 delta_0 wcsph dt_half boundary_cell_0.5"
for v in $VARIANTS; do
  [ "$v" = shipped ] || ! cmp -s "$S" "$TMP/$v.toml" || { echo "variant $v changed nothing" >&2; exit 1; }
done
one() {
  "$BIN" validate spheric2 --scene "$TMP/$1.toml" --threads 1 --spacing "$DX" --until "$UNTIL" \
    --series "$TMP/$1.csv" > "$TMP/$1.out" 2>&1 || true
}
# shellcheck disable=SC2086 # the variants are words
two_at_a_time one $VARIANTS
first_wet() { # FILE COLUMN: the first time the column reads above 5 mm
  awk -F, -v c="$2" 'NR > 1 && $1 !~ /^#/ && $c + 0 > 0.005 {print $1 + 0; exit}' "$1"
}
level=data/reference/spheric_test2_kleefsman_water_level.csv
# The reference's columns: time, H1, H2, H3, H4; the series': time, P1..P8, H1..H4.
printf '%-18s %9s %9s %11s %8s %s\n' run "H3 wet s" "H2 wet s" "P1 peak Pa" "P1 at s" "P1 rises"
printf '%-18s %9.4f %9.4f %11s %8s %s\n' measured "$(first_wet $level 4)" "$(first_wet $level 3)" 11239 0.415 1
for v in $VARIANTS; do
  if ! grep -q '^   P1 ' "$TMP/$v.out"; then
    printf '%-18s   %s\n' "$v" "$(grep -m1 error "$TMP/$v.out" || echo 'no result')"
    continue
  fi
  read -r _ _ _ peak _ t _ rises <<< "$(grep '^   P1 ' "$TMP/$v.out")"
  printf '%-18s %9.4f %9.4f %11s %8s %s\n' "$v" "$(first_wet "$TMP/$v.csv" 12)" "$(first_wet "$TMP/$v.csv" 11)" "$peak" "$t" "$rises"
done
echo "# load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
