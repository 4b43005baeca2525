"""Batch jobs: one frame each, read from JSON Lines, validated up front.

A job is a dict (the normalized form of one line of a job file):

    {"id": "bunny-007", "scene": "models/bunny.ply",
     "camera": {"eye": [...], "target": [...], "up": [0, 1, 0], "fov": 40},
     "size": [640, 480], "outputs": ["color", "depth", "normal", "instance_id"],
     "settings": {...}, "seed": 7}

`normalize` fills the defaults and checks every field; `read_jobs` reads a
file and reports every bad line (with its number) at once; `job_hash` is
the hash the manifest keeps to know whether a job changed.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import pinhole

#: What a frame renders when its job names no outputs.
DEFAULT_OUTPUTS = ("color", "depth", "normal", "instance_id")
#: The image size of a job that gives none.
DEFAULT_SIZE = (640, 480)
#: The keys a job line may have.
JOB_KEYS = ("id", "scene", "camera", "size", "outputs", "settings", "seed")
#: The keys of an explicit camera.
CAMERA_KEYS = ("eye", "target", "up", "fov", "near", "far")
#: Frame ids: path segments of letters, digits, ``.``, ``_`` and ``-``,
#: not starting with a dot (so no ``..`` and no hidden files).
_ID_SEGMENT = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9._-]*$")
_MAX_DIMENSION = 16384


class JobError(pinhole.SettingsError):
    """A job file or job set is invalid; ``problems`` lists each bad job as
    ``(line, message)`` (line numbers from 1; for a list of jobs the index
    plus one)."""

    def __init__(self, problems: List[Tuple[int, str]], source: str = "jobs") -> None:
        self.problems = problems
        self.source = source
        lines = [f"{source}:{n}: {msg}" for n, msg in problems]
        super().__init__(
            f"{len(problems)} invalid job{'s' if len(problems) != 1 else ''}:\n"
            + "\n".join(lines)
        )


def _vec3(value: Any, what: str) -> List[float]:
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 3
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        or not all(math.isfinite(v) for v in value)
    ):
        raise ValueError(f"{what}: expected 3 finite numbers, got {json.dumps(value)}")
    return [float(v) for v in value]


def _camera(value: Any) -> Union[str, Dict[str, Any]]:
    if value == "auto" or value is None:
        return "auto"
    if not isinstance(value, dict):
        raise ValueError(
            'camera: expected "auto", {"index": N} or {"eye": [...], "target": [...]}, '
            f"got {json.dumps(value)}"
        )
    if "index" in value:
        if set(value) != {"index"}:
            raise ValueError("camera: an indexed camera has only the key 'index'")
        i = value["index"]
        if not isinstance(i, int) or isinstance(i, bool) or i < 0:
            raise ValueError(f"camera.index: expected an integer >= 0, got {json.dumps(i)}")
        return {"index": i}
    unknown = sorted(set(value) - set(CAMERA_KEYS))
    if unknown:
        raise ValueError(
            f"camera: unknown key {unknown[0]!r} (expected index or {', '.join(CAMERA_KEYS)})"
        )
    for key in ("eye", "target"):
        if key not in value:
            raise ValueError(f"camera: '{key}' is missing")
    cam: Dict[str, Any] = {
        "eye": _vec3(value["eye"], "camera.eye"),
        "target": _vec3(value["target"], "camera.target"),
        "up": _vec3(value.get("up", [0, 1, 0]), "camera.up"),
    }
    fov = value.get("fov", 40)
    if not isinstance(fov, (int, float)) or isinstance(fov, bool) or not 0 < fov < 180:
        raise ValueError(f"camera.fov: expected degrees in (0, 180), got {json.dumps(fov)}")
    cam["fov"] = float(fov)
    for key in ("near", "far"):
        if key in value:
            v = value[key]
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0:
                raise ValueError(f"camera.{key}: expected a positive number, got {json.dumps(v)}")
            cam[key] = float(v)
    return cam


def _settings(value: Any) -> Dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"settings: expected an object, got {json.dumps(value)}")
    for name in value:
        if name != "renderer" and name not in pinhole.SETTINGS:
            raise ValueError(
                f"settings: unknown setting {name!r} (see pinhole.SETTINGS or `pinhole settings`)"
            )
    return dict(sorted(value.items()))


_checked_settings: Dict[str, Optional[str]] = {}


def check_settings(settings: Dict[str, Any]) -> None:
    """Raises ValueError when the library refuses a setting's value (checked
    by preparing a renderer for an empty scene; results are remembered)."""
    key = json.dumps(settings, sort_keys=True)
    if key not in _checked_settings:
        s = dict(settings)
        renderer = s.pop("renderer", "raster")
        # The projection is applied to the camera (a setting would override
        # the camera the manifest describes): checked against its words.
        projection = s.pop("projection", None)
        words = next(d["words"] for d in pinhole.SETTING_TABLE if d["name"] == "projection")
        try:
            if projection is not None and projection not in words:
                raise pinhole.SettingsError(
                    f"setting projection: expected {', '.join(words)}, got {projection!r}"
                )
            pinhole.Renderer(pinhole.Scene(), renderer, **s)
            _checked_settings[key] = None
        except (pinhole.PinholeError, TypeError, ValueError) as e:
            _checked_settings[key] = str(e)
    if _checked_settings[key] is not None:
        raise ValueError(f"settings: {_checked_settings[key]}")


def normalize(line: Any) -> Dict[str, Any]:
    """The job `line` (a dict) checked, with its defaults filled in; raises
    ValueError with the first problem."""
    if not isinstance(line, dict):
        raise ValueError(f"expected a JSON object, got {json.dumps(line)[:60]}")
    unknown = sorted(set(line) - set(JOB_KEYS))
    if unknown:
        raise ValueError(f"unknown key {unknown[0]!r} (expected {', '.join(JOB_KEYS)})")
    if "id" not in line:
        raise ValueError("'id' is missing")
    fid = line["id"]
    if not isinstance(fid, str) or not all(_ID_SEGMENT.match(s) for s in fid.split("/")):
        raise ValueError(
            f"id: expected letters, digits, '.', '_', '-' (and '/' between folders), "
            f"not starting with '.', got {json.dumps(fid)}"
        )
    if "scene" not in line:
        raise ValueError("'scene' is missing")
    scene = line["scene"]
    if not isinstance(scene, str) or not scene:
        raise ValueError(f"scene: expected a path or 'builtin:NAME', got {json.dumps(scene)}")
    if scene.startswith("builtin:") and scene[len("builtin:") :] not in pinhole.BUILTIN_SCENES:
        raise ValueError(
            f"scene: unknown built-in scene {scene!r} "
            f"(expected one of {', '.join('builtin:' + b for b in pinhole.BUILTIN_SCENES)})"
        )
    size = line.get("size", list(DEFAULT_SIZE))
    if (
        not isinstance(size, (list, tuple))
        or len(size) != 2
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in size)
        or not all(1 <= v <= _MAX_DIMENSION for v in size)
    ):
        raise ValueError(
            f"size: expected [width, height], integers 1..{_MAX_DIMENSION}, got {json.dumps(size)}"
        )
    outputs = line.get("outputs", list(DEFAULT_OUTPUTS))
    if isinstance(outputs, str):
        outputs = [outputs]
    if not isinstance(outputs, (list, tuple)) or not outputs:
        raise ValueError(f"outputs: expected a non-empty list, got {json.dumps(outputs)}")
    for o in outputs:
        if o not in pinhole.OUTPUTS:
            raise ValueError(f"outputs: unknown output {o!r} (expected {', '.join(pinhole.OUTPUTS)})")
    outputs = [o for o in pinhole.OUTPUTS if o in outputs]
    settings = _settings(line.get("settings"))
    seed = line.get("seed")
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool)):
        raise ValueError(f"seed: expected an integer, got {json.dumps(seed)}")
    camera = _camera(line.get("camera", "auto"))
    if isinstance(camera, dict) and "index" in camera and "projection" in settings:
        raise ValueError("settings.projection: a scene's own camera keeps its projection")
    check_settings(settings)
    return {
        "id": fid,
        "scene": scene,
        "camera": camera,
        "size": [size[0], size[1]],
        "outputs": outputs,
        "settings": settings,
        "seed": seed,
    }


def job_hash(job: Dict[str, Any]) -> str:
    """The SHA-256 of the normalized job's canonical JSON: what resume
    compares to decide whether a frame's job changed."""
    text = json.dumps(job, sort_keys=True, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


def validate(jobs: Iterable[Any], source: str = "jobs") -> List[Dict[str, Any]]:
    """Every job of `jobs` (dicts) normalized; raises `JobError` listing
    every bad one (and every repeated id) before anything is rendered."""
    out: List[Dict[str, Any]] = []
    problems: List[Tuple[int, str]] = []
    seen: Dict[str, int] = {}
    for n, line in enumerate(jobs, 1):
        try:
            # (jobs from read_jobs keep their private keys: the folder
            # their scenes are relative to)
            job = normalize(public(line) if isinstance(line, dict) else line)
            if isinstance(line, dict) and "_base" in line:
                job["_base"] = line["_base"]
        except ValueError as e:
            problems.append((n, str(e)))
            continue
        if job["id"] in seen:
            problems.append((n, f"id {job['id']!r} repeats line {seen[job['id']]}"))
            continue
        seen[job["id"]] = n
        job["_line"] = n
        out.append(job)
    if problems:
        raise JobError(problems, source)
    return out


def read_jobs(path: Union[str, "os.PathLike[str]"]) -> List[Dict[str, Any]]:
    """The jobs of a JSON Lines file, validated (`validate`); blank lines and
    lines starting with ``#`` are skipped. Relative scene paths are relative
    to the file's folder. Raises `JobError` listing every bad line."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except FileNotFoundError:
        raise pinhole.MissingInputError(f"job file {path}: not found") from None
    except OSError as e:
        raise pinhole.InputError(f"job file {path}: {e.strerror or e}") from None
    base = os.path.dirname(os.path.abspath(path))
    lines: List[Tuple[int, Any]] = []
    problems: List[Tuple[int, str]] = []
    for n, raw in enumerate(text.splitlines(), 1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        try:
            lines.append((n, json.loads(raw)))
        except json.JSONDecodeError as e:
            problems.append((n, f"not JSON: {e.msg} at column {e.colno}"))
    jobs: List[Dict[str, Any]] = []
    try:
        jobs = validate((v for _, v in lines), path)
    except JobError as e:
        problems += [(lines[i - 1][0], msg) for i, msg in e.problems]
    if problems:
        raise JobError(sorted(problems), path)
    for job in jobs:
        job["_line"] = lines[job["_line"] - 1][0]
        job["_base"] = base
    return jobs


def resolve_scene(job: Dict[str, Any]) -> str:
    """The job's scene as a worker loads it: ``builtin:NAME`` as is, a path
    made absolute (against the job file's folder, else the current one)."""
    scene = job["scene"]
    if scene.startswith("builtin:"):
        return scene
    return os.path.abspath(os.path.join(job.get("_base") or os.getcwd(), scene))


def public(job: Dict[str, Any]) -> Dict[str, Any]:
    """The job without the runner's private keys (``_line``, ``_base``)."""
    return {k: v for k, v in job.items() if not k.startswith("_")}


def orbit(
    scene: str,
    n: int,
    elevation: float = 20.0,
    radius: Optional[float] = None,
    target: Optional[Sequence[float]] = None,
    fov: float = 40.0,
    size: Sequence[int] = DEFAULT_SIZE,
    outputs: Sequence[str] = DEFAULT_OUTPUTS,
    settings: Optional[Dict[str, Any]] = None,
    prefix: Optional[str] = None,
    start: float = 0.0,
) -> List[Dict[str, Any]]:
    """`n` jobs looking at `target` from a circle around it (up is +y),
    `elevation` degrees above its horizontal plane, at distance `radius`,
    the first at azimuth `start` degrees (0: on +z), turning about +y.

    `target` None is the centre of the scene's bounding box; `radius` None
    the distance at which the box's bounding sphere just fits the view at
    `fov` (either loads the scene once here). Ids are ``PREFIX-000``…
    (prefix: the scene file's stem, or the built-in scene's name)."""
    if not isinstance(n, int) or n < 1:
        raise pinhole.SettingsError(f"orbit: n must be a positive integer, got {n!r}")
    if target is None or radius is None:
        centre, r = _bounding_sphere(scene)
        if target is None:
            target = centre
        if radius is None:
            half = math.radians(fov) / 2
            half = min(half, math.atan(math.tan(half) * size[0] / size[1]))
            radius = (r + math.dist(centre, target)) / math.sin(half)
    target = [float(v) for v in target]
    if not radius > 0:
        raise pinhole.SettingsError(f"orbit: radius must be positive, got {radius!r}")
    if prefix is None:
        prefix = _stem(scene)
    width = max(3, len(str(n - 1)))
    el = math.radians(elevation)
    out = []
    for k in range(n):
        az = math.radians(start + 360.0 * k / n)
        eye = [
            target[0] + radius * math.cos(el) * math.sin(az),
            target[1] + radius * math.sin(el),
            target[2] + radius * math.cos(el) * math.cos(az),
        ]
        out.append(
            {
                "id": f"{prefix}-{k:0{width}d}",
                "scene": scene,
                "camera": {"eye": eye, "target": target, "up": [0.0, 1.0, 0.0], "fov": fov},
                "size": list(size),
                "outputs": list(outputs),
                "settings": dict(settings or {}),
            }
        )
    return out


def _stem(scene: str) -> str:
    if scene.startswith("builtin:"):
        return scene[len("builtin:") :]
    return os.path.splitext(os.path.basename(scene))[0]


def _bounding_sphere(scene: str) -> Tuple[List[float], float]:
    s = (
        pinhole.Scene.builtin(scene[len("builtin:") :])
        if scene.startswith("builtin:")
        else pinhole.Scene.load(scene)
    )
    lo, hi = s.bounds()
    return [(a + b) / 2 for a, b in zip(lo, hi)], 0.5 * math.dist(lo, hi)


def jobs(
    scenes: Iterable[str],
    cameras: Union[str, Iterable[Any]] = "auto",
    size: Sequence[int] = DEFAULT_SIZE,
    outputs: Sequence[str] = DEFAULT_OUTPUTS,
    settings: Optional[Dict[str, Any]] = None,
    seed: Optional[int] = None,
) -> List[Dict[str, Any]]:
    """Every scene × every camera: ``cameras`` is ``"auto"``, or a list of
    cameras as a job writes them (``"auto"``, ``{"index": N}``, ``{"eye":
    …}``). Ids are ``STEM-VIEW`` (the scene's file stem, the camera's index
    from 000; a stem repeated between scenes gets its scene's index too)."""
    scenes = list(scenes)
    cams = ["auto"] if cameras == "auto" else list(cameras)
    stems = [_stem(s) for s in scenes]
    width = max(3, len(str(len(cams) - 1)))
    out = []
    for si, (scene, stem) in enumerate(zip(scenes, stems)):
        if stems.count(stem) > 1:
            stem = f"{stem}.{si}"
        for ci, cam in enumerate(cams):
            job: Dict[str, Any] = {
                "id": f"{stem}-{ci:0{width}d}",
                "scene": scene,
                "camera": cam,
                "size": list(size),
                "outputs": list(outputs),
                "settings": dict(settings or {}),
            }
            if seed is not None:
                job["seed"] = seed
            out.append(job)
    return out


def write_jobs(jobs_: Iterable[Dict[str, Any]], path: Union[str, "os.PathLike[str]"]) -> None:
    """Writes jobs as a JSON Lines job file (one compact line each)."""
    with open(path, "w", encoding="utf-8") as f:
        for job in jobs_:
            f.write(json.dumps(public(job), separators=(",", ":")) + "\n")
