#!/usr/bin/env bash
# The GPU measurement: atoll bench at 1920x1080 very_high and at 3840x2160 on a machine with an
# NVIDIA GPU and no network. Wheels come from a folder made beforehand on a networked machine:
#
#   benchmarks/gpu.sh --fetch-wheels   # on a networked machine of the same platform
#   benchmarks/gpu.sh                  # on the GPU machine (the run tool carries the wheels folder)
#
# Writes out/gpu/bench-<size>.json (and a --clutter 2000 run) and prints each table; then the
# throughput mode (no readback, nothing waits inside a frame): frames per second and the Python ms
# a frame at medium and very_high, across vegetation density 1x/4x/16x and clutter 0/2000, into
# out/gpu/throughput-*.json and one table. A run takes a few minutes.
# Environment: WHEELS (default benchmarks/wheels), OUT (default out/gpu), ADAPTER (default gpu),
# SIZES (default "1920x1080:very_high 3840x2160:very_high"), FRAMES (default 30),
# THROUGHPUT_SIZE (default 1920x1080).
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
# Throughput: what Python can feed the GPU (#23's measure: Python ms a frame, flat in the plant and object counts).
tsize=${THROUGHPUT_SIZE:-1920x1080}
tw=${tsize%x*}; th=${tsize#*x}
throughput() {   # name, then bench options
    local name=$1; shift
    echo "== atoll bench --throughput ${tw}x${th} $* (${ADAPTER})"
    "$VENV/bin/atoll" bench --throughput --adapter "$ADAPTER" --width "$tw" --height "$th" --camera beach \
        --frames "$FRAMES" --warmup 3 --json "$OUT/throughput-$name.json" "$@"
}
for preset in medium very_high; do
    throughput "$preset" --preset "$preset"
done
for d in 4 16; do
    throughput "very_high-density$d" --preset very_high --set "vegetation.density_scale=$d"
done
throughput "very_high-clutter2000" --preset very_high --clutter 2000
for preset in medium very_high; do   # a moving eye: nothing kept for a still camera applies
    throughput "$preset-orbit" --preset "$preset" --orbit 1
done
"$VENV/bin/python" - "$OUT" <<'PY'
import json, pathlib, sys
rows = sorted(pathlib.Path(sys.argv[1]).glob("throughput-*.json"))
print(f"{'run':32} {'fps':>8} {'Python ms':>10}  (median, min..max)")
for f in rows:
    r = json.loads(f.read_text())
    p = r["python_ms"]
    print(f"{f.stem[len('throughput-'):]:32} {r['fps']:8.1f} {p['median']:10.2f}  ({p['min']:.2f}..{p['max']:.2f})")
PY
echo "gpu.sh: results in $OUT"
