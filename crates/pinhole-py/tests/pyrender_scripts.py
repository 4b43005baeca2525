"""User-style pyrender scripts, each run twice by test_pyrender_compat.py:
once with pyrender itself (OpenGL through EGL on Mesa llvmpipe, in a
subprocess) and once with `pinhole.pyrender`. Each script takes the module
as `pyrender` and returns its outputs by name: what `render` returned, as
numpy arrays ("NAME.color", "NAME.depth"). Run as

    python pyrender_scripts.py {pyrender|pinhole} OUT.npz

to write every script's outputs to OUT.npz.
"""

import os
import sys

import numpy as np
import trimesh

W, H = 320, 240


def look_at(eye, target, up=(0.0, 1.0, 0.0)):
    """A camera-to-world pose at `eye` looking at `target` (−z forward)."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = eye - target
    z /= np.linalg.norm(z)
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, y, z, eye
    return pose


def translate(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def objects():
    """A few trimesh solids, as a user loads or makes them."""
    return {
        "box": trimesh.creation.box(extents=(1.0, 0.6, 0.8)),
        "sphere": trimesh.creation.icosphere(subdivisions=3, radius=0.5),
        "cylinder": trimesh.creation.cylinder(radius=0.3, height=1.0, sections=32),
        "torus": trimesh.creation.torus(major_radius=0.5, minor_radius=0.18),
    }


def render_all(r, scene, name, out, pyrender, flags=None, seg=None):
    F = pyrender.RenderFlags
    flags = F.NONE if flags is None else flags
    result = r.render(scene, flags, seg) if seg is not None else r.render(scene, flags)
    if isinstance(result, tuple):
        out[f"{name}.color"], out[f"{name}.depth"] = result
    else:
        out[f"{name}.depth"] = result


def script_posed_meshes(pyrender):
    """Meshes from trimesh on posed nodes (one a child of another), a
    perspective camera and a directional light; every flag once."""
    F = pyrender.RenderFlags
    o = objects()
    scene = pyrender.Scene(ambient_light=[0.1, 0.1, 0.1], bg_color=[0.2, 0.3, 0.4, 1.0])
    box = scene.add(pyrender.Mesh.from_trimesh(o["box"]), pose=translate(-0.8, 0.0, 0.0), name="box")
    rot = trimesh.transformations.rotation_matrix(0.7, [0, 1, 0])
    sph = scene.add(pyrender.Mesh.from_trimesh(o["sphere"]), pose=translate(0.8, 0.2, -0.3) @ rot)
    cyl = scene.add(
        pyrender.Mesh.from_trimesh(o["cylinder"], smooth=False), pose=translate(0.0, 0.8, 0.0), parent_node=box
    )
    cam = look_at((0.5, 1.5, 4.0), (0, 0.2, 0))
    scene.add(pyrender.PerspectiveCamera(yfov=np.pi / 3.0), pose=cam)
    scene.add(pyrender.DirectionalLight(color=[1.0, 1.0, 1.0], intensity=3.0), pose=cam)
    r = pyrender.OffscreenRenderer(W, H)
    out = {}
    for name, flags in [
        ("none", F.NONE),
        ("rgba", F.RGBA),
        ("flat", F.FLAT),
        ("skip_cull", F.SKIP_CULL_FACES),
        ("solid", F.ALL_SOLID),
        ("shadows", F.SHADOWS_DIRECTIONAL),
        ("offscreen", F.OFFSCREEN),
    ]:
        render_all(r, scene, name, out, pyrender, flags)
    out["depth_only.depth"] = r.render(scene, F.DEPTH_ONLY)
    seg = {box: (255, 0, 0), sph: [0, 255, 0], cyl: np.array([0, 0, 255])}
    render_all(r, scene, "seg", out, pyrender, F.SEG, seg)
    # A node left out of the map is not drawn (nor hides anything).
    render_all(r, scene, "seg_partial", out, pyrender, F.SEG, {sph: (10, 20, 30)})
    render_all(r, scene, "seg_rgba", out, pyrender, F.SEG | F.RGBA, seg)
    r.delete()
    return out


def script_instancing(pyrender):
    """One mesh drawn 25 times through `poses=`, seen by an orthographic
    camera; a point light."""
    o = objects()
    poses = np.array([translate(x, 0.0, z) for x in np.linspace(-2, 2, 5) for z in np.linspace(-2, 2, 5)])
    scene = pyrender.Scene(ambient_light=[0.2, 0.2, 0.2])
    node = scene.add(pyrender.Mesh.from_trimesh(o["torus"], poses=poses))
    cam = look_at((3.0, 4.0, 5.0), (0, 0, 0))
    scene.add(pyrender.OrthographicCamera(xmag=3.0, ymag=3.0, znear=0.1, zfar=20.0), pose=cam)
    scene.add(pyrender.PointLight(color=[1.0, 0.9, 0.8], intensity=40.0), pose=translate(0.0, 3.0, 2.0))
    r = pyrender.OffscreenRenderer(W, H)
    out = {}
    render_all(r, scene, "ortho", out, pyrender)
    render_all(r, scene, "seg", out, pyrender, pyrender.RenderFlags.SEG, {node: (200, 100, 50)})
    r.delete()
    return out


def script_intrinsics(pyrender):
    """A textured-looking object pose dataset setup: an IntrinsicsCamera
    with an off-centre principal point, OpenCV extrinsics turned into
    pyrender's pose, a spot light, several object poses rendered in turn."""
    F = pyrender.RenderFlags
    o = objects()
    fx, fy, cx, cy = 300.0, 310.0, 140.0, 130.0
    scene = pyrender.Scene(bg_color=[0, 0, 0, 0], ambient_light=[0.3, 0.3, 0.3])
    cam = pyrender.IntrinsicsCamera(fx=fx, fy=fy, cx=cx, cy=cy, znear=0.05, zfar=20.0)
    # OpenCV camera (x right, y down, z forward) at the origin, objects in
    # front of it at +z: pyrender's pose flips y and z.
    cv_to_gl = np.diag([1.0, -1.0, -1.0, 1.0])
    scene.add(cam, pose=cv_to_gl)
    scene.add(
        pyrender.SpotLight(color=[1, 1, 1], intensity=20.0, innerConeAngle=0.3, outerConeAngle=0.6),
        pose=cv_to_gl,
    )
    mesh = pyrender.Mesh.from_trimesh(o["box"])
    node = pyrender.Node(mesh=mesh, translation=[0.1, 0.05, 2.0], rotation=[0.0, 0.38268343, 0.0, 0.92387953])
    scene.add_node(node)
    r = pyrender.OffscreenRenderer(W, H)
    out = {}
    for k, (x, y, z) in enumerate([(0.1, 0.05, 2.0), (-0.4, 0.2, 3.0), (0.3, -0.3, 1.5)]):
        pose = translate(x, y, z) @ trimesh.transformations.rotation_matrix(0.5 * k + 0.3, [1, 1, 0])
        scene.set_pose(node, pose)
        render_all(r, scene, f"pose{k}", out, pyrender)
        render_all(r, scene, f"pose{k}_seg", out, pyrender, F.SEG, {node: (255, 255, 255)})
    r.delete()
    return out


def script_points(pyrender):
    """A coloured point cloud (a sampled sphere) and a mesh behind it."""
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(3000, 3))
    pts = 0.6 * pts / np.linalg.norm(pts, axis=1, keepdims=True)
    colors = (rng.random((3000, 3)) * 255).astype(np.uint8)
    scene = pyrender.Scene()
    cloud = scene.add(pyrender.Mesh.from_points(pts, colors=colors))
    plane = trimesh.creation.box(extents=(4.0, 4.0, 0.1))
    wall = scene.add(pyrender.Mesh.from_trimesh(plane), pose=translate(0.0, 0.0, -1.5))
    scene.add(pyrender.PerspectiveCamera(yfov=0.8, znear=0.1, zfar=10.0), pose=translate(0.0, 0.0, 2.5))
    scene.add(pyrender.DirectionalLight(intensity=2.0), pose=translate(0.0, 0.0, 2.5))
    r = pyrender.OffscreenRenderer(W, H, point_size=1.0)
    out = {}
    render_all(r, scene, "points", out, pyrender)
    render_all(r, scene, "seg", out, pyrender, pyrender.RenderFlags.SEG, {cloud: (255, 0, 0), wall: (0, 0, 255)})
    r.point_size = 3.0
    render_all(r, scene, "points3", out, pyrender)
    r.delete()
    return out


def script_lights_and_cameras(pyrender):
    """Each light type with each perspective variant: a fixed aspect ratio
    other than the viewport's, an infinite far plane."""
    o = objects()
    out = {}
    lights = {
        "directional": pyrender.DirectionalLight(color=[1.0, 0.5, 0.5], intensity=4.0),
        "point": pyrender.PointLight(color=[0.5, 1.0, 0.5], intensity=30.0),
        "spot": pyrender.SpotLight(color=[0.5, 0.5, 1.0], intensity=60.0, innerConeAngle=0.2, outerConeAngle=0.5),
    }
    cams = {
        "aspect": pyrender.PerspectiveCamera(yfov=0.9, aspectRatio=1.0, znear=0.1, zfar=50.0),
        "infinite": pyrender.PerspectiveCamera(yfov=0.9, znear=0.1),
    }
    r = pyrender.OffscreenRenderer(W, H)
    for lname, light in lights.items():
        for cname, camera in cams.items():
            scene = pyrender.Scene(ambient_light=[0.05, 0.05, 0.05])
            scene.add(pyrender.Mesh.from_trimesh(o["torus"]), pose=trimesh.transformations.rotation_matrix(1.0, [1, 0, 0]))
            scene.add(pyrender.Mesh.from_trimesh(trimesh.creation.box(extents=(3, 0.1, 3))), pose=translate(0, -0.6, 0))
            scene.add(camera, pose=look_at((0.0, 1.2, 2.5), (0, 0, 0)))
            scene.add(light, pose=look_at((1.0, 3.0, 1.0), (0, 0, 0)))
            render_all(r, scene, f"{lname}_{cname}", out, pyrender)
    r.delete()
    return out


def script_edits(pyrender):
    """Nodes removed, added back and re-posed between renders; the
    viewport resized; the main camera switched; meshes hidden; wireframes."""
    F = pyrender.RenderFlags
    o = objects()
    scene = pyrender.Scene()
    a = scene.add(pyrender.Mesh.from_trimesh(o["sphere"]), pose=translate(-0.6, 0, 0))
    b = scene.add(pyrender.Mesh.from_trimesh(o["box"]), pose=translate(0.6, 0, 0))
    c1 = scene.add(pyrender.PerspectiveCamera(yfov=1.0), pose=look_at((0, 0.5, 3), (0, 0, 0)))
    scene.add(pyrender.DirectionalLight(intensity=2.0), pose=look_at((0, 2, 3), (0, 0, 0)))
    r = pyrender.OffscreenRenderer(W, H)
    out = {}
    render_all(r, scene, "start", out, pyrender)
    scene.remove_node(a)
    render_all(r, scene, "removed", out, pyrender)
    scene.add_node(a)
    scene.set_pose(a, translate(0.0, 0.7, -0.5))
    render_all(r, scene, "readded", out, pyrender)
    b.translation = [0.6, -0.4, 0.2]
    render_all(r, scene, "translated", out, pyrender)
    r.viewport_width, r.viewport_height = 200, 300
    render_all(r, scene, "resized", out, pyrender)
    render_all(r, scene, "resized_seg", out, pyrender, F.SEG, {a: (1, 2, 3), b: (4, 5, 6)})
    c2 = scene.add(pyrender.PerspectiveCamera(yfov=0.6), pose=look_at((2.5, 1.5, 1.5), (0, 0, 0)))
    scene.main_camera_node = c2
    render_all(r, scene, "camera2", out, pyrender)
    b.mesh.is_visible = False
    render_all(r, scene, "hidden", out, pyrender)
    b.mesh.is_visible = True
    scene.main_camera_node = c1
    r.viewport_width, r.viewport_height = W, H
    render_all(r, scene, "wireframe", out, pyrender, F.ALL_WIREFRAME)
    render_all(r, scene, "wireframe_depth", out, pyrender, F.ALL_WIREFRAME | F.DEPTH_ONLY)
    r.delete()
    return out


def script_visuals(pyrender):
    """What trimesh's visuals bring: a textured box (uvs and an image), a
    mesh with vertex colours, one with face colours (faceted), a
    MetallicRoughnessMaterial given by the user; and meshes drawn as
    wireframes beside solid ones (per-material wireframe, FLIP_WIREFRAME)."""
    from PIL import Image

    F = pyrender.RenderFlags
    rng = np.random.default_rng(3)
    box = trimesh.creation.box()
    image = np.zeros((64, 64, 3), np.uint8)
    image[:32] = (230, 40, 40)
    image[32:] = (40, 40, 230)
    uv = np.c_[box.vertices[:, 0] + 0.5, box.vertices[:, 1] + 0.5]
    textured = trimesh.Trimesh(
        box.vertices, box.faces, visual=trimesh.visual.TextureVisuals(uv=uv, image=Image.fromarray(image)), process=False
    )
    vcol = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    vcol.visual.vertex_colors = (rng.random((len(vcol.vertices), 4)) * 255).astype(np.uint8)
    fcol = trimesh.creation.cylinder(radius=0.4, height=0.8, sections=16)
    fcol.visual.face_colors = (rng.random((len(fcol.faces), 4)) * 255).astype(np.uint8)
    scene = pyrender.Scene(ambient_light=[0.2, 0.2, 0.2])
    scene.add(pyrender.Mesh.from_trimesh(textured), pose=translate(-1.2, 0, 0))
    scene.add(pyrender.Mesh.from_trimesh(vcol), pose=translate(0.0, 0, 0))
    scene.add(pyrender.Mesh.from_trimesh(fcol, smooth=False), pose=translate(1.2, 0, 0))
    gold = pyrender.MetallicRoughnessMaterial(baseColorFactor=[1.0, 0.8, 0.3, 1.0], metallicFactor=0.9, roughnessFactor=0.3)
    scene.add(pyrender.Mesh.from_trimesh(objects()["torus"], material=gold), pose=translate(0, 1.0, -0.5))
    wire = scene.add(pyrender.Mesh.from_trimesh(objects()["box"], wireframe=True), pose=translate(0, -1.0, 0))
    cam = look_at((0.3, 0.8, 4.0), (0, 0, 0))
    scene.add(pyrender.PerspectiveCamera(yfov=1.0), pose=cam)
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=cam)
    r = pyrender.OffscreenRenderer(W, H)
    out = {}
    render_all(r, scene, "mixed_wire", out, pyrender)
    render_all(r, scene, "flipped_wire", out, pyrender, F.FLIP_WIREFRAME)
    scene.remove_node(wire)
    render_all(r, scene, "visuals", out, pyrender)
    render_all(r, scene, "visuals_flat", out, pyrender, F.FLAT)
    r.delete()
    return out


SCRIPTS = {
    name[len("script_"):]: f for name, f in sorted(globals().items()) if name.startswith("script_")
}


def run(module):
    """Every script's outputs, keyed "SCRIPT/NAME.color" and so on."""
    out = {}
    for name, script in SCRIPTS.items():
        for k, v in script(module).items():
            out[f"{name}/{k}"] = np.asarray(v)
    return out


def main():
    backend, path = sys.argv[1], sys.argv[2]
    if backend == "pyrender":
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
        # pyrender 0.1.45 still uses numpy's np.infty, gone in numpy 2.
        if not hasattr(np, "infty"):
            np.infty = np.inf
        import pyrender as module
    else:
        import pinhole.pyrender as module
    np.savez(path, **run(module))


if __name__ == "__main__":
    main()
