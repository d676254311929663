#!/usr/bin/env bash
# Render every POV-Ray frame of a pcsph run, headless, and assemble a video.
#
#   render/render.sh RUN_DIR [--width W] [--height H] [--aa A] [--first K] [--last K]
#
# Needs povray 3.7 (Debian/Ubuntu: apt-get install -y povray); ffmpeg is optional (shot.mp4).
# Reads RUN_DIR/pov/scene.pov (written by pcsph when "pov" output is on) and
# RUN_DIR/pov/frame_NNNNN.inc; writes RUN_DIR/render/frame_NNNNN.png and, with ffmpeg,
# RUN_DIR/render/shot.mp4 at the run's fps. povray's messages go to RUN_DIR/render/povray.log.
set -euo pipefail

usage() { sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 1; }
[ $# -ge 1 ] || usage
RUN=$1; shift
W=1280; H=720; AA=0.3; FIRST=0; LAST=-1
while [ $# -gt 0 ]; do
  case $1 in
    --width) W=$2; shift 2 ;;
    --height) H=$2; shift 2 ;;
    --aa) AA=$2; shift 2 ;;
    --first) FIRST=$2; shift 2 ;;
    --last) LAST=$2; shift 2 ;;
    *) echo "render.sh: unknown option $1" >&2; usage ;;
  esac
done
command -v povray >/dev/null || { echo "render.sh: povray not found; install it: apt-get install -y povray" >&2; exit 1; }
[ -f "$RUN/pov/scene.pov" ] || { echo "render.sh: $RUN/pov/scene.pov missing: run with \"pov\" in [output] formats" >&2; exit 1; }

cd "$RUN"
mkdir -p render
: > render/povray.log
n=0
for inc in pov/frame_*.inc; do
  [ -e "$inc" ] || { echo "render.sh: no frames in $RUN/pov" >&2; exit 1; }
  k=${inc#pov/frame_}; k=${k%.inc}; i=$((10#$k))
  [ "$i" -ge "$FIRST" ] || continue
  [ "$LAST" -lt 0 ] || [ "$i" -le "$LAST" ] || continue
  if ! povray +Ipov/scene.pov +Lpov +Orender/frame_$k.png +W"$W" +H"$H" -D +A"$AA" +FN \
       Declare=Frame="$i" >>render/povray.log 2>&1; then
    echo "render.sh: povray failed on $inc, see $RUN/render/povray.log" >&2; exit 1
  fi
  n=$((n + 1))
  echo "rendered render/frame_$k.png"
done
echo "$n frames rendered into $RUN/render"

if command -v ffmpeg >/dev/null; then
  FPS=$(grep -o '"fps"[[:space:]]*:[[:space:]]*[0-9.eE+-]*' run.json 2>/dev/null | head -1 | sed 's/.*:[[:space:]]*//')
  FPS=${FPS:-30}
  ffmpeg -y -loglevel error -framerate "$FPS" -start_number "$FIRST" -i render/frame_%05d.png \
    -vf "pad=ceil(iw/2)*2:ceil(ih/2)*2" -pix_fmt yuv420p -c:v libx264 render/shot.mp4 \
    && echo "wrote $RUN/render/shot.mp4"
else
  echo "ffmpeg not found: frames only (apt-get install -y ffmpeg for shot.mp4)"
fi
