#!/bin/bash
# CHANGELOG.md from the history: every commit on main, newest first, under its date.
#   scripts/changelog.sh > CHANGELOG.md
set -euo pipefail
cd "$(dirname "$0")/.."
echo "# Changelog"
echo
echo 'Every change on `main`, newest first, by date and commit (`git log --no-merges`).'
git log --no-merges --date=short --format='%ad %h %s' | awk '
  { date = $1; hash = $2; $1 = ""; $2 = ""; sub(/^  /, "");
    if (date != last) { printf "\n## %s\n\n", date; last = date }
    printf "- `%s` %s\n", hash, $0 }'
