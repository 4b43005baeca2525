"""The Python package: every function, the outputs of both renderers, and
bad arguments. Run by scripts/test (pytest crates/pinhole-py/tests)."""

import os
import pathlib
import struct
import threading
import time

import numpy as np
import pytest

import pinhole

REPO = pathlib.Path(__file__).resolve().parents[3]
ASSETS = REPO.parent / "shared" / "assets"


def need_asset(path):
    """Skips the test when the shared asset `path` is absent, or fails it
    under PINHOLE_REQUIRE_ASSETS=1 (scripts/test, and so CI, sets it)."""
    if path.exists():
        return
    message = f"{path} is absent (the shared assets are not beside this clone)"
    if os.environ.get("PINHOLE_REQUIRE_ASSETS") == "1":
        pytest.fail(f"{message} and PINHOLE_REQUIRE_ASSETS=1")
    pytest.skip(message)
W, H = 96, 72
RENDERERS = ["raster", "trace"]


def quad(z=0.0, size=1.0):
    """A square facing +z at depth z: two counter-clockwise triangles."""
    v = np.array(
        [[-size, -size, z], [size, -size, z], [size, size, z], [-size, size, z]],
        dtype=np.float32,
    )
    f = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
    return v, f


def icosphere(radius=1.0, center=(0.0, 0.0, 0.0)):
    """An icosahedron subdivided twice, outward counter-clockwise faces."""
    t = (1 + 5**0.5) / 2
    v = [
        [-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
        [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
        [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1],
    ]
    f = [
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
        [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
        [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
        [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
    ]
    v = [np.array(p, float) / np.linalg.norm(p) for p in v]
    for _ in range(2):
        cache, nf = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = v[a] + v[b]
                v.append(m / np.linalg.norm(m))
                cache[key] = len(v) - 1
            return cache[key]

        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        f = nf
    return np.array(v) * radius + np.array(center), np.array(f)


def two_ball_scene():
    s = pinhole.Scene()
    a = s.add_mesh(*icosphere(0.8, (-1.0, 0.0, 0.0)), name="left")
    b = s.add_mesh(*icosphere(0.8, (1.0, 0.0, 0.0)), name="right")
    s.add_light("point", position=(2, 3, 4))
    return s, (a, b)


def front_camera():
    return pinhole.Camera.look_at((0, 0, 5), (0, 0, 0), fov=45, near=1, far=20)


# ------------------------------------------------------------------ scene


def test_empty_scene_has_only_the_root():
    s = pinhole.Scene()
    assert (s.object_count, s.node_count, s.light_count, s.triangle_count) == (0, 1, 0, 0)
    assert "0 objects" in repr(s)


def test_add_mesh_returns_instance_ids_in_order_and_counts_triangles():
    s, (a, b) = two_ball_scene()
    assert (a, b) == (0, 1)
    assert s.object_count == 2
    assert s.triangle_count == 2 * 320
    assert s.instance_names == ["left", "right"]
    lo, hi = s.bounds()
    assert lo[0] == pytest.approx(-1.8, abs=1e-5) and hi[0] == pytest.approx(1.8, abs=1e-5)


@pytest.mark.parametrize("vdtype", [np.float32, np.float64])
@pytest.mark.parametrize("fdtype", [np.int32, np.int64, np.uint32, np.uint16])
def test_add_mesh_accepts_float32_float64_and_any_integer_faces(vdtype, fdtype):
    v, f = quad()
    s = pinhole.Scene()
    s.add_mesh(v.astype(vdtype), f.astype(fdtype))
    ref = pinhole.Scene()
    ref.add_mesh(v.tolist(), f.tolist())
    cam = front_camera()
    a = pinhole.render(s, cam, W, H)
    b = pinhole.render(ref, cam, W, H)
    for k in pinhole.OUTPUTS:
        np.testing.assert_array_equal(a[k], b[k])


def test_add_mesh_normals_and_uvs_are_used():
    v, f = quad()
    s = pinhole.Scene()
    # Normals tilted towards +x light the quad differently from the face
    # normal, with the light straight in front.
    tilted = np.tile([0.6, 0.0, 0.8], (4, 1))
    s.add_mesh(v, f, normals=tilted, uvs=np.zeros((4, 2)))
    s.add_light("directional", direction=(0, 0, -1))
    plain = pinhole.Scene()
    plain.add_mesh(v, f)
    plain.add_light("directional", direction=(0, 0, -1))
    cam = front_camera()
    a = pinhole.render(s, cam, W, H, outputs=("color", "normal"))
    b = pinhole.render(plain, cam, W, H, outputs=("color", "normal"))
    c = (H // 2, W // 2)
    np.testing.assert_allclose(a["normal"][c], [0.6, 0.0, 0.8], atol=1e-5)
    np.testing.assert_allclose(b["normal"][c], [0.0, 0.0, 1.0], atol=1e-6)
    assert not np.array_equal(a["color"], b["color"])


def test_nodes_compose_transforms_and_instances_share_meshes():
    s = pinhole.Scene()
    up = np.eye(4)
    up[:3, 3] = [0.0, 1.0, 0.0]
    group = s.add_node(0, up, "group")
    right = np.eye(4)
    right[:3, 3] = [1.5, 0.0, 0.0]
    child = s.add_node(group, right, "child")
    assert (group, child) == (1, 2)
    ball = s.add_mesh(*icosphere(0.5), node=child)
    twin = s.add_instance(ball, group)
    assert (ball, twin) == (0, 1)
    assert s.triangle_count == 640
    lo, hi = s.bounds()
    # The first ball at (1.5, 1, 0), the second at (0, 1, 0).
    np.testing.assert_allclose(lo, [-0.5, 0.5, -0.5], atol=1e-5)
    np.testing.assert_allclose(hi, [2.0, 1.5, 0.5], atol=1e-5)
    s.set_transform(group, np.eye(4))
    lo, hi = s.bounds()
    np.testing.assert_allclose(lo, [-0.5, -0.5, -0.5], atol=1e-5)


def test_add_mesh_with_a_transform_places_it():
    s = pinhole.Scene()
    m = np.diag([2.0, 2.0, 2.0, 1.0])
    m[:3, 3] = [0, 0, -1]
    s.add_mesh(*quad(), transform=m)
    lo, hi = s.bounds()
    np.testing.assert_allclose(lo, [-2, -2, -1])
    np.testing.assert_allclose(hi, [2, 2, -1])


def test_lights_spheres_and_planes():
    s = pinhole.Scene()
    assert s.add_light("point", position=(0, 2, 0)) == 0
    assert s.add_light("directional", direction=(0, -1, 0), color=(0.5, 0.5, 0.5)) == 1
    assert (
        s.add_light("spot", position=(0, 3, 0), direction=(0, -1, 0), cone_angle=20, falloff=2)
        == 2
    )
    assert s.light_count == 3
    assert s.add_sphere((0, 0, 0), 1.0) == 0
    assert s.add_plane((0, -1, 0), (0, 1, 0)) == 0
    s.ambient = (0.2, 0.2, 0.2)
    s.background = (0.0, 0.0, 1.0)
    assert s.ambient == pytest.approx((0.2, 0.2, 0.2))
    assert s.background == (0.0, 0.0, 1.0)


def test_material():
    m = pinhole.Material((0.8, 0.1, 0.1), shininess=8, name="red")
    assert m.color == pytest.approx((0.8, 0.1, 0.1))
    assert m.name == "red"
    assert "red" in repr(m)
    s = pinhole.Scene()
    s.add_mesh(*quad(), material=m)
    s.add_light("directional", direction=(0, 0, -1))
    out = pinhole.render(s, front_camera(), W, H, outputs="color", shading="unlit")
    # Unlit shows the diffuse colour itself, sRGB encoded.
    srgb = [round(255 * (1.055 * c ** (1 / 2.4) - 0.055)) for c in (0.8, 0.1, 0.1)]
    np.testing.assert_allclose(out["color"][H // 2, W // 2], srgb, atol=1)


def test_builtin_scene():
    s = pinhole.Scene.builtin()
    assert s.object_count > 0 and s.light_count > 0
    out = pinhole.render(s, None, W, H, outputs=("instance_id",))
    assert len(np.unique(out["instance_id"])) > 3


# ------------------------------------------------------------------ camera


def test_cameras_of_every_projection_render():
    s, _ = two_ball_scene()
    cams = [
        pinhole.Camera.look_at((0, 0, 5), (0, 0, 0)),
        pinhole.Camera.look_at((0, 0, 5), (0, 0, 0), projection="cavalier"),
        pinhole.Camera.orthographic((0, 0, 5), (0, 0, 0), height=4),
        pinhole.Camera.oblique((0, 0, 5), (0, 0, 0), kind="cabinet"),
        pinhole.Camera.isometric((3, 3, 3), (0, 0, 0)),
        pinhole.Camera.auto(),
        pinhole.Camera.auto(projection="orthographic"),
    ]
    images = []
    for cam in cams:
        out = pinhole.render(s, cam, W, H, outputs=("depth",))
        assert np.isfinite(out["depth"]).sum() > 200, repr(cam)
        images.append(out["depth"])
    # Different projections see differently.
    assert not np.array_equal(images[0], images[2])
    assert not np.array_equal(images[2], images[3])


def test_camera_properties_and_matrices():
    cam = pinhole.Camera.look_at((0, 0, 5), (0, 0, 0), fov=30)
    assert cam.eye == (0, 0, 5) and cam.target == (0, 0, 0)
    assert cam.fov == 30 and cam.projection == "perspective"
    assert pinhole.Camera.auto().eye is None
    s, _ = two_ball_scene()
    view, proj = cam.matrices(s, W, H)
    assert view.shape == (4, 4) and proj.shape == (4, 4)
    # The eye maps to the view origin; the target lies on −z.
    np.testing.assert_allclose(view @ [0, 0, 5, 1], [0, 0, 0, 1], atol=1e-6)
    np.testing.assert_allclose(view @ [0, 0, 0, 1], [0, 0, -5, 1], atol=1e-6)
    # The vertical field of view: tan(15°) at unit depth reaches NDC y = 1.
    p = proj @ [0, np.tan(np.radians(15)), -1, 1]
    assert p[1] / p[3] == pytest.approx(1.0, abs=1e-5)


def test_orthographic_height_sets_the_view():
    s = pinhole.Scene()
    s.add_mesh(*quad(size=1.0))
    cam = pinhole.Camera.orthographic((0, 0, 5), (0, 0, 0), height=4.0, near=1, far=10)
    d = pinhole.render(s, cam, 80, 80, outputs=("depth",))["depth"]
    # A 2-unit square in a 4-unit view covers half the rows and columns.
    rows = np.isfinite(d).any(axis=1).sum()
    cols = np.isfinite(d).any(axis=0).sum()
    assert (rows, cols) == (40, 40)


# ------------------------------------------------------------------ render


@pytest.mark.parametrize("renderer", RENDERERS)
def test_output_shapes_and_dtypes(renderer):
    s, _ = two_ball_scene()
    out = pinhole.render(s, front_camera(), W, H, renderer=renderer)
    assert isinstance(out, pinhole.Render) and isinstance(out, dict)
    assert set(out) == set(pinhole.OUTPUTS)
    assert out["color"].shape == (H, W, 3) and out["color"].dtype == np.uint8
    assert out["depth"].shape == (H, W) and out["depth"].dtype == np.float32
    assert out["normal"].shape == (H, W, 3) and out["normal"].dtype == np.float32
    assert out["instance_id"].shape == (H, W) and out["instance_id"].dtype == np.int32
    assert out["triangle_id"].shape == (H, W) and out["triangle_id"].dtype == np.int32
    lin = pinhole.render(s, front_camera(), W, H, renderer=renderer, outputs="color", linear=True)
    assert set(lin) == {"color"}
    assert lin["color"].shape == (H, W, 3) and lin["color"].dtype == np.float32
    # Linear colour encodes to the same sRGB bytes.
    assert pinhole.encode_png(lin["color"]) == pinhole.encode_png(out["color"])
    assert out.stats


@pytest.mark.parametrize("renderer", RENDERERS)
def test_masks_agree_with_the_depth_map(renderer):
    s, (a, b) = two_ball_scene()
    s.add_sphere((0.0, 1.2, -1.0), 0.5)
    out = pinhole.render(s, front_camera(), W, H, renderer=renderer)
    finite = np.isfinite(out["depth"])
    ids = out["instance_id"]
    np.testing.assert_array_equal(finite, ids >= 0)
    np.testing.assert_array_equal(finite, out["triangle_id"] >= 0)
    assert set(np.unique(ids)) == {-1, a, b, 2}
    n = np.linalg.norm(out["normal"], axis=2)
    np.testing.assert_allclose(n[finite], 1.0, atol=1e-4)
    assert (out["normal"][~finite] == 0).all()
    # Mesh triangle ids index the mesh's faces; the sphere is one primitive.
    assert out["triangle_id"][ids == a].max() < 320
    assert (out["triangle_id"][ids == 2] == 0).all()
    # The left ball is on the left of the image.
    cols = np.nonzero(ids == a)[1]
    assert cols.max() < W // 2 + 2


@pytest.mark.parametrize("renderer", RENDERERS)
def test_depth_is_the_distance_from_the_eye_plane(renderer):
    # A square facing the camera: its view depth is the same everywhere
    # (distance along the view axis, not along the ray).
    s = pinhole.Scene()
    s.add_mesh(*quad(z=-1.0, size=2.0))
    cam = pinhole.Camera.look_at((0, 0, 4), (0, 0, 0), fov=60, near=1, far=10)
    d = pinhole.render(s, cam, W, H, renderer=renderer, outputs="depth")["depth"]
    inside = np.isfinite(d)
    assert inside.sum() > 500
    np.testing.assert_allclose(d[inside], 5.0, rtol=1e-5)
    assert np.isposinf(d[~inside]).all()


@pytest.mark.parametrize("renderer", RENDERERS)
def test_triangle_ids_split_the_quad_along_its_diagonal(renderer):
    s = pinhole.Scene()
    s.add_mesh(*quad(size=1.0))
    cam = pinhole.Camera.orthographic((0, 0, 5), (0, 0, 0), height=2.0, near=1, far=10)
    t = pinhole.render(s, cam, 64, 64, renderer=renderer, outputs="triangle_id")["triangle_id"]
    y, x = np.mgrid[0:64, 0:64]
    # Triangle 0 is (-1,-1),(1,-1),(1,1): below the diagonal y = x in the
    # world, which is above-right... in image rows (y down) it is row > col.
    lower = (63 - y) < x
    upper = (63 - y) > x
    assert (t[lower] == 0).all() and (t[upper] == 1).all()


def test_raster_and_trace_ids_agree_away_from_silhouettes():
    s, _ = two_ball_scene()
    r = pinhole.render(s, front_camera(), W, H)
    t = pinhole.render(s, front_camera(), W, H, renderer="trace")
    ids_r, ids_t = r["instance_id"], t["instance_id"]

    def uniform(a):
        u = np.ones_like(a, dtype=bool)
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                u &= np.roll(np.roll(a, dy, 0), dx, 1) == a
        return u

    inside = uniform(ids_r) & uniform(ids_t)
    inside[[0, -1], :] = False
    inside[:, [0, -1]] = False
    assert inside.sum() > W * H // 2
    np.testing.assert_array_equal(ids_r[inside], ids_t[inside])
    both = inside & (ids_r >= 0)
    dots = (r["normal"] * t["normal"]).sum(axis=2)[both]
    assert dots.min() > 0.99


@pytest.mark.parametrize("renderer", RENDERERS)
def test_identical_across_runs_and_thread_counts(renderer):
    s, _ = two_ball_scene()
    s.add_plane((0, -1, 0), (0, 1, 0))
    extra = {"samples": 3} if renderer == "trace" else {}
    one = pinhole.render(s, front_camera(), W, H, renderer=renderer, threads=1, **extra)
    again = pinhole.render(s, front_camera(), W, H, renderer=renderer, threads=1, **extra)
    two = pinhole.render(s, front_camera(), W, H, renderer=renderer, threads=2, **extra)
    three = pinhole.render(s, front_camera(), W, H, renderer=renderer, threads=3, **extra)
    default = pinhole.render(s, front_camera(), W, H, renderer=renderer, **extra)
    for k in pinhole.OUTPUTS:
        for other in (again, two, three, default):
            np.testing.assert_array_equal(one[k], other[k], err_msg=k)


def test_the_gil_is_released_while_rendering():
    s, _ = two_ball_scene()
    done = threading.Event()

    def work():
        pinhole.render(s, front_camera(), 640, 480, renderer="trace", samples=4,
                       outputs="color")
        done.set()

    th = threading.Thread(target=work)
    th.start()
    time.sleep(0.02)
    ticks = 0
    while not done.is_set():
        ticks += 1
    th.join()
    # Holding the GIL, the render would have kept this loop from running.
    assert ticks > 1000


# ------------------------------------------------------------------ settings


def test_every_setting_is_accepted():
    s, _ = two_ball_scene()
    values = {
        "shading": "gouraud",
        "cull": "none",
        "wireframe": True,
        "line_algorithm": "dda",
        "triangle_algorithm": "scanline",
        "viewport": (0, 0, W // 2, H // 2),
        "accel": "kdtree",
        "max_depth": 2,
        "samples": 2,
        "area_light_samples": 2,
        "aperture": 0.01,
        "focus_distance": 5.0,
        "shadows": False,
        "threads": 1,
        "projection": "orthographic",
        "scissor": (4, 2, 20, 16),
        "visibility": "painter",
        "shadow_filter": "none",
        "shadow_map_size": 64,
        "cull_frustum": True,
        "levels": "two",
        "texture": "grid",
        "texture_filter": "bilinear",
        "texture_wrap": "clamp",
        "normal_maps": False,
        "environment": "gradient:#8fb4e8,#3a3028",
        "environment_light": 0.5,
        "max_memory": 512,
        "msaa": 4,
    }
    assert set(values) == set(pinhole.SETTINGS)
    for name, value in values.items():
        for renderer in RENDERERS:
            out = pinhole.render(s, front_camera(), 32, 24, renderer=renderer,
                                 outputs=("color", "depth"), **{name: value})
            assert out["color"].shape == (24, 32, 3), name


def effect_scene():
    """Two balls (the left a mirror) on a floor plane under a point light,
    and a quad with uvs outside [0, 1] behind them (for the texture
    settings): every setting has something to act on."""
    s = pinhole.Scene()
    s.add_mesh(*icosphere(0.8, (-1.0, 0.0, 0.0)), material=pinhole.Material(reflectivity=(0.8,) * 3))
    s.add_mesh(*icosphere(0.8, (1.0, 0.0, 0.0)))
    v, f = quad(z=-2.0, size=2.5)
    s.add_mesh(v, f, uvs=np.array([[-1, -1], [2, -1], [2, 2], [-1, 2]], dtype=np.float32))
    s.add_plane((0, -0.8, 0), (0, 1, 0))
    s.add_light("point", position=(2, 3, 4))
    return s


RASTER_ONLY = {"cull", "visibility", "wireframe", "line_algorithm", "triangle_algorithm",
               "viewport", "shadow_filter", "shadow_map_size", "cull_frustum", "msaa"}
TRACE_ONLY = {"accel", "max_depth", "samples", "aperture", "focus_distance", "levels"}


def test_each_setting_has_its_effect():
    """Each setting changes the output the way it says in the renderer it
    applies to, and leaves the other renderer's output unchanged, bit for
    bit (the setting is not passed to it); settings with nothing to act on
    (normal maps without a normal map, a filter without a texture) leave
    both unchanged."""
    s = effect_scene()
    cam = front_camera()
    outs = ("color", "depth", "instance_id")

    def go(renderer, outputs=outs, **settings):
        return pinhole.render(s, cam, W, H, renderer=renderer, outputs=outputs, **settings)

    def same(a, b, what):
        for k in outs:
            np.testing.assert_array_equal(a[k], b[k], err_msg=f"{what}: {k}")

    def colour_changed(a, b, what):
        assert not np.array_equal(a["color"], b["color"]), f"{what}: colour unchanged"

    def same_surfaces(a, b, what):
        # The rasterizer's depth may move by an ulp between shading paths.
        np.testing.assert_array_equal(a["instance_id"], b["instance_id"], err_msg=what)
        np.testing.assert_allclose(a["depth"], b["depth"], rtol=1e-6, err_msg=what)

    checked = set()
    for renderer in RENDERERS:
        base = go(renderer)
        fin = np.isfinite(base["depth"])
        assert fin.sum() > W * H // 2
        other = "trace" if renderer == "raster" else "raster"
        # Settings that belong to the other renderer: not a bit changes.
        only_other = TRACE_ONLY if renderer == "raster" else RASTER_ONLY
        samples = {"cull": "front", "visibility": "painter", "wireframe": True,
                   "line_algorithm": "dda", "triangle_algorithm": "scanline",
                   "viewport": (0, 0, W // 2, H // 2), "shadow_filter": "none",
                   "shadow_map_size": 64, "cull_frustum": True, "accel": "kdtree",
                   "max_depth": 1, "samples": 4, "aperture": 0.2, "focus_distance": 3.0,
                   "levels": "two", "msaa": 4}
        for name in only_other:
            same(base, go(renderer, **{name: samples[name]}), f"{renderer} {name} ({other} only)")
            checked.add(name)
        # Both renderers: shading changes colour, not the surfaces seen.
        out = go(renderer, shading="normals")
        colour_changed(base, out, f"{renderer} shading")
        same_surfaces(base, out, f"{renderer} shading")
        # Without shadows no pixel is darker, and some (the floor under the
        # balls) are lighter.
        out = go(renderer, shadows=False)
        assert (out["color"].astype(int) >= base["color"].astype(int) - 1).all(), renderer
        assert (out["color"].astype(int) > base["color"].astype(int) + 8).any(), renderer
        # Threads: the same bits.
        same(base, go(renderer, threads=1), f"{renderer} threads")
        # Orthographic: the balls' silhouettes move; colour and depth change.
        out = go(renderer, projection="orthographic")
        assert not np.array_equal(np.isfinite(out["depth"]), fin), renderer
        # The scissor: the full image inside, background outside.
        out = go(renderer, scissor=(10, 20, 50, 30))
        inside = np.zeros((H, W), dtype=bool)
        inside[20:50, 10:60] = True
        for k in outs:
            np.testing.assert_array_equal(out[k][inside], base[k][inside], err_msg=k)
        assert np.isposinf(out["depth"][~inside]).all()
        # Textures: a grid on every material changes colours, not depth;
        # the filter and the wrap act only on a texture (the quad's uvs
        # reach outside [0, 1], so clamping shows).
        grid = go(renderer, texture="grid")
        colour_changed(base, grid, f"{renderer} texture")
        same_surfaces(base, grid, f"{renderer} texture")
        colour_changed(grid, go(renderer, texture="grid", texture_wrap="clamp"), "wrap")
        colour_changed(grid, go(renderer, texture="grid", texture_filter="nearest"), "filter")
        same(base, go(renderer, texture_wrap="clamp"), f"{renderer} wrap without texture")
        same(base, go(renderer, texture_filter="nearest"), f"{renderer} filter without texture")
        # No material has a normal map: nothing to turn off.
        same(base, go(renderer, normal_maps=False), f"{renderer} normal_maps")
        # No emissive surface: no area light to sample.
        same(base, go(renderer, area_light_samples=9), f"{renderer} area_light_samples")
        # An environment: seen behind the scene and lighting it, depth as it was.
        sky = go(renderer, environment="#334455")
        colour_changed(base, sky, f"{renderer} environment")
        same_surfaces(base, sky, f"{renderer} environment")
        colour_changed(sky, go(renderer, environment="#334455", environment_light=0),
                       f"{renderer} environment_light")
        same(base, go(renderer, environment_light=0), f"{renderer} environment_light alone")
        # A memory bound the render fits in changes nothing; one it does
        # not is refused before rendering.
        same(base, go(renderer, max_memory=4096), f"{renderer} max_memory")
        with pytest.raises(pinhole.LimitsError, match="max_memory"):
            pinhole.render(s, cam, 2000, 2000, renderer=renderer, outputs=outs, max_memory=1)
        checked |= {"shading", "shadows", "threads", "projection", "scissor", "texture",
                    "texture_wrap", "texture_filter", "normal_maps", "area_light_samples",
                    "environment", "environment_light", "max_memory"}

    r = go("raster")
    rfin = np.isfinite(r["depth"])
    # Culling front faces shows the balls' far sides: never nearer.
    out = go("raster", cull="front")
    both = rfin & np.isfinite(out["depth"])
    assert (out["depth"][both] >= r["depth"][both]).all()
    assert (out["depth"][both] > r["depth"][both]).any()
    # Painter's on two apart balls: the same surfaces cover the same pixels
    # (no ids: the list-priority algorithms keep no visibility buffer).
    out = go("raster", outputs=("color", "depth"), visibility="painter")
    np.testing.assert_array_equal(np.isfinite(out["depth"]), rfin)
    # Wireframe: edges only, fewer pixels covered.
    out = go("raster", outputs=("color", "depth"), wireframe=True)
    assert np.isfinite(out["depth"]).sum() < rfin.sum()
    # Twins: the same bits (no lines in the scene for the line algorithm).
    for name, value in [("triangle_algorithm", "scanline"), ("line_algorithm", "dda"),
                        ("cull_frustum", True)]:
        same(r, go("raster", **{name: value}), name)
    # The viewport: nothing outside its rectangle.
    out = go("raster", viewport=(0, 0, W // 2, H // 2))
    outside = np.ones((H, W), dtype=bool)
    outside[: H // 2, : W // 2] = False
    assert np.isposinf(out["depth"][outside]).all()
    assert np.isfinite(out["depth"][~outside]).any()
    # Multisampling smooths the edges: colours change there, the surfaces
    # seen (ids and coverage, sample 0's) stay nearly everywhere.
    out = go("raster", msaa=4)
    colour_changed(r, out, "msaa")
    assert (out["instance_id"] == r["instance_id"]).mean() > 0.95
    assert (np.isfinite(out["depth"]) == rfin).mean() > 0.95
    # Shadow maps: filter and size move the shadow's edge, not the depth.
    for name, value in [("shadow_filter", "none"), ("shadow_map_size", 64)]:
        out = go("raster", **{name: value})
        colour_changed(r, out, name)
        same_surfaces(r, out, name)

    t = go("trace")
    # Exact twins.
    for name, value in [("accel", "kdtree"), ("levels", "two")]:
        same(t, go("trace", **{name: value}), name)
    # One bounce: the mirror shows no reflection; the depth is the same.
    out = go("trace", max_depth=1)
    colour_changed(t, out, "max_depth")
    same_surfaces(t, out, "max_depth")
    # Several samples smooth the edges; a lens blurs what is off focus,
    # and where the focus lies matters only with a lens.
    colour_changed(t, go("trace", samples=4), "samples")
    lens = go("trace", aperture=0.2, samples=4)
    colour_changed(go("trace", samples=4), lens, "aperture")
    colour_changed(lens, go("trace", aperture=0.2, samples=4, focus_distance=3.0), "focus")
    same(t, go("trace", focus_distance=3.0), "focus_distance without a lens")
    checked |= RASTER_ONLY | TRACE_ONLY
    assert checked == set(pinhole.SETTINGS)


def differs(scene, renderer="raster", outputs="color", **settings):
    a = pinhole.render(scene, front_camera(), W, H, renderer=renderer, outputs=outputs)
    b = pinhole.render(scene, front_camera(), W, H, renderer=renderer, outputs=outputs, **settings)
    return not np.array_equal(a[outputs], b[outputs])


def test_settings_take_effect():
    s, _ = two_ball_scene()
    for name, value in [("shading", "normals"), ("shading", "flat"), ("cull", "front"),
                        ("wireframe", True), ("projection", "orthographic")]:
        assert differs(s, **{name: value}), name
    mirror = pinhole.Scene()
    mirror.add_mesh(*icosphere(0.8, (-1, 0, 0)), material=pinhole.Material(reflectivity=(0.8,) * 3))
    mirror.add_mesh(*icosphere(0.8, (1, 0, 0)))
    mirror.add_plane((0, -0.8, 0), (0, 1, 0))
    mirror.add_light("point", position=(0, 4, 3))
    for name, value in [("samples", 4), ("max_depth", 1), ("shadows", False),
                        ("aperture", 0.2), ("shading", "flat")]:
        assert differs(mirror, "trace", **{name: value}), name


def test_twin_algorithms_give_identical_outputs():
    s, _ = two_ball_scene()
    cam = front_camera()
    half = pinhole.render(s, cam, W, H, triangle_algorithm="halfspace")
    scan = pinhole.render(s, cam, W, H, triangle_algorithm="scanline")
    for k in pinhole.OUTPUTS:
        np.testing.assert_array_equal(half[k], scan[k], err_msg=k)
    ref = pinhole.render(s, cam, W, H, renderer="trace", accel="none")
    for accel in ["grid", "hgrid", "octree", "kdtree", "bvh"]:
        out = pinhole.render(s, cam, W, H, renderer="trace", accel=accel)
        for k in pinhole.OUTPUTS:
            np.testing.assert_array_equal(ref[k], out[k], err_msg=f"{accel} {k}")


@pytest.mark.parametrize("renderer", RENDERERS)
def test_scissor_renders_only_inside_and_matches_the_full_image(renderer):
    s, _ = two_ball_scene()
    full = pinhole.render(s, front_camera(), W, H, renderer=renderer)
    cut = pinhole.render(s, front_camera(), W, H, renderer=renderer, scissor=(10, 20, 50, 30))
    inside = np.zeros((H, W), dtype=bool)
    inside[20:50, 10:60] = True
    for k in pinhole.OUTPUTS:
        np.testing.assert_array_equal(cut[k][inside], full[k][inside], err_msg=k)
    assert (cut["instance_id"][~inside] == -1).all()
    assert np.isposinf(cut["depth"][~inside]).all()
    with pytest.raises(pinhole.PinholeError, match="scissor"):
        pinhole.render(s, front_camera(), W, H, renderer=renderer, scissor=(90, 0, 20, 10))


def test_viewport_leaves_the_rest_as_background():
    s, _ = two_ball_scene()
    d = pinhole.render(s, front_camera(), W, H, outputs=("depth", "instance_id"),
                       viewport=(0, 0, W // 2, H // 2))
    assert np.isposinf(d["depth"][H // 2:, :]).all()
    assert (d["instance_id"][:, W // 2:] == -1).all()
    assert np.isfinite(d["depth"]).any()


# ------------------------------------------------------------------ errors


@pytest.mark.parametrize(
    "vertices, faces, message",
    [
        (np.zeros((4, 2)), [[0, 1, 2]], "shape (N, 3)"),
        (np.zeros(12), [[0, 1, 2]], "shape (N, 3)"),
        (np.zeros((4, 3)), [[0, 1, 2, 3]], "shape (N, 3)"),
        (np.zeros((4, 3)), [[0.0, 1.0, 2.0]], "integer"),
        (np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]]), [[0, 1, 2]], "non-finite"),
        (np.array([[0, 0, 0], [1, 0, 0], [np.inf, 1, 0]]), [[0, 1, 2]], "non-finite"),
        (np.array([[0, 0, 0], [1, 0, 0], [1e39, 1, 0]]), [[0, 1, 2]], "non-finite"),
        (np.zeros((3, 3)), [[0, 1, 3]], "vertex index 3"),
        (np.zeros((3, 3)), [[0, -1, 2]], "vertex index -1"),
        (np.array([["a", "b", "c"]]), [[0, 0, 0]], "real"),
    ],
)
@pytest.mark.filterwarnings("ignore:overflow encountered in cast")
def test_bad_meshes_raise_clear_errors(vertices, faces, message):
    s = pinhole.Scene()
    with pytest.raises((ValueError, TypeError), match=message.replace("(", r"\(").replace(")", r"\)")):
        s.add_mesh(vertices, faces)
    assert s.object_count == 0


def test_bad_mesh_extras_raise():
    s = pinhole.Scene()
    v, f = quad()
    with pytest.raises(pinhole.PinholeError, match="normals: 3 rows for 4 vertices"):
        s.add_mesh(v, f, normals=np.ones((3, 3)))
    with pytest.raises(pinhole.PinholeError, match="shape"):
        s.add_mesh(v, f, uvs=np.ones((4, 3)))
    with pytest.raises(TypeError, match="give faces"):
        s.add_mesh(v)
    with pytest.raises(pinhole.PinholeError, match="not a node"):
        s.add_mesh(v, f, node=5)
    with pytest.raises(pinhole.PinholeError, match="affine"):
        s.add_mesh(v, f, transform=np.ones((4, 4)))
    with pytest.raises(pinhole.PinholeError, match="4x4|shape"):
        s.add_node(0, np.eye(3))
    with pytest.raises(pinhole.PinholeError, match="not a node"):
        s.add_node(7)
    with pytest.raises(pinhole.PinholeError, match="instance 3 does not exist"):
        s.add_instance(3, 0)
    assert s.object_count == 0


def test_bad_lights_materials_and_primitives_raise():
    s = pinhole.Scene()
    with pytest.raises(pinhole.PinholeError, match="needs a position"):
        s.add_light("point")
    with pytest.raises(pinhole.PinholeError, match="unknown light kind 'laser'"):
        s.add_light("laser", position=(0, 0, 0))
    with pytest.raises(pinhole.PinholeError, match="direction must not be zero"):
        s.add_light("directional", direction=(0, 0, 0))
    with pytest.raises(pinhole.PinholeError, match="cone_angle"):
        s.add_light("spot", position=(0, 0, 0), direction=(0, -1, 0), cone_angle=0)
    with pytest.raises(pinhole.PinholeError, match="opacity"):
        pinhole.Material(opacity=2)
    with pytest.raises(pinhole.PinholeError, match="must be finite"):
        pinhole.Material(color=(float("nan"), 0, 0))
    with pytest.raises(pinhole.PinholeError, match="radius"):
        s.add_sphere((0, 0, 0), -1)
    with pytest.raises(pinhole.PinholeError, match="normal must not be zero"):
        s.add_plane((0, 0, 0), (0, 0, 0))


def test_bad_cameras_raise():
    with pytest.raises(pinhole.PinholeError):
        pinhole.Camera.look_at((1, 2, 3), (1, 2, 3))
    with pytest.raises(pinhole.PinholeError, match="fov"):
        pinhole.Camera.look_at((0, 0, 5), (0, 0, 0), fov=180)
    with pytest.raises(pinhole.PinholeError, match="unknown projection"):
        pinhole.Camera.look_at((0, 0, 5), (0, 0, 0), projection="fisheye")
    with pytest.raises(pinhole.PinholeError, match="height"):
        pinhole.Camera.orthographic((0, 0, 5), (0, 0, 0), height=0)
    with pytest.raises(pinhole.PinholeError, match="cavalier or cabinet"):
        pinhole.Camera.oblique((0, 0, 5), (0, 0, 0), kind="orthographic")
    s, _ = two_ball_scene()
    with pytest.raises(pinhole.PinholeError, match="near"):
        pinhole.render(s, pinhole.Camera.look_at((0, 0, 5), (0, 0, 0), near=-1, far=10), W, H)
    with pytest.raises(pinhole.PinholeError, match="no geometry to frame"):
        pinhole.render(pinhole.Scene(), None, W, H)


@pytest.mark.parametrize("width, height, message", [
    (0, 10, "empty"), (10, 0, "empty"), (-5, 10, "positive"), (20000, 10, "too large"),
])
def test_bad_sizes_raise(width, height, message):
    s, _ = two_ball_scene()
    with pytest.raises(pinhole.PinholeError, match=message):
        pinhole.render(s, front_camera(), width, height)


def test_bad_settings_raise():
    s, _ = two_ball_scene()
    cam = front_camera()
    with pytest.raises(TypeError, match="unknown setting 'shadding'.*known: shading"):
        pinhole.render(s, cam, W, H, shadding="flat")
    cases = [
        ({"shading": "shiny"}, "unknown shading mode 'shiny'|shiny"),
        ({"shading": 3}, "setting shading: expects flat, gouraud"),
        ({"cull": "sideways"}, "sideways"),
        ({"accel": "rtree"}, "unknown acceleration structure 'rtree'"),
        ({"max_depth": 0}, "setting max_depth: must be at least 1, got 0"),
        ({"max_depth": -1}, "setting max_depth: must be at least 1, got -1"),
        ({"samples": 0}, "setting samples: must be at least 1, got 0"),
        ({"samples": True}, "setting samples: expects a whole number"),
        ({"aperture": -1.0}, "setting aperture: must be at least 0, got -1"),
        ({"focus_distance": 0.0}, "setting focus_distance: must be greater than 0, got 0"),
        ({"threads": 0}, "setting threads: must lie in 1..=1024, got 0"),
        ({"viewport": (0, 0, 0, 10)}, "viewport"),
        ({"viewport": "all"}, "setting viewport: expects x,y,w,h in pixels"),
        ({"wireframe": "yes"}, "setting wireframe: expects on or off"),
        ({"projection": "fisheye"}, "unknown projection"),
        ({"scissor": (0, 0, -1, 4)}, "whole pixels"),
        ({"scissor": (0, 0, 0, 4)}, "empty"),
    ]
    for settings, message in cases:
        with pytest.raises(pinhole.PinholeError, match=message):
            pinhole.render(s, cam, W, H, renderer="trace", **settings)
    with pytest.raises(pinhole.PinholeError, match="unknown renderer 'gpu'"):
        pinhole.render(s, cam, W, H, renderer="gpu")
    with pytest.raises(pinhole.PinholeError, match="unknown output 'gloss'"):
        pinhole.render(s, cam, W, H, outputs=("color", "gloss"))
    with pytest.raises(pinhole.PinholeError, match="outputs is empty"):
        pinhole.render(s, cam, W, H, outputs=())
    with pytest.raises(pinhole.PinholeError, match="wireframe"):
        pinhole.render(s, cam, W, H, wireframe=True, outputs=("instance_id",))
    with pytest.raises(pinhole.PinholeError, match="perspective"):
        pinhole.render(s, pinhole.Camera.orthographic((0, 0, 5), (0, 0, 0)), W, H,
                       renderer="trace", aperture=0.1)
    # PinholeError is a ValueError.
    assert issubclass(pinhole.PinholeError, ValueError)


# ------------------------------------------------------------------ files


OBJ = """\
v -1 -1 0
v 1 -1 0
v 1 1 0
v -1 1 0
f 1 2 3
f 1 3 4
"""


def test_load_an_obj_file(tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text(OBJ)
    s = pinhole.Scene.load(str(path))
    assert (s.object_count, s.triangle_count) == (1, 2)
    s2 = pinhole.Scene.load(path)  # a pathlib.Path works too
    out = pinhole.render(s2, front_camera(), W, H)
    assert set(np.unique(out["triangle_id"])) == {-1, 0, 1}


@pytest.mark.parametrize("renderer", RENDERERS)
def test_gltf_points_and_lines_render_with_their_ids(renderer):
    # One mesh (floor and cube) and five sets of points and lines
    # (docs/ARCHITECTURE.md, "Points and lines"): instance ids 1..5.
    s = pinhole.Scene.load(REPO / "crates/pinhole-cli/tests/data/lines.gltf")
    cam = pinhole.Camera.look_at((2.2, 2.0, 3.4), (0, 0.5, 0), fov=40, near=0.5, far=20)
    out = pinhole.render(s, cam, 240, 180, renderer=renderer)
    ids, depth, color = out["instance_id"], out["depth"], out["color"]
    assert set(np.unique(ids)) == {-1, 0, 1, 2, 3, 4, 5}
    lines = ids >= 1
    assert np.isfinite(depth[lines]).all()
    assert (out["normal"][lines] == 0).all()
    # The box's edges (set 1, unlit base colour (1, 0.85, 0.2)) in sRGB.
    box = color[ids == 1]
    assert len(box) > 100
    linear = np.array([1.0, 0.85, 0.2])
    srgb = np.round(255 * (1.055 * linear ** (1 / 2.4) - 0.055)).astype(np.uint8)
    assert (box == srgb).all()
    # The segment ids of the box run over its 12 edges; LINE_STRIP's 160.
    assert set(np.unique(out["triangle_id"][ids == 1])) <= set(range(12))
    assert out["triangle_id"][ids == 2].max() < 160


def test_load_errors_name_the_file(tmp_path):
    missing = tmp_path / "nope.obj"
    with pytest.raises(pinhole.PinholeError, match="nope.obj"):
        pinhole.Scene.load(missing)
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")
    with pytest.raises(pinhole.PinholeError, match="bad.ply"):
        pinhole.Scene.load(bad)


def lamp_gltf():
    """A glTF of one unit quad (two triangles in z = 0, facing +z) with a
    point light in front of it, its buffer a base64 data URI."""
    import base64
    import json

    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    indices = np.array([0, 1, 2, 0, 2, 3], np.uint16)
    blob = positions.tobytes() + indices.tobytes()
    uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    return json.dumps({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 5}]}},
        "buffers": [{"uri": uri, "byteLength": len(blob)}],
        "bufferViews": [
            {"buffer": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 12},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [
            {"mesh": 0},
            {"translation": [0.5, 0.5, 2], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        ],
        "scenes": [{"nodes": [0, 1]}],
    })


def test_load_a_scene_file_with_a_gltf_inside(tmp_path):
    (tmp_path / "lamp.gltf").write_text(lamp_gltf())
    (tmp_path / "two.toml").write_text(
        """
[[node]]
name = "left"
file = "lamp.gltf"
transform = [{ translate = [-1.5, -0.5, 0] }]

[[node]]
name = "right"
file = "lamp.gltf"
lights = false
transform = [{ translate = [0.5, -0.5, 0] }]
"""
    )
    s = pinhole.Scene.load(tmp_path / "two.toml")
    # Both instances, their glTF node graphs grafted; one keeps its light.
    assert (s.object_count, s.triangle_count, s.light_count) == (2, 4, 1)
    (lo, hi) = s.bounds()
    np.testing.assert_allclose(lo, (-1.5, -0.5, 0), atol=1e-6)
    np.testing.assert_allclose(hi, (1.5, 0.5, 0), atol=1e-6)
    out = pinhole.render(s, front_camera(), W, H)
    ids = out["instance_id"]
    np.testing.assert_array_equal(np.isfinite(out["depth"]), ids >= 0)
    # The left quad on the left of the image, the right one on the right.
    cols = np.nonzero(ids == 0)[1]
    assert cols.size > 100 and cols.max() < W // 2
    cols = np.nonzero(ids == 1)[1]
    assert cols.size > 100 and cols.min() >= W // 2
    # A glTF error inside the scene file names the scene file's line.
    (tmp_path / "bad.toml").write_text('[[node]]\nfile = "nope.gltf"\n')
    with pytest.raises(pinhole.PinholeError, match=r"bad.toml:2:8: mesh file 'nope.gltf'"):
        pinhole.Scene.load(tmp_path / "bad.toml")


def test_load_a_shared_model():
    bunny = ASSETS / "stanford" / "bunny" / "reconstruction" / "bun_zipper_res2.ply"
    need_asset(bunny)
    s = pinhole.Scene.load(bunny)
    assert s.triangle_count > 10000
    for renderer in RENDERERS:
        out = pinhole.render(s, None, W, H, renderer=renderer)
        finite = np.isfinite(out["depth"])
        assert finite.sum() > 500
        np.testing.assert_array_equal(finite, out["instance_id"] == 0)
        assert out["triangle_id"].max() < s.triangle_count


@pytest.mark.parametrize(
    "relative",
    [
        "gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb",
        "scenes/dabrovic-sponza/sponza.obj",
        "gltf/OrientationTest/glTF/OrientationTest.gltf",
    ],
)
def test_real_scenes_render_to_arrays_that_line_up(relative):
    path = ASSETS / relative
    need_asset(path)
    s = pinhole.Scene.load(path)
    out = pinhole.render(s, None, 96, 64)
    assert out["color"].shape == (64, 96, 3) and out["color"].dtype == np.uint8
    finite = np.isfinite(out["depth"])
    assert finite.sum() > 100
    ids = out["instance_id"]
    np.testing.assert_array_equal(finite, ids >= 0)
    assert ids.max() < s.object_count
    normal = out["normal"][finite]
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1.0, atol=1e-3)


def test_normal_maps_change_the_helmet_and_can_be_turned_off():
    path = ASSETS / "gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb"
    need_asset(path)
    s = pinhole.Scene.load(path)
    cam = pinhole.Camera.look_at((2.6, 0.9, 4.6), (0, 0, 0), (0, 1, 0), fov=35)
    for renderer in RENDERERS:
        on = pinhole.render(s, cam, 64, 64, renderer=renderer, outputs=("color", "depth"))
        off = pinhole.render(s, cam, 64, 64, renderer=renderer, outputs=("color", "depth"),
                             normal_maps=False)
        # Same geometry, different shading normals: most pixels change a
        # little (the map's fine relief), some a lot (dents in highlights).
        np.testing.assert_array_equal(on["depth"], off["depth"])
        diff = np.abs(on["color"].astype(int) - off["color"].astype(int)).max(axis=2)
        assert (diff > 0).sum() > 0.4 * np.isfinite(on["depth"]).sum(), renderer
        assert diff.max() > 16, renderer


def test_trimesh_input():
    trimesh = pytest.importorskip("trimesh", reason="trimesh is not installed")
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.8)
    a = pinhole.Scene()
    assert a.add_mesh(mesh) == 0
    b = pinhole.Scene()
    b.add_mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    assert a.triangle_count == len(mesh.faces)
    ra = pinhole.render(a, front_camera(), W, H)
    rb = pinhole.render(b, front_camera(), W, H)
    for k in pinhole.OUTPUTS:
        np.testing.assert_array_equal(ra[k], rb[k])
    assert (ra["instance_id"] == 0).sum() > 500


# ------------------------------------------------------------------ display


def png_size(data):
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_render_shows_itself_and_saves(tmp_path):
    s, _ = two_ball_scene()
    out = pinhole.render(s, front_camera(), W, H)
    assert png_size(out._repr_png_()) == (W, H)
    path = tmp_path / "out.png"
    out.save(path)
    assert path.read_bytes() == out.png()
    assert "color: uint8[72, 96, 3]" in repr(out)
    depth_only = pinhole.render(s, front_camera(), W, H, outputs="depth")
    assert depth_only._repr_png_() is None
    with pytest.raises(KeyError):
        depth_only.png()
    with pytest.raises(pinhole.PinholeError, match="shape"):
        pinhole.encode_png(np.zeros((4, 4)))


def test_stubs_cover_the_public_api():
    stub = pathlib.Path(pinhole.__file__).with_suffix(".pyi")
    assert stub.exists(), stub
    assert (stub.parent / "py.typed").exists()
    text = stub.read_text()
    for name in pinhole.__all__:
        assert name in text, name
    for cls in (pinhole.Scene, pinhole.Camera, pinhole.Material):
        for attr in dir(cls):
            if not attr.startswith("_"):
                assert f"def {attr}(" in text or f"{attr}:" in text, f"{cls.__name__}.{attr}"
