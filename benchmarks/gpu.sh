#!/usr/bin/env bash
# The GPU measurement: atoll bench at 1920x1080 very_high and at 3840x2160 on a machine with an
# NVIDIA GPU and no network. Wheels come from a folder made beforehand on a networked machine:
#
#   benchmarks/gpu.sh --fetch-wheels   # on a networked machine of the same platform
#   benchmarks/gpu.sh                  # on the GPU machine (the run tool carries the wheels folder)
#
# Writes out/gpu/bench-<size>.json (and a --clutter 2000 run) and prints each table; a run takes a few minutes.
# Environment: WHEELS (default benchmarks/wheels), OUT (default out/gpu), ADAPTER (default gpu),
# SIZES (default "1920x1080:very_high 3840x2160:very_high"), FRAMES (default 30).
set -euo pipefail
cd "$(dirname "$0")/.."
WHEELS=${WHEELS:-benchmarks/wheels}
OUT=${OUT:-out/gpu}
ADAPTER=${ADAPTER:-gpu}
SIZES=${SIZES:-"1920x1080:very_high 3840x2160:very_high"}
FRAMES=${FRAMES:-30}
VENV=${VENV:-.venv-gpu}

if [ "${1:-}" = "--fetch-wheels" ]; then
    # On a networked machine of the same platform: everything the package needs, as wheels.
    mkdir -p "$WHEELS"
    python3 -m pip download -q -d "$WHEELS" .
    echo "gpu.sh: wheels in $WHEELS ($(ls "$WHEELS" | wc -l) files)"
    exit 0
fi

if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c "import atoll" 2>/dev/null; then
    if [ -d "$WHEELS" ]; then
        "$VENV/bin/python" -m pip install -q --no-index --find-links "$WHEELS" -e .
    else
        "$VENV/bin/python" -m pip install -q -e .   # networked machines only
    fi
fi
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true
mkdir -p "$OUT"
for spec in $SIZES; do
    size=${spec%%:*}; preset=${spec#*:}
    w=${size%x*}; h=${size#*x}
    echo "== atoll bench ${w}x${h} ${preset} (${ADAPTER})"
    "$VENV/bin/atoll" bench --adapter "$ADAPTER" --width "$w" --height "$h" --preset "$preset" \
        --camera beach --frames "$FRAMES" --json "$OUT/bench-${size}-${preset}.json"
done
# The report's scale: 2000 distinct objects more (--clutter), and the Python cost of drawing them.
echo "== atoll bench 1920x1080 very_high --clutter 2000 (${ADAPTER})"
"$VENV/bin/atoll" bench --adapter "$ADAPTER" --width 1920 --height 1080 --preset very_high --clutter 2000 \
    --camera overview --frames "$FRAMES" --json "$OUT/bench-1920x1080-very_high-clutter2000.json"
ATOLL_ADAPTER="$ADAPTER" "$VENV/bin/python" benchmarks/scale_scene.py --frames 10 --preset very_high
echo "gpu.sh: results in $OUT"
