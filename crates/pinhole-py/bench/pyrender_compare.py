#!/usr/bin/env python3
"""pinhole.render beside pyrender's OffscreenRenderer (OpenGL through EGL on
Mesa llvmpipe, the software rasterizer): the same 100k-triangle torus, the
same camera, colour + depth read back to numpy, 640x480; alternating
frames in one process, one run on one machine.

Needs an environment with both packages (not the project's .venv):

    python3 -m venv /tmp/pyr && /tmp/pyr/bin/pip install pyrender==0.1.45 numpy==2.4.6
    .venv/bin/maturin build --release -m crates/pinhole-py/Cargo.toml -o /tmp/wheels
    /tmp/pyr/bin/pip install /tmp/wheels/pinhole-*.whl
    PYOPENGL_PLATFORM=egl /tmp/pyr/bin/python crates/pinhole-py/bench/pyrender_compare.py
"""

import os
import sys
import time

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np  # noqa: E402
import pyrender  # noqa: E402
import trimesh  # noqa: E402

import pinhole  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from overhead import torus  # noqa: E402

W, H, RUNS = 640, 480, 21
EYE, TARGET, FOV, NEAR, FAR = (0.0, 1.6, 3.0), (0.0, 0.0, 0.0), 40.0, 0.5, 10.0


def main():
    verts, faces = torus()
    cam = pinhole.Camera.look_at(EYE, TARGET, fov=FOV, near=NEAR, far=FAR)
    scene = pinhole.Scene()
    scene.add_mesh(verts, faces)
    light = np.array([2.0, 3.0, 4.0])
    scene.add_light("point", position=tuple(light))

    view, _ = cam.matrices(scene, W, H)
    pose = np.linalg.inv(view)  # pyrender wants camera-to-world
    mesh = trimesh.Trimesh(verts, faces, process=False)
    pscene = pyrender.Scene(ambient_light=[0.1, 0.1, 0.1])
    pscene.add(pyrender.Mesh.from_trimesh(mesh, smooth=True))
    pscene.add(
        pyrender.PerspectiveCamera(yfov=np.radians(FOV), aspectRatio=W / H, znear=NEAR, zfar=FAR),
        pose=pose,
    )
    lp = np.eye(4)
    lp[:3, 3] = light
    pscene.add(pyrender.PointLight(intensity=30.0), pose=lp)
    renderer = pyrender.OffscreenRenderer(W, H)

    def ours():
        out = pinhole.render(scene, cam, W, H, outputs=("color", "depth"))
        return out["color"], out["depth"]

    def theirs():
        return renderer.render(pscene)  # colour (H, W, 3) uint8, depth (H, W) float32

    for _ in range(3):
        ours()
        theirs()
    t_ours, t_theirs = [], []
    for _ in range(RUNS):
        t = time.perf_counter()
        ours()
        t_ours.append((time.perf_counter() - t) * 1e3)
        t = time.perf_counter()
        theirs()
        t_theirs.append((time.perf_counter() - t) * 1e3)
    a, b = np.median(t_ours), np.median(t_theirs)
    (c0, d0), (c1, d1) = ours(), theirs()
    # pyrender's depth is 0 for background, ours +inf; both are view depth.
    both = np.isfinite(d0) & (d1 > 0)
    diff = np.abs(d0[both] - d1[both])
    print(f"| renderer ({len(faces)} triangles, {W}x{H}, colour + depth, median of {RUNS}) | ms |")
    print("|---|---|")
    print(f"| pinhole.render (raster) | {a:.2f} |")
    import OpenGL.GL as gl

    name = gl.glGetString(gl.GL_RENDERER).decode()
    print(f"| pyrender {pyrender.__version__} OffscreenRenderer ({name}) | {b:.2f} |")
    print(f"\nratio pyrender / pinhole: {b / a:.2f}")
    print(f"coverage: pinhole {np.isfinite(d0).sum()} px, pyrender {(d1 > 0).sum()} px; "
          f"depth difference where both cover: median {np.median(diff):.2e}, "
          f"99th percentile {np.percentile(diff, 99):.2e} (scene units; the rest are silhouettes)")
    renderer.delete()


if __name__ == "__main__":
    main()
