"""Rendering one job on a worker: the scene cache, the camera's matrices,
the output files (written atomically, the same bytes wherever they are
made) and the manifest record.

`Worker` is what every backend runs: the local backend's worker processes
hold one each, the Ray backend's actors are one each.
"""

from __future__ import annotations

import hashlib
import io
import os
import socket
import time
import traceback
from collections import OrderedDict
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

import pinhole

from .jobs import job_hash, public, resolve_scene

#: Output file formats: ``png+npy`` (colour as an sRGB PNG, every other
#: output a NumPy ``.npy``) or ``exr`` (one multi-channel OpenEXR file).
FORMATS = ("png+npy", "exr")
#: What an EXR frame renders besides the job's outputs so its file holds
#: them: the EXR writer stores N, albedo and both ids together.
_EXR_AUX = ("normal", "albedo", "instance_id", "triangle_id")

# OpenCV's camera axes (x right, y down, z forward) from OpenGL's (x right,
# y up, looking down -z).
_CV_FROM_GL = np.diag([1.0, -1.0, -1.0, 1.0])


def version() -> str:
    """The installed pinhole package's version."""
    try:
        from importlib.metadata import version as v

        return v("pinhole")
    except Exception:  # pragma: no cover - not installed as a distribution
        return "unknown"


def file_names(job: Dict[str, Any], fmt: str) -> Dict[str, str]:
    """The files a job's frame is written to, by output (relative to the
    output folder): ``ID.png`` for colour and ``ID.OUTPUT.npy`` for the
    rest, or ``{"exr": "ID.exr"}``."""
    fid = job["id"]
    if fmt == "exr":
        return {"exr": f"{fid}.exr"}
    return {o: f"{fid}.png" if o == "color" else f"{fid}.{o}.npy" for o in job["outputs"]}


def camera_matrices(
    camera: "pinhole.Camera", scene: "pinhole.Scene", width: int, height: int
) -> Dict[str, Any]:
    """The manifest's camera fields for `camera` at `width`×`height`:

    - ``world_to_camera.opengl``: 4×4, world → OpenGL camera axes (x right,
      y up, the camera looking down −z), the renderer's own view matrix;
    - ``world_to_camera.opencv``: 4×4, world → OpenCV camera axes (x right,
      y down, z forward): the OpenGL one with its y and z rows negated;
    - ``projection``: the 4×4 OpenGL clip-from-camera matrix; pixel
      ``(col, row)`` with the image's top-left corner at (0, 0) is
      ``((ndc_x + 1) W/2, (1 − ndc_y) H/2)``, pixel centres at +0.5;
    - ``K``: 3×3 OpenCV intrinsics for the OpenCV camera axes, pixel
      coordinates with the CENTRE of the top-left pixel at (0, 0) (so
      ``cx = W/2 − 0.5`` for a centred camera); None unless the projection
      is a perspective one.
    """
    view, proj = camera.matrices(scene, width, height)
    view = np.asarray(view, dtype=np.float64)
    proj = np.asarray(proj, dtype=np.float64)
    K = None
    if proj[3, 2] == -1.0 and proj[3, 3] == 0.0 and proj[3, 0] == 0.0 and proj[3, 1] == 0.0:
        # With OpenCV axes (x, y, z) = (x, -y, -z) of OpenGL's: ndc_x =
        # P00 x/z - P01 y/z - P02, u = (ndc_x + 1) W/2 - 0.5; ndc_y = P10 x/z
        # - P11 y/z - P12, v = (1 - ndc_y) H/2 - 0.5.
        w2, h2 = width / 2.0, height / 2.0
        K = [
            [proj[0, 0] * w2, -proj[0, 1] * w2, w2 * (1.0 - proj[0, 2]) - 0.5],
            [-proj[1, 0] * h2, proj[1, 1] * h2, h2 * (1.0 + proj[1, 2]) - 0.5],
            [0.0, 0.0, 1.0],
        ]
    # (+ 0.0 turns the -0.0s of negated zeros into 0.0.)
    return {
        "K": None if K is None else (np.array(K) + 0.0).tolist(),
        "projection": (proj + 0.0).tolist(),
        "world_to_camera": {
            "opencv": (_CV_FROM_GL @ view + 0.0).tolist(),
            "opengl": (view + 0.0).tolist(),
        },
    }


def _npy_bytes(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(array), allow_pickle=False)
    return buf.getvalue()


def write_atomic(path: str, data: bytes) -> None:
    """Writes `data` to `path` by a temporary name in the same folder, then
    a rename: a reader sees the old file or the whole new one."""
    folder = os.path.dirname(path) or "."
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(
        folder, f".{os.path.basename(path)}.{socket.gethostname()}.{os.getpid()}.tmp"
    )
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


class FrameError(Exception):
    """A frame's own failure (its scene, camera or settings), not its
    worker's: retrying it elsewhere gives the same error."""


class Worker:
    """Renders jobs, keeping the last `max_scenes` scenes loaded (keyed by
    path, modification time and size, so an edited file is loaded again)
    and a prepared `pinhole.Renderer` per scene and settings, so a worker
    loads and prepares each scene once for all its frames.

    `threads` is the render threads per frame unless a job's settings say.
    """

    def __init__(self, threads: Optional[int] = None, name: str = "", max_scenes: int = 4) -> None:
        self.threads = threads
        self.name = name or f"{socket.gethostname()}:{os.getpid()}"
        self.max_scenes = max_scenes
        self._scenes: "OrderedDict[Tuple, Tuple[pinhole.Scene, Dict]]" = OrderedDict()
        self.loads = 0

    def ping(self) -> str:
        """The worker's name (Ray uses it to know an actor is up)."""
        return self.name

    def _scene(self, where: str) -> Tuple[Tuple, "pinhole.Scene", Dict, bool]:
        if where.startswith("builtin:"):
            key: Tuple = (where,)
        else:
            try:
                st = os.stat(where)
            except FileNotFoundError:
                raise FrameError(f"scene {where}: not found") from None
            except OSError as e:
                raise FrameError(f"scene {where}: {e.strerror or e}") from None
            key = (where, st.st_mtime_ns, st.st_size)
        hit = self._scenes.get(key)
        if hit is not None:
            self._scenes.move_to_end(key)
            return key, hit[0], hit[1], True
        try:
            scene = (
                pinhole.Scene.builtin(where[len("builtin:") :])
                if where.startswith("builtin:")
                else pinhole.Scene.load(where)
            )
        except pinhole.PinholeError as e:
            raise FrameError(f"scene {where}: {e}") from None
        self.loads += 1
        self._scenes[key] = (scene, {})
        while len(self._scenes) > self.max_scenes:
            self._scenes.popitem(last=False)
        return key, scene, self._scenes[key][1], False

    def _camera(self, job: Dict[str, Any], scene: "pinhole.Scene") -> "pinhole.Camera":
        cam = job["camera"]
        projection = job["settings"].get("projection", "perspective")
        if cam == "auto":
            return pinhole.Camera.auto(projection=projection)
        if "index" in cam:
            return pinhole.Camera.from_scene(scene, cam["index"])
        return pinhole.Camera.look_at(
            cam["eye"],
            cam["target"],
            cam["up"],
            fov=cam["fov"],
            near=cam.get("near"),
            far=cam.get("far"),
            projection=projection,
        )

    def render(
        self, job: Dict[str, Any], out_dir: str, fmt: str = "png+npy", collect: bool = False
    ) -> Dict[str, Any]:
        """Renders one job; returns ``{"record": …}`` (the manifest line; with
        `collect` also ``"data"``, the files' bytes by name, which are then
        not written here) or ``{"error": …}`` for a frame that cannot be
        rendered. Files go to `out_dir` atomically."""
        t0 = time.perf_counter()
        try:
            return self._render(job, out_dir, fmt, collect, t0)
        except FrameError as e:
            error = str(e)
        except (pinhole.PinholeError, TypeError, ValueError) as e:
            error = f"{type(e).__name__}: {e}"
        except OSError as e:
            error = f"writing the frame: {e}"
        except Exception:  # pragma: no cover - a bug: keep the trace in failed.jsonl
            error = "internal error: " + traceback.format_exc(limit=5)
        return {"error": error, "worker": self.name}

    def _render(
        self, job: Dict[str, Any], out_dir: str, fmt: str, collect: bool, t0: float
    ) -> Dict[str, Any]:
        key, scene, renderers, cached = self._scene(resolve_scene(job))
        settings = dict(job["settings"])
        settings.pop("projection", None)
        renderer_name = settings.pop("renderer", "raster")
        if self.threads is not None:
            settings.setdefault("threads", self.threads)
        rkey = (renderer_name, tuple(sorted((k, repr(v)) for k, v in settings.items())))
        renderer = renderers.get(rkey)
        if renderer is None:
            renderer = renderers[rkey] = pinhole.Renderer(scene, renderer_name, **settings)
        t_load = time.perf_counter() - t0
        camera = self._camera(job, scene)
        width, height = job["size"]
        outputs = list(job["outputs"])
        if fmt == "exr":
            if "color" not in outputs:
                raise FrameError("format exr: the job's outputs must include 'color'")
            if any(o in _EXR_AUX for o in outputs):
                outputs += [o for o in _EXR_AUX if o not in outputs]
            if "depth" not in outputs:
                outputs.append("depth")
        frame = renderer.render(camera, width, height, outputs=outputs, linear=fmt == "exr")
        names = file_names(job, fmt)
        data = self._encode(frame, names, fmt)
        if not collect:
            for name, blob in data.items():
                write_atomic(os.path.join(out_dir, names[name]), blob)
        record = {
            "id": job["id"],
            "job_hash": job_hash(public(job)),
            "scene": job["scene"],
            "files": names,
            "bytes": {k: len(v) for k, v in data.items()},
            "sha256": {k: hashlib.sha256(v).hexdigest() for k, v in data.items()},
            "size": job["size"],
            "outputs": job["outputs"],
            "camera": job["camera"],
            **self._matrices(job, camera, scene),
            "settings": job["settings"],
            "seed": job["seed"],
            "render_time_s": round(time.perf_counter() - t0, 6),
            "scene_load_s": None if cached else round(t_load, 6),
            "worker": self.name,
            "pinhole_version": version(),
        }
        out: Dict[str, Any] = {"record": record}
        if collect:
            out["data"] = data
        return out

    def _matrices(
        self, job: Dict[str, Any], camera: "pinhole.Camera", scene: "pinhole.Scene"
    ) -> Dict[str, Any]:
        if "viewport" in job["settings"]:
            # The viewport setting maps the view into part of the image:
            # the matrices below would not describe the pixels.
            return {"K": None, "projection": None, "world_to_camera": None}
        return camera_matrices(camera, scene, *job["size"])

    @staticmethod
    def _encode(frame: "pinhole.Render", names: Dict[str, str], fmt: str) -> Dict[str, bytes]:
        if fmt == "exr":
            import tempfile

            # The EXR writer takes a path: write it to a private temporary
            # file and read its bytes back.
            fd, tmp = tempfile.mkstemp(suffix=".exr")
            os.close(fd)
            try:
                frame.save(tmp)
                with open(tmp, "rb") as f:
                    return {"exr": f.read()}
            finally:
                os.unlink(tmp)
        out: Dict[str, bytes] = {}
        for name in names:
            out[name] = frame.png() if name == "color" else _npy_bytes(frame[name])
        return out


def expected_files(job: Dict[str, Any], fmt: str) -> List[str]:
    """The file names (relative) a finished frame of `job` has."""
    return sorted(file_names(job, fmt).values())
