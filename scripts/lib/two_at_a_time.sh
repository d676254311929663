# two_at_a_time FUNC CASE...: runs `FUNC` with each case's words as its arguments, two cases
# at a time (the machine's two cores), and waits for all of them.
two_at_a_time() {
  local f=$1 i=0 c
  shift
  for c in "$@"; do
    # shellcheck disable=SC2086
    "$f" $c &
    i=$((i + 1))
    if [ $((i % 2)) -eq 0 ]; then wait; fi
  done
  wait
}
