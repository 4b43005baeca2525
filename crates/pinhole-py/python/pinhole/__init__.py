"""pinhole: a CPU renderer with numpy outputs.

The classic graphics pipeline of a university course (rasterizer with
clipping, culling, z-buffer, flat/Gouraud/Phong shading) and a Whitted ray
tracer, over one scene model, deterministic whatever the thread count, with
no GPU and no system libraries.

    import pinhole
    scene = pinhole.Scene.load("bunny.ply")
    out = pinhole.render(scene, pinhole.Camera.auto(), 640, 480)
    out["color"]        # (480, 640, 3) uint8, sRGB
    out["depth"]        # (480, 640) float32, +inf for background

Rendering one scene again (another camera, a moved node) reuses what the
last render derived from it: the scene object keeps it. `Renderer(scene,
**settings)` does the same with fixed settings, renders many views at once
(`render_many`, stacked arrays) and reports what it keeps (`memory()`).

`render` returns a `Render`: a dict of numpy arrays that shows its colour
image in Jupyter (`_repr_png_`) and can `save(path)` it as a PNG.

Errors are `PinholeError`s (each a ValueError), of a class by what is to
fix, each also the built-in that fits: `MissingInputError` (an input file
does not exist; also a FileNotFoundError), `InputError` (it cannot be
read; an OSError), `ParseError` (its content is malformed), `SettingsError`
(a setting or parameter is impossible), `LimitsError` (a request exceeds a
limit) and `OutputError` (a file cannot be written; an OSError). A bug
in pinhole (a panic in the library) is an `InternalError` (a RuntimeError)
whose message asks for a report; it never aborts the interpreter.
"""

from __future__ import annotations

from typing import Any, Iterable, Optional, Union

from . import _pinhole
from ._pinhole import (
    Camera,
    InputError,
    InternalError,
    LimitsError,
    Material,
    MissingInputError,
    OutputError,
    ParseError,
    PinholeError,
    Scene,
    SettingsError,
    cmyk,
    encode_png,
    render_svg,
    scanout,
    write_cmyk_separations,
    write_cmyk_tiff,
    write_vcd,
)

__all__ = [
    "BUILTIN_SCENES",
    "Camera",
    "InputError",
    "InternalError",
    "LimitsError",
    "Material",
    "MissingInputError",
    "OUTPUTS",
    "OutputError",
    "ParseError",
    "PinholeError",
    "Render",
    "Renderer",
    "SETTINGS",
    "SETTING_TABLE",
    "SHAPES",
    "Scene",
    "SettingsError",
    "cmyk",
    "encode_png",
    "render",
    "render_svg",
    "scanout",
    "write_cmyk_separations",
    "write_cmyk_tiff",
    "write_vcd",
]

#: The names `Scene.builtin` accepts.
BUILTIN_SCENES = tuple(_pinhole.BUILTIN_SCENES)
#: The names `Scene.add_shape` accepts.
SHAPES = tuple(_pinhole.SHAPES)

#: The names `render` accepts in `outputs`.
OUTPUTS = tuple(_pinhole.OUTPUTS)
#: The keyword settings `render` accepts: the library's settings table (the
#: command line's flags, a scene file's ``[render]`` keys).
SETTINGS = tuple(_pinhole.SETTINGS)
#: The settings table itself: one dict per setting, with its ``name``,
#: what it ``accepts``, its ``words`` (choices), its ``default`` (``"none"``
#: when unset), the renderer it is ``used_by`` and its ``help``.
SETTING_TABLE = tuple(_pinhole.SETTING_TABLE)


class Render(dict):
    """The outputs of one render: a dict from output name to numpy array.

    A plain dict in every way (``out["depth"]``), plus:

    - ``_repr_png_``: Jupyter shows the colour image (when ``"color"`` was
      rendered);
    - ``save(path)``: writes the colour image as an sRGB PNG, or with a
      ``.exr`` name the render as a multi-channel OpenEXR file (as
      ``pinhole render -o x.exr``);
    - ``stats``: the renderer's counters (a dict).
    """

    stats: dict

    def __init__(
        self, arrays: Optional[dict] = None, stats: Optional[dict] = None, **more: Any
    ) -> None:
        super().__init__(arrays or {}, **more)
        self.stats = dict(stats or {})

    def png(self) -> bytes:
        """The colour image as PNG bytes (linear colour is encoded to sRGB)."""
        if "color" not in self:
            raise KeyError("this render has no 'color' output")
        return encode_png(self["color"])

    def _repr_png_(self) -> Optional[bytes]:
        return self.png() if "color" in self else None

    def save(self, path: Any, hdr: bool = False) -> None:
        """Writes the colour image to `path` as a PNG; a name ending in
        ``.exr`` writes an OpenEXR file instead: linear half RGBA (colour
        rendered with ``linear=True`` keeps its precision; ``hdr=True``
        keeps values above 1), Z from ``depth``, and N, albedo,
        instance_id and triangle_id when the render has all four."""
        if str(path).lower().endswith(".exr"):
            if "color" not in self:
                raise KeyError("this render has no 'color' output")
            _pinhole.write_exr(str(path), dict(self), hdr)
            return
        data = self.png()
        with open(path, "wb") as f:
            f.write(data)

    def __repr__(self) -> str:
        parts = ", ".join(
            f"{k}: {v.dtype}{list(v.shape)}" for k, v in self.items()
        )
        return f"Render({parts})"


def render(
    scene: Scene,
    camera: Optional[Camera] = None,
    width: int = 640,
    height: int = 480,
    renderer: str = "raster",
    outputs: Union[str, Iterable[str], None] = OUTPUTS,
    linear: bool = False,
    **settings: Any,
) -> Render:
    """Renders `scene` as `camera` sees it at `width`×`height`.

    `renderer` is ``"raster"`` (the pipeline) or ``"trace"`` (the Whitted
    ray tracer). `camera` None frames the scene automatically, as the
    command line does without ``--eye``. `outputs` is any of:

    - ``"color"``: H×W×3 uint8 sRGB, or float32 linear RGB with
      ``linear=True``;
    - ``"depth"``: H×W float32 view depth (distance from the eye plane along
      the view axis, in scene units), +inf where nothing is visible;
    - ``"normal"``: H×W×3 float32 unit world-space normals, turned towards
      the viewer, 0 for background;
    - ``"albedo"``: H×W×3 float32 linear diffuse colour of the visible
      surface (times its texture), 0 for background;
    - ``"instance_id"``: H×W int32, the index of the visible object: mesh
      objects in the order added (the id ``add_mesh`` returned), then
      spheres, then planes; −1 for background;
    - ``"triangle_id"``: H×W int32, the index of the visible triangle in
      its mesh's faces (0 for spheres and planes); −1 for background.

    Keyword settings are the library's settings table, the command line's
    flags and a scene file's ``[render]`` keys under the same names
    (``pinhole.SETTINGS``; ``pinhole.SETTING_TABLE`` gives each one's
    accepted values, default, renderer and help): e.g. ``shading="flat"``,
    ``visibility="bsp"``, ``accel="kdtree"``, ``shadows=False`` (or
    ``"off"``), ``scissor=(x, y, w, h)``, ``projection="isometric"``
    (overrides the camera's), ``threads=2``. The result does not depend on ``threads``.

    The GIL is released while rendering. Errors raise a subclass of
    `PinholeError` (a ValueError) by group, with the library's message:
    `SettingsError` for a bad setting or camera, `LimitsError` for an
    image too large, `MissingInputError` (a FileNotFoundError) for a
    texture file that does not exist; an unknown setting raises TypeError.
    """
    arrays = _pinhole.render(
        scene, camera, width, height, renderer, outputs, linear, **settings
    )
    stats = arrays.pop("_stats", None)
    return Render(arrays, stats)


class Renderer:
    """A renderer prepared for one scene and one set of settings.

    What its renders derive from the scene (the flattened draw list, the
    ray tracer's acceleration structure, the culling bounds, frame
    buffers) is kept between them and rebuilt only where the scene changed:
    a new camera costs only the frame; a moved node rebuilds the draw list
    (and, with two-level structures, ``levels="two"``, only the top level);
    a changed material re-flattens without rebuilding the structure. Each
    render sees the scene as it is when it starts (changes made from
    another thread during a render apply to the next one), and its result
    is bit-identical to `pinhole.render`'s with the same arguments.

    ``renderer`` is ``"raster"`` or ``"trace"``; the keyword settings are
    `render`'s.
    """

    def __init__(self, scene: Scene, renderer: str = "raster", **settings: Any) -> None:
        self._inner = _pinhole.Renderer(scene, renderer, **settings)
        self.scene = scene

    def render(
        self,
        camera: Optional[Camera] = None,
        width: int = 640,
        height: int = 480,
        outputs: Union[str, Iterable[str], None] = OUTPUTS,
        linear: bool = False,
    ) -> Render:
        """One frame, as `pinhole.render` returns it."""
        arrays = self._inner.render(camera, width, height, outputs, linear)
        stats = arrays.pop("_stats", None)
        return Render(arrays, stats)

    def render_many(
        self,
        cameras: Iterable[Camera],
        width: int = 640,
        height: int = 480,
        outputs: Union[str, Iterable[str], None] = OUTPUTS,
        linear: bool = False,
    ) -> Render:
        """One frame per camera, stacked: each output is an array whose
        first axis is the view (N×H×W…), equal view by view to a loop of
        `render`. The scene is prepared once and the views rendered in
        parallel. ``stats`` is the list of the views' counters."""
        import numpy as np

        cameras = list(cameras)
        if not cameras:
            raise SettingsError("render_many: no cameras")
        frames = self._inner.render_many(cameras, width, height, outputs, linear)
        stats = [f.pop("_stats", None) for f in frames]
        stacked = {k: np.stack([f[k] for f in frames]) for k in frames[0]}
        out = Render(stacked)
        out.stats = stats  # type: ignore[assignment]
        return out

    def memory(self) -> dict:
        """Bytes kept, by part: ``draw_list``, ``accel``, ``bounds``,
        ``views`` (per-view buffers) and ``total``."""
        return self._inner.memory()

    def counts(self) -> dict:
        """What has been built so far: ``renders``, ``draw_lists``,
        ``accel_builds``, ``top_rebuilds``…"""
        return self._inner.counts()

    def clear(self) -> None:
        """Drops what is kept (the next render builds it again)."""
        self._inner.clear()
