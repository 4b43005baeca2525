#!/usr/bin/env bash
# pinhole beside Mesa llvmpipe on the peers' raster workload, in one run on
# this machine. Needs ../shared/peers set up (its README: a venv with
# requirements.txt); PY names that venv's python.
#
#   scripts/bench-raster.sh                # 1k,100k,1m,5m knots + bunny, dragon, armadillo
#   SIZES=1k,100k ASSETS=bunny scripts/bench-raster.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PEERS=${PEERS:-../shared/peers}
PY=${PY:-$HOME/.venvs/peers/bin/python}
SIZES=${SIZES:-1k,100k,1m,5m}
ASSETS=${ASSETS:-bunny,dragon,armadillo}
FRAMES=${FRAMES:-20}
MESHDIR=${PEERS_MESH_DIR:-${TMPDIR:-/tmp}/peers-meshes}
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"

cargo build --release -q
"$PY" "$PEERS/workload.py" --sizes "$SIZES" --assets "$ASSETS" > "$OUT/workloads.txt"
"$PY" "$PEERS/bench_llvmpipe.py" --threads 2 --sizes "$SIZES" --assets "$ASSETS" \
    --no-breakdown --json "$OUT/llvmpipe.json" > "$OUT/llvmpipe.md"
: > "$OUT/pinhole.jsonl"
while read -r wl; do
    for t in 1 2; do
        target/release/pinhole bench raster --workload "$wl" --threads "$t" --frames "$FRAMES" >> "$OUT/pinhole.jsonl"
    done
done < "$OUT/workloads.txt"
"$PY" - "$OUT" <<'PYEOF'
import json, sys, os
out = sys.argv[1]
doc = json.load(open(os.path.join(out, "llvmpipe.json")))
lp = {}
for run in doc["runs"]:
    if str(run["lp_num_threads"]) == "2":
        for r in run["results"]:
            lp[r["mesh"]] = (r["draw"]["median"], r["draw_rb"]["median"])
ph = {}
rows = []
for line in open(os.path.join(out, "pinhole.jsonl")):
    r = json.loads(line)
    ph[(r["mesh"], r["threads"])] = r["frame_ms"]["median"]
    if r["threads"] == 2:
        rows.append((r["mesh"], r["triangles"]))
print(f"machine: {doc['machine']['cpu']}, {doc['machine']['logical_cpus']} CPUs")
print()
print("| mesh | triangles | llvmpipe LP=2 (a) draw ms | llvmpipe LP=2 (b) +readback ms | pinhole 1 thread ms | pinhole 2 threads ms | speed-up over llvmpipe (b), 2 threads |")
print("|---|---:|---:|---:|---:|---:|---:|")
for m, tris in rows:
    a, b = lp.get(m, (None, None))
    p1, p2 = ph.get((m, 1)), ph.get((m, 2))
    f = lambda v: f"{v:.1f}" if v is not None else "?"
    ratio = f"{b / p2:.2f}x" if b and p2 else "?"
    print(f"| {m} | {tris:,} | {f(a)} | {f(b)} | {f(p1)} | {f(p2)} | {ratio} |")
PYEOF
echo "raw output in $OUT"
