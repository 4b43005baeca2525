"""`OffscreenRenderer`: renders a `pinhole.pyrender.Scene` with
`pinhole.render` and returns pyrender's outputs.

The pyrender scene is turned into a `pinhole.Scene` once per structure
(which nodes, meshes, materials and lights, and the mode the flags ask
for: shaded, flat or geometry only) and kept; between renders only the
nodes' transforms are updated. Each primitive's mesh is converted once (a
one-object `pinhole.Scene` kept on the primitive) and placed with
`Scene.add_object_from`, so meshes are shared, not copied. Point clouds are
drawn as camera-facing squares of `point_size` pixels, built for each
render. The camera becomes a `pinhole.Camera.from_pose` with pyrender's
exact frustum. See docs/PYRENDER.md for the mapping of materials and lights.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

import pinhole

from ._objects import (
    GLTF,
    DirectionalLight,
    IntrinsicsCamera,
    MetallicRoughnessMaterial,
    PointLight,
    RenderFlags,
    SpotLight,
    _unsupported,
)

#: Flags that change nothing here; using one warns once.
_IGNORED = {
    RenderFlags.VERTEX_NORMALS: "VERTEX_NORMALS (pyrender draws normal vectors as lines; use outputs=('normal',))",
    RenderFlags.FACE_NORMALS: "FACE_NORMALS (pyrender draws normal vectors as lines; use outputs=('normal',))",
}
_warned = set()

#: The far plane used for pyrender's infinite one (zfar=None), as a
#: multiple of the near plane.
_INFINITE_FAR = 2.0**20

#: Where in a pixel (x right, y down, from its top-left corner) pyrender's
#: depth and colour are sampled when it renders with multisampling (every
#: mode but SEG): its depth is the 4× multisample buffer's sample 0, which
#: Mesa places at (0.375, 0.125) from the bottom-left (the standard 4×
#: pattern), measured here on llvmpipe. SEG renders without multisampling,
#: at pixel centres.
MSAA_SAMPLE = (0.375, 0.875)

#: Point lights' attenuation (0, 0, k): the notes' min(1, 1/(k d²)) is
#: 1/(k d²) for every d > 1/√k, and the colour is scaled by k back.
_ATT = 1.0e4


def _warn_once(key, message):
    if key not in _warned:
        _warned.add(key)
        warnings.warn(message, UserWarning, stacklevel=3)


def _srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _linear_to_srgb8(c):
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    s = np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)
    return np.round(s * 255.0).astype(np.uint8)


def _gl_bytes(c):
    """uint8 of colours in [0, 1] as OpenGL converts them (Mesa)."""
    c = np.clip(np.asarray(c, dtype=np.float32), 0, 1)
    return np.rint(c * np.float32(255.0)).astype(np.uint8)


# Materials ---------------------------------------------------------------

_FILTERS = {
    GLTF.NEAREST: "nearest",
    GLTF.LINEAR: "bilinear",
    GLTF.NEAREST_MIPMAP_NEAREST: "nearest",
    GLTF.LINEAR_MIPMAP_NEAREST: "bilinear",
    GLTF.NEAREST_MIPMAP_LINEAR: "trilinear",
    GLTF.LINEAR_MIPMAP_LINEAR: "trilinear",
}
_WRAPS = {GLTF.REPEAT: "repeat", GLTF.CLAMP_TO_EDGE: "clamp", GLTF.MIRRORED_REPEAT: "mirror"}


def _sampler_args(texture):
    s = texture.sampler
    mag = _FILTERS.get(s.magFilter, "bilinear")
    return dict(
        min_filter=_FILTERS.get(s.minFilter, "trilinear"),
        mag_filter="nearest" if mag == "nearest" else "bilinear",
        wrap_u=_WRAPS.get(s.wrapS, "repeat"),
        wrap_v=_WRAPS.get(s.wrapT, "repeat"),
    )


def _material_key(m):
    """What of a material the pinhole material depends on (for the cache)."""
    if not isinstance(m, MetallicRoughnessMaterial):
        return (id(m),)
    return (
        id(m),
        m.baseColorFactor.tobytes(),
        m.metallicFactor,
        m.roughnessFactor,
        m.emissiveFactor.tobytes(),
        m.alphaMode,
        m.doubleSided,
        m.wireframe,
        id(m.baseColorTexture),
        id(m.emissiveTexture),
    )


def _pinhole_material(m, mode, colors):
    """The pinhole material for pyrender material `m` in `mode` ("shaded",
    "flat" or "geometry"); `colors` is a colour texture standing for the
    primitive's vertex colours (or None)."""
    if mode == "geometry":
        return pinhole.Material(double_sided=False)
    if m.normalTexture is not None:
        _warn_once("normalTexture", "pinhole.pyrender: normalTexture is ignored (meshes here have no tangents)")
    if m.occlusionTexture is not None or m.metallicRoughnessTexture is not None:
        _warn_once("mrtex", "pinhole.pyrender: occlusion and metallic-roughness textures are ignored")
    base = np.asarray(m.baseColorFactor, dtype=np.float64)
    tex = m.baseColorTexture
    extra = {}
    image = None
    if colors is not None:
        image = colors
        if tex is not None:
            _warn_once("colortex", "pinhole.pyrender: a primitive with both vertex colours and a texture uses its colours")
        extra = dict(min_filter="nearest", mag_filter="nearest", wrap_u="clamp", wrap_v="clamp")
    elif tex is not None:
        image = tex._rgba()
        extra = _sampler_args(tex)
    opacity = float(base[3]) if m.alphaMode == "BLEND" else 1.0
    if mode == "flat":
        # pyrender's flat shader writes the base colour as it is: emission
        # of its sRGB-decoded value encodes back to the same bytes.
        return pinhole.Material(
            color=(0.0, 0.0, 0.0),
            ambient=(0.0, 0.0, 0.0),
            specular=(0.0, 0.0, 0.0),
            emissive=tuple(_srgb_to_linear(np.clip(base[:3], 0, 1))),
            emissive_texture=image,
            opacity=opacity,
            double_sided=bool(m.doubleSided),
            **extra,
        )
    # The glTF loader's mapping (one implementation, in the library).
    coeffs = pinhole.Material.metallic_roughness(tuple(base[:3]), m.metallicFactor, m.roughnessFactor)
    emissive = np.asarray(m.emissiveFactor, dtype=np.float64) ** 2
    args = dict(
        **coeffs,
        emissive=tuple(emissive),
        opacity=opacity,
        double_sided=bool(m.doubleSided),
        texture=image,
        **extra,
    )
    if m.emissiveTexture is not None and image is None:
        args.update(emissive_texture=m.emissiveTexture._rgba(), **_sampler_args(m.emissiveTexture))
    return pinhole.Material(**args)


# Meshes -----------------------------------------------------------------


def _color_texture(colors):
    """A texture with one texel per colour (linear RGBA in [0, 1]) and the
    uv of each texel's centre."""
    n = len(colors)
    w = min(n, 4096)
    h = -(-n // w)
    img = np.zeros((h * w, 4), np.uint8)
    img[:n, :3] = _linear_to_srgb8(colors[:, :3])
    img[:n, 3] = np.round(np.clip(colors[:, 3], 0, 1) * 255)
    k = np.arange(n)
    uv = np.stack([(k % w + 0.5) / w, 1.0 - (k // w + 0.5) / h], axis=1).astype(np.float32)
    return img.reshape(h, w, 4), uv


def _converted(prim):
    """(one-object pinhole.Scene, colour texture or None) of a triangle
    primitive, converted once and kept on the primitive."""
    # The arrays themselves (kept alive here, so compared by identity).
    key = (prim.positions, prim.indices, prim.normals, prim.texcoord_0, prim.color_0)
    if prim._pinhole is not None and all(a is b for a, b in zip(prim._pinhole[0], key)):
        return prim._pinhole[1], prim._pinhole[2]
    v = prim.positions
    f = prim.indices
    if f is None:
        f = np.arange(len(v) - len(v) % 3, dtype=np.int64).reshape(-1, 3)
    f = f.reshape(-1, 3)
    nrm, uv = prim.normals, prim.texcoord_0
    colors = None
    if prim.color_0 is not None:
        c = prim.color_0
        if np.all(c == c[0]):
            colors = c[:1]
            uvs = None
        else:
            # One colour per face (the mean of its corners): faces get their
            # own corners so that each can sample its own texel.
            if not np.all(c[f] == c[f][:, :1]):
                _warn_once("vertex colours", "pinhole.pyrender: vertex colours are averaged over each face")
            colors = c[f].mean(axis=1)
            v = v[f].reshape(-1, 3)
            nrm = None if nrm is None else nrm[f].reshape(-1, 3)
            f = np.arange(len(v), dtype=np.int64).reshape(-1, 3)
            uvs = None
        image, texel_uv = _color_texture(colors)
        uv = np.repeat(texel_uv, 3, axis=0) if len(colors) > 1 else np.tile(texel_uv, (len(v), 1))
        colors = image
    src = pinhole.Scene()
    if nrm is not None and not np.all(np.isfinite(nrm)):
        nrm = None
    src.add_mesh(v, f, normals=nrm, uvs=uv)
    prim._pinhole = (key, src, colors)
    return src, colors


def _point_quads(points, colors, cam_pose, camera, width, height, point_size):
    """Camera-facing squares of `point_size` pixels at world `points`:
    (vertices, faces, uvs or None, colour texture or None)."""
    view = np.linalg.inv(cam_pose)
    p = points @ view[:3, :3].T + view[:3, 3]
    left, right, bottom, top, ortho = camera._window(width, height)
    n = camera.znear
    sx = 0.5 * point_size * (right - left) / width
    sy = 0.5 * point_size * (top - bottom) / height
    if not ortho:
        d = -p[:, 2] / n
        sx, sy = sx * d, sy * d
    else:
        sx, sy = np.full(len(p), sx), np.full(len(p), sy)
    corners = np.empty((len(p), 4, 3))
    for k, (a, b) in enumerate(((-1, -1), (1, -1), (1, 1), (-1, 1))):
        corners[:, k, 0] = p[:, 0] + a * sx
        corners[:, k, 1] = p[:, 1] + b * sy
        corners[:, k, 2] = p[:, 2]
    world = corners.reshape(-1, 3) @ cam_pose[:3, :3].T + cam_pose[:3, 3]
    base = 4 * np.arange(len(p))[:, None]
    faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]]).astype(np.int64)
    uv = image = None
    if colors is not None and len(colors):
        image, texel = _color_texture(colors)
        uv = np.repeat(texel, 4, axis=0)
    return world.astype(np.float32), faces, uv, image


# Lights -----------------------------------------------------------------


def _add_light(ps, light, pose):
    rgb = np.asarray(light.color, dtype=np.float64) * light.intensity / math.pi
    direction = tuple(-pose[:3, 2])
    position = tuple(pose[:3, 3])
    if isinstance(light, DirectionalLight):
        ps.add_light("directional", direction=direction, color=tuple(rgb))
    elif isinstance(light, SpotLight):
        outer = max(light.outerConeAngle, 1e-4)
        inner = min(light.innerConeAngle, outer)
        # pyrender's smooth step, squared, is 1/4 halfway between the
        # cones: a cos^e falloff matched there, cut at the outer cone.
        mid = 0.5 * (inner + outer)
        falloff = math.log(0.25) / math.log(math.cos(mid)) if 0 < mid < math.pi / 2 else 1.0
        ps.add_light(
            "spot",
            position=position,
            direction=direction,
            color=tuple(rgb * _ATT),
            cone_angle=math.degrees(outer),
            falloff=falloff,
            attenuation=(0.0, 0.0, _ATT),
        )
    elif isinstance(light, PointLight):
        ps.add_light("point", position=position, color=tuple(rgb * _ATT), attenuation=(0.0, 0.0, _ATT))


# The renderer -----------------------------------------------------------


class _Built:
    """A pinhole scene built for one structure and mode, with its nodes."""

    def __init__(self, key, scene, placed, points, id_nodes):
        self.key = key
        self.scene = scene
        self.placed = placed  # [(pyrender node, pinhole node, world pose)]
        self.points = points  # [(pyrender node, primitive)]
        self.id_nodes = id_nodes  # instance id -> pyrender node


class OffscreenRenderer:
    """pyrender's offscreen renderer, drawn by pinhole on the CPU.

    `render(scene, flags, seg_node_map)` returns `(color, depth)` as
    pyrender: colour (H, W, 3) uint8 ((H, W, 4) with `RenderFlags.RGBA`),
    depth (H, W) float32, the linear z-distance from the camera, 0 where
    nothing is; `RenderFlags.DEPTH_ONLY` returns the depth alone.

    Beyond pyrender: `renderer="trace"` (the ray tracer), any of
    `pinhole.render`'s keyword settings (e.g. `threads=2`; the pixels do not
    depend on it), here as defaults or per `render` call, and
    `render(..., outputs=(...))` for the normal and id outputs.

    `match_msaa` (default True) samples each pixel where pyrender's
    multisampled depth buffer does (`MSAA_SAMPLE`, in every mode but SEG),
    so that depth matches pyrender's to its buffer's precision; False
    samples pixel centres, the exact depth at each pixel's centre.
    """

    def __init__(
        self, viewport_width, viewport_height, point_size=1.0, renderer="raster", match_msaa=True, **settings
    ):
        self.match_msaa = bool(match_msaa)
        self.viewport_width = viewport_width
        self.viewport_height = viewport_height
        self.point_size = point_size
        self.renderer = renderer
        self.settings = dict(settings)
        self._cache = {}
        #: After a render: the pyrender Node of each instance id.
        self.instance_nodes = ()

    @property
    def viewport_width(self):
        """int : The image width in pixels."""
        return self._width

    @viewport_width.setter
    def viewport_width(self, value):
        value = int(value)
        if value <= 0:
            raise ValueError("viewport_width must be positive")
        self._width = value

    @property
    def viewport_height(self):
        """int : The image height in pixels."""
        return self._height

    @viewport_height.setter
    def viewport_height(self, value):
        value = int(value)
        if value <= 0:
            raise ValueError("viewport_height must be positive")
        self._height = value

    @property
    def point_size(self):
        """float : The side of a drawn point, in pixels."""
        return self._point_size

    @point_size.setter
    def point_size(self, value):
        self._point_size = float(value)

    def delete(self):
        """Frees the kept scenes (pyrender frees its OpenGL context)."""
        self._cache = {}

    def render_text(self, *args, **kwargs):
        """Not implemented: raises NotImplementedError."""
        _unsupported("OffscreenRenderer.render_text", "draw captions on the returned image (e.g. with PIL)")

    # -- building ------------------------------------------------------

    def _structure(self, scene, mode, seg):
        """The cache key of what the built scene depends on, and the mesh
        nodes to draw in order."""
        nodes = [
            n
            for n in scene._nodes
            if n.mesh is not None and n.mesh.is_visible and (seg is None or n in seg)
        ]
        meshes = tuple(
            (
                id(n),
                id(n.mesh),
                tuple(
                    (id(p), _material_key(p.material), id(p.poses), id(p.positions), id(p.indices), id(p.color_0))
                    for p in n.mesh.primitives
                ),
            )
            for n in nodes
        )
        lights = ()
        if mode == "shaded":
            lights = tuple(
                (id(n), id(n.light), scene.get_pose(n).tobytes(), n.light.color.tobytes(), n.light.intensity,
                 getattr(n.light, "innerConeAngle", 0), getattr(n.light, "outerConeAngle", 0))
                for n in scene._nodes
                if n.light is not None
            )
        key = (mode, meshes, lights, scene.ambient_light.tobytes(), scene.bg_color.tobytes())
        return key, nodes

    @staticmethod
    def _refs(scene, nodes):
        """Everything whose id is in a key, kept alive with the built scene
        so that no id can be reused by a new object while it is cached."""
        refs = [scene]
        for n in scene._nodes:
            refs += [n, n.mesh, n.light]
        for n in nodes:
            for p in n.mesh.primitives:
                m = p.material
                refs += [p, m, p.poses, p.positions, p.indices, p.color_0]
                refs += [getattr(m, "baseColorTexture", None), m.emissiveTexture]
        return refs

    def _build(self, scene, key, nodes, mode, wire):
        ps = pinhole.Scene()
        # The bytes OpenGL clears to (float32 × 255, rounded half to even),
        # as the linear colour that pinhole's sRGB encoding turns into them.
        ps.background = tuple(_srgb_to_linear(_gl_bytes(scene.bg_color[:3]) / 255.0)) if mode != "geometry" else (0.0, 0.0, 0.0)
        ps.ambient = tuple(float(a) for a in scene.ambient_light) if mode == "shaded" else (0.0, 0.0, 0.0)
        placed, points, id_nodes = [], [], []
        for node in nodes:
            pose = scene.get_pose(node)
            pn = ps.add_node(0, pose)
            placed.append((node, pn, pose))
            for prim in node.mesh.primitives:
                if prim.mode == GLTF.POINTS:
                    if wire is None or wire[2]:
                        points.append((node, prim))
                    continue
                m = prim.material
                if wire is not None and bool(m.wireframe) != wire[1]:
                    continue
                src, colors = _converted(prim)
                mat = _pinhole_material(m, mode, colors)
                for local in [None] if prim.poses is None else prim.poses:
                    k = pn if local is None else ps.add_node(pn, local)
                    ps.add_object_from(src, 0, k, mat)
                    id_nodes.append(node)
        lit = False
        if mode == "shaded":
            for n in scene._nodes:
                if n.light is not None:
                    _add_light(ps, n.light, scene.get_pose(n))
                    lit = True
        if not lit:
            # An unlit scene stays unlit (pinhole would light it by default).
            ps.add_light("directional", direction=(0.0, 0.0, -1.0), color=(0.0, 0.0, 0.0))
        built = _Built(key, ps, placed, points, id_nodes)
        built.refs = self._refs(scene, nodes)
        return built

    def _scene_for(self, scene, mode, seg, wire):
        key, nodes = self._structure(scene, mode, seg)
        key = key + (wire,)
        slot = (id(scene), mode, wire)
        if any(k[0] != id(scene) for k in self._cache):
            # Another scene: keep only this one's (a loop making a new
            # scene per frame keeps one).
            self._cache = {}
        built = self._cache.get(slot)
        if built is None or built.key != key:
            built = self._build(scene, key, nodes, mode, wire)
            self._cache[slot] = built
        else:
            for i, (node, pn, old) in enumerate(built.placed):
                pose = scene.get_pose(node)
                if not np.array_equal(pose, old):
                    built.scene.set_transform(pn, pose)
                    built.placed[i] = (node, pn, pose)
        return built

    def _with_points(self, built, scene, mode, cam_pose, camera):
        """The built scene, plus this camera's point squares when it has
        point clouds; and the instance ids' nodes."""
        if not built.points:
            return built.scene, built.id_nodes
        ps = built.scene.copy()
        id_nodes = list(built.id_nodes)
        for node, prim in built.points:
            world = scene.get_pose(node)
            locals_ = [np.eye(4)] if prim.poses is None else prim.poses
            for local in locals_:
                m = world @ local
                pts = prim.positions @ m[:3, :3].T + m[:3, 3]
                colors = prim.color_0
                v, f, uv, image = _point_quads(
                    pts, colors, cam_pose, camera, self._width, self._height, self._point_size
                )
                # Points are drawn unlit, in their colours.
                mat = _pinhole_material(prim.material, "flat" if mode != "geometry" else mode, image)
                ps.add_mesh(v, f, uvs=uv, material=mat, name="points")
                id_nodes.append(node)
        return ps, id_nodes

    # -- rendering -----------------------------------------------------

    def render(self, scene, flags=RenderFlags.NONE, seg_node_map=None, renderer=None, outputs=None, **settings):
        """Renders `scene` from its main camera node; see the class."""
        cam_node = scene.main_camera_node
        if cam_node is None:
            raise ValueError("Scene has no camera: add one (scene.add(PerspectiveCamera(...), pose=...)) before rendering")
        for bit, what in _IGNORED.items():
            if flags & bit:
                _warn_once(bit, f"pinhole.pyrender ignores RenderFlags.{what}")
        w, h = self._width, self._height
        camera = cam_node.camera
        cam_pose = scene.get_pose(cam_node)
        depth_only = bool(flags & RenderFlags.DEPTH_ONLY)
        seg = bool(flags & RenderFlags.SEG)
        if seg or depth_only:
            mode = "geometry"
        elif flags & RenderFlags.FLAT:
            mode = "flat"
        else:
            mode = "shaded"
        seg_map = (seg_node_map or {}) if seg else None
        left, right, bottom, top, ortho = camera._window(w, h)
        if self.match_msaa and not seg:
            dx = (MSAA_SAMPLE[0] - 0.5) * (right - left) / w
            dy = (MSAA_SAMPLE[1] - 0.5) * (top - bottom) / h
            left, right, bottom, top = left + dx, right + dx, bottom - dy, top - dy
        far = camera.zfar if camera.zfar is not None else camera.znear * _INFINITE_FAR
        pcam = pinhole.Camera.from_pose(cam_pose, left, right, bottom, top, camera.znear, far, orthographic=ortho)
        opts = dict(self.settings)
        opts.update(settings)
        opts.setdefault("shadows", bool(flags & RenderFlags.SHADOWS_ALL) and mode == "shaded")
        if mode == "geometry":
            opts["cull"] = "back"
        elif flags & RenderFlags.SKIP_CULL_FACES:
            opts.setdefault("cull", "none")
        want = list(outputs) if outputs is not None else []
        need = {"depth"}
        if not (depth_only or seg):
            need.add("color")
        if seg or (flags & RenderFlags.RGBA) or outputs is not None:
            need.add("instance_id")
        need.update(want)
        passes = self._passes(scene, flags, mode, seg_map)
        results = []
        for wire, built in passes:
            ps, id_nodes = self._with_points(built, scene, mode, cam_pose, camera)
            o = dict(opts)
            if wire:
                o["wireframe"] = True
            out = pinhole.render(
                ps, pcam, w, h, renderer=renderer or self.renderer,
                outputs=[k for k in pinhole.OUTPUTS if k in need], **o
            )
            results.append((out, id_nodes))
        out, id_nodes = self._composite(results)
        self.instance_nodes = tuple(id_nodes)
        depth = out["depth"]
        np.copyto(depth, 0.0, where=np.isinf(depth))
        if seg:
            lut = np.zeros((len(id_nodes) + 1, 3), np.uint8)
            for i, node in enumerate(id_nodes):
                c = seg_map[node]
                c = np.repeat(c, 3) if not isinstance(c, (list, tuple, np.ndarray)) else np.asarray(c)
                lut[i] = np.clip(np.rint(np.asarray(c, dtype=np.float64)), 0, 255).astype(np.uint8)[:3]
            color = lut[out["instance_id"]]  # -1 picks the last row: black
        elif not depth_only:
            color = out["color"]
        if outputs is not None:
            out["depth"] = depth
            if seg:
                out["color"] = color
            return out
        if depth_only:
            return depth
        if flags & RenderFlags.RGBA:
            if seg:
                alpha = np.full(depth.shape, 255, np.uint8)
            else:
                a = np.array([self._alpha_of(n) for n in id_nodes] + [0.0])
                ids = out["instance_id"]
                alpha = np.where(ids >= 0, _gl_bytes(a)[ids], _gl_bytes(scene.bg_color[3]))
                alpha = alpha.astype(np.uint8)
            color = np.concatenate([color, alpha[:, :, None]], axis=2)
        return color, depth

    @staticmethod
    def _alpha_of(node):
        m = node.mesh.primitives[0].material
        base = getattr(m, "baseColorFactor", np.ones(4))
        return float(base[3]) if m.alphaMode == "BLEND" else 1.0

    def _passes(self, scene, flags, mode, seg_map):
        """[(wireframe?, built scene)]: one pass, or two (solid, wireframe)
        when some meshes are drawn as wireframes and some not."""
        seg = None if seg_map is None else set(seg_map)
        if mode == "geometry":
            return [(False, self._scene_for(scene, mode, seg, None))]
        flip = bool(flags & RenderFlags.FLIP_WIREFRAME)
        if flags & RenderFlags.ALL_WIREFRAME:
            return [(True, self._scene_for(scene, mode, seg, None))]
        kinds = {
            bool(p.material.wireframe) != flip
            for n in scene._nodes
            if n.mesh is not None and n.mesh.is_visible
            for p in n.mesh.primitives
            if p.mode != GLTF.POINTS
        }
        if kinds == {True}:
            return [(True, self._scene_for(scene, mode, seg, None))]
        if kinds != {True, False}:
            return [(False, self._scene_for(scene, mode, seg, None))]
        return [
            (False, self._scene_for(scene, mode, seg, ("wire", flip, True))),
            (True, self._scene_for(scene, mode, seg, ("wire", not flip, False))),
        ]

    @staticmethod
    def _composite(results):
        """One result from the passes: per pixel the nearest one's."""
        out, ids = results[0]
        if len(results) == 1:
            return out, ids
        out = dict(out)
        (o2, ids2) = results[1]
        near = o2["depth"] < out["depth"]
        for k in out:
            if k == "instance_id":
                shifted = np.where(o2[k] >= 0, o2[k] + len(ids), -1)
                out[k] = np.where(near, shifted, out[k])
            elif out[k].ndim == 3:
                out[k] = np.where(near[:, :, None], o2[k], out[k])
            else:
                out[k] = np.where(near, o2[k], out[k])
        return out, list(ids) + list(ids2)


class Viewer:
    """pyrender's interactive viewer: not available here."""

    def __init__(self, *args, **kwargs):
        raise NotImplementedError(
            "pinhole.pyrender has no interactive Viewer (it needs a window and OpenGL); "
            "render images with pinhole.pyrender.OffscreenRenderer(width, height).render(scene) instead"
        )
