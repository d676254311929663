#!/bin/bash
# One whole shot timed by two pcsph binaries (or one binary with two option sets) at the same
# time, one thread each, so that both see the same machine: `pcsph bench --shot SCENE
# --threads 1` for each case, the cases' reports one after the other:
#   scripts/bench_shot_pair.sh SCENE "LABEL=BINARY [OPTIONS]" "LABEL=BINARY [OPTIONS]" > RESULT
# e.g. the binary of an earlier commit (built in a `git worktree`) with `--iterations 5` against
# this one. The ratio of the two wall times is the comparison; each absolute time is one
# thread's on a machine shared with the other run.
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
SCENE=${1:?usage: scripts/bench_shot_pair.sh SCENE \"LABEL=BINARY [OPTIONS]\" \"LABEL=BINARY [OPTIONS]\"}
shift
[ $# -eq 2 ] || { echo "give two cases" >&2; exit 1; }
echo "# commit $(git rev-parse --short HEAD), $(date -u '+%F %H:%M'), $(nproc) cores, load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
k=0
for case in "$@"; do
  read -r bin options <<< "${case#*=}"
  echo "# ${case%%=*}: $bin ($("$bin" --version)): pcsph bench --shot $SCENE --threads 1 $options"
  # shellcheck disable=SC2086 # the options are words
  "$bin" bench --shot "$SCENE" --threads 1 $options > "$TMP/$k.txt" 2>&1 &
  k=$((k + 1))
done
wait
k=0
for case in "$@"; do
  sed "s/^/${case%%=*}: /" "$TMP/$k.txt"
  k=$((k + 1))
done
echo "# load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
