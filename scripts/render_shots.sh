#!/bin/bash
# The full-size "after" renders of docs/renders.md (and the terrain's "before"): export the
# frame's POV-Ray include with the scene's current [output] settings and templates, render it at
# 1280 x 720 on 2 threads (nice 10), scale it to 720 px wide into docs/img, and collect povray's
# resolution and Trace Time of every shot into docs/render_times_full.txt:
#   scripts/render_shots.sh [NAME ...]   # wetbed, terrain_full, terrain_full_before, times;
#                                        # drop_full, drop_full_before, drop_times;
#                                        # casa_full, casa_full_before, casa_times;
#                                        # drop_settle (the settling drop's frames and table)
# "times" only re-reads the povray logs. Runs: out/wetbed01 (docs/renders.md), and
# out/terrain_full / out/terrain_full_before, each holding run.json and ply/frame_00050.ply of
# the full-size terrain run ($TERRAIN_FULL, copied so the shared run directory is not written);
# out/drop_full, the full-size cube drop (scenes/drop.toml, the paper's settings) run here to
# the paper's 0.114 s frame (frame 27 at 240 fps, 0.1125 s), and a copy of it for "before";
# out/casa_full / out/casa_full_before, run.json and frame 57 (the paper's 1.14 s) of the
# full-size CASA 2009 run ($CASA_FULL); out/drop_settle_full, the full-size settling drop
# (scenes/drop_settle.toml as shipped, PLY frames every 0.025 s) run here to 2 s.
# shellcheck source=lib/preamble.sh
. "$(dirname "$0")/lib/preamble.sh" || exit 1
mkdir -p out/sc

# copy_frame SRC NAME K: a copy of run SRC's run.json and PLY frame K in out/NAME, so that
# exports do not write into SRC (the shared full-size run, or the "after" run for "before").
copy_frame() {
  local k
  k=$(printf '%05d' "$3")
  mkdir -p "out/$2/ply"
  [ -f "out/$2/run.json" ] || cp "$1/run.json" "out/$2/"
  [ -f "out/$2/ply/frame_$k.ply" ] || cp "$1/ply/frame_$k.ply" "out/$2/ply/"
}

# A shot scene (default the terrain) with absolute DEM paths and, for "before", all
# post-processing off: the marching-cubes mesh of splashsurf alone (the scene's radius and cube).
before_scene() {
  local name=${1:-terrain}
  sed "s|\"\\.\\./terrains/|\"$PWD/terrains/|; /^\[output\]/a mesh_cleanup = false\nmesh_smoothing_iters = 0\nmesh_normal_smoothing_iters = 0\nmesh_droplets = 0\nmesh_volume = \"free\"" \
    "scenes/$name.toml" > "out/sc/${name}_before.toml"
  echo "out/sc/${name}_before.toml"
}

# The full-size drop (15,625 particles) to 0.1125 s with PLY frames to export from.
run_drop() {
  [ -f out/drop_full/ply/frame_00027.ply ] && return
  sed 's/^formats = \["pov"\]$/formats = ["ply"]/' scenes/drop.toml > out/sc/drop_full.toml
  grep -q '^formats = \["ply"\]$' out/sc/drop_full.toml
  "$BIN" run out/sc/drop_full.toml --until 0.1125 --out out/drop_full -q --threads 2
}

# The full-size settling drop to 2 s with PLY frames every 1/DROP_SETTLE_FPS s (the scene writes
# POV-Ray every 0.1 s): the paper's frames at 0.0255 and 0.0518 s need the finer rate.
DROP_SETTLE_FPS=40
run_drop_settle() {
  [ -f out/drop_settle_full/ply/frame_00080.ply ] && return
  sed "s/^formats = \[\"pov\"\]\$/formats = [\"ply\"]/; s/^fps = 10\$/fps = $DROP_SETTLE_FPS/" scenes/drop_settle.toml \
    > out/sc/drop_settle_full.toml
  grep -q '^formats = \["ply"\]$' out/sc/drop_settle_full.toml && grep -q "^fps = $DROP_SETTLE_FPS\$" out/sc/drop_settle_full.toml
  /usr/bin/time -f "%e s wall, %M kB peak" -o out/sc/drop_settle_full.time \
    "$BIN" run out/sc/drop_settle_full.toml --out out/drop_settle_full -q --threads 2
}

# The settling drop's frames at 0, 0.025, 0.05, 0.1, 1 and 2 s rendered, and their table with
# the run's time and the povray times into docs/results/drop_settle_frames.md.
drop_settle() {
  run_drop_settle
  local k frames="0 1 2 4 40 80" cases=()
  for k in $frames; do
    local image
    image="drop_settle_t$(python3 -c "print(f'{$k / $DROP_SETTLE_FPS:g}')")"
    shot drop_settle_full "$k" scenes/drop_settle.toml "$image"
    cases+=("drop_settle_full $image")
  done
  {
    echo "# commit $(git rev-parse --short HEAD), $(date -u +%F), $(nproc) cores"
    echo "\$ pcsph run out/sc/drop_settle_full.toml --out out/drop_settle_full -q --threads 2"
    echo "# out/sc/drop_settle_full.toml: scenes/drop_settle.toml with formats = [\"ply\"], fps = $DROP_SETTLE_FPS"
    cat out/sc/drop_settle_full.time
    python3 scripts/lib/frame_table.py out/drop_settle_full drop_settle $frames
    echo
    times "$TMP/times.txt" "${cases[@]}"
    echo
    for k in 40 80; do
      python3 scripts/lib/drop_shape.py "out/drop_settle_full/ply/frame_$(printf '%05d' $k).ply" 0.0002
    done
  } > docs/results/drop_settle_frames.md
}

# shot RUN FRAME SCENE IMAGE: export, render, scale.
shot() {
  local run=$1 frame=$2 scene=$3 image=$4 k
  k=$(printf '%05d' "$frame")
  "$BIN" export "out/$run" --formats pov --first "$frame" --last "$frame" --scene "$scene" --threads 2
  (cd out && nice -n 10 bash "$run/pov/render.sh" "$run" --first "$frame" --last "$frame" \
    --width 1280 --height 720 --no-video --threads 2 --log "render/povray_$image.log")
  python3 -c 'import sys; from PIL import Image
im = Image.open(sys.argv[1]); w = 720
im.resize((w, round(im.height * w / im.width)), Image.LANCZOS).save(sys.argv[2], optimize=True)' \
    "out/$run/render/frame_$k.png" "docs/img/$image.png"
}

# times FILE "RUN IMAGE"...: povray's resolution and Trace Time of each rendered shot into FILE.
times() {
  local file=$1 case
  shift
  for case in "$@"; do
    set -- $case
    local log="out/$1/render/povray_$2.log"
    [ -f "$log" ] || continue
    echo "== docs/img/$2.png: out/$1, $(grep -m1 -o 'Image Resolution [0-9]* x [0-9]*' "$log")"
    grep -A1 "Trace Time:" "$log" | tr '\r' '\n' | grep -v '^--$'
  done | tee "$file"
}

for name in "${@:-wetbed terrain_full terrain_full_before times}"; do
  for n in $name; do
    case $n in
      wetbed) shot wetbed01 17 scenes/wetbed.toml wetbed01_after_t0.34 ;;
      terrain_full) copy_frame "$TERRAIN_FULL" terrain_full 50
        shot terrain_full 50 scenes/terrain.toml terrain_full_after_t2.0 ;;
      terrain_full_before) copy_frame "$TERRAIN_FULL" terrain_full_before 50
        shot terrain_full_before 50 "$(before_scene)" terrain_full_before_t2.0 ;;
      drop_full) run_drop
        shot drop_full 27 scenes/drop.toml drop_full_after_t0.1125 ;;
      drop_full_before) run_drop
        copy_frame out/drop_full drop_full_before 27
        shot drop_full_before 27 "$(before_scene drop)" drop_full_before_t0.1125 ;;
      casa_full) copy_frame "$CASA_FULL" casa_full 57
        shot casa_full 57 scenes/casa2009.toml casa2009_full_after_t1.14 ;;
      casa_full_before) copy_frame "$CASA_FULL" casa_full_before 57
        shot casa_full_before 57 "$(before_scene casa2009)" casa2009_full_before_t1.14 ;;
      times) times docs/render_times_full.txt "wetbed01 wetbed01_after_t0.34" \
        "terrain_full terrain_full_after_t2.0" "terrain_full_before terrain_full_before_t2.0" ;;
      drop_times) times docs/render_times_drop_full.txt "drop_full drop_full_after_t0.1125" \
        "drop_full_before drop_full_before_t0.1125" ;;
      drop_settle) drop_settle ;;
      casa_times) times docs/render_times_casa_full.txt "casa_full casa2009_full_after_t1.14" \
        "casa_full_before casa2009_full_before_t1.14" ;;
      *) echo "render_shots.sh: unknown shot $n" >&2; exit 1 ;;
    esac
  done
done
