"""The driver: resume, scheduling with bounded in-flight work, retries of
frames whose worker died, and the local backend (worker processes on this
machine). The Ray backend (`ray_backend`) plugs into the same driver.

A backend offers workers; the driver gives each at most `depth` frames at
a time, preferring frames of the scene it already holds, and takes back
the frames of a worker that died (each retried at most `retries` times,
never recorded twice).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections import OrderedDict, deque
from dataclasses import dataclass, field
from multiprocessing.connection import wait as mp_wait
from typing import Any, Deque, Dict, Iterable, List, Optional, Tuple, Union

import pinhole

from .frame import FORMATS, Worker
from .jobs import read_jobs, resolve_scene, validate
from .store import Progress, Store, summary_line

BACKENDS = ("local", "ray")


@dataclass
class Summary:
    """What a run did: every job's frame is in exactly one of `rendered`
    (this run), `skipped` (finished by an earlier run) and `failed` (ids,
    with their errors in ``failed.jsonl``)."""

    total: int = 0
    rendered: List[str] = field(default_factory=list)
    skipped: List[str] = field(default_factory=list)
    failed: List[str] = field(default_factory=list)
    seconds: float = 0.0
    #: Frames whose worker died with them in flight (each given to another).
    frames_lost: int = 0

    def line(self) -> str:
        """The one-line summary the command prints."""
        return summary_line(
            self.total, len(self.rendered), len(self.skipped), len(self.failed), self.seconds
        )


class Lost(Exception):
    """A worker died with frames in flight."""


class LocalBackend:
    """`workers` processes on this machine (spawned, each with one `Worker`,
    so each loads a scene once for all the frames it is given); frames
    travel over a pipe per process, and a process that dies is replaced."""

    def __init__(self, workers: Optional[int] = None, threads: Optional[int] = None) -> None:
        cpus = os.cpu_count() or 1
        self.n = workers or cpus
        self.threads = threads if threads is not None else max(1, cpus // self.n)
        self._ctx = mp.get_context("spawn")
        self._procs: Dict[int, Tuple[Any, Any]] = {}
        self._next = 0
        self._tokens: Dict[int, List[int]] = {}
        self.replaced = 0

    def start(self, out_dir: str, fmt: str, collect: bool) -> None:
        self._args = (out_dir, fmt, collect)
        for _ in range(self.n):
            self._spawn()

    def _spawn(self) -> None:
        parent, child = self._ctx.Pipe()
        wid = self._next
        self._next += 1
        proc = self._ctx.Process(
            target=_local_main,
            args=(child, self.threads, wid, *self._args),
            name=f"pinhole-batch-{wid}",
            daemon=True,
        )
        proc.start()
        child.close()
        self._procs[wid] = (proc, parent)
        self._tokens[wid] = []

    def ready(self) -> List[int]:
        return list(self._procs)

    def pending(self) -> bool:
        return False

    def submit(self, wid: int, token: int, job: Dict[str, Any]) -> None:
        self._procs[wid][1].send((token, job))
        self._tokens[wid].append(token)

    def poll(self, timeout: float) -> List[Tuple[int, Dict[str, Any]]]:
        conns = {p[1]: wid for wid, p in self._procs.items()}
        sentinels = {p[0].sentinel: wid for wid, p in self._procs.items()}
        out: List[Tuple[int, Dict[str, Any]]] = []
        for obj in mp_wait(list(conns) + list(sentinels), timeout):
            wid = conns.get(obj, sentinels.get(obj))
            if wid not in self._procs:
                continue
            proc, conn = self._procs[wid]
            try:
                while conn.poll():
                    token, outcome = conn.recv()
                    self._tokens[wid].remove(token)
                    out.append((token, outcome))
                if obj in sentinels or not proc.is_alive():
                    raise EOFError
            except (EOFError, OSError):
                why = f"worker process {proc.pid} exited (code {proc.exitcode})"
                out += [(t, {"lost": why}) for t in self._tokens.pop(wid)]
                del self._procs[wid]
                conn.close()
                self.replaced += 1
                self._spawn()
        return out

    def close(self) -> None:
        for proc, conn in self._procs.values():
            try:
                conn.send(None)
            except OSError:
                pass
        for proc, conn in self._procs.values():
            proc.join(timeout=10)
            if proc.is_alive():
                proc.kill()
                proc.join()
            conn.close()
        self._procs.clear()


def _local_main(conn: Any, threads: int, wid: int, out_dir: str, fmt: str, collect: bool) -> None:
    import socket

    worker = Worker(threads, name=f"local-{wid}@{socket.gethostname()}:{os.getpid()}")
    while True:
        try:
            msg = conn.recv()
        except (EOFError, KeyboardInterrupt):
            return
        if msg is None:
            return
        token, job = msg
        conn.send((token, worker.render(job, out_dir, fmt, collect)))


class _Queue:
    """The frames to render, grouped by scene (in job order within each):
    a worker is given frames of the scene it last rendered while any are
    left, else of the scene fewest workers hold."""

    def __init__(self, jobs: Iterable[Dict[str, Any]]) -> None:
        self.groups: "OrderedDict[str, Deque[Dict[str, Any]]]" = OrderedDict()
        for job in jobs:
            self.groups.setdefault(resolve_scene(job), deque()).append(job)
        self.holds: Dict[Any, str] = {}

    def __bool__(self) -> bool:
        return bool(self.groups)

    def take(self, worker: Any) -> Dict[str, Any]:
        scene = self.holds.get(worker)
        if scene not in self.groups:
            held = list(self.holds.values())
            scene = min(self.groups, key=lambda s: (held.count(s), -len(self.groups[s])))
            self.holds[worker] = scene
        group = self.groups[scene]
        job = group.popleft()
        if not group:
            del self.groups[scene]
        return job

    def put_back(self, job: Dict[str, Any]) -> None:
        scene = resolve_scene(job)
        self.groups.setdefault(scene, deque()).appendleft(job)

    def forget(self, worker: Any) -> None:
        self.holds.pop(worker, None)


def drive(
    backend: Any,
    todo: List[Dict[str, Any]],
    store: Store,
    summary: Summary,
    retries: int,
    collect: bool,
    depth: int = 2,
    progress: Optional[Progress] = None,
    worker_timeout: float = 300.0,
) -> None:
    """Runs `todo` on `backend`, recording every frame in `store`."""
    queue = _Queue(todo)
    inflight: Dict[int, Tuple[Dict[str, Any], Any]] = {}
    load: Dict[Any, int] = {}
    attempts: Dict[str, int] = {}
    token = 0
    idle_since = time.monotonic()
    while queue or inflight:
        workers = backend.ready()
        for w in workers:
            while queue and load.get(w, 0) < depth:
                job = queue.take(w)
                token += 1
                inflight[token] = (job, w)
                load[w] = load.get(w, 0) + 1
                backend.submit(w, token, job)
        if not inflight:
            if not workers and not backend.pending():
                raise Lost("no worker is left to render on")
            if time.monotonic() - idle_since > worker_timeout:
                raise Lost(f"no worker became available in {worker_timeout:.0f} s")
        else:
            idle_since = time.monotonic()
        for tok, outcome in backend.poll(0.5):
            job, w = inflight.pop(tok)
            load[w] = load.get(w, 1) - 1
            if "record" in outcome:
                if collect:
                    store.write_files(outcome["record"], outcome["data"])
                store.done(outcome["record"])
                summary.rendered.append(job["id"])
                if progress:
                    progress.step()
            elif "error" in outcome:
                store.fail(job, outcome["error"], attempts.get(job["id"], 0) + 1, outcome.get("worker", ""))
                summary.failed.append(job["id"])
                if progress:
                    progress.step(failed=True)
            else:
                # (worker ids are never reused: a lost one is not seen again)
                summary.frames_lost += 1
                queue.forget(w)
                n = attempts[job["id"]] = attempts.get(job["id"], 0) + 1
                if n > retries:
                    store.fail(job, f"{outcome['lost']} ({n} times)", n, "")
                    summary.failed.append(job["id"])
                    if progress:
                        progress.step(failed=True)
                else:
                    queue.put_back(job)


def _load_jobs(jobs: Union[str, "os.PathLike[str]", Iterable[Dict[str, Any]]]) -> List[Dict[str, Any]]:
    if isinstance(jobs, (str, os.PathLike)):
        return read_jobs(jobs)
    out = validate(jobs)
    base = os.getcwd()
    for job in out:
        job.setdefault("_base", base)
    return out


def run(
    jobs: Union[str, "os.PathLike[str]", Iterable[Dict[str, Any]]],
    out_dir: Union[str, "os.PathLike[str]"],
    backend: str = "local",
    workers: Optional[int] = None,
    retries: int = 3,
    format: str = "png+npy",
    address: Optional[str] = None,
    collect: bool = False,
    progress: Optional[bool] = None,
    threads: Optional[int] = None,
) -> Summary:
    """Renders every frame of `jobs` (a job file's path, or job dicts) not
    already finished in `out_dir`; see docs/BATCH.md.

    `backend` ``"local"`` runs `workers` processes here (default: one per
    CPU; each renders with ``threads`` = CPUs / workers unless a job's
    settings say); ``"ray"`` runs `workers` actors (default: one per CPU
    of the cluster) on the Ray cluster at `address` (None: a new local
    one; ``"auto"``: the running one). A frame whose worker dies is given
    to another, at most `retries` times. `collect` (Ray) sends the files
    back to write here instead of on the workers. `progress` None shows
    the bar when stderr is a terminal.

    Invalid jobs raise `JobError` (every bad one listed) before anything
    renders; frames that fail are listed in ``failed.jsonl`` and in the
    summary's ``failed``.
    """
    if backend not in BACKENDS:
        raise pinhole.SettingsError(f"backend: expected local or ray, got {backend!r}")
    if format not in FORMATS:
        raise pinhole.SettingsError(f"format: expected png+npy or exr, got {format!r}")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise pinhole.SettingsError(f"workers: expected a positive integer, got {workers!r}")
    if not isinstance(retries, int) or retries < 0:
        raise pinhole.SettingsError(f"retries: expected an integer >= 0, got {retries!r}")
    t0 = time.monotonic()
    all_jobs = _load_jobs(jobs)
    store = Store(os.fspath(out_dir), format)
    summary = Summary(total=len(all_jobs))
    try:
        todo = store.plan(all_jobs)
        todo_ids = {j["id"] for j in todo}
        summary.skipped = [j["id"] for j in all_jobs if j["id"] not in todo_ids]
        if todo:
            if backend == "local":
                impl: Any = LocalBackend(workers, threads)
            else:
                from .ray_backend import RayBackend

                impl = RayBackend(workers, address, threads)
            bar = Progress(len(todo), enabled=progress)
            impl.start(store.out_dir, format, collect)
            try:
                drive(impl, todo, store, summary, retries, collect,
                      depth=getattr(impl, "depth", 2), progress=bar)
            finally:
                bar.close()
                impl.close()
    finally:
        store.close()
    summary.seconds = time.monotonic() - t0
    return summary
