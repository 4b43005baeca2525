"""pinhole.pyrender against pyrender 0.1.45 itself.

The user-style scripts of pyrender_scripts.py run once with pyrender
(OpenGL through EGL on Mesa llvmpipe, in a subprocess) and once with
`pinhole.pyrender` (also in a subprocess, the same runner); every output
must have pyrender's shape, dtype and background conventions, the depth
maps must agree on coverage (≥ 99.5 % of pixels) and value (1e-3 relative
on ≥ 99.5 % of the pixels both cover: the rest are silhouette ties), the
masks on ≥ 99.5 % of pixels. Without pyrender (or EGL) the comparisons
skip, saying so, unless PINHOLE_REQUIRE_PYRENDER=1 (scripts/test sets it).
"""

import os
import pathlib
import subprocess
import sys
import warnings

import numpy as np
import pytest

import pinhole
import pinhole.pyrender as ppr

HERE = pathlib.Path(__file__).resolve().parent
SCRIPTS = HERE / "pyrender_scripts.py"
sys.path.insert(0, str(HERE))
import pyrender_scripts  # noqa: E402

REQUIRE = os.environ.get("PINHOLE_REQUIRE_PYRENDER") == "1"
COVERAGE = 0.995
WITHIN = 0.995
REL = 1e-3


def _run(backend, tmp):
    out = tmp / f"{backend}.npz"
    env = dict(os.environ, PYOPENGL_PLATFORM="egl")
    p = subprocess.run(
        [sys.executable, str(SCRIPTS), backend, str(out)], capture_output=True, text=True, env=env, timeout=600
    )
    if p.returncode != 0:
        return None, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else f"exit {p.returncode}"
    return dict(np.load(out)), None


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("pyrender")
    theirs, why = _run("pyrender", tmp)
    if theirs is None:
        if REQUIRE:
            pytest.fail(f"pyrender could not run (PINHOLE_REQUIRE_PYRENDER=1): {why}")
        pytest.skip(f"pyrender is not usable here ({why}): install requirements-pyrender.txt and Mesa EGL")
    ours, why = _run("pinhole", tmp)
    assert ours is not None, why
    return theirs, ours


def _keys():
    # The names the scripts produce, without running pyrender at collection.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the scripts' vertex colours warn
        ours = pyrender_scripts.run(ppr)
    return sorted(ours)


KEYS = _keys()
# Wireframes are 1-pixel lines: every pixel is a rasterization tie (OpenGL's
# multisampled line rule is not pinhole's midpoint lines, which also snap
# their ends to pixels: about 0.3 % of depth on steep lines). Their
# coverage must agree on 99.5 % of pixels allowing a line to lie one pixel
# over, and their depth, seen the same way, within 2 % on 99.5 %.
WIREFRAME = {f"{k}.{o}" for k in ("edits/wireframe", "visuals/flipped_wire", "visuals/mixed_wire") for o in ("color", "depth")}
# pyrender linearises an orthographic camera's depth with the perspective
# formula: its value is n·f / (f + n − d) for the true distance d.
ORTHO = {"instancing/ortho.depth": (0.1, 20.0), "instancing/seg.depth": (0.1, 20.0)}


def test_scripts_give_the_same_outputs(outputs):
    theirs, ours = outputs
    assert sorted(theirs) == sorted(ours) == KEYS


@pytest.mark.parametrize("key", KEYS)
def test_output_matches_pyrender(outputs, key):
    theirs, ours = outputs
    a, b = theirs[key], ours[key]
    assert b.shape == a.shape and b.dtype == a.dtype, (a.shape, a.dtype, b.shape, b.dtype)
    if key.endswith(".depth"):
        assert (b >= 0).all() and np.isfinite(b).all()
        if key in ORTHO:
            n, f = ORTHO[key]
            b = np.where(b > 0, n * f / (f + n - b), 0).astype(np.float32)
        cover = np.mean((a > 0) == (b > 0))
        both = (a > 0) & (b > 0)
        if key in WIREFRAME:
            _compare_lines(a, b)
            return
        assert cover >= COVERAGE, f"coverage agrees on {cover:.4%}"
        if both.any():
            rel = np.abs(a[both] - b[both]) / a[both]
            assert np.mean(rel <= REL) >= WITHIN, f"depth within 1e-3 on {np.mean(rel <= REL):.4%}"
        return
    depth = key[: -len(".color")] + ".depth"
    if ".seg" in key or key.split("/")[1].startswith("seg") or "_seg" in key:
        same = np.mean((a == b).all(axis=-1))
        assert same >= COVERAGE, f"masks agree on {same:.4%}"
        return
    # Background convention: where neither depth covers, the colour is the
    # scene's bg_color as OpenGL stores it (alpha included with RGBA).
    bg = (theirs[depth] == 0) & (ours[depth] == 0)
    if bg.any():
        # Not next to anything: pyrender's edge pixels blend its 4 samples,
        # so one whose sample 0 misses is not quite the background.
        inner = _erode(bg)
        assert (a[inner] == b[inner]).all()
        assert len(np.unique(b[bg].reshape(-1, b.shape[-1]), axis=0)) == 1


def _neighbours(x, fill):
    """The 9 shifts of `x` by up to one pixel (outside: `fill`)."""
    h, w = x.shape
    p = np.pad(x, 1, constant_values=fill)
    return [p[dy : dy + h, dx : dx + w] for dy in range(3) for dx in range(3)]


def _compare_lines(a, b):
    """Wireframe depth maps: each covered pixel of one has a covered pixel
    of the other within one pixel, of a depth within 2 %."""
    for x, y in ((a, b), (b, a)):
        near = np.any(_neighbours(y > 0, False), axis=0)
        assert np.mean((x > 0) <= near) >= COVERAGE
        best = np.full(x.shape, np.inf)
        with np.errstate(invalid="ignore", divide="ignore"):
            for s in _neighbours(np.where(y > 0, y, np.nan), np.nan):
                best = np.fmin(best, np.abs(x - s) / x)
        assert np.mean(best[x > 0] <= 0.02) >= WITHIN


def _erode(mask):
    """Pixels of `mask` whose 8 neighbours are in it too."""
    m = np.pad(mask, 1, constant_values=False)
    out = np.ones_like(mask)
    h, w = mask.shape
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            out &= m[dy : dy + h, dx : dx + w]
    return out


def test_msaa_sampling_is_what_matches():
    """Sampling at pixel centres gives a different depth on a slanted plane:
    the offset MSAA_SAMPLE is doing the matching, not a loose tolerance."""
    import trimesh

    def depth(match):
        s = ppr.Scene()
        plane = trimesh.Trimesh([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], [[0, 1, 2], [0, 2, 3]])
        rot = trimesh.transformations.rotation_matrix(1.2, [0, 1, 0])
        s.add(ppr.Mesh.from_trimesh(plane), pose=rot)
        s.add(ppr.PerspectiveCamera(yfov=1.0), pose=pyrender_scripts.translate(0, 0, 3))
        return ppr.OffscreenRenderer(64, 48, match_msaa=match).render(s, ppr.RenderFlags.DEPTH_ONLY)

    a, b = depth(True), depth(False)
    both = (a > 0) & (b > 0)
    assert both.mean() > 0.5
    assert np.median(np.abs(a[both] - b[both]) / b[both]) > 2 * REL


def _scene():
    import trimesh

    s = ppr.Scene()
    n = s.add(ppr.Mesh.from_trimesh(trimesh.creation.box(), smooth=False))
    s.add(ppr.PerspectiveCamera(yfov=1.0), pose=pyrender_scripts.translate(0, 0, 3))
    return s, n


def test_conventions_without_pyrender():
    s, n = _scene()
    r = ppr.OffscreenRenderer(40, 30)
    color, depth = r.render(s)
    assert color.shape == (30, 40, 3) and color.dtype == np.uint8
    assert depth.shape == (30, 40) and depth.dtype == np.float32
    assert depth[0, 0] == 0 and (color[0, 0] == 255).all()  # default bg: white
    assert abs(depth[15, 20] - 2.5) < 1e-3  # the box's front face at z = 0.5
    rgba, _ = r.render(s, ppr.RenderFlags.RGBA)
    assert rgba.shape == (30, 40, 4) and rgba[15, 20, 3] == 255
    d = r.render(s, ppr.RenderFlags.DEPTH_ONLY)
    assert isinstance(d, np.ndarray) and d.shape == (30, 40)
    seg, _ = r.render(s, ppr.RenderFlags.SEG, {n: (9, 8, 7)})
    assert (seg[15, 20] == (9, 8, 7)).all() and (seg[0, 0] == 0).all()


def test_extras_trace_threads_outputs():
    s, n = _scene()
    r = ppr.OffscreenRenderer(40, 30)
    c1, d1 = r.render(s, threads=1)
    c2, d2 = r.render(s, threads=2)
    assert (c1 == c2).all() and (d1 == d2).all()
    ct, dt = r.render(s, renderer="trace")
    cover = (dt > 0) == (d1 > 0)
    assert cover.mean() > 0.98
    out = r.render(s, outputs=("depth", "normal", "instance_id"))
    assert out["normal"].shape == (30, 40, 3) and out["instance_id"][15, 20] == 0
    assert r.instance_nodes[0] is n
    assert abs(out["normal"][15, 20, 2] - 1.0) < 1e-5


def test_unimplemented_calls_name_the_piece_and_the_alternative():
    with pytest.raises(NotImplementedError, match="Viewer.*OffscreenRenderer"):
        ppr.Viewer(ppr.Scene())
    with pytest.raises(NotImplementedError, match="SpecularGlossinessMaterial.*MetallicRoughnessMaterial"):
        ppr.SpecularGlossinessMaterial()
    with pytest.raises(NotImplementedError, match="render_text"):
        ppr.OffscreenRenderer(10, 10).render_text("hi", 0, 0)
    with pytest.raises(NotImplementedError, match="LINES.*TRIANGLES"):
        ppr.Primitive(positions=np.zeros((2, 3)), mode=ppr.GLTF.LINES)
    with pytest.raises(NotImplementedError, match="Trackball.*set_pose"):
        ppr.Trackball  # noqa: B018
    with pytest.raises(NotImplementedError, match="skinning"):
        ppr.Node(skin=object())


def test_ignored_flags_warn():
    s, _ = _scene()
    ppr._render._warned.discard(ppr.RenderFlags.VERTEX_NORMALS)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = ppr.OffscreenRenderer(20, 20)
        r.render(s, ppr.RenderFlags.VERTEX_NORMALS)
        r.render(s, ppr.RenderFlags.VERTEX_NORMALS)
    said = [x for x in w if "VERTEX_NORMALS" in str(x.message)]
    assert len(said) == 1  # once


def test_no_camera_is_a_clear_error():
    s = ppr.Scene()
    with pytest.raises(ValueError, match="no camera"):
        ppr.OffscreenRenderer(10, 10).render(s)


def test_node_trs_and_pose_follow_pyrender():
    q = [0.0, 0.0, np.sin(0.25), np.cos(0.25)]  # 0.5 rad about z
    n = ppr.Node(translation=[1, 2, 3], rotation=q, scale=[2, 2, 2])
    m = n.matrix
    assert np.allclose(m[:3, 3], [1, 2, 3])
    assert np.allclose(m[:3, :3] / 2, [[np.cos(0.5), -np.sin(0.5), 0], [np.sin(0.5), np.cos(0.5), 0], [0, 0, 1]])
    back = ppr.Node(matrix=m)
    assert np.allclose(back.rotation, q) and np.allclose(back.scale, 2)
    s = ppr.Scene()
    s.add_node(n)
    child = ppr.Node(translation=[1, 0, 0])
    s.add_node(child, parent_node=n)
    assert np.allclose(s.get_pose(child), m @ child.matrix)
    assert s.get_nodes(obj=None, name=None) == {n, child}
    s.remove_node(n)
    assert not s.has_node(child) and not s.nodes


def test_camera_from_pose_rejects_scale():
    with pytest.raises(pinhole.SettingsError, match="orthonormal"):
        pinhole.Camera.from_pose(np.diag([2.0, 1, 1, 1]), -1, 1, -1, 1, 0.1, 10)


def test_one_renderer_many_scenes_matches_fresh_renderers():
    """The kept scenes never stand in for another scene's (a data loop
    building a new scene per frame, objects freed and their ids reused)."""
    import trimesh

    shared = ppr.OffscreenRenderer(48, 36)
    for k in range(6):
        s = ppr.Scene()
        tm = trimesh.creation.box(extents=(0.4 + 0.2 * k, 0.5, 0.5))
        s.add(ppr.Mesh.from_trimesh(tm), pose=pyrender_scripts.translate(0.1 * k - 0.3, 0, 0))
        s.add(ppr.PerspectiveCamera(yfov=1.0), pose=pyrender_scripts.translate(0, 0, 2.5))
        d_shared = shared.render(s, ppr.RenderFlags.DEPTH_ONLY)
        d_fresh = ppr.OffscreenRenderer(48, 36).render(s, ppr.RenderFlags.DEPTH_ONLY)
        assert (d_shared == d_fresh).all(), k
        del s, tm


def test_replaced_positions_are_rendered():
    s = ppr.Scene()
    prim = ppr.Primitive(positions=[[-1, -1, 0], [1, -1, 0], [1, 1, 0]], indices=[[0, 1, 2]])
    s.add(ppr.Mesh(primitives=[prim]))
    s.add(ppr.PerspectiveCamera(yfov=1.0), pose=pyrender_scripts.translate(0, 0, 3))
    r = ppr.OffscreenRenderer(32, 32)
    before = r.render(s, ppr.RenderFlags.DEPTH_ONLY)
    prim.positions = np.array([[-1, -1, 1], [1, -1, 1], [1, 1, 1]], np.float32)
    after = r.render(s, ppr.RenderFlags.DEPTH_ONLY)
    covered = before > 0
    assert covered.any() and np.allclose(before[covered], 3.0, rtol=1e-3)
    assert np.allclose(after[covered], 2.0, rtol=1e-3)


def test_scene_from_nodes_and_from_trimesh_scene():
    import trimesh

    child = ppr.Node(name="child", mesh=ppr.Mesh.from_trimesh(trimesh.creation.box()), translation=[0, 1, 0])
    parent = ppr.Node(name="parent", children=[child], translation=[1, 0, 0])
    s = ppr.Scene(nodes=[parent, child])
    assert s.get_nodes(name="child") == {child} and s.mesh_nodes == {child}
    assert np.allclose(s.get_pose(child)[:3, 3], [1, 1, 0])
    assert np.allclose(s.bounds, [[0.5, 0.5, -0.5], [1.5, 1.5, 0.5]])
    ts = trimesh.Scene()
    ts.add_geometry(trimesh.creation.box(), transform=pyrender_scripts.translate(0, 0, -1))
    ts.add_geometry(trimesh.creation.icosphere(), transform=pyrender_scripts.translate(2, 0, 0))
    s2 = ppr.Scene.from_trimesh_scene(ts, bg_color=[0, 0, 0])
    assert len(s2.mesh_nodes) == 2 and (s2.bg_color == [0, 0, 0, 1]).all()


def test_pinhole_metallic_roughness_is_the_gltf_loaders():
    c = pinhole.Material.metallic_roughness((0.8, 0.4, 0.2), 0.0, 0.5)
    assert np.allclose(c["color"], (0.8, 0.4, 0.2)) and np.allclose(c["specular"], 0.04)
    alpha = 0.25
    assert abs(c["shininess"] - (2 / alpha**2 - 2) / 4) < 1e-4
    metal = pinhole.Material.metallic_roughness((0.8, 0.4, 0.2), 1.0, 0.5)
    assert np.allclose(metal["color"], 0) and np.allclose(metal["specular"], (0.8, 0.4, 0.2))
