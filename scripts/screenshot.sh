#!/usr/bin/env bash
# Screenshot of a polydem recording taken by the Rerun viewer itself, headless.
#
#   scripts/screenshot.sh [FILE.rrd] [OUT.png]
#
# Without FILE.rrd it first makes one: a short shear run with --rrd from PACKING (default
# the shipped 1500-grain sample; empty: `shear` generates one) with STRAIN and VELOCITY
# below, the README's command but with fewer frames (RRD_EVERY, default 2900 steps: about
# 15 frames, 3 MB, see step 4).
# Installs what it needs: the viewer of the SDK's exact version (pip rerun-sdk==0.36.3; a
# newer viewer is not guaranteed to read the files), xvfb, mesa's Vulkan drivers (lavapipe,
# a CPU Vulkan) and xdotool (to park the pointer off the window, or the viewer shows a
# hover tooltip). Then `rerun rrd verify FILE`, then the screenshot with
# WGPU_BACKEND=vulkan (under Xvfb, or headless: METHOD below).
set -euo pipefail
cd "$(dirname "$0")/.."

RERUN_VERSION=0.36.3
RRD="${1:-}"
PNG="${2:-docs/book/src/images/shear_rerun.png}"
PACKING="${PACKING-data/packing-iso-1500-s1.json}"
STRAIN="${STRAIN:-0.05}"
VELOCITY="${VELOCITY:-0.4}"
RRD_EVERY="${RRD_EVERY:-2900}"
WINDOW="${WINDOW:-1600x1000}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/polydem-target}"

# 1. What it needs.
installed="$(rerun --version 2>/dev/null || true)"
case "$installed" in
    "rerun-cli $RERUN_VERSION "*) ;;
    *) pip install "rerun-sdk==$RERUN_VERSION" ;;
esac
missing=()
command -v xvfb-run >/dev/null || missing+=(xvfb xauth)
command -v xdotool >/dev/null || missing+=(xdotool)
compgen -G "/usr/share/vulkan/icd.d/lvp_icd.*.json" >/dev/null || missing+=(mesa-vulkan-drivers)
if [ ${#missing[@]} -gt 0 ]; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y "${missing[@]}"
fi
rerun analytics disable >/dev/null 2>&1 || true

# 2. A recording, unless one was given.
if [ -z "$RRD" ]; then
    work="$CARGO_TARGET_DIR/screenshot-run"
    rm -rf "$work" && mkdir -p "$work"
    cargo build --release --bin polydem
    "$CARGO_TARGET_DIR/release/polydem" shear ${PACKING:+--packing "$PACKING"} --out "$work/out" \
        --strain "$STRAIN" --velocity "$VELOCITY" --rrd "$work/out/shear.rrd" --rrd-every "$RRD_EVERY" --quiet
    RRD="$work/out/shear.rrd"
fi

# 3. The file is complete and valid for this version.
rerun rrd verify "$RRD"

# 4. The screenshot, by one of two methods of the viewer itself:
#    * METHOD=screenshot-to (default): `rerun --screenshot-to` under Xvfb. The viewer takes
#      the picture 10 UI frames after it starts, loaded or not: right for files of a few MB
#      (hence the short default recording above); a larger file shows an earlier frame and
#      plots not yet drawn. In 0.36.3 it may then panic while shutting down ("Failed to take
#      store hub"): the picture counts, not the exit status.
#    * METHOD=headless: `rerun --headless` (an offscreen viewer, no X) loads the file, and
#      after WAIT seconds the Python SDK's ViewerClient asks it for the picture.
mkdir -p "$(dirname "$PNG")"
rm -f "$PNG"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
export WGPU_BACKEND=vulkan
METHOD="${METHOD:-screenshot-to}"
WAIT="${WAIT:-30}"
PORT="${PORT:-9877}"
if [ "$METHOD" = headless ]; then
    # Its own process group: `rerun` from pip is a launcher whose child is the viewer.
    setsid rerun --headless --port "$PORT" --window-size "$WINDOW" "$RRD" &
    viewer=$!
    sleep "$WAIT"
    python3 -c 'import sys; from rerun.experimental import ViewerClient
ViewerClient.connect(sys.argv[1]).save_screenshot(sys.argv[2])' "rerun+http://127.0.0.1:$PORT/proxy" "$(realpath "$PNG")"
    sleep 2
    kill -- "-$viewer" 2>/dev/null || kill "$viewer" 2>/dev/null || true
    wait "$viewer" 2>/dev/null || true
else
    # The pointer is parked on the empty middle of the viewer's top bar, or the picture may
    # show a hover tooltip (-noreset: Xvfb would otherwise reset the pointer to the centre
    # when xdotool disconnects). The viewer doubles its pixels per point for the picture,
    # beyond the screen; a screen of twice the window makes it show a wgpu error toast.
    w="${WINDOW%x*}"
    h="${WINDOW#*x}"
    screen="$((w + 200))x$((h + 200))x24"
    timeout 600 xvfb-run -a -s "-noreset -screen 0 $screen" sh -c '
        for i in 1 2 3 4 5 6 7 8 9 10; do xdotool mousemove "$3" "$4" && break; sleep 0.3; done
        rerun --port "$6" --window-size "$5" --screenshot-to "$1" "$2"' \
        _ "$PNG" "$RRD" "$w" 12 "$WINDOW" "$PORT" || true
fi
if [ ! -s "$PNG" ]; then
    echo "error: no screenshot written to $PNG" >&2
    exit 1
fi
echo "screenshot of $RRD → $PNG"
