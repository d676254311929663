#!/usr/bin/env bash
# Render every POV-Ray frame of a pcsph run, headless, and assemble a video.
#
#   render/render.sh RUN_DIR [--width W] [--height H] [--aa A] [--first K] [--last K]
#                    [--threads N] [--no-video] [--log FILE]
#
# Needs povray 3.7 (Debian/Ubuntu: apt-get install -y povray); ffmpeg is optional (shot.mp4).
# Reads RUN_DIR/pov/scene.pov (written by pcsph when "pov" output is on) and
# RUN_DIR/pov/frame_NNNNN.inc; writes RUN_DIR/render/frame_NNNNN.png and, with ffmpeg and
# without --no-video, RUN_DIR/render/shot.mp4 at the run's fps (render/video.sh). povray's
# messages go to RUN_DIR/render/povray.log (--log: another file, relative to RUN_DIR).
# --threads: povray's render threads (default: povray's own, one per core).
set -euo pipefail

usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 1; }
[ $# -ge 1 ] || usage
RUN=$1; shift
W=1280; H=720; AA=0.3; FIRST=0; LAST=-1; VIDEO=1; LOG=render/povray.log; THREADS=()
while [ $# -gt 0 ]; do
  case $1 in
    --width) W=$2; shift 2 ;;
    --height) H=$2; shift 2 ;;
    --aa) AA=$2; shift 2 ;;
    --first) FIRST=$2; shift 2 ;;
    --last) LAST=$2; shift 2 ;;
    --threads) THREADS=(+WT"$2"); shift 2 ;;
    --no-video) VIDEO=0; shift ;;
    --log) LOG=$2; shift 2 ;;
    *) echo "render.sh: unknown option $1" >&2; usage ;;
  esac
done
command -v povray >/dev/null || { echo "render.sh: povray not found; install it: apt-get install -y povray" >&2; exit 1; }
[ -f "$RUN/pov/scene.pov" ] || { echo "render.sh: $RUN/pov/scene.pov missing: run with \"pov\" in [output] formats" >&2; exit 1; }

HERE=$(cd "$(dirname "$0")" && pwd)
cd "$RUN"
mkdir -p render "$(dirname "$LOG")"
: > "$LOG"
n=0
for inc in pov/frame_*.inc; do
  [ -e "$inc" ] || { echo "render.sh: no frames in $RUN/pov" >&2; exit 1; }
  k=${inc#pov/frame_}; k=${k%.inc}; i=$((10#$k))
  [ "$i" -ge "$FIRST" ] || continue
  [ "$LAST" -lt 0 ] || [ "$i" -le "$LAST" ] || continue
  if ! povray +Ipov/scene.pov +Lpov +Orender/frame_$k.png +W"$W" +H"$H" -D +A"$AA" +FN ${THREADS[@]+"${THREADS[@]}"} \
       Declare=Frame="$i" >>"$LOG" 2>&1; then
    echo "render.sh: povray failed on $inc, see $RUN/$LOG" >&2; exit 1
  fi
  n=$((n + 1))
  echo "rendered render/frame_$k.png"
done
echo "$n frames rendered into $RUN/render"

[ "$VIDEO" = 0 ] || bash "$HERE/video.sh" . --first "$FIRST"
