#!/bin/bash
# Two or more pcsph binaries on the same scene, `pcsph bench` on 2 threads (5 steps after 2
# warm-up, no export; from rest unless the options say `--from-frame FRAME`, a frame of a run
# of SCENE, to time a fast phase), one after the other and the order rotated each round so that
# the machine's drift spreads over all of them (scripts/lib/bench_rounds.sh); each run's step
# time and stage lines:
#   scripts/bench_binaries.sh "LABEL=BINARY LABEL=BINARY ..." SCENE [ROUNDS [BENCH OPTIONS]] > RESULT
# e.g. the binary of an earlier commit (built in a `git worktree`) against this one.
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
. scripts/lib/bench_rounds.sh
read -r -a CASES <<< "${1:?usage: scripts/bench_binaries.sh \"LABEL=BINARY ...\" SCENE [ROUNDS]}"
SCENE=${2:?a scene}
ROUNDS=${3:-3}
shift $(($# < 3 ? $# : 3))
OPTIONS="$*"
echo "# commit $(git rev-parse --short HEAD), $(date -u '+%F %H:%M'), $(nproc) cores, load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
for case in "${CASES[@]}"; do
  echo "# ${case%%=*}: ${case#*=} ($("${case#*=}" --version))"
done
[ -n "$OPTIONS" ] && echo "# options: $OPTIONS"
cases=()
for case in "${CASES[@]}"; do
  cases+=("${case%%=*} ${case#*=} $SCENE $OPTIONS")
done
bench_rounds "$ROUNDS" 's/step|^  (neighbors|forces|correction|density|integrate) ' "${cases[@]}"
echo "# load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
