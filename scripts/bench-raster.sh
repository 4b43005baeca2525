#!/usr/bin/env bash
# pinhole beside Mesa llvmpipe on the peers' raster workload, in one run on
# this machine. Needs ../shared/peers set up (its README: a venv with
# requirements.txt); PY names that venv's python.
#
#   scripts/bench-raster.sh                # 1k,100k,1m,5m knots + bunny, dragon, armadillo
#   SIZES=1k,100k ASSETS=bunny scripts/bench-raster.sh
#   MSAA=1,4 scripts/bench-raster.sh       # also 4x MSAA (llvmpipe --msaa 4, pinhole --msaa 4)
#   NO_BUILD=1 QUIET=/work/tools/quiet-run.sh ...  # skip the build; each timed command under QUIET
set -euo pipefail
cd "$(dirname "$0")/.."
PEERS=${PEERS:-../shared/peers}
PY=${PY:-$HOME/.venvs/peers/bin/python}
SIZES=${SIZES:-1k,100k,1m,5m}
ASSETS=${ASSETS:-bunny,dragon,armadillo}
FRAMES=${FRAMES:-20}
MSAA=${MSAA:-1}
QUIET=${QUIET:-}
MESHDIR=${PEERS_MESH_DIR:-${TMPDIR:-/tmp}/peers-meshes}
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"

[ -n "${NO_BUILD:-}" ] || cargo build --release -q
"$PY" "$PEERS/workload.py" --sizes "$SIZES" --assets "$ASSETS" > "$OUT/workloads.txt"
: > "$OUT/pinhole.jsonl"
for m in ${MSAA//,/ }; do
    lp_msaa=()
    [ "$m" = 1 ] || lp_msaa=(--msaa "$m")
    $QUIET "$PY" "$PEERS/bench_llvmpipe.py" --threads 2 --sizes "$SIZES" --assets "$ASSETS" \
        --no-breakdown "${lp_msaa[@]}" --json "$OUT/llvmpipe.msaa$m.json" > "$OUT/llvmpipe.msaa$m.md"
    while read -r wl; do
        for t in 1 2; do
            $QUIET target/release/pinhole bench raster --workload "$wl" --threads "$t" --frames "$FRAMES" \
                --msaa "$m" >> "$OUT/pinhole.jsonl"
        done
    done < "$OUT/workloads.txt"
done
"$PY" - "$OUT" "$MSAA" <<'PYEOF'
import json, sys, os
out, msaas = sys.argv[1], sys.argv[2].split(",")
ph, rows, machine = {}, [], None
for line in open(os.path.join(out, "pinhole.jsonl")):
    r = json.loads(line)
    ph[(r["mesh"], r["threads"], str(r.get("msaa", 1)))] = r["frame_ms"]["median"]
    if r["threads"] == 2 and (r["mesh"], r["triangles"]) not in rows:
        rows.append((r["mesh"], r["triangles"]))
f = lambda v: f"{v:.1f}" if v is not None else "?"
for m in msaas:
    doc = json.load(open(os.path.join(out, f"llvmpipe.msaa{m}.json")))
    lp = {}
    for run in doc["runs"]:
        if str(run["lp_num_threads"]) == "2":
            for r in run["results"]:
                lp[r["mesh"]] = (r["draw"]["median"], r["draw_rb"]["median"])
    print(f"machine: {doc['machine']['cpu']}, {doc['machine']['logical_cpus']} CPUs; MSAA {m}x")
    print()
    print("| mesh | triangles | llvmpipe LP=2 (a) draw ms | llvmpipe LP=2 (b) +readback ms | pinhole 1 thread ms | pinhole 2 threads ms | speed-up over llvmpipe (b), 2 threads |" + (" pinhole 2 threads, vs 1x |" if m != "1" else ""))
    print("|---|---:|---:|---:|---:|---:|---:|" + ("---:|" if m != "1" else ""))
    for mesh, tris in rows:
        a, b = lp.get(mesh, (None, None))
        p1, p2 = ph.get((mesh, 1, m)), ph.get((mesh, 2, m))
        ratio = f"{b / p2:.2f}x" if b and p2 else "?"
        extra = ""
        if m != "1":
            base = ph.get((mesh, 2, "1"))
            extra = f" {p2 / base:.2f}x |" if base and p2 else " ? |"
        print(f"| {mesh} | {tris:,} | {f(a)} | {f(b)} | {f(p1)} | {f(p2)} | {ratio} |{extra}")
    print()
PYEOF
echo "raw output in $OUT"
