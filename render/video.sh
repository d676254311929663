#!/usr/bin/env bash
# Assemble a run's rendered frames into a video, when ffmpeg is installed.
#
#   render/video.sh RUN_DIR [--first K]
#
# Reads RUN_DIR/render/frame_NNNNN.png from frame K on (default 0) and writes
# RUN_DIR/render/shot.mp4 (H.264, yuv420p) at the run's fps (run.json; 30 if absent).
# Without ffmpeg it says so and exits 0: the frames are the result.
set -euo pipefail

usage() { sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 1; }
[ $# -ge 1 ] || usage
RUN=$1; shift
FIRST=0
while [ $# -gt 0 ]; do
  case $1 in
    --first) FIRST=$2; shift 2 ;;
    *) echo "video.sh: unknown option $1" >&2; usage ;;
  esac
done

cd "$RUN"
if command -v ffmpeg >/dev/null; then
  FPS=$(grep -o '"fps"[[:space:]]*:[[:space:]]*[0-9.eE+-]*' run.json 2>/dev/null | head -1 | sed 's/.*:[[:space:]]*//')
  FPS=${FPS:-30}
  ffmpeg -y -loglevel error -framerate "$FPS" -start_number "$FIRST" -i render/frame_%05d.png \
    -vf "pad=ceil(iw/2)*2:ceil(ih/2)*2" -pix_fmt yuv420p -c:v libx264 render/shot.mp4 \
    && echo "wrote $RUN/render/shot.mp4"
else
  echo "ffmpeg not found: frames only (apt-get install -y ffmpeg for shot.mp4)"
fi
