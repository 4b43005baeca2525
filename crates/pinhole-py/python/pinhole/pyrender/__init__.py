"""`pinhole.pyrender`: pyrender 0.1.45's offscreen API, drawn by pinhole.

Existing pyrender scripts run with one changed line and no OpenGL, EGL or
OSMesa::

    import pinhole.pyrender as pyrender

    scene = pyrender.Scene(ambient_light=[0.1, 0.1, 0.1])
    scene.add(pyrender.Mesh.from_trimesh(tm), pose=object_pose)
    scene.add(pyrender.IntrinsicsCamera(fx, fy, cx, cy), pose=camera_pose)
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=camera_pose)
    color, depth = pyrender.OffscreenRenderer(640, 480).render(scene)

pyrender's conventions hold: camera poses are camera-to-world with the
camera looking down its −z axis, `yfov` is in radians, depth is the linear
z-distance with 0 on the background, colour is (H, W, 3) uint8 ((H, W, 4)
with `RenderFlags.RGBA`), `RenderFlags.SEG` paints each node of
`seg_node_map` its colour, unshaded, on black. Depth and masks are
geometry and match pyrender's; colour follows pinhole's illumination model
(docs/PYRENDER.md gives the mapping of materials and lights). What pyrender
has and this module does not raises `NotImplementedError` naming the
missing piece and what to use instead.

Extras: `OffscreenRenderer(..., renderer="trace")` (the ray tracer), any
`pinhole.render` keyword setting (``threads=2``; the output does not depend
on the thread count), and ``render(scene, outputs=("color", "depth",
"normal", "instance_id"))`` for world normals and ids, with
`OffscreenRenderer.instance_nodes` naming each id's node.
"""

from ._objects import (
    DEFAULT_Z_FAR,
    DEFAULT_Z_NEAR,
    GLTF,
    MAX_N_LIGHTS,
    Camera,
    DirectionalLight,
    IntrinsicsCamera,
    Light,
    Material,
    Mesh,
    MetallicRoughnessMaterial,
    OrthographicCamera,
    PerspectiveCamera,
    PointLight,
    Primitive,
    RenderFlags,
    Sampler,
    SpecularGlossinessMaterial,
    SpotLight,
    TextAlign,
    Texture,
)
from ._render import OffscreenRenderer, Viewer
from ._scene import Node, Scene

#: The pyrender release whose API this module follows.
__version__ = "0.1.45"


def __getattr__(name):
    known = {
        "Renderer": "use OffscreenRenderer (pinhole has no OpenGL renderer object)",
        "Trackball": "pose the camera node yourself (scene.set_pose)",
        "Font": "draw text on the returned image (e.g. with PIL)",
        "FontCache": "draw text on the returned image (e.g. with PIL)",
        "Skin": "pose the mesh's vertices yourself",
    }
    if name in known:
        raise NotImplementedError(f"pinhole.pyrender does not implement {name}; {known[name]}")
    raise AttributeError(f"module 'pinhole.pyrender' has no attribute {name!r}")


__all__ = [
    "Camera",
    "DEFAULT_Z_FAR",
    "DEFAULT_Z_NEAR",
    "DirectionalLight",
    "GLTF",
    "IntrinsicsCamera",
    "Light",
    "MAX_N_LIGHTS",
    "Material",
    "Mesh",
    "MetallicRoughnessMaterial",
    "Node",
    "OffscreenRenderer",
    "OrthographicCamera",
    "PerspectiveCamera",
    "PointLight",
    "Primitive",
    "RenderFlags",
    "Sampler",
    "Scene",
    "SpecularGlossinessMaterial",
    "SpotLight",
    "TextAlign",
    "Texture",
    "Viewer",
]
