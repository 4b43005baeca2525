#!/usr/bin/env python3
"""The many-views table (PERFORMANCE.md, issue 21) from the JSON lines
scripts/bench-views.sh leaves in DIR (default /tmp/bench-views):
pinhole.jsonl (views.py), bench.jsonl (`pinhole bench raster`, `trace`
and `frame` at each size), mitsuba.jsonl and pyrender.jsonl.

Per mesh, size and mode: pinhole's first and median later frame from
Python for each renderer, Mitsuba 3's and pyrender's later frame, and the
floors' ratios: the later Python frame over the library's own frame of
the same outputs (`bench frame`: rays or rasterization plus the shading
of those outputs), and for the AOV mode over `bench raster` (a Phong
frame) and over the pure ray time (`bench trace` coherent).

    python3 crates/pinhole-py/bench/views_table.py [DIR]
"""
import collections
import json
import sys

MODES = {
    "aov": (["depth", "normal", "instance_id"], False),
    "direct": (["color", "depth", "normal", "instance_id"], True),
}


def lines(d, name):
    try:
        with open(f"{d}/{name}") as f:
            return [json.loads(line) for line in f if line.startswith("{")]
    except FileNotFoundError:
        return []


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "/tmp/bench-views"
    bench = collections.defaultdict(dict)
    frames = {}
    for b in lines(d, "bench.jsonl"):
        size = b.get("size")
        if b["work"] == "frame":
            frames[(b["mesh"], size, b["renderer"], tuple(b["outputs"]), b["shadows"])] = b
        else:
            bench[(b["mesh"], size)][b["work"]] = b
    mits = {(m["mesh"], f'{m["width"]}x{m["height"]}', m["integrator"]): m
            for m in lines(d, "mitsuba.jsonl")}
    pyr = {(y["mesh"], y["size"]): y for y in lines(d, "pyrender.jsonl")}
    rows = collections.defaultdict(dict)
    for p in lines(d, "pinhole.jsonl"):
        rows[(p["mesh"], p["size"], p["mode"])][p["renderer"]] = p
    print("| mesh | size | outputs | raster first / later ms | trace first / later ms "
          "| Mitsuba 3 ms | pyrender ms | raster ÷ `bench frame` | trace ÷ `bench frame` "
          "| raster ÷ `bench raster` | trace ÷ pure rays |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for (mesh, size, mode), r in sorted(rows.items()):
        outputs, shadows = MODES.get(mode, (None, None))

        def cell(x):
            return f'{x["first_ms"]:.1f} / {x["later_ms_median"]:.1f}' if x else "—"

        def over_frame(renderer):
            x = r.get(renderer)
            f = frames.get((mesh, size, renderer, tuple(outputs or ()), shadows))
            if not x or not f:
                return "—"
            ref = f["frame_ms"]["median"]
            return f'{x["later_ms_median"] / ref:.2f}× ({ref:.1f} ms)'

        b = bench.get((mesh, size), {})
        over_raster = over_rays = "—"
        if "raster" in r and "raster" in b and mode == "aov":
            ref = b["raster"]["frame_ms"]["median"]
            over_raster = f'{r["raster"]["later_ms_median"] / ref:.2f}× ({ref:.1f} ms)'
        if "trace" in r and "trace" in b and mode == "aov":
            w, h = map(int, size.split("x"))
            pure = w * h / b["trace"]["mrays_per_s"]["median"] / 1e3
            over_rays = f'{r["trace"]["later_ms_median"] / pure:.2f}× ({pure:.1f} ms)'
        mi = mits.get((mesh, size, mode))
        py = pyr.get((mesh, size)) if mode == "direct" else None
        print(f'| {mesh} | {size} | {mode} | {cell(r.get("raster"))} | {cell(r.get("trace"))} | '
              f'{mi["frame_ms"]["median"] if mi else "—"} | '
              f'{py["later_ms_median"] if py else "—"} | {over_frame("raster")} | '
              f'{over_frame("trace")} | {over_raster} | {over_rays} |')


if __name__ == "__main__":
    main()
