#!/usr/bin/env bash
# pinhole's ray casting beside Intel Embree (embreex) on the peers' trace
# workload, in one run on this machine, plus the acceleration-structure
# table on the teapot in a stadium. Needs ../shared/peers set up (its
# README); PY names that venv's python.
#
#   scripts/bench-trace.sh                 # 100k,1m knots + bunny, 2 CPUs
#   SIZES=1k,100k,1m ASSETS=bunny,armadillo scripts/bench-trace.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PEERS=${PEERS:-../shared/peers}
PY=${PY:-$HOME/.venvs/peers/bin/python}
SIZES=${SIZES:-100k,1m}
ASSETS=${ASSETS:-bunny}
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"

cargo build --release -q
"$PY" "$PEERS/workload.py" --sizes "$SIZES" --assets "$ASSETS" > "$OUT/workloads.txt"
"$PY" "$PEERS/bench_embree.py" --cpus 2 --sizes "$SIZES" --assets "$ASSETS" \
    --json "$OUT/embree.json" > "$OUT/embree.md"
: > "$OUT/pinhole.jsonl"
while read -r wl; do
    for rays in coherent incoherent; do
        target/release/pinhole bench trace --workload "$wl" --rays "$rays" --threads 2 >> "$OUT/pinhole.jsonl"
    done
done < "$OUT/workloads.txt"
"$PY" - "$OUT" <<'PYEOF'
import json, sys, os
out = sys.argv[1]
doc = json.load(open(os.path.join(out, "embree.json")))
em = {}
for run in doc["runs"]:
    if run["cpus"] != 2:
        continue
    for r in run["results"]:
        if not r.get("robust"):
            em[r["mesh"]] = r
ph = {}
for line in open(os.path.join(out, "pinhole.jsonl")):
    r = json.loads(line)
    ph[(r["mesh"], r["rays"])] = r
print(f"machine: {doc['machine'].get('cpu', '?')}, 2 CPUs; Embree = embreex, scene flags NONE, one rtcIntersect1 per ray")
print()
print("| mesh | triangles | Embree build ms | pinhole BVH build ms | Embree coherent Mrays/s | pinhole coherent (packets) | Embree incoherent Mrays/s | pinhole incoherent |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
for mesh in sorted({m for m, _ in ph}, key=lambda m: ph[(m, 'coherent')]['triangles']):
    e = em.get(mesh)
    c, i = ph.get((mesh, "coherent")), ph.get((mesh, "incoherent"))
    f = lambda v: f"{v:.2f}" if v is not None else "?"
    eb = e["build_ms"]["median"] if e else None
    ec = e["coherent"]["mrays_s"]["median"] if e else None
    ei = e["incoherent"]["mrays_s"]["median"] if e else None
    print(f"| {mesh} | {c['triangles']:,} | {f(eb)} | {f(c['build_ms']['median'])} | {f(ec)} | {f(c['mrays_per_s']['median'])} | {f(ei)} | {f(i['mrays_per_s']['median'])} |")
PYEOF
echo
target/release/pinhole bench accel --threads 2
echo "raw output in $OUT"
