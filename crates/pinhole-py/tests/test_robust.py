"""Python edges (issue 18), as hypothesis properties: arrays of the wrong
dtype, shape, layout or size, NaN and infinity, and argument objects whose
protocols raise (the Python code the extension calls back into: the API has
no callback parameters) each end as a Python exception with the library's
message, never an abort; a panic in the library is an `InternalError`
asking for a report."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import pinhole

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])

TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float32)
FACES = np.array([[0, 1, 2]], dtype=np.uint32)

#: The exceptions a bad argument may raise: the library's (with its
#: message) or a TypeError for a wrong kind of value.
EXPECTED = (pinhole.PinholeError, TypeError)


def add(vertices, faces=FACES, **kw):
    scene = pinhole.Scene()
    scene.add_mesh(vertices, faces, **kw)
    return scene


@SETTINGS
@given(
    hnp.arrays(
        dtype=st.sampled_from(
            [np.float16, np.float32, np.float64, np.int8, np.int32, np.int64, np.uint8, np.bool_, np.complex64]
        ),
        shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5),
    )
)
def test_vertex_arrays_of_any_dtype_and_shape_load_or_raise(vertices):
    try:
        scene = add(vertices)
    except EXPECTED as e:
        assert str(e)
        return
    # Accepted: (N, 3) of real numbers, finite, with the faces in range.
    assert vertices.ndim == 2 and vertices.shape[1] == 3 and vertices.shape[0] >= 3
    assert scene.triangle_count == 1


@SETTINGS
@given(
    hnp.arrays(
        dtype=st.sampled_from([np.int64, np.int32, np.uint32, np.float64, np.int8]),
        shape=hnp.array_shapes(min_dims=1, max_dims=3, min_side=0, max_side=5),
    )
)
def test_face_arrays_of_any_dtype_and_shape_load_or_raise(faces):
    try:
        add(TRIANGLE, faces)
    except EXPECTED as e:
        assert str(e)


@SETTINGS
@given(
    st.lists(
        st.sampled_from([0.0, 1.0, -1.0, np.nan, np.inf, -np.inf, 1e38, -1e38, 1e-45]),
        min_size=9,
        max_size=9,
    )
)
def test_nan_and_infinity_in_vertices_are_a_settings_error(values):
    vertices = np.array(values, dtype=np.float64).reshape(3, 3)
    finite = np.isfinite(vertices.astype(np.float32)).all()
    if finite:
        add(vertices)
    else:
        with pytest.raises(pinhole.SettingsError, match="non-finite|finite"):
            add(vertices)


@SETTINGS
@given(st.integers(2, 4), st.integers(1, 3))
def test_non_contiguous_arrays_are_read_as_their_values(step, repeat):
    big = np.zeros((3 * step, 3 * repeat), dtype=np.float64)
    big[::step, ::repeat] = TRIANGLE
    view = big[::step, ::repeat]
    assert not view.flags["C_CONTIGUOUS"] or step == 1
    scene = add(view)
    assert scene.bounds() == ((0.0, 0.0, 0.0), (1.0, 1.0, 0.0))
    fortran = np.asfortranarray(TRIANGLE.astype(np.float64))
    assert add(fortran).bounds() == scene.bounds()


@pytest.mark.parametrize("rows", [2**31, 2**40])
def test_enormous_arrays_are_a_limits_error_before_any_copy(rows):
    # A broadcast view claims `rows` rows without the memory behind them.
    vertices = np.broadcast_to(np.zeros(3, dtype=np.float32), (rows, 3))
    with pytest.raises(pinhole.LimitsError, match="rows exceed the limit"):
        add(vertices)
    faces = np.broadcast_to(np.zeros(3, dtype=np.uint32), (rows, 3))
    with pytest.raises(pinhole.LimitsError, match="rows exceed the limit"):
        add(TRIANGLE, faces)


@SETTINGS
@given(st.integers(-(2**40), 2**40), st.integers(-(2**40), 2**40))
def test_any_image_size_renders_or_raises(width, height):
    """Any size either renders an image of that size or raises one of the
    library's errors (an empty or negative size always raises), within a
    memory bound that keeps the huge ones from being tried."""
    scene = pinhole.Scene.builtin()
    try:
        out = pinhole.render(scene, width=width, height=height, max_memory=256)
    except (pinhole.PinholeError, OverflowError, TypeError):
        return
    assert width > 0 and height > 0
    assert out["color"].shape == (height, width, 3)


def test_max_memory_refuses_a_large_render_with_the_librarys_message():
    scene = pinhole.Scene.builtin()
    with pytest.raises(pinhole.LimitsError, match=r"^max_memory: this render needs about \d+ MiB"):
        pinhole.render(scene, width=8000, height=8000, max_memory=64)
    with pytest.raises(pinhole.SettingsError, match="max_memory"):
        pinhole.render(scene, width=8, height=8, max_memory=0)


class Boom(Exception):
    pass


class Raising:
    """An argument whose every protocol the extension may call raises."""

    def __array__(self, *a, **k):
        raise Boom("__array__")

    def __float__(self):
        raise Boom("__float__")

    def __index__(self):
        raise Boom("__index__")

    def __len__(self):
        raise Boom("__len__")

    def __iter__(self):
        raise Boom("__iter__")

    def __getitem__(self, i):
        raise Boom("__getitem__")

    def __fspath__(self):
        raise Boom("__fspath__")


@pytest.mark.parametrize(
    "call",
    [
        lambda r: add(r),
        lambda r: add(TRIANGLE, r),
        lambda r: add(TRIANGLE, FACES, transform=r),
        lambda r: pinhole.Scene().add_node(0, r),
        lambda r: pinhole.Scene().add_sphere(r, 1.0),
        lambda r: pinhole.Scene().add_light("point", position=r),
        lambda r: pinhole.Scene.load(r),
        lambda r: pinhole.render(pinhole.Scene.builtin(), width=r, height=8),
        lambda r: pinhole.render(pinhole.Scene.builtin(), width=8, height=8, max_depth=r),
        lambda r: pinhole.encode_png(r),
        lambda r: pinhole.cmyk(r),
    ],
)
def test_arguments_whose_protocols_raise_give_a_python_exception(call):
    with pytest.raises((Boom, TypeError, pinhole.PinholeError)):
        call(Raising())


def test_a_panic_is_an_internal_error_asking_for_a_report():
    assert issubclass(pinhole.InternalError, RuntimeError)
    assert "InternalError" in pinhole.__all__
    with pytest.raises(pinhole.InternalError, match=r"^internal error: a deliberate panic .*please report"):
        pinhole._pinhole._internal_panic()
    # The interpreter and the library go on.
    assert pinhole.render(pinhole.Scene.builtin(), width=8, height=8)["color"].shape == (8, 8, 3)
