# bench_rounds ROUNDS PATTERN "LABEL BINARY SCENE [BENCH OPTIONS]"...: `pcsph bench` on 2 threads
# (5 steps after 2 warm-up, no export; from rest unless the options say `--from-frame FRAME`)
# of every case in each of ROUNDS rounds, the order rotated
# each round so that the machine's drift spreads over all of them; the output lines matching
# the extended regex PATTERN, each prefixed with "LABEL round R: ". Sourced by the scripts that
# compare options or binaries side by side.
bench_rounds() {
  local rounds=$1 pattern=$2 r case label bin scene options
  shift 2
  local cases=("$@")
  for r in $(seq "$rounds"); do
    for case in "${cases[@]}"; do
      read -r label bin scene options <<< "$case"
      # shellcheck disable=SC2086 # the options are words
      "$bin" bench "$scene" --threads 2 --steps 5 --no-export $options 2>&1 \
        | grep -E "$pattern" | sed "s/^ */$label round $r: /"
    done
    cases=("${cases[@]:1}" "${cases[0]}")
  done
}
