#!/usr/bin/env bash
# Many views of one scene (issue 21), one run, back to back on one machine:
# pinhole's prepared renderer from Python (crates/pinhole-py/bench/views.py),
# Mitsuba 3 (../shared/peers/bench_mitsuba.py: load once, then frames of the
# workload's camera) and pyrender on Mesa llvmpipe (views.py --pyrender-only),
# for the bunny and knot_1m at 640x480 and 1920x1080.
#
#   MITSUBA_PYTHON=/path/to/venv-with-mitsuba/bin/python scripts/bench-views.sh [VIEWS]
#
# The workloads come from ../shared/peers/workload.py in $PEERS_MESH_DIR
# (default /tmp/peers-meshes); pinhole and pyrender run in .venv (scripts/test
# installs both; build pinhole with `maturin develop --release` first), or
# pinhole in $PYTHON and pyrender in $PYRENDER_PYTHON.
set -euo pipefail
cd "$(dirname "$0")/.."
views=${1:-100}
dir=${PEERS_MESH_DIR:-/tmp/peers-meshes}
py=${PYTHON:-.venv/bin/python}
pyr=${PYRENDER_PYTHON:-.venv/bin/python}
out=${OUT:-/tmp/bench-views}
mkdir -p "$out"
rm -f "$out"/*.jsonl
for mesh in bunny knot_1m; do
    wl="$dir/$mesh.workload.json"
    [ -f "$wl" ] || { echo "no $wl: run ../shared/peers/workload.py first" >&2; exit 66; }
    # The workload at 640x480 too (same camera and light).
    "$py" - "$wl" "$out/$mesh.640x480.workload.json" <<'PY'
import json, sys
w = json.load(open(sys.argv[1])); w["width"], w["height"] = 640, 480
json.dump(w, open(sys.argv[2], "w"))
PY
    cp "$wl" "$out/$mesh.1920x1080.workload.json"
done
"$py" crates/pinhole-py/bench/views.py --views "$views" --json "$out/pinhole.jsonl" \
    "$dir/bunny.workload.json" "$dir/knot_1m.workload.json"
# The floors' references, in the same run: `bench raster` (a Phong frame),
# `bench trace` (coherent rays, closest hits) and `bench frame` (the
# library's own frame of each mode's outputs, without Python) at each size.
bin=${PINHOLE:-target/release/pinhole}
for f in "$out"/*.workload.json; do
    size=$(basename "$f" | cut -d. -f2)  # NAME.WxH.workload.json
    for work in raster trace; do
        "$bin" bench "$work" --workload "$f" --threads 2 | grep '^{' |
            sed "s/}\$/,\"size\":\"$size\"}/" >> "$out/bench.jsonl"
        "$bin" bench frame --workload "$f" --threads 2 --renderer "$work" \
            --outputs depth,normal,instance_id | grep '^{' >> "$out/bench.jsonl"
        "$bin" bench frame --workload "$f" --threads 2 --renderer "$work" --shadows \
            --outputs color,depth,normal,instance_id | grep '^{' >> "$out/bench.jsonl"
    done
done
PYOPENGL_PLATFORM=egl "$pyr" crates/pinhole-py/bench/views.py --pyrender-only --views "$views" \
    --json "$out/pyrender.jsonl" "$dir/bunny.workload.json" "$dir/knot_1m.workload.json"
if [ -n "${MITSUBA_PYTHON:-}" ]; then
    for f in "$out"/*.workload.json; do
        "$MITSUBA_PYTHON" ../shared/peers/bench_mitsuba.py --frames 12 --json "$out/mitsuba.jsonl" "$f"
    done
else
    echo "MITSUBA_PYTHON unset: Mitsuba 3 skipped (pip install -r ../shared/peers/requirements-mitsuba.txt)" >&2
fi
"$py" crates/pinhole-py/bench/views_table.py "$out"
