"""The objects of `pinhole.pyrender` that a scene holds: flags and constants,
cameras, lights, materials, textures, primitives and meshes, with pyrender
0.1.45's constructors, defaults and conventions. Pure Python and numpy;
`_render` maps them onto pinhole's cameras, lights and materials."""

from __future__ import annotations

import copy
import math

import numpy as np

#: pyrender's default near and far planes.
DEFAULT_Z_NEAR = 0.05
DEFAULT_Z_FAR = 100.0
#: pyrender's most lights of each kind (kept for scripts that read it).
MAX_N_LIGHTS = 4


def _unsupported(what, instead):
    """Raises NotImplementedError naming the missing piece and what to use."""
    raise NotImplementedError(
        f"pinhole.pyrender does not implement {what}; {instead}"
    )


def _positive(name, doc, message):
    """A float property that refuses values <= 0 with `message`, stored
    as ``_name`` (pyrender's validated camera attributes)."""
    attr = "_" + name

    def get(self):
        return getattr(self, attr)

    def set(self, value):
        value = float(value)
        if value <= 0.0:
            raise ValueError(message)
        setattr(self, attr, value)

    return property(get, set, doc=doc)


class RenderFlags:
    """Flags of `OffscreenRenderer.render`, combined with `|`."""

    NONE = 0
    DEPTH_ONLY = 1
    OFFSCREEN = 2
    FLIP_WIREFRAME = 4
    ALL_WIREFRAME = 8
    ALL_SOLID = 16
    SHADOWS_DIRECTIONAL = 32
    SHADOWS_POINT = 64
    SHADOWS_SPOT = 128
    SHADOWS_ALL = 32 | 64 | 128
    VERTEX_NORMALS = 256
    FACE_NORMALS = 512
    SKIP_CULL_FACES = 1024
    RGBA = 2048
    FLAT = 4096
    SEG = 8192


class TextAlign:
    """Caption alignments (`render_text` is not implemented)."""

    CENTER = 0
    CENTER_LEFT = 1
    CENTER_RIGHT = 2
    BOTTOM_LEFT = 3
    BOTTOM_RIGHT = 4
    BOTTOM_CENTER = 5
    TOP_LEFT = 6
    TOP_RIGHT = 7
    TOP_CENTER = 8


class GLTF:
    """glTF constants: sampler filters and wraps, primitive modes."""

    NEAREST = 9728
    LINEAR = 9729
    NEAREST_MIPMAP_NEAREST = 9984
    LINEAR_MIPMAP_NEAREST = 9985
    NEAREST_MIPMAP_LINEAR = 9986
    LINEAR_MIPMAP_LINEAR = 9987
    CLAMP_TO_EDGE = 33071
    MIRRORED_REPEAT = 33648
    REPEAT = 10497
    POINTS = 0
    LINES = 1
    LINE_LOOP = 2
    LINE_STRIP = 3
    TRIANGLES = 4
    TRIANGLE_STRIP = 5
    TRIANGLE_FAN = 6


def format_color_vector(value, length):
    """A colour as a float32 vector of `length`: ints are 0..255, floats
    0..1; a short vector is padded with ones (pyrender's rule)."""
    if isinstance(value, int):
        value = value / 255.0
    if isinstance(value, float):
        value = np.repeat(value, length)
    if isinstance(value, (list, tuple)):
        value = np.array(value)
    if not isinstance(value, np.ndarray):
        raise ValueError("Invalid vector data type")
    value = value.squeeze()
    if np.issubdtype(value.dtype, np.integer):
        value = value / 255.0
    if value.ndim != 1:
        raise ValueError("Format vector takes only 1-D vectors")
    if value.shape[0] < length:
        value = np.hstack((value, np.ones(length - value.shape[0])))
    return np.asarray(value[:length], dtype=np.float32)


def _color_array(value, n):
    """Per-vertex colours as float32 (n, 4) in [0, 1]."""
    a = np.asanyarray(value)
    if a.ndim == 1:
        a = np.tile(a, (n, 1))
    if np.issubdtype(a.dtype, np.integer):
        a = a / 255.0
    a = np.asarray(a, dtype=np.float32)
    if a.shape[1] == 3:
        a = np.hstack([a, np.ones((len(a), 1), np.float32)])
    return a[:, :4]


def _corners(b):
    """The 8 corners (8, 3) of the box b = [min, max]."""
    return np.array([[b[i, 0], b[j, 1], b[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])


class _Bounded:
    """`centroid`, `extents` and `scale` from a class's `bounds`."""

    @property
    def centroid(self):
        """(3,) float : The centre of `bounds`."""
        return np.mean(self.bounds, axis=0)

    @property
    def extents(self):
        """(3,) float : The sides of `bounds`."""
        return np.diff(self.bounds, axis=0).reshape(-1)

    @property
    def scale(self):
        """float : The diagonal of `bounds`."""
        return float(np.linalg.norm(self.extents))


# Cameras ----------------------------------------------------------------


class Camera:
    """The base of the cameras: near and far planes and a name."""

    def __init__(self, znear=DEFAULT_Z_NEAR, zfar=DEFAULT_Z_FAR, name=None):
        self.name = name
        self.znear = znear
        self.zfar = zfar

    @property
    def znear(self):
        """float : The distance to the near plane."""
        return self._znear

    @znear.setter
    def znear(self, value):
        value = float(value)
        if value < 0:
            raise ValueError("z-near must be >= 0.0")
        self._znear = value

    @property
    def zfar(self):
        """float : The distance to the far plane."""
        return self._zfar

    @zfar.setter
    def zfar(self, value):
        value = float(value)
        if value <= 0 or value <= self.znear:
            raise ValueError("zfar must be >0 and >znear")
        self._zfar = value

    def get_projection_matrix(self, width=None, height=None):
        """The OpenGL projection matrix for a `width`×`height` viewport."""
        raise NotImplementedError

    def _window(self, width, height):
        """(left, right, bottom, top) of the view window on the near plane
        (perspective) or of the box (orthographic), and whether parallel."""
        raise NotImplementedError


def _perspective_z(P, n, f):
    if f is None:
        P[2, 2] = -1.0
        P[2, 3] = -2.0 * n
    else:
        P[2, 2] = (f + n) / (n - f)
        P[2, 3] = (2 * f * n) / (n - f)


class PerspectiveCamera(Camera):
    """A perspective camera: vertical field of view `yfov` in radians,
    `aspectRatio` (None: the viewport's), `zfar` None for an infinite far
    plane."""

    def __init__(self, yfov, znear=DEFAULT_Z_NEAR, zfar=None, aspectRatio=None, name=None):
        super().__init__(znear=znear, zfar=DEFAULT_Z_FAR, name=name)
        self.yfov = yfov
        self.zfar = zfar
        self.aspectRatio = aspectRatio

    yfov = _positive("yfov", "float : The vertical field of view in radians.", "Field of view must be positive")

    @property
    def zfar(self):
        """float : The far plane, or None (infinite)."""
        return self._zfar

    @zfar.setter
    def zfar(self, value):
        if value is not None:
            value = float(value)
            if value <= 0 or value <= self.znear:
                raise ValueError("zfar must be >0 and >znear")
        self._zfar = value

    @property
    def aspectRatio(self):
        """float : Width over height of the view, or None (the viewport's)."""
        return self._aspectRatio

    @aspectRatio.setter
    def aspectRatio(self, value):
        if value is not None:
            value = float(value)
            if value <= 0.0:
                raise ValueError("Aspect ratio must be positive")
        self._aspectRatio = value

    def _aspect(self, width, height):
        if self.aspectRatio is not None:
            return self.aspectRatio
        if width is None or height is None:
            raise ValueError("Aspect ratio of camera must be defined")
        return float(width) / float(height)

    def get_projection_matrix(self, width=None, height=None):
        a = self._aspect(width, height)
        t = math.tan(self.yfov / 2.0)
        P = np.zeros((4, 4))
        P[0, 0] = 1.0 / (a * t)
        P[1, 1] = 1.0 / t
        P[3, 2] = -1.0
        _perspective_z(P, self.znear, self.zfar)
        return P

    def _window(self, width, height):
        top = self.znear * math.tan(self.yfov / 2.0)
        right = top * self._aspect(width, height)
        return -right, right, -top, top, False


class OrthographicCamera(Camera):
    """An orthographic camera showing `[-xmag, xmag] × [-ymag, ymag]`; as in
    pyrender, the viewport's aspect replaces `xmag` when rendering."""

    def __init__(self, xmag, ymag, znear=DEFAULT_Z_NEAR, zfar=DEFAULT_Z_FAR, name=None):
        super().__init__(znear=znear, zfar=zfar, name=name)
        self.xmag = xmag
        self.ymag = ymag

    xmag = _positive("xmag", "float : The half-width of the view.", "X magnification must be positive")

    ymag = _positive("ymag", "float : The half-height of the view.", "Y magnification must be positive")

    znear = _positive("znear", "float : The distance to the near plane (> 0).", "z-near must be > 0.0")

    def _xmag_for(self, width, height):
        if width is not None and height is not None:
            return width / height * self.ymag
        return self.xmag

    def get_projection_matrix(self, width=None, height=None):
        xmag = self._xmag_for(width, height)
        n, f = self.znear, self.zfar
        P = np.zeros((4, 4))
        P[0, 0] = 1.0 / xmag
        P[1, 1] = 1.0 / self.ymag
        P[2, 2] = 2.0 / (n - f)
        P[2, 3] = (f + n) / (n - f)
        P[3, 3] = 1.0
        return P

    def _window(self, width, height):
        x = self._xmag_for(width, height)
        return -x, x, -self.ymag, self.ymag, True


class IntrinsicsCamera(Camera):
    """A pinhole camera from intrinsics: focal lengths `fx`, `fy` and
    principal point (`cx`, `cy`) in pixels, measured from the image's
    top-left corner with y down (OpenCV's), the camera looking down −z with
    y up (OpenGL's), as pyrender's."""

    def __init__(self, fx, fy, cx, cy, znear=DEFAULT_Z_NEAR, zfar=DEFAULT_Z_FAR, name=None):
        super().__init__(znear=znear, zfar=zfar, name=name)
        self.fx, self.fy, self.cx, self.cy = float(fx), float(fy), float(cx), float(cy)

    @property
    def zfar(self):
        """float : The far plane, or None (infinite)."""
        return self._zfar

    @zfar.setter
    def zfar(self, value):
        if value is not None:
            value = float(value)
            if value <= 0 or value <= self.znear:
                raise ValueError("zfar must be >0 and >znear")
        self._zfar = value

    def get_projection_matrix(self, width, height):
        w, h = float(width), float(height)
        P = np.zeros((4, 4))
        P[0, 0] = 2.0 * self.fx / w
        P[1, 1] = 2.0 * self.fy / h
        P[0, 2] = 1.0 - 2.0 * self.cx / w
        P[1, 2] = 2.0 * self.cy / h - 1.0
        P[3, 2] = -1.0
        _perspective_z(P, self.znear, self.zfar)
        return P

    def _window(self, width, height):
        # The frustum whose glFrustum matrix is get_projection_matrix's.
        n = self.znear
        return (
            -n * self.cx / self.fx,
            n * (width - self.cx) / self.fx,
            n * (self.cy - height) / self.fy,
            n * self.cy / self.fy,
            False,
        )


# Lights -----------------------------------------------------------------


class Light:
    """The base of the lights: `color` (RGB) and `intensity`."""

    def __init__(self, color=None, intensity=None, name=None):
        self.name = name
        self.color = np.ones(3) if color is None else color
        self.intensity = 1.0 if intensity is None else intensity

    @property
    def color(self):
        """(3,) float32 : The light's colour."""
        return self._color

    @color.setter
    def color(self, value):
        self._color = format_color_vector(value, 3)

    @property
    def intensity(self):
        """float : The light's intensity (lux or candela, as pyrender's)."""
        return self._intensity

    @intensity.setter
    def intensity(self, value):
        self._intensity = float(value)


class DirectionalLight(Light):
    """A directional light shining down its node's −z axis (intensity in
    lux)."""


class PointLight(Light):
    """A point light at its node's origin (intensity in candela); `range`
    is accepted and, as in pyrender's shader, not used."""

    def __init__(self, color=None, intensity=None, range=None, name=None):
        super().__init__(color=color, intensity=intensity, name=name)
        self.range = range


class SpotLight(PointLight):
    """A spot light at its node's origin shining down its −z axis, full
    within `innerConeAngle` and fading to nothing at `outerConeAngle`
    (radians)."""

    def __init__(
        self,
        color=None,
        intensity=None,
        range=None,
        innerConeAngle=0.0,
        outerConeAngle=np.pi / 4.0,
        name=None,
    ):
        super().__init__(color=color, intensity=intensity, range=range, name=name)
        if not 0.0 <= outerConeAngle <= np.pi / 2.0:
            raise ValueError("Invalid value for outer cone angle")
        if not 0.0 <= innerConeAngle <= outerConeAngle:
            raise ValueError("Invalid value for inner cone angle")
        self.innerConeAngle = float(innerConeAngle)
        self.outerConeAngle = float(outerConeAngle)


# Textures and materials -------------------------------------------------


class Sampler:
    """How a texture is filtered and wrapped (glTF constants, `GLTF.*`)."""

    def __init__(
        self,
        name=None,
        magFilter=None,
        minFilter=None,
        wrapS=GLTF.REPEAT,
        wrapT=GLTF.REPEAT,
    ):
        self.name = name
        self.magFilter = GLTF.LINEAR if magFilter is None else magFilter
        self.minFilter = GLTF.LINEAR_MIPMAP_LINEAR if minFilter is None else minFilter
        self.wrapS = wrapS
        self.wrapT = wrapT


def _texture_source(source):
    """An image (numpy array or PIL image) as a uint8 array (H, W, C)."""
    if source is None:
        return None
    if not isinstance(source, np.ndarray):
        source = np.array(source.convert("RGBA") if getattr(source, "mode", "") == "P" else source)
    if np.issubdtype(source.dtype, np.floating):
        source = np.array(source * 255.0, dtype=np.uint8)
    else:
        source = source.astype(np.uint8)
    if source.ndim == 2:
        source = source[:, :, None]
    return source


class Texture:
    """An image texture: `source` a numpy array (uint8 0..255 or float
    0..1) or a PIL image, top row first, with a `sampler`."""

    def __init__(
        self,
        name=None,
        sampler=None,
        source=None,
        source_channels=None,
        width=None,
        height=None,
        tex_type=None,
        data_format=None,
    ):
        self.name = name
        self.sampler = Sampler() if sampler is None else sampler
        self.source = _texture_source(source)
        self.source_channels = source_channels
        self.width = width if self.source is None else self.source.shape[1]
        self.height = height if self.source is None else self.source.shape[0]
        self.tex_type = tex_type
        self.data_format = data_format

    def _rgba(self):
        """The image as uint8 (H, W, 3 or 4)."""
        s = self.source
        if s is None:
            _unsupported("a Texture without a source image", "give Texture(source=array)")
        c = s.shape[2]
        if c == 1:
            s = np.repeat(s, 3, axis=2)
        elif c == 2:
            s = np.concatenate([np.repeat(s[:, :, :1], 3, axis=2), s[:, :, 1:2]], axis=2)
        return s[:, :, :4]

    def delete(self):
        """Nothing to free (pyrender frees its OpenGL texture)."""


def _as_texture(value, what):
    if value is None or isinstance(value, Texture):
        return value
    if isinstance(value, np.ndarray) or hasattr(value, "convert"):
        return Texture(source=value)
    raise TypeError(f"{what} must be a Texture, an image array or a PIL image")


class Material:
    """The base of the materials: emission, alpha mode, sidedness,
    smoothness and wireframe."""

    def __init__(
        self,
        name=None,
        normalTexture=None,
        occlusionTexture=None,
        emissiveTexture=None,
        emissiveFactor=None,
        alphaMode=None,
        alphaCutoff=None,
        doubleSided=False,
        smooth=True,
        wireframe=False,
    ):
        self.name = name
        self.normalTexture = _as_texture(normalTexture, "normalTexture")
        self.occlusionTexture = _as_texture(occlusionTexture, "occlusionTexture")
        self.emissiveTexture = _as_texture(emissiveTexture, "emissiveTexture")
        self.emissiveFactor = (
            np.zeros(3, np.float32)
            if emissiveFactor is None
            else format_color_vector(emissiveFactor, 3)
        )
        self.alphaMode = "OPAQUE" if alphaMode is None else alphaMode
        self.alphaCutoff = 0.5 if alphaCutoff is None else alphaCutoff
        self.doubleSided = doubleSided
        self.smooth = smooth
        self.wireframe = wireframe

    @property
    def alphaMode(self):
        """str : OPAQUE, MASK or BLEND."""
        return self._alphaMode

    @alphaMode.setter
    def alphaMode(self, value):
        if value not in ("OPAQUE", "MASK", "BLEND"):
            raise ValueError("Invalid alpha mode {}".format(value))
        self._alphaMode = value

    @property
    def is_transparent(self):
        """bool : Whether the material blends."""
        return self.alphaMode == "BLEND"


class MetallicRoughnessMaterial(Material):
    """A glTF metallic-roughness material; mapped onto pinhole's Phong
    material as `docs/PYRENDER.md` describes."""

    def __init__(
        self,
        name=None,
        normalTexture=None,
        occlusionTexture=None,
        emissiveTexture=None,
        emissiveFactor=None,
        alphaMode=None,
        alphaCutoff=None,
        doubleSided=False,
        smooth=True,
        wireframe=False,
        baseColorFactor=None,
        baseColorTexture=None,
        metallicFactor=1.0,
        roughnessFactor=1.0,
        metallicRoughnessTexture=None,
    ):
        super().__init__(
            name=name,
            normalTexture=normalTexture,
            occlusionTexture=occlusionTexture,
            emissiveTexture=emissiveTexture,
            emissiveFactor=emissiveFactor,
            alphaMode=alphaMode,
            alphaCutoff=alphaCutoff,
            doubleSided=doubleSided,
            smooth=smooth,
            wireframe=wireframe,
        )
        self.baseColorFactor = (
            np.ones(4, np.float32) if baseColorFactor is None else format_color_vector(baseColorFactor, 4)
        )
        self.baseColorTexture = _as_texture(baseColorTexture, "baseColorTexture")
        self.metallicFactor = float(metallicFactor)
        self.roughnessFactor = float(roughnessFactor)
        self.metallicRoughnessTexture = _as_texture(metallicRoughnessTexture, "metallicRoughnessTexture")


class SpecularGlossinessMaterial(Material):
    """Not implemented: raises NotImplementedError."""

    def __init__(self, *args, **kwargs):
        _unsupported(
            "SpecularGlossinessMaterial",
            "use MetallicRoughnessMaterial (or pinhole.Material's Phong coefficients directly)",
        )


# Primitives and meshes --------------------------------------------------


class Primitive:
    """A drawable part of a mesh: vertex `positions` (n, 3) with optional
    `normals`, `texcoord_0`, `color_0`, triangle `indices` (m, 3) (None:
    consecutive triples), a `material`, a `mode` (`GLTF.TRIANGLES` or
    `GLTF.POINTS`) and instancing `poses` (k, 4, 4)."""

    def __init__(
        self,
        positions,
        normals=None,
        tangents=None,
        texcoord_0=None,
        texcoord_1=None,
        color_0=None,
        joints_0=None,
        weights_0=None,
        indices=None,
        material=None,
        mode=None,
        targets=None,
        poses=None,
    ):
        mode = GLTF.TRIANGLES if mode is None else mode
        if mode not in (GLTF.TRIANGLES, GLTF.POINTS):
            names = {1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 5: "TRIANGLE_STRIP", 6: "TRIANGLE_FAN"}
            _unsupported(
                f"Primitive(mode=GLTF.{names.get(mode, mode)})",
                "give triangles (GLTF.TRIANGLES with indices) or points (GLTF.POINTS)",
            )
        for value, what in ((joints_0, "joints_0"), (weights_0, "weights_0")):
            if value is not None:
                _unsupported(f"Primitive({what}=...): skinning", "pass posed positions")
        if targets is not None:
            _unsupported("Primitive(targets=...): morph targets", "pass the morphed positions")
        self.positions = np.ascontiguousarray(positions, dtype=np.float32)
        n = len(self.positions)
        self.normals = None if normals is None else np.ascontiguousarray(normals, dtype=np.float32)
        self.tangents = tangents
        self.texcoord_0 = None if texcoord_0 is None else np.ascontiguousarray(texcoord_0, dtype=np.float32)
        self.texcoord_1 = texcoord_1
        self.color_0 = None if color_0 is None else _color_array(color_0, n)
        self.indices = None if indices is None else np.asarray(indices, dtype=np.int64)
        self.material = material
        self.mode = mode
        self.poses = None if poses is None else np.asarray(poses, dtype=float).reshape(-1, 4, 4)
        self._pinhole = None  # the converted mesh, made when first rendered

    @property
    def material(self):
        """Material : The primitive's material."""
        return self._material

    @material.setter
    def material(self, value):
        if value is None:
            value = MetallicRoughnessMaterial()
        elif not isinstance(value, Material):
            raise TypeError("Object material must be of type Material")
        self._material = value

    @property
    def bounds(self):
        """(2, 3) float : The box around the positions."""
        p = self.positions
        return np.array([p.min(axis=0), p.max(axis=0)])

    @property
    def is_transparent(self):
        """bool : Whether the material blends or a colour has alpha < 1."""
        if self.material.is_transparent:
            return True
        return self.color_0 is not None and bool(np.any(self.color_0[:, 3] < 1))


class Mesh(_Bounded):
    """A mesh: a list of primitives, visible or not."""

    def __init__(self, primitives, name=None, weights=None, is_visible=True):
        self.primitives = primitives
        self.name = name
        self.weights = weights
        self.is_visible = is_visible

    @property
    def bounds(self):
        """(2, 3) float : The box around every primitive, instances included."""
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        for p in self.primitives:
            b = p.bounds
            if p.poses is not None:
                c = _corners(b)
                w = np.einsum("kij,cj->kci", p.poses[:, :3, :3], c) + p.poses[:, None, :3, 3]
                b = np.array([w.reshape(-1, 3).min(axis=0), w.reshape(-1, 3).max(axis=0)])
            lo = np.minimum(lo, b[0])
            hi = np.maximum(hi, b[1])
        return np.array([lo, hi])

    @property
    def is_transparent(self):
        """bool : Whether any primitive is transparent."""
        return any(p.is_transparent for p in self.primitives)

    @staticmethod
    def from_points(points, colors=None, normals=None, is_visible=True, poses=None):
        """A point cloud: `points` (n, 3), optional per-point `colors` (n, 3|4)."""
        prim = Primitive(positions=points, normals=normals, color_0=colors, mode=GLTF.POINTS, poses=poses)
        return Mesh(primitives=[prim], is_visible=is_visible)

    @staticmethod
    def from_trimesh(mesh, material=None, is_visible=True, poses=None, wireframe=False, smooth=True):
        """A mesh from a `trimesh.Trimesh` (or a list of them, one primitive
        each), with pyrender's rules: vertex or face colours and textures
        from the mesh's visual, `smooth` vertex normals or faceted ones,
        `material` overriding the visual's, instancing `poses`."""
        import trimesh

        if isinstance(mesh, (list, tuple, set, np.ndarray)):
            meshes = list(mesh)
        elif isinstance(mesh, trimesh.Trimesh):
            meshes = [mesh]
        else:
            raise TypeError("Expected a Trimesh or a list, got a {}".format(type(mesh)))
        prims = []
        for m in meshes:
            if smooth:
                positions, normals, indices = m.vertices.copy(), m.vertex_normals.copy(), m.faces.copy()
            else:
                positions = m.vertices[m.faces].reshape((3 * len(m.faces), 3))
                normals = np.repeat(m.face_normals, 3, axis=0)
                indices = None
            colors, uvs, mat = _trimesh_visual(m, smooth, material)
            if material is not None:
                mat = copy.deepcopy(material)
            if mat is None:
                mat = MetallicRoughnessMaterial(
                    alphaMode="BLEND", baseColorFactor=[0.3, 0.3, 0.3, 1.0], metallicFactor=0.2, roughnessFactor=0.8
                )
            mat.wireframe = wireframe
            prims.append(
                Primitive(
                    positions=positions,
                    normals=normals,
                    texcoord_0=uvs,
                    color_0=colors,
                    indices=indices,
                    material=mat,
                    mode=GLTF.TRIANGLES,
                    poses=poses,
                )
            )
        return Mesh(primitives=prims, is_visible=is_visible)


def _trimesh_visual(m, smooth, material):
    """(colours, uvs, material) from a trimesh's visual, as pyrender reads it."""
    import trimesh

    colors = uvs = None
    visual = m.visual
    if not visual.defined:
        return colors, uvs, material
    plain = dict(alphaMode="BLEND", baseColorFactor=[1.0, 1.0, 1.0, 1.0], metallicFactor=0.2, roughnessFactor=0.8)
    if material is None and visual.kind == "vertex":
        vc = visual.vertex_colors.copy()
        colors = vc if smooth else vc[m.faces].reshape((3 * len(m.faces), vc.shape[1]))
        material = MetallicRoughnessMaterial(**plain)
    elif material is None and visual.kind == "face":
        if smooth:
            raise ValueError("Cannot use face colors with a smooth mesh")
        colors = np.repeat(visual.face_colors, 3, axis=0)
        material = MetallicRoughnessMaterial(**plain)
    if visual.kind == "texture":
        if visual.uv is not None:
            uv = visual.uv.copy()
            uvs = uv if smooth else uv[m.faces].reshape((3 * len(m.faces), uv.shape[1]))
        if material is None:
            mat = visual.material
            if isinstance(mat, trimesh.visual.material.PBRMaterial):
                material = MetallicRoughnessMaterial(
                    normalTexture=mat.normalTexture,
                    occlusionTexture=mat.occlusionTexture,
                    emissiveTexture=mat.emissiveTexture,
                    emissiveFactor=mat.emissiveFactor,
                    alphaMode="BLEND",
                    baseColorFactor=mat.baseColorFactor,
                    baseColorTexture=mat.baseColorTexture,
                    metallicFactor=mat.metallicFactor,
                    roughnessFactor=mat.roughnessFactor,
                    metallicRoughnessTexture=mat.metallicRoughnessTexture,
                    doubleSided=mat.doubleSided,
                    alphaCutoff=mat.alphaCutoff,
                )
            elif isinstance(mat, trimesh.visual.material.SimpleMaterial):
                gloss = mat.kwargs.get("Ns", 1.0)
                if isinstance(gloss, list):
                    gloss = float(gloss[0])
                material = MetallicRoughnessMaterial(
                    alphaMode="BLEND",
                    roughnessFactor=(2 / (gloss + 2)) ** 0.25,
                    baseColorFactor=mat.diffuse,
                    baseColorTexture=mat.image,
                )
            elif isinstance(mat, MetallicRoughnessMaterial):
                material = mat
    return colors, uvs, material
