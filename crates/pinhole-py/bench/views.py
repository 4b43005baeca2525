#!/usr/bin/env python3
"""Many views of one scene: pinhole's prepared renderer against Mitsuba 3.

For each workload (NAME.workload.json of ../shared/peers/workload.py) and
image size, `views` cameras orbit the workload's target at the workload
camera's distance, around its up axis, and pinhole renders them from
Python through one `pinhole.Renderer` (the scene prepared once) in modes:

  aov     depth + normal + instance id (the machine-learning outputs)
  direct  those and colour, one point light with shadows (shadow maps in
          the rasterizer, shadow rays in the ray tracer)
  color   colour only, no shadows (the work of `pinhole bench raster`)

and prints, per renderer × mode × size: the first frame (which prepares
the scene: draw list, acceleration structure), the median later frame,
views per second one by one, and views per second with `render_many`
(batches of 8 views rendered in parallel). One JSON line per row with
--json. With --pyrender-only (in an environment with pyrender, on Mesa
llvmpipe through EGL) it renders the same orbit with pyrender instead:
colour + depth, one point light. Mitsuba's side is ../shared/peers/bench_mitsuba.py (same camera,
light and outputs, its --width/--height via a rewritten workload), run
back to back by scripts/bench-views.sh.

  python3 crates/pinhole-py/bench/views.py [--views 100] [--sizes 640x480,1920x1080]
        [--threads 2] [--renderers raster,trace] [--modes aov,direct,color] NAME.workload.json ...
"""
import argparse
import json
import math
import os
import statistics
import time

# The harness's own numpy (the orbit's few vector operations) must not keep
# BLAS threads spinning beside the renderer on the machine's cores.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

try:
    import pinhole
except ImportError:  # --pyrender-only in an environment without pinhole
    pinhole = None

OUTPUTS = {
    "aov": ("depth", "normal", "instance_id"),
    "direct": ("color", "depth", "normal", "instance_id"),
    "color": ("color",),
}


def orbit_eyes(wl, n):
    """`n` eyes around the workload's target at the workload camera's
    distance, turned about its up axis (the first the workload's), with
    the target and the unit up."""
    c = wl["camera"]
    eye, target, up = (np.array(c[k], dtype=float) for k in ("eye", "target", "up"))
    up = up / np.linalg.norm(up)
    offset = eye - target
    eyes = []
    for k in range(n):
        a = 2 * math.pi * k / n
        # Rodrigues: the offset turned by a about up.
        o = (
            offset * math.cos(a)
            + np.cross(up, offset) * math.sin(a)
            + up * np.dot(up, offset) * (1 - math.cos(a))
        )
        eyes.append(target + o)
    return eyes, target, up


def orbit(wl, n):
    """The orbit's pinhole cameras."""
    c = wl["camera"]
    eyes, target, up = orbit_eyes(wl, n)
    return [
        pinhole.Camera.look_at(
            tuple(e), tuple(target), up=tuple(up), fov=c["fovy_deg"], near=c["near"], far=c["far"]
        )
        for e in eyes
    ]


def orbit_poses(wl, n):
    """The orbit as pyrender camera poses (camera-to-world, looking down −z)."""
    eyes, target, up = orbit_eyes(wl, n)
    poses = []
    for e in eyes:
        z = (e - target) / np.linalg.norm(e - target)
        x = np.cross(up, z)
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        m = np.eye(4)
        m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, e
        poses.append(m)
    return poses


def run_pyrender(wl, width, height, views):
    """pyrender's OffscreenRenderer (OpenGL on Mesa llvmpipe through EGL)
    on the same orbit: colour + depth, one point light, read back."""
    import os

    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    import pyrender
    import trimesh

    mesh = trimesh.load(wl["mesh"], process=False)
    scene = pyrender.Scene(ambient_light=[0.1, 0.1, 0.1])
    scene.add(pyrender.Mesh.from_trimesh(mesh, smooth=True))
    c = wl["camera"]
    cam = pyrender.PerspectiveCamera(
        yfov=math.radians(c["fovy_deg"]), aspectRatio=width / height, znear=c["near"], zfar=c["far"]
    )
    light_pose = np.eye(4)
    light_pose[:3, 3] = wl["light"]["position"]
    scene.add(pyrender.PointLight(color=[1, 1, 1], intensity=1.0), pose=light_pose)
    node = scene.add(cam, pose=np.eye(4))
    r = pyrender.OffscreenRenderer(width, height)
    times = []
    for pose in orbit_poses(wl, views):
        scene.set_pose(node, pose)
        t = time.perf_counter()
        r.render(scene)
        times.append((time.perf_counter() - t) * 1e3)
    r.delete()
    return {
        "work": "views",
        "peer": "pyrender",
        "mesh": wl["mesh"].rsplit("/", 1)[-1].rsplit(".", 1)[0],
        "renderer": "pyrender/llvmpipe",
        "mode": "color+depth",
        "size": f"{width}x{height}",
        "views": views,
        "first_ms": round(times[0], 2),
        "later_ms_median": round(statistics.median(times[1:]), 2),
        "views_per_s": round(len(times) / (sum(times) / 1e3), 2),
        "render_many_views_per_s": None,
    }


def scene_of(wl):
    s = pinhole.Scene.load(wl["mesh"])
    s.add_light("point", position=tuple(wl["light"]["position"]))
    return s


def run(wl, renderer, mode, width, height, views, threads):
    scene = scene_of(wl)
    cams = orbit(wl, views)
    settings = {"threads": threads, "shadows": mode == "direct"}
    r = pinhole.Renderer(scene, renderer, **settings)
    outputs = OUTPUTS[mode]
    times = []
    for cam in cams:
        t = time.perf_counter()
        r.render(cam, width, height, outputs=outputs)
        times.append((time.perf_counter() - t) * 1e3)
    batched = pinhole.Renderer(scene, renderer, **settings)
    batched.render(cams[0], width, height, outputs=outputs)  # prepare
    t = time.perf_counter()
    done = 0
    for k in range(0, len(cams), 8):
        out = batched.render_many(cams[k : k + 8], width, height, outputs=outputs)
        done += len(out.stats)
        del out
    many = done / (time.perf_counter() - t)
    counts = r.counts()
    return {
        "work": "views",
        "mesh": wl["mesh"].rsplit("/", 1)[-1].rsplit(".", 1)[0],
        "triangles": wl["triangles"],
        "renderer": renderer,
        "mode": mode,
        "size": f"{width}x{height}",
        "threads": threads,
        "views": views,
        "first_ms": round(times[0], 2),
        "later_ms_median": round(statistics.median(times[1:]), 2),
        "views_per_s": round(len(times) / (sum(times) / 1e3), 2),
        "render_many_views_per_s": round(many, 2),
        "builds": {"draw_lists": counts["draw_lists"], "accel": counts["accel_builds"]},
    }


def main():
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("workloads", nargs="+")
    ap.add_argument("--views", type=int, default=100)
    ap.add_argument("--sizes", default="640x480,1920x1080")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--renderers", default="raster,trace")
    ap.add_argument("--modes", default="aov,direct,color")
    ap.add_argument("--json", help="append one JSON line per row to this file")
    ap.add_argument(
        "--pyrender-only",
        action="store_true",
        help="render the orbit with pyrender on llvmpipe instead (an environment with pyrender)",
    )
    args = ap.parse_args()
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    print(
        "| mesh | renderer | mode | size | first frame ms | later frame ms (median) "
        "| views/s | views/s, render_many |"
    )
    print("|---|---|---|---|---:|---:|---:|---:|")
    for path in args.workloads:
        with open(path) as f:
            wl = json.load(f)
        for width, height in sizes:
            if args.pyrender_only:
                row = run_pyrender(wl, width, height, args.views)
                print(
                    f"| {row['mesh']} | {row['renderer']} | {row['mode']} | {row['size']} | "
                    f"{row['first_ms']} | {row['later_ms_median']} | {row['views_per_s']} | — |",
                    flush=True,
                )
                if args.json:
                    with open(args.json, "a") as f:
                        f.write(json.dumps(row) + "\n")
                continue
            for renderer in args.renderers.split(","):
                for mode in args.modes.split(","):
                    if mode == "color" and renderer == "trace":
                        continue
                    row = run(wl, renderer, mode, width, height, args.views, args.threads)
                    print(
                        f"| {row['mesh']} | {renderer} | {mode} | {row['size']} | "
                        f"{row['first_ms']} | {row['later_ms_median']} | "
                        f"{row['views_per_s']} | {row['render_many_views_per_s']} |",
                        flush=True,
                    )
                    if args.json:
                        with open(args.json, "a") as f:
                            f.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
