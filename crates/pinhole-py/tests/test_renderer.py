"""Build once, render many from Python: `pinhole.render` reuses what the
scene object keeps, `pinhole.Renderer` renders many views; cached renders
equal fresh ones after every kind of change; the structure is built once
for many views; what is kept is released with the scene."""

import gc
import math
import threading

import numpy as np
import pytest

import pinhole

W, H = 80, 60
RENDERERS = ["raster", "trace"]
OUTPUTS = ("color", "depth", "normal", "instance_id", "triangle_id")


def build(moved=False, red=False, extra=False, lit_left=False):
    """A scene in one of several states, built from nothing each time (a
    fresh scene object: nothing kept)."""
    s = pinhole.Scene()
    n = s.add_node(0, name="pair")
    cube = s.add_shape("cube", node=n)
    s.add_shape("torus", node=n)
    s.set_transform(
        n,
        np.array(
            [[1, 0, 0, 0.5 if moved else 0.0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
            dtype=np.float32,
        ),
    )
    s.add_sphere((1.5, 0.0, 0.0), 0.5)
    if extra:
        s.add_shape("cone")
    s.add_light("point", position=(-3 if lit_left else 3, 4, 5))
    s.add_plane((0, -1, 0), (0, 1, 0))
    if red:
        s.add_shape("sphere", material=pinhole.Material((0.9, 0.1, 0.1)))
    return s, n, cube


def orbit(k, n=6):
    a = 2 * math.pi * k / n
    return pinhole.Camera.look_at((5 * math.cos(a), 2.0, 5 * math.sin(a)), (0, 0, 0), fov=45)


def same(a, b):
    assert set(a) == set(b)
    for k in a:
        assert a[k].dtype == b[k].dtype and a[k].shape == b[k].shape, k
        assert np.array_equal(a[k], b[k], equal_nan=True), f"output {k} differs"


@pytest.mark.parametrize("renderer", RENDERERS)
def test_render_reuses_the_scene_and_equals_a_fresh_render_after_each_change(renderer):
    s, node, _ = build()
    first = pinhole.render(s, orbit(0), W, H, renderer=renderer)
    assert first.stats["cache"]["draw_lists"] == 1
    # Camera only: nothing rebuilt.
    second = pinhole.render(s, orbit(1), W, H, renderer=renderer)
    assert second.stats["cache"]["draw_lists"] == 1
    if renderer == "trace":
        assert second.stats["accel_reused"] is True and second.stats["build_ms"] == 0
        assert second.stats["cache"]["accel_builds"] == 1
    same(second, pinhole.render(build()[0], orbit(1), W, H, renderer=renderer))
    # A node moved.
    s.set_transform(
        node,
        np.array([[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=np.float32),
    )
    moved = pinhole.render(s, orbit(1), W, H, renderer=renderer)
    assert moved.stats["cache"]["draw_lists"] == 2
    same(moved, pinhole.render(build(moved=True)[0], orbit(1), W, H, renderer=renderer))
    # An object added.
    s.add_shape("cone")
    added = pinhole.render(s, orbit(2), W, H, renderer=renderer)
    same(
        added,
        pinhole.render(build(moved=True, extra=True)[0], orbit(2), W, H, renderer=renderer),
    )
    # Settings changed, then back.
    flat = pinhole.render(s, orbit(2), W, H, renderer=renderer, shading="flat")
    fresh_flat = pinhole.render(
        build(moved=True, extra=True)[0], orbit(2), W, H, renderer=renderer, shading="flat"
    )
    same(flat, fresh_flat)


@pytest.mark.parametrize("renderer", RENDERERS)
def test_render_many_equals_a_loop_and_builds_once(renderer):
    s, _, _ = build()
    r = pinhole.Renderer(s, renderer, threads=2)
    cams = [orbit(k) for k in range(6)]
    many = r.render_many(cams, W, H)
    assert many["color"].shape == (6, H, W, 3) and many["color"].dtype == np.uint8
    assert many["depth"].shape == (6, H, W) and many["instance_id"].shape == (6, H, W)
    assert len(many.stats) == 6
    for k, c in enumerate(cams):
        one = r.render(c, W, H)
        for name in OUTPUTS:
            assert np.array_equal(many[name][k], one[name]), (k, name)
    counts = r.counts()
    assert counts["renders"] == 12
    assert counts["draw_lists"] == 1
    assert counts["accel_builds"] == (1 if renderer == "trace" else 0)
    mem = r.memory()
    assert mem["draw_list"] > 0 and mem["total"] >= mem["draw_list"]
    if renderer == "trace":
        assert mem["accel"] > 0


def test_a_renderer_sees_the_scene_as_it_is_at_each_render():
    s, node, _ = build()
    r = pinhole.Renderer(s, "trace")
    r.render(orbit(0), W, H)
    s.set_transform(
        node,
        np.array([[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=np.float32),
    )
    same(
        r.render(orbit(0), W, H),
        pinhole.render(build(moved=True)[0], orbit(0), W, H, renderer="trace"),
    )


def test_what_is_kept_is_released_with_the_scene_and_the_renderer():
    gc.collect()
    before = pinhole._pinhole.live_caches()
    s, _, _ = build()
    r = pinhole.Renderer(s, "trace")
    r.render(orbit(0), W, H)
    pinhole.render(s, orbit(0), W, H)
    assert pinhole._pinhole.live_caches() == before + 2
    del r, s
    gc.collect()
    assert pinhole._pinhole.live_caches() == before


def test_renders_of_one_scene_from_two_threads_take_turns_and_agree():
    s, _, _ = build()
    expected = [pinhole.render(build()[0], orbit(k), W, H, renderer="trace") for k in range(4)]
    got = [None] * 4

    def work(k):
        got[k] = pinhole.render(s, orbit(k), W, H, renderer="trace")

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for e, g in zip(expected, got):
        same(e, g)


def test_a_renderer_refuses_bad_settings_and_an_empty_view_list():
    s, _, _ = build()
    with pytest.raises(pinhole.SettingsError):
        pinhole.Renderer(s, "painter")
    with pytest.raises(pinhole.SettingsError):
        pinhole.Renderer(s).render_many([], W, H)


@pytest.mark.parametrize("renderer", RENDERERS)
def test_outputs_asked_for_in_turn_equal_a_fresh_render_of_them_all(renderer):
    """Each render fills only the outputs asked for, and buffers the cache
    gets back from one render (those numpy was not given) and reuses in
    the next do not show through."""
    r = pinhole.Renderer(build()[0], renderer)
    asks = [
        ("depth", "normal"),
        ("color", "instance_id"),
        ("triangle_id", "albedo", "depth"),
        ("normal",),
        ("color", "depth", "normal", "albedo", "instance_id", "triangle_id"),
    ]
    for k, outputs in enumerate(asks):
        cam = orbit(k)
        got = r.render(cam, W, H, outputs=outputs)
        fresh = pinhole.render(build()[0], cam, W, H, renderer=renderer)
        assert set(got) == set(outputs)
        for name in outputs:
            assert np.array_equal(got[name], fresh[name], equal_nan=True), (outputs, name)


@pytest.mark.parametrize("renderer", RENDERERS)
@pytest.mark.parametrize("linear", [False, True])
def test_arrays_freed_by_the_user_are_reused_and_kept_ones_are_never_overwritten(renderer, linear):
    """A frame's arrays go back to the renderer when numpy frees them (the
    next frames write into them); an array, or a view of one, that is still
    alive keeps its pixels whatever is rendered after it."""
    r = pinhole.Renderer(build()[0], renderer)
    fresh = [pinhole.render(build()[0], orbit(k), W, H, renderer=renderer, linear=linear)
             for k in range(4)]
    kept = r.render(orbit(0), W, H, linear=linear)
    views = {name: a[::2, 1:] for name, a in r.render(orbit(1), W, H, linear=linear).items()
             if name != "_stats"}
    for k in [2, 3, 2, 3]:
        # Each frame dropped at once: its buffers serve the next.
        same(r.render(orbit(k), W, H, linear=linear), fresh[k])
    same(kept, fresh[0])
    for name, v in views.items():
        assert np.array_equal(v, fresh[1][name][::2, 1:], equal_nan=True), name
    # The arrays are numpy's to write into as well.
    kept["depth"][:] = 0
    assert np.array_equal(r.render(orbit(0), W, H, linear=linear)["depth"], fresh[0]["depth"])
