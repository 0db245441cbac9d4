#!/usr/bin/env bash
# levysim render --animate end to end: MP4 and GIF files checked by an independent reader
# (audit/video_check.py, written from the ISO base media and GIF89a specifications, with
# no FFmpeg), the same bytes on a second run, and bad options refused with exit 2 before
# anything is written.
set -u
bin=$1
src=$2
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
# shellcheck source=check.sh
source "$(dirname "${BASH_SOURCE[0]}")/check.sh"
video() {  # video NAME FILE CHECKER-OPTIONS...
  local name=$1 file=$2
  shift 2
  if out=$("$py" "$src/tests/audit/video_check.py" "$file" "$@" 2>&1); then
    echo "ok   $name: $out"
  else
    echo "FAIL $name: $out"; fail=1
  fi
}

cd "$src" || exit 1
check "run 2D" 0 "$bin" run worlds/paper_two_clusters.yaml --set stop.max_time=3000 --out "$tmp/r2" --quiet
check "run quadrotor" 0 "$bin" run worlds/quadrotor_two_clusters.yaml --set stop.max_time=300 --out "$tmp/rq" --quiet

check "mp4, top view" 0 "$bin" render "$tmp/r2" --animate "$tmp/a.mp4" --duration 2 --video-size 640x360
video "mp4, top view" "$tmp/a.mp4" --frames 60 --size 640x360 --fps 30
grep -q "animated $tmp/a.mp4 (60 frames" "$tmp/out" || { echo "FAIL mp4: $(cat "$tmp/out")"; fail=1; }

check "mp4 again" 0 "$bin" render "$tmp/r2" --animate "$tmp/b.mp4" --duration 2 --video-size 640x360
cmp -s "$tmp/a.mp4" "$tmp/b.mp4" || { echo "FAIL the same animation twice differs"; fail=1; }
check "gif, defaults" 0 "$bin" render "$tmp/r2" --animate "$tmp/a.gif" --duration 2
video "gif, defaults" "$tmp/a.gif" --frames 30 --size 800x450 --fps 15
check "mp4 by speed-up" 0 "$bin" render "$tmp/r2" --animate "$tmp/s.mp4" --speedup 1000 --video-size 640x360 --fps 20
video "mp4 by speed-up" "$tmp/s.mp4" --frames 61 --fps 20  # 3000 s at 1000x: 60 frame periods
check "3D quadrotor, orbit" 0 "$bin" render "$tmp/rq" --animate "$tmp/q.mp4" --animate-view 3d --orbit 90 --duration 1 --video-size 640x360 --theme dark
video "3D quadrotor, orbit" "$tmp/q.mp4" --frames 30 --size 640x360 --fps 30

check "one frame as PNG" 0 "$bin" render "$tmp/r2" --animate "$tmp/f.png" --frame-at 1500 --video-size 1280x720
"$py" - "$tmp/f.png" <<'PY' || { echo "FAIL the frame is not a 1280x720 PNG"; fail=1; }
import struct, sys
b = open(sys.argv[1], "rb").read(24)
assert b[:8] == b"\x89PNG\r\n\x1a\n" and b[12:16] == b"IHDR", "not a PNG"
assert struct.unpack(">II", b[16:24]) == (1280, 720), struct.unpack(">II", b[16:24])
PY
check "frame needs a png" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.mp4" --frame-at 10
check "a png needs the frame" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.png"

# Refused before any work: exit 2, and no file.
check "not mp4 or gif" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.avi"
grep -q "neither" "$tmp/err" || { echo "FAIL .avi message: $(cat "$tmp/err")"; fail=1; }
check "odd mp4 size" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.mp4" --video-size 641x360
grep -q -- "--video-size" "$tmp/err" || { echo "FAIL odd size message: $(cat "$tmp/err")"; fail=1; }
check "orbit without 3d" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.mp4" --orbit 90
check "gif too fast" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.gif" --fps 60
check "duration without animate" 2 "$bin" render "$tmp/r2" --duration 5 --out "$tmp/png"
check "duration and speed-up" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.mp4" --duration 5 --speedup 10
check "no such folder" 2 "$bin" render "$tmp/r2" --animate "$tmp/nope/x.mp4"
check "zero duration" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.mp4" --duration 0
check "summary-only run" 2 "$bin" render "$tmp/missing" --animate "$tmp/x.mp4"
check "too many frames" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.mp4" --duration 7200 --fps 60
check "one frame is no video" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.mp4" --duration 0.02
check "speed-up too slow" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.mp4" --speedup 0.001
grep -q -- "--speedup" "$tmp/err" || { echo "FAIL --speedup message: $(cat "$tmp/err")"; fail=1; }
for opt in "--out $tmp/o" "--format svg" "--size 800x600" "--figsize 3x3in" "--dpi 150" "--view3d"; do
  # shellcheck disable=SC2086
  check "animate refuses $opt" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.mp4" $opt
done
check "frame refuses --fps" 2 "$bin" render "$tmp/r2" --animate "$tmp/x.png" --frame-at 10 --fps 10
check "frame name in capitals" 0 "$bin" render "$tmp/r2" --animate "$tmp/F.PNG" --frame-at 10
ls "$tmp"/x.* "$tmp"/*.tmp.* "$tmp/png" >/dev/null 2>&1 && { echo "FAIL a refused animation left a file"; fail=1; }
check "render help" 0 "$bin" render --help
grep -q -- "--animate" "$tmp/out" || { echo "FAIL render --help lacks --animate"; fail=1; }

# The checker itself must catch a truncated file.
head -c 20000 "$tmp/a.mp4" >"$tmp/cut.mp4"
if "$py" "$src/tests/audit/video_check.py" "$tmp/cut.mp4" --frames 60 >/dev/null 2>&1; then
  echo "FAIL video_check accepted a truncated MP4"; fail=1
fi
exit $fail
