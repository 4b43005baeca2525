#!/usr/bin/env python3
"""pinhole.pyrender's speed, one run on one machine:

1. the user-style scripts of tests/pyrender_scripts.py, each timed under
   pyrender 0.1.45 (OpenGL through EGL on Mesa llvmpipe) and under
   pinhole.pyrender, back to back: milliseconds per rendered frame (the
   scripts' whole time, scene set-up included, over their render calls;
   best of 3);
2. the wrapper's overhead over pinhole.render: a 100k-triangle mesh at
   640x480, colour + depth, the same camera, alternating calls, median of 21.

    .venv/bin/maturin develop --release -m crates/pinhole-py/Cargo.toml
    .venv/bin/python crates/pinhole-py/bench/pyrender_wrapper.py [--mesh /tmp/peers-meshes/knot_100k.ply]

(pyrender from requirements-pyrender.txt; the mesh defaults to the torus of
bench/overhead.py when the file is absent.)
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
TESTS = HERE.parent / "tests"


def time_scripts(backend):
    """{script: (ms per frame, frames)} for one backend, in this process."""
    sys.path.insert(0, str(TESTS))
    if backend == "pyrender":
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
        if not hasattr(np, "infty"):
            np.infty = np.inf
        import pyrender as module
    else:
        import pinhole.pyrender as module
    import pyrender_scripts

    frames = {"n": 0}
    original = module.OffscreenRenderer.render

    def counted(self, *a, **k):
        frames["n"] += 1
        return original(self, *a, **k)

    module.OffscreenRenderer.render = counted
    result = {}
    for name, script in pyrender_scripts.SCRIPTS.items():
        best = None
        for _ in range(3):
            frames["n"] = 0
            t = time.perf_counter()
            script(module)
            ms = (time.perf_counter() - t) * 1e3
            best = ms if best is None else min(best, ms)
        result[name] = (best / frames["n"], frames["n"])
    return result


def overhead(mesh_path, runs=21):
    import pinhole
    import pinhole.pyrender as ppr

    sys.path.insert(0, str(HERE))
    if mesh_path and pathlib.Path(mesh_path).exists():
        import trimesh

        tm = trimesh.load(mesh_path, process=False)
        verts, faces = np.asarray(tm.vertices, np.float32), np.asarray(tm.faces, np.int32)
        label = pathlib.Path(mesh_path).name
    else:
        from overhead import torus

        verts, faces = torus()
        label = "torus (bench/overhead.py)"
    W, H = 640, 480
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    centre, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2
    eye = centre + np.array([0.0, 0.4, 1.0]) * 2.8 * radius / np.linalg.norm([0.0, 0.4, 1.0])
    import trimesh

    # pinhole.pyrender: a user's scene.
    scene = ppr.Scene(ambient_light=[0.1, 0.1, 0.1])
    tmesh = trimesh.Trimesh(verts, faces, process=False)
    scene.add(ppr.Mesh.from_trimesh(tmesh))
    z = eye - centre
    z /= np.linalg.norm(z)
    x = np.cross([0, 1, 0], z)
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, np.cross(z, x), z, eye
    yfov, near, far = np.radians(40.0), 0.1 * radius, 10.0 * radius
    scene.add(ppr.PerspectiveCamera(yfov=yfov, znear=near, zfar=far), pose=pose)
    scene.add(ppr.PointLight(intensity=30.0 * radius * radius), pose=pose)
    r = ppr.OffscreenRenderer(W, H, match_msaa=False)
    r.render(scene)
    # pinhole.render on the very scene and camera the wrapper renders: the
    # difference is the wrapper alone (structure check, poses, camera,
    # depth's background to 0).
    (built,) = r._cache.values()
    left, right, bottom, top, _ = scene.main_camera_node.camera._window(W, H)
    cam = pinhole.Camera.from_pose(pose, left, right, bottom, top, near, far)

    def direct():
        out = pinhole.render(built.scene, cam, W, H, outputs=("color", "depth"), shadows=False)
        return out["color"], out["depth"]

    def wrapped():
        return r.render(scene)

    for _ in range(3):
        direct()
        wrapped()
    t_direct, t_wrapped = [], []
    for _ in range(runs):
        t = time.perf_counter()
        direct()
        t_direct.append((time.perf_counter() - t) * 1e3)
        t = time.perf_counter()
        wrapped()
        t_wrapped.append((time.perf_counter() - t) * 1e3)
    return label, len(faces), float(np.median(t_direct)), float(np.median(t_wrapped))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesh", default="/tmp/peers-meshes/knot_100k.ply")
    ap.add_argument("--scripts-only", choices=["pyrender", "pinhole"])
    args = ap.parse_args()
    if args.scripts_only:
        print(json.dumps(time_scripts(args.scripts_only)))
        return
    env = dict(os.environ, PYOPENGL_PLATFORM="egl")
    times = {}
    for backend in ("pyrender", "pinhole"):
        p = subprocess.run(
            [sys.executable, __file__, "--scripts-only", backend], capture_output=True, text=True, env=env, check=True
        )
        times[backend] = json.loads(p.stdout.strip().splitlines()[-1])
    print("| script (320x240 unless resized) | frames | pyrender on llvmpipe, ms/frame | pinhole.pyrender, ms/frame | ratio |")
    print("|---|---|---|---|---|")
    for name in times["pyrender"]:
        a, n = times["pyrender"][name]
        b, _ = times["pinhole"][name]
        print(f"| {name} | {n} | {a:.2f} | {b:.2f} | {a / b:.2f} |")
    label, tris, direct, wrapped = overhead(args.mesh)
    print()
    print(f"| {label}, {tris} triangles, 640x480, colour + depth, median of 21 | ms |")
    print("|---|---|")
    print(f"| pinhole.render | {direct:.2f} |")
    print(f"| pinhole.pyrender OffscreenRenderer.render | {wrapped:.2f} |")
    print(f"\nwrapper overhead: {100 * (wrapped / direct - 1):+.1f} %")


if __name__ == "__main__":
    main()
