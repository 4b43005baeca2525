#!/usr/bin/env python3
"""Python overhead of pinhole.render: a 100k-triangle mesh from numpy at
640x480 (colour + depth), against the same library call from Rust
(crates/pinhole/benches/overhead.rs), one run on one machine.

    .venv/bin/maturin develop --release -m crates/pinhole-py/Cargo.toml
    .venv/bin/python crates/pinhole-py/bench/overhead.py

Prints a Markdown table row per measurement and the ratio. The mesh is a
torus generated here; the Rust side reads the same vertices and faces from a
binary PLY written here.
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import pinhole

REPO = pathlib.Path(__file__).resolve().parents[3]


def torus(segments=250, sides=200, major=1.0, minor=0.35):
    """A torus of 2·segments·sides triangles (100k by default), CCW outward."""
    u = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    v = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    r = major + minor * np.cos(vv)
    verts = np.stack([r * np.cos(uu), minor * np.sin(vv), -r * np.sin(uu)], axis=-1)
    verts = verts.reshape(-1, 3).astype(np.float32)
    i, j = np.meshgrid(np.arange(segments), np.arange(sides), indexing="ij")
    a = i * sides + j
    b = ((i + 1) % segments) * sides + j
    c = ((i + 1) % segments) * sides + (j + 1) % sides
    d = i * sides + (j + 1) % sides
    faces = np.concatenate(
        [np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)]
    ).astype(np.int32)
    return verts, faces


def write_ply(path, verts, faces):
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    rows = np.empty(len(faces), dtype=[("n", "u1"), ("i", "<i4", 3)])
    rows["n"] = 3
    rows["i"] = faces
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(verts.astype("<f4").tobytes())
        f.write(rows.tobytes())


def timed(fn, runs):
    fn()
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1e3)
    return times


def median_ms(fn, runs):
    for _ in range(2):
        fn()
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1e3)
    times.sort()
    return times[len(times) // 2], times[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=35)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--size", default="640x480")
    args = ap.parse_args()
    width, height = map(int, args.size.split("x"))
    verts, faces = torus()
    cam = pinhole.Camera.look_at((0, 1.6, 3.0), (0, 0, 0), near=0.5, far=10.0)

    def build():
        s = pinhole.Scene()
        s.add_mesh(verts, faces)
        return s

    scene = build()
    render = lambda: pinhole.render(scene, cam, width, height, outputs=("color", "depth"))  # noqa: E731
    with tempfile.TemporaryDirectory() as tmp:
        ply = os.path.join(tmp, "torus.ply")
        write_ply(ply, verts, faces)
        built = subprocess.run(
            ["cargo", "bench", "-q", "-p", "pinhole", "--bench", "overhead", "--no-run",
             "--message-format=json"],
            cwd=REPO, check=True, capture_output=True, text=True,
        )
        exe = [json.loads(line)["executable"] for line in built.stdout.splitlines()
               if '"executable":"' in line and "overhead" in line][-1]
        # Rounds alternate the two, so a busy machine slows both alike.
        rust_ms, py_ms, rust = [], [], None
        per = max(1, args.runs // args.rounds)
        for _ in range(args.rounds):
            out = subprocess.run([exe, ply, str(width), str(height), str(per)],
                                 check=True, capture_output=True, text=True)
            rust = json.loads(out.stdout.strip().splitlines()[-1])
            rust_ms += rust["times_ms"]
            py_ms += timed(render, per)
        r = {"median_ms": float(np.median(rust_ms)), "min_ms": min(rust_ms), **{
            k: rust[k] for k in ("triangles", "checksum")}}

    assert scene.triangle_count == r["triangles"] == len(faces)
    out = render()
    checksum = int(out["color"].astype(np.uint64).sum()) + int(np.isfinite(out["depth"]).sum())
    assert checksum == r["checksum"], (checksum, r["checksum"])  # the same image

    py_render, py_min = float(np.median(py_ms)), min(py_ms)
    # In one process, per call: the whole pinhole.render against the
    # library call inside it (stats["library_ms"]: camera, lights, render,
    # sRGB encoding, with the GIL released), insensitive to what else the
    # machine runs.
    ratios, inner = [], []
    for _ in range(args.runs):
        t = time.perf_counter()
        o = render()
        wall = (time.perf_counter() - t) * 1e3
        ratios.append(wall / o.stats["library_ms"])
        inner.append(o.stats["library_ms"])
    py_full, _ = median_ms(lambda: pinhole.render(
        build(), cam, width, height, outputs=("color", "depth")), args.runs)
    py_all, _ = median_ms(lambda: pinhole.render(scene, cam, width, height), args.runs)

    print(f"| what ({len(faces)} triangles, {width}x{height}, {len(py_ms)} runs) | median ms | min ms |")
    print("|---|---|---|")
    print(f"| Rust: `pinhole::render::render` + sRGB encode (colour, depth) | {r['median_ms']:.2f} | {r['min_ms']:.2f} |")
    print(f"| Python: `pinhole.render` (colour, depth) | {py_render:.2f} | {py_min:.2f} |")
    print(f"| Python: `Scene()` + `add_mesh` from numpy + `pinhole.render` | {py_full:.2f} | |")
    print(f"| Python: `pinhole.render`, all five outputs | {py_all:.2f} | |")
    print(f"| Python: the library call inside `pinhole.render` | {np.median(inner):.2f} | {min(inner):.2f} |")
    print(f"\nper call, whole pinhole.render / the library call inside it: median {np.median(ratios):.3f}")
    print(f"ratio Python / Rust (render): median {py_render / r['median_ms']:.3f}, min {py_min / r['min_ms']:.3f}")
    print(f"ratio Python / Rust (add_mesh + render): {py_full / r['median_ms']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
