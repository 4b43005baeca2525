"""Type stubs of the pinhole package (see the docstrings in the module)."""

from typing import Any, Iterable, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Vec3 = Sequence[float]

OUTPUTS: Tuple[str, ...]
SETTINGS: Tuple[str, ...]
SETTING_TABLE: Tuple[dict, ...]
BUILTIN_SCENES: Tuple[str, ...]
SHAPES: Tuple[str, ...]

class PinholeError(ValueError):
    """An error of the pinhole library, with the library's message."""

class InputError(PinholeError, OSError):
    """An input file exists but cannot be read (permissions, a folder)."""

class MissingInputError(InputError, FileNotFoundError):
    """An input file does not exist."""

class ParseError(PinholeError, ValueError):
    """An input file's content is malformed or uses what pinhole does not do."""

class SettingsError(PinholeError, ValueError):
    """A setting or parameter is impossible or out of range."""

class LimitsError(PinholeError, ValueError):
    """A request exceeds a documented limit (image size, triangle count)."""

class OutputError(PinholeError, OSError):
    """An output file could not be created or written."""

class InternalError(RuntimeError):
    """A bug in pinhole (the library panicked); the message asks for a report."""

class Material:
    def __init__(
        self,
        color: Vec3 = ...,
        *,
        ambient: Optional[Vec3] = ...,
        specular: Vec3 = ...,
        shininess: float = ...,
        emissive: Vec3 = ...,
        opacity: float = ...,
        reflectivity: Vec3 = ...,
        ior: float = ...,
        double_sided: bool = ...,
        name: str = ...,
        texture: Optional[ArrayLike] = None,
        emissive_texture: Optional[ArrayLike] = None,
        min_filter: str = "trilinear",
        mag_filter: str = "bilinear",
        wrap_u: str = "repeat",
        wrap_v: str = "repeat",
    ) -> None: ...
    @staticmethod
    def metallic_roughness(base: Vec3, metallic: float, roughness: float) -> dict: ...
    @property
    def color(self) -> Tuple[float, float, float]: ...
    @property
    def name(self) -> str: ...

class Scene:
    ambient: Tuple[float, float, float]
    background: Tuple[float, float, float]
    def __init__(self) -> None: ...
    @staticmethod
    def load(path: Union[str, "os.PathLike[str]"]) -> "Scene": ...
    @staticmethod
    def builtin(name: str = "default") -> "Scene": ...
    def add_shape(
        self,
        shape: str,
        node: int = 0,
        material: Optional[Material] = None,
        name: Optional[str] = None,
    ) -> int: ...
    def camera_names(self) -> list[str]: ...
    def add_node(
        self, parent: int = 0, transform: Optional[ArrayLike] = None, name: str = "node"
    ) -> int: ...
    def set_transform(self, node: int, transform: ArrayLike) -> None: ...
    def add_mesh(
        self,
        vertices: Any,
        faces: Optional[ArrayLike] = None,
        normals: Optional[ArrayLike] = None,
        uvs: Optional[ArrayLike] = None,
        material: Optional[Material] = None,
        node: Optional[int] = None,
        transform: Optional[ArrayLike] = None,
        name: str = "mesh",
    ) -> int: ...
    def add_instance(self, instance: int, node: int, material: Optional[Material] = None) -> int: ...
    def add_object_from(
        self, source: "Scene", instance: int, node: int, material: Optional[Material] = None
    ) -> int: ...
    def copy(self) -> "Scene": ...
    def __copy__(self) -> "Scene": ...
    def add_light(
        self,
        kind: str = "point",
        *,
        position: Optional[Vec3] = None,
        direction: Optional[Vec3] = None,
        color: Vec3 = ...,
        cone_angle: float = 30.0,
        falloff: float = 1.0,
        attenuation: Vec3 = ...,
    ) -> int: ...
    def add_sphere(
        self, center: Vec3, radius: float, material: Optional[Material] = None, name: str = "sphere"
    ) -> int: ...
    def add_plane(
        self, point: Vec3, normal: Vec3, material: Optional[Material] = None, name: str = "plane"
    ) -> int: ...
    @property
    def object_count(self) -> int: ...
    @property
    def instance_names(self) -> list[str]: ...
    @property
    def node_count(self) -> int: ...
    @property
    def light_count(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...
    def bounds(self) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]: ...

class Camera:
    @staticmethod
    def from_scene(scene: Scene, index: int = 0) -> "Camera": ...
    @staticmethod
    def from_pose(
        pose: ArrayLike,
        left: float,
        right: float,
        bottom: float,
        top: float,
        near: float,
        far: float,
        orthographic: bool = False,
    ) -> "Camera": ...
    @staticmethod
    def look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3 = ...,
        fov: float = 40.0,
        near: Optional[float] = None,
        far: Optional[float] = None,
        projection: str = "perspective",
        fovx: Optional[float] = None,
        frustum: Optional[Tuple[float, float, float, float]] = None,
    ) -> "Camera": ...
    @staticmethod
    def orthographic(
        eye: Vec3,
        target: Vec3,
        up: Vec3 = ...,
        height: Optional[float] = None,
        near: Optional[float] = None,
        far: Optional[float] = None,
    ) -> "Camera": ...
    @staticmethod
    def oblique(
        eye: Vec3,
        target: Vec3,
        up: Vec3 = ...,
        kind: str = "cabinet",
        height: Optional[float] = None,
        near: Optional[float] = None,
        far: Optional[float] = None,
    ) -> "Camera": ...
    @staticmethod
    def isometric(
        eye: Vec3,
        target: Vec3,
        up: Vec3 = ...,
        height: Optional[float] = None,
        near: Optional[float] = None,
        far: Optional[float] = None,
    ) -> "Camera": ...
    @staticmethod
    def auto(
        projection: str = "perspective",
        fov: float = 40.0,
        up: Vec3 = ...,
        target: Optional[Vec3] = None,
        fovx: Optional[float] = None,
    ) -> "Camera": ...
    @property
    def eye(self) -> Optional[Tuple[float, float, float]]: ...
    @property
    def target(self) -> Optional[Tuple[float, float, float]]: ...
    @property
    def fov(self) -> float: ...
    @property
    def projection(self) -> str: ...
    def matrices(
        self, scene: Scene, width: int, height: int
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

class Render(dict):
    stats: dict
    def __init__(
        self, arrays: Optional[dict] = None, stats: Optional[dict] = None, **more: Any
    ) -> None: ...
    def png(self) -> bytes: ...
    def save(self, path: Any, hdr: bool = False) -> None: ...
    def _repr_png_(self) -> Optional[bytes]: ...

def encode_png(image: ArrayLike) -> bytes: ...

class Renderer:
    scene: Scene
    def __init__(self, scene: Scene, renderer: str = "raster", **settings: Any) -> None: ...
    def render(
        self,
        camera: Optional[Camera] = None,
        width: int = 640,
        height: int = 480,
        outputs: Union[str, Iterable[str], None] = ...,
        linear: bool = False,
    ) -> Render: ...
    def render_many(
        self,
        cameras: Iterable[Camera],
        width: int = 640,
        height: int = 480,
        outputs: Union[str, Iterable[str], None] = ...,
        linear: bool = False,
    ) -> Render: ...
    def memory(self) -> dict: ...
    def counts(self) -> dict: ...
    def clear(self) -> None: ...
def render(
    scene: Scene,
    camera: Optional[Camera] = None,
    width: int = 640,
    height: int = 480,
    renderer: str = "raster",
    outputs: Union[str, Iterable[str], None] = ...,
    linear: bool = False,
    **settings: Any,
) -> Render: ...

import os
def cmyk(image: ArrayLike) -> npt.NDArray[np.uint8]: ...
def write_cmyk_tiff(path: Union[str, "os.PathLike[str]"], image: ArrayLike) -> None: ...
def write_cmyk_separations(
    prefix: Union[str, "os.PathLike[str]"], image: ArrayLike
) -> list[str]: ...
def scanout(image: ArrayLike, mode: str = "640x480@60", frames: int = 1) -> dict: ...
def write_vcd(
    path: Union[str, "os.PathLike[str]"],
    image: ArrayLike,
    mode: str = "640x480@60",
    frames: int = 1,
) -> None: ...
def render_svg(
    scene: Scene,
    camera: Optional[Camera] = None,
    width: int = 640,
    height: int = 480,
    **settings: Any,
) -> str: ...
